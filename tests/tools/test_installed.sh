#!/usr/bin/env bash
# test_installed.sh: what `meson install` puts in place runs from anywhere.
#
# The build is installed into a staging folder (meson install --destdir),
# as a package build does, and every installed program is run from another,
# empty folder: --version and --help work, each has its man page, the
# examples are installed as data (each modeline naming an installed
# schema), sdgc renders an installed example, and
# sdgc-bench, given no scene, renders the installed office example -- not
# the source tree's, which it must not need.
set -euo pipefail
build=${SDGC_BUILD_ROOT:?} prefix=${SDGC_PREFIX:?} bindir=${SDGC_BINDIR:?} datadir=${SDGC_DATADIR:?}
mandir=${SDGC_MANDIR:?} version=${SDGC_VERSION:?}
meson=${MESON:-meson}
command -v "$meson" >/dev/null 2>&1 || { echo "meson is not on PATH: the install cannot be staged"; exit 77; }
work=$(mktemp -d /tmp/sdgc-installed-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

stage="$work/stage"
"$meson" install -C "$build" --no-rebuild --quiet --destdir "$stage" > "$work/install.log" 2>&1 ||
	fail "meson install: $(cat "$work/install.log")"
# Paths of the installed tree; an absolute bindir, datadir or mandir is
# taken as it is, a relative one under the prefix (as meson does).
under() { case $1 in /*) echo "$stage$1" ;; *) echo "$stage$prefix/$1" ;; esac; }
bin=$(under "$bindir") data=$(under "$datadir")/sdgc man1=$(under "$mandir")/man1

mkdir "$work/elsewhere"
cd "$work/elsewhere"
programs="sdgc sdgc-merge sdgc-bench sdgc-eval sdgc-coco sdgc-yolo sdgc-preview sdgc-report sdgc-split"
for p in $programs; do
	[ -x "$bin/$p" ] || fail "$p is not installed in $bin"
	[ "$("$bin/$p" --version)" = "$p $version" ] || fail "installed $p --version: $("$bin/$p" --version 2>&1)"
	"$bin/$p" --help > "$work/help" 2>&1 || fail "installed $p --help failed"
	grep -q "^usage: $p " "$work/help" || fail "installed $p --help: $(head -n 3 "$work/help")"
	[ -f "$man1/$p.1" ] || fail "$p.1 is not installed in $man1"
done
[ -f "$data/examples/office/scene.yaml" ] || fail "the examples are not installed in $data"
[ -f "$data/schemas/sdgc-scene.schema.json" ] || fail "the scene schema is not installed in $data/schemas"
# Each installed example's modeline leads its editor to an installed schema.
for scene in "$data"/examples/*/scene.yaml; do
	schema=$(sed -n '1s/^# yaml-language-server: \$schema=//p' "$scene")
	[ -n "$schema" ] || fail "$scene has no modeline on its first line"
	[ -f "$(dirname "$scene")/$schema" ] || fail "$scene: its modeline's schema $schema is not installed there"
done

# The installed sdgc renders an installed example.
"$bin/sdgc" "$data/examples/minimal/scene.yaml" -n 1 -j 1 --set 'render.resolution=[16, 16]' \
	--set render.subframes=1 -o out 2> "$work/err" || fail "installed sdgc: $(cat "$work/err")"
[ -f out/frames.jsonl ] || fail "installed sdgc wrote no frames.jsonl"

# sdgc-bench with no scene: the installed office example, whose path its
# JSON report names.
"$bin/sdgc-bench" -n 1 -j 1 --set 'render.resolution=[16, 16]' --set render.subframes=1 --json - \
	> "$work/bench.json" 2> "$work/err" || fail "installed sdgc-bench: $(cat "$work/err")"
scene=$(sed -n 's/^  "scene": "\(.*\)",$/\1/p' "$work/bench.json")
[ "$scene" = "$data/examples/office/scene.yaml" ] ||
	fail "installed sdgc-bench rendered '$scene', not $data/examples/office/scene.yaml"
echo "PASS"
