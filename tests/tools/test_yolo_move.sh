#!/usr/bin/env bash
# test_yolo_move.sh: a YOLO folder of sdgc-yolo still loads after it and
# its dataset are moved together: the image links are relative, and
# data.yaml names no absolute path (its splits are relative to its own
# folder, as Ultralytics reads a data.yaml without `path:`).
set -euo pipefail
sdgc=${SDGC:?} tools=${SDGC_TOOLS:?} root=${SDGC_SOURCE_ROOT:?}
work=$(mktemp -d /tmp/sdgc-yolo-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir "$work/here"
"$sdgc" "$root/examples/minimal/scene.yaml" -n 6 -j 1 --set 'render.resolution=[32, 32]' \
	--set render.subframes=1 -o "$work/here/ds" >/dev/null 2>&1 || fail "sdgc"
"$tools/sdgc-yolo" -o "$work/here/yolo" "$work/here/ds" >/dev/null || fail "sdgc-yolo"
grep -q "$work" "$work/here/yolo/data.yaml" && fail "data.yaml names an absolute path: $(cat "$work/here/yolo/data.yaml")"
mv "$work/here" "$work/elsewhere"
cd "$work/elsewhere/yolo"
links=0
for link in images/*/*; do
	target=$(readlink "$link")
	case "$target" in /*) fail "$link links to an absolute path: $target" ;; esac
	[ -f "$link" ] || fail "$link is broken after the move: $target"
	label=${link/images/labels}
	[ -f "${label%.*}.txt" ] || fail "no label for $link"
	links=$((links + 1))
done
[ "$links" -eq 6 ] || fail "$links images, expected 6"
# Each split data.yaml names is a folder beside data.yaml.
for split in $(sed -n 's/^\(train\|val\|test\): //p' data.yaml); do
	[ -d "$split" ] || fail "data.yaml's split $split is not beside it"
done
echo "PASS: $links images and labels load after the move"
