#!/usr/bin/env bash
# test_shard_race.sh: two shards that start at once into a new folder
# both run, however their preparations interleave.
#
# Shard 1 starts first, under slow_listing.so, which holds it inside its
# look for the manifests already in the folder; shard 0 then starts, and
# writes the folder's dataset.json and its own manifest while shard 1 is
# held; shard 1 then goes on. A run that read dataset.json (none yet)
# before it looked for manifests would now see shard 0's, conclude that
# frames of an unknown dataset are there, and refuse the folder (73): what
# 200 pods or array tasks started together into one empty folder would
# hit. Both must finish, and sdgc-merge find every frame.
set -euo pipefail
sdgc=${SDGC:?} merge=${SDGC_MERGE:?} root=${SDGC_SOURCE_ROOT:?} shim=${SLOW_LISTING:?}
work=$(mktemp -d /tmp/sdgc-race-XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=$root/examples/minimal/scene.yaml
small=(--set 'render.resolution=[16, 16]' --set render.subframes=1 -n 4 -j 1 -o "$work/out" --resume)

SLOW_LISTING_MARK=$work/held SLOW_LISTING_UNTIL=$work/out/frames.shard-00000-of-00002.jsonl \
	LD_PRELOAD=$shim "$sdgc" "$scene" --shard 1/2 "${small[@]}" > /dev/null 2> "$work/err1" &
held=$!
for _ in $(seq 1 6000); do [ -e "$work/held" ] && break; sleep 0.01; done
[ -e "$work/held" ] || { echo "FAIL: shard 1 never looked for manifests: $(cat "$work/err1")"; exit 1; }
"$sdgc" "$scene" --shard 0/2 "${small[@]}" > /dev/null 2> "$work/err0" ||
	{ echo "FAIL: shard 0: $(cat "$work/err0")"; exit 1; }
status=0
wait "$held" || status=$?
[ "$status" -eq 0 ] || { echo "FAIL: shard 1, started beside shard 0, exited $status: $(cat "$work/err1")"; exit 1; }
"$merge" -n 4 "$work/out"
echo "PASS: shard 1, held while shard 0 wrote dataset.json and its manifest, ran and the dataset is whole"
