#!/usr/bin/env bash
# test_tool_inputs.sh: the companion tools refuse what sdgc never writes,
# with 65 and the file (and line) named, instead of waiting or writing a
# wrong annotation: a FIFO where a mask or the manifest goes is never
# opened (sdgc-preview, sdgc-report, sdgc-eval, sdgc-split); a frame
# listed twice, or two frames naming one rgb file, is refused by
# sdgc-coco and sdgc-yolo at loading, as are ids and boxes out of range
# (tests/bad/manifests holds those cases for sdgc-split).
set -euo pipefail
root=${SDGC_SOURCE_ROOT:?} sdgc=${SDGC:?} tools=${SDGC_TOOLS:?}
work=$(mktemp -d /tmp/sdgc-tool-inputs-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
sed -e 's/resolution: \[512, 512\]/resolution: [16, 16]/' -e 's/subframes: 25/subframes: 1/' \
	"$root/examples/office/scene.yaml" > "$work/office.yaml"
"$sdgc" "$work/office.yaml" -n 2 -o "$work/ds" > /dev/null 2>&1

# expect STATUS TEXT TOOL ARGS...: the tool ends (within 20 s) with STATUS
# and its first line of error has TEXT.
expect() {
	local want=$1 text=$2 got=0
	shift 2
	timeout -s KILL 20 "$@" > /dev/null 2> "$work/err" || got=$?
	[ "$got" = "$want" ] || fail "$*: exit $got, not $want: $(cat "$work/err")"
	head -n 1 "$work/err" | grep -qF -- "$text" || fail "$*: the message lacks '$text': $(cat "$work/err")"
}

cp -r "$work/ds" "$work/pred"
mv "$work/ds/semantic/00000000.png" "$work/semantic0.png"
mkfifo "$work/ds/semantic/00000000.png"
fifo="$work/ds/semantic/00000000.png: not a regular file"
expect 65 "$fifo" "$tools/sdgc-preview" -o "$work/sheet.png" "$work/ds"
expect 65 "$fifo" "$tools/sdgc-report" -o "$work/report.html" "$work/ds"
expect 65 "$fifo" "$tools/sdgc-eval" "$work/pred/semantic" "$work/ds"
rm "$work/ds/semantic/00000000.png" && mv "$work/semantic0.png" "$work/ds/semantic/00000000.png"

mv "$work/ds/frames.jsonl" "$work/frames.jsonl"
mkfifo "$work/ds/frames.jsonl"
expect 65 "$work/ds/frames.jsonl: not a regular file" "$tools/sdgc-split" "$work/ds" --train 1
rm "$work/ds/frames.jsonl"

# The first line twice, then the second line naming the first one's rgb.
head -n 1 "$work/frames.jsonl" > "$work/ds/frames.jsonl"
cat "$work/frames.jsonl" >> "$work/ds/frames.jsonl"
twice="$work/ds/frames.jsonl:2: the same frame (index and view) as line 1"
expect 65 "$twice" "$tools/sdgc-coco" -o "$work/coco.json" "$work/ds"
expect 65 "$twice" "$tools/sdgc-yolo" -o "$work/yolo" "$work/ds"
head -n 1 "$work/frames.jsonl" > "$work/ds/frames.jsonl"
sed -n 2p "$work/frames.jsonl" | sed 's|rgb/00000001.png|rgb/00000000.png|' >> "$work/ds/frames.jsonl"
shared="$work/ds/frames.jsonl:2: names a file that line 1 names too"
expect 65 "$shared" "$tools/sdgc-coco" -o "$work/coco.json" "$work/ds"
expect 65 "$shared" "$tools/sdgc-yolo" -o "$work/yolo2" "$work/ds"
[ ! -e "$work/coco.json" ] && [ ! -e "$work/yolo/data.yaml" ] || fail "a refused dataset left output"
cp "$work/frames.jsonl" "$work/ds/frames.jsonl"
"$tools/sdgc-coco" -o "$work/coco.json" "$work/ds" || fail "the dataset as sdgc wrote it is refused"
echo "PASS: FIFOs, repeated frames and shared files refused with 65, named"
