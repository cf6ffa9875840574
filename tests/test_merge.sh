#!/usr/bin/env bash
# test_merge.sh: sdgc-merge joins shards into the single run's manifest,
# lists missing frames with the command that renders them, and refuses to
# mix two datasets; sdgc refuses a folder whose classes.json differs.
set -euo pipefail
root=${SDGC_SOURCE_ROOT:?} sdgc=${SDGC:?} merge=${SDGC_MERGE:?}
work=$(mktemp -d /tmp/sdgc-merge-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

sed -e 's/resolution: \[512, 512\]/resolution: [32, 32]/' -e 's/subframes: 25/subframes: 1/' \
	"$root/examples/office/scene.yaml" > "$work/office.yaml"
render() { "$sdgc" "$work/office.yaml" -n 12 -j 1 "$@" 2>/dev/null; }

# Shard 2 of 4 (frames 6..8) is missing: nothing is written, the gap and
# its command are listed.
for i in 0 1 3; do render --shard $i/4 -o "$work/ds"; done
if "$merge" -n 12 --scene "$work/office.yaml" "$work/ds" 2> "$work/err"; then fail "merge of an incomplete dataset succeeded"; fi
grep -q '^  6-8  render them with:$' "$work/err" || fail "missing range not listed: $(cat "$work/err")"
grep -q -- "--shard 2/4 -o $work/ds" "$work/err" || fail "command not listed: $(cat "$work/err")"
[ ! -e "$work/ds/frames.jsonl" ] || fail "frames.jsonl written for an incomplete dataset"

# The listed command, run as it is, completes the dataset.
command=$(grep -- "--shard 2/4" "$work/err" | sed -e 's/^ *sdgc //')
[ -n "$command" ] || fail "no command for shard 2"
eval "\"\$sdgc\" $command -j 1" 2>/dev/null || fail "the listed command failed: sdgc $command"
"$merge" -n 12 "$work/ds" 2>/dev/null || fail "merge of a complete dataset failed"
# ... and equals a single run.
render -o "$work/single"
cmp "$work/single/frames.jsonl" "$work/ds/frames.jsonl" || fail "merged manifest differs from a single run's"
# Merging again (frames.jsonl now an input too) changes nothing.
"$merge" -n 12 "$work/ds" 2>/dev/null && cmp "$work/single/frames.jsonl" "$work/ds/frames.jsonl"

# A frame whose file is gone is reported.
mv "$work/ds/depth/00000004.exr" "$work/depth4"
if "$merge" -n 12 "$work/ds" 2> "$work/err"; then fail "merge with a missing file succeeded"; fi
grep -q "claims depth/00000004.exr, which is missing" "$work/err" || fail "missing file not named: $(cat "$work/err")"
mv "$work/depth4" "$work/ds/depth/00000004.exr"

# Two different lines for one frame: two datasets mixed.
sed 's/"seed":0/"seed":1/' "$work/ds/frames.shard-00001-of-00004.jsonl" > "$work/ds/frames.jsonl"
if "$merge" -n 12 "$work/ds" 2> "$work/err"; then fail "merge of mixed datasets succeeded"; fi
grep -q "two datasets are mixed" "$work/err" || fail "mixing not reported: $(cat "$work/err")"

# A different class table in the folder: sdgc refuses to write into it.
sed -i 's/"props"/"things"/' "$work/ds/classes.json"
if "$sdgc" "$work/office.yaml" -n 12 --shard 0/4 -o "$work/ds" 2> "$work/err"; then
	fail "sdgc wrote into a folder of another dataset"
fi
grep -q "classes.json holds another class table: refusing to mix two datasets" "$work/err" || fail "no refusal message: $(cat "$work/err")"
echo "PASS"
