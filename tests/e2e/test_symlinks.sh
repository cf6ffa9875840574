#!/usr/bin/env bash
# test_symlinks.sh: a symlink planted where an output file goes is not
# followed: the file outside the output folder keeps its bytes, and the
# output is a regular file in its place. (The writer creates each file
# fresh with O_EXCL under a temporary name and renames it into place.)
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
echo "PASS: planted symlinks were replaced, their target untouched"
