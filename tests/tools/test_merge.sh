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
render() { "$sdgc" "$work/office.yaml" -n 12 -j 1 "$@" >/dev/null 2>&1; }

# Shard 2 of 4 (frames 6..8) is missing: nothing is written, the gap and
# its command are listed, and the status is 75 (incomplete: render what
# is missing, then merge again).
for i in 0 1 3; do render --shard $i/4 -o "$work/ds"; done
status=0
"$merge" -n 12 --scene "$work/office.yaml" "$work/ds" 2> "$work/err" || status=$?
[ "$status" = 75 ] || fail "merge of an incomplete dataset: exit $status, not 75: $(cat "$work/err")"
grep -q '^  6-8  render them with:$' "$work/err" || fail "missing range not listed: $(cat "$work/err")"
grep -q -- "--first 6 -n 3 -o $work/ds --resume" "$work/err" || fail "command not listed: $(cat "$work/err")"
[ ! -e "$work/ds/frames.jsonl" ] || fail "frames.jsonl written for an incomplete dataset"

# The listed command, run as it is, completes the dataset.
command=$(grep -- "--first 6 -n 3" "$work/err" | sed -e 's/^ *sdgc //')
[ -n "$command" ] || fail "no command for frames 6-8"
eval "\"\$sdgc\" $command -j 1" >/dev/null 2>&1 || fail "the listed command failed: sdgc $command"
"$merge" -n 12 "$work/ds" 2>/dev/null || fail "merge of a complete dataset failed"
# ... and equals a single run.
render -o "$work/single"
cmp "$work/single/frames.jsonl" "$work/ds/frames.jsonl" || fail "merged manifest differs from a single run's"
# Merging again (frames.jsonl now an input too) changes nothing.
"$merge" -n 12 "$work/ds" 2>/dev/null && cmp "$work/single/frames.jsonl" "$work/ds/frames.jsonl"

# A deleted frame is reported, exactly that frame, with the command that
# restores it; running the command makes the merge pass again.
rm "$work/ds/depth/00000004.exr"
status=0
"$merge" -n 12 --scene "$work/office.yaml" "$work/ds" 2> "$work/err" || status=$?
[ "$status" = 75 ] || fail "merge with a missing file: exit $status, not 75: $(cat "$work/err")"
grep -q "claims depth/00000004.exr, which is missing" "$work/err" || fail "missing file not named: $(cat "$work/err")"
[ "$(grep -c 'render them with' "$work/err")" -eq 1 ] && grep -q '^  4-4  render them with:$' "$work/err" ||
	fail "not exactly frame 4 reported: $(cat "$work/err")"
command=$(grep -- "--first 4 -n 1 " "$work/err" | sed -e 's/^ *sdgc //')
eval "\"\$sdgc\" $command -j 1" >/dev/null 2>&1 || fail "the listed command failed: sdgc $command"
"$merge" -n 12 "$work/ds" 2>/dev/null || fail "merge after restoring frame 4 failed"
cmp "$work/single/frames.jsonl" "$work/ds/frames.jsonl" || fail "restored dataset differs"
cmp "$work/single/depth/00000004.exr" "$work/ds/depth/00000004.exr" || fail "restored frame differs"
rm "$work/ds/frames.first-00000004.jsonl"

# Pieces of unequal sizes (--first) give the same dataset.
for piece in "0 5" "5 6" "11 1"; do
	set -- $piece
	"$sdgc" "$work/office.yaml" --first "$1" -n "$2" -j 1 -o "$work/pieces" >/dev/null 2>&1 || fail "piece $piece"
done
"$merge" -n 12 "$work/pieces" 2>/dev/null || fail "merge of --first pieces failed"
diff -r "$work/single" "$work/pieces" -x 'frames.first-*' || fail "--first pieces differ from a single run"

# GNU parallel running the four shards, where it can be installed.
if command -v parallel >/dev/null 2>&1 ||
	DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends parallel >/dev/null 2>&1; then
	parallel --will-cite --jobs 2 "\"$sdgc\" \"$work/office.yaml\" -n 12 -j 1 --shard {}/4 -o \"$work/par\" >/dev/null 2>&1" ::: 0 1 2 3 ||
		fail "GNU parallel shards failed"
	"$merge" -n 12 "$work/par" 2>/dev/null || fail "merge of GNU parallel shards failed"
	diff -r "$work/single" "$work/par" -x 'frames.shard-*' || fail "GNU parallel shards differ from a single run"
else
	echo "note: GNU parallel cannot be installed here; its case was not run"
fi

# A dataset of 10^12 frames of which the folder holds 3 (6..8, a
# --first piece): the work follows what the folder holds, so the two
# gaps around them are listed within seconds, not after hours.
render --first 6 -n 3 -o "$work/huge"
status=0
timeout -s KILL 20 "$merge" -n 1000000000000 "$work/huge" 2> "$work/err" || status=$?
[ "$status" = 75 ] || fail "-n 10^12: exit $status, not 75 (137: it ran out of time): $(cat "$work/err")"
grep -q '^  0-5  render them with:$' "$work/err" && grep -q '^  9-999999999999  render them with:$' "$work/err" ||
	fail "-n 10^12: the gaps are not listed: $(cat "$work/err")"

# Two different lines for one frame: two datasets mixed, bad data (65),
# which rendering again would not mend.
sed 's/"seed":0/"seed":1/' "$work/ds/frames.shard-00001-of-00004.jsonl" > "$work/ds/frames.jsonl"
status=0
"$merge" -n 12 "$work/ds" 2> "$work/err" || status=$?
[ "$status" = 65 ] || fail "merge of mixed datasets: exit $status, not 65: $(cat "$work/err")"
grep -q "two datasets are mixed" "$work/err" || fail "mixing not reported: $(cat "$work/err")"

# A different class table in the folder: sdgc refuses to write into it.
sed -i 's/"props"/"things"/' "$work/ds/classes.json"
if "$sdgc" "$work/office.yaml" -n 12 --shard 0/4 -o "$work/ds" 2> "$work/err"; then
	fail "sdgc wrote into a folder of another dataset"
fi
grep -q "classes.json holds another class table: refusing to mix two datasets" "$work/err" || fail "no refusal message: $(cat "$work/err")"
echo "PASS"
