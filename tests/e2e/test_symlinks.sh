#!/usr/bin/env bash
# test_symlinks.sh: a symlink planted in the output folder is never
# followed. Where an image or its temporary goes, it is replaced: the
# file outside keeps its bytes, and the output is a regular file in its
# place (the writer creates each file fresh with O_EXCL under a temporary
# name and renames it into place). Where a folder, the manifest or
# dataset.json goes, the run stops with 74 naming it, and nothing outside
# is written, --force or not. A scene's output.folder that leads out of
# the working directory through a link is refused (65, file:line:col),
# and the tar stream's temporary is never made through a link.
set -euo pipefail
root=${SDGC_SOURCE_ROOT:?} sdgc=${SDGC:?}
work=$(mktemp -d /tmp/sdgc-symlink-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
sed -e 's/resolution: \[512, 512\]/resolution: [16, 16]/' -e 's/subframes: 25/subframes: 1/' \
	"$root/examples/office/scene.yaml" > "$work/office.yaml"
"$sdgc" "$work/office.yaml" -n 2 -o "$work/ds" > /dev/null 2>&1

echo "precious" > "$work/victim"
ln -s "$work/victim" "$work/ds/rgb/00000002.png"          # where frame 2's image goes
ln -s "$work/victim" "$work/ds/depth/.00000002.exr.tmp"   # and its depth's temporary
"$sdgc" "$work/office.yaml" -n 3 --resume -o "$work/ds" > /dev/null 2> "$work/err" ||
	fail "the run failed: $(cat "$work/err")"
[ "$(cat "$work/victim")" = "precious" ] || fail "the symlink's target was written"
[ -f "$work/ds/rgb/00000002.png" ] && [ ! -L "$work/ds/rgb/00000002.png" ] || fail "rgb/00000002.png is not a regular file"
[ ! -L "$work/ds/depth/.00000002.exr.tmp" ] || fail "the planted temporary is still there"
"$sdgc" "$work/office.yaml" -n 3 -o "$work/fresh" > /dev/null 2>&1
cmp "$work/ds/rgb/00000002.png" "$work/fresh/rgb/00000002.png" || fail "frame 2 differs from a fresh run"

# Run sdgc expecting exit status $1 and a message naming $2; the rest are
# its arguments.
expect() {
	local want=$1 names=$2 got=0
	shift 2
	"$sdgc" "$@" > /dev/null 2> "$work/err" || got=$?
	[ "$got" = "$want" ] || fail "sdgc $*: exit $got, not $want: $(cat "$work/err")"
	grep -qF -- "$names" "$work/err" || fail "sdgc $*: the message does not name $names: $(cat "$work/err")"
}
untouched() { [ "$(cat "$work/victim")" = "precious" ] || fail "$1: the symlink's target was written"; }

# The manifest, with --force and with --resume.
rm -f "$work/ds/frames.jsonl" && ln -s "$work/victim" "$work/ds/frames.jsonl"
expect 74 "$work/ds/frames.jsonl: is a symbolic link" "$work/office.yaml" -n 1 --force -o "$work/ds"
untouched "frames.jsonl, --force"
expect 74 "$work/ds/frames.jsonl: is a symbolic link" "$work/office.yaml" -n 1 --resume -o "$work/ds"
untouched "frames.jsonl, --resume"

# An output folder: nothing lands in the folder it points at.
mkdir -p "$work/outside" "$work/linked"
ln -s "$work/outside" "$work/linked/rgb"
expect 74 "$work/linked/rgb: is a symbolic link" "$work/office.yaml" -n 1 -o "$work/linked"
[ -z "$(ls -A "$work/outside")" ] || fail "files were written through the rgb link"

# dataset.json of a fresh folder, and with --force.
mkdir -p "$work/identity" && ln -s "$work/victim" "$work/identity/dataset.json"
expect 74 "$work/identity/dataset.json: is a symbolic link" "$work/office.yaml" -n 1 -o "$work/identity"
untouched "dataset.json"
"$sdgc" "$work/office.yaml" -n 1 --force -o "$work/identity" > /dev/null 2>&1 || fail "--force over a linked dataset.json failed"
untouched "dataset.json, --force"
[ -f "$work/identity/dataset.json" ] && [ ! -L "$work/identity/dataset.json" ] || fail "dataset.json is not a regular file"

# The scene's own folder, through a link in the working directory.
mkdir -p "$work/cwd" && ln -s "$work/outside" "$work/cwd/escape"
sed 's|folder: out/office|folder: escape/x|' "$work/office.yaml" > "$work/cwd/escape.yaml"
grep -q 'folder: escape/x' "$work/cwd/escape.yaml" || fail "the scene has no output.folder to change"
(cd "$work/cwd" && expect 65 "escape.yaml:" escape.yaml -n 1)
grep -q "escape/x' leaves the working directory through 'escape'" "$work/err" || fail "the link is not named: $(cat "$work/err")"
ln -s "$work/nowhere" "$work/cwd/dangling"
sed 's|folder: escape/x|folder: dangling/x|' "$work/cwd/escape.yaml" > "$work/cwd/dangling.yaml"
(cd "$work/cwd" && expect 65 "dangling/x' leaves the working directory" dangling.yaml -n 1)
[ -z "$(ls -A "$work/outside")" ] && [ ! -e "$work/nowhere" ] || fail "a folder was made through the link"
ln -s . "$work/cwd/here"
sed 's|folder: escape/x|folder: here/x|' "$work/cwd/escape.yaml" > "$work/cwd/here.yaml"
(cd "$work/cwd" && "$sdgc" here.yaml -n 1 > /dev/null 2>&1) || fail "a link that stays below was refused"

# The tar stream's temporary: $TMPDIR a link to a file is not written.
ln -s "$work/victim" "$work/tmplink"
TMPDIR="$work/tmplink" expect 74 "$work/tmplink" "$work/office.yaml" -n 1 -o - 
untouched "TMPDIR"
echo "PASS: planted symlinks were replaced or refused, their targets untouched"
