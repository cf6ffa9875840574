#!/usr/bin/env bash
# test_identity.sh: a dataset knows what made it. dataset.json records the
# overrides and the hash of every file the scene reads; --resume, a shard
# and a --first piece refuse (73) a folder made otherwise, naming what
# differs, before writing anything; sdgc-merge refuses pieces of another
# identity; and the repair command sdgc-merge prints, overrides and all,
# completes a dataset byte-identical to one uninterrupted run.
set -euo pipefail
root=${SDGC_SOURCE_ROOT:?} sdgc=${SDGC:?} merge=${SDGC_MERGE:?}
work=$(mktemp -d /tmp/sdgc-identity-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# office-meshes reads mesh files, an OBJ's material file and its texture.
cp -r "$root/examples/office-meshes" "$work/scene"
scene=$work/scene/scene.yaml
small=(--set 'render.resolution=[24,24]' --set render.subframes=1)
run() { "$sdgc" "$scene" -j 1 "${small[@]}" "$@" >/dev/null 2>"$work/err"; }
refused() { # refused MESSAGE ARGS...: sdgc exits 73 and says MESSAGE
	local message=$1 status=0
	shift
	run "$@" || status=$?
	[ "$status" -eq 73 ] || fail "expected 73, got $status for $*: $(cat "$work/err")"
	grep -qF -- "$message" "$work/err" || fail "no '$message' for $*: $(cat "$work/err")"
}
snapshot() { find "$1" -type f -exec md5sum {} + | sort -k2; }

# The identity is recorded whole, and the command reproduces the dataset.
run -n 2 -o "$work/a" --set render.exposure=0.5 || fail "first run: $(cat "$work/err")"
grep -q '"resolved": "render.resolution=\[24, 24\]"' "$work/a/dataset.json" || fail "no resolved override"
grep -q '"given": "render.exposure=0.5"' "$work/a/dataset.json" || fail "no given override"
grep -q '"path": "meshes/mug_glaze.png"' "$work/a/dataset.json" || fail "texture not hashed"
grep -q '"path": "meshes/mug.mtl"' "$work/a/dataset.json" || fail "material file not hashed"
command=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["command"])' "$work/a/dataset.json")
eval "\"$sdgc\" ${command#sdgc } -n 2 -j 1 -o \"$work/again\"" >/dev/null 2>&1 || fail "the recorded command failed"
diff -r "$work/a" "$work/again" >/dev/null || fail "the recorded command does not reproduce the dataset"

# --resume with another override, or none: refused, nothing written.
before=$(snapshot "$work/a")
refused "override render.exposure: 0.7 here, 0.5 in the folder" -n 4 -o "$work/a" --resume --set render.exposure=0.7
refused "override render.exposure: not set (the default) here, 0.5 in the folder" -n 4 -o "$work/a" --resume
[ "$before" = "$(snapshot "$work/a")" ] || fail "a refused resume changed the folder"
# ... with the same ones it continues.
run -n 4 -o "$work/a" --resume --set render.exposure=0.5 || fail "resume: $(cat "$work/err")"

# A shard and a --first piece of another identity: refused.
run -n 4 --shard 0/2 -o "$work/s" || fail "shard 0: $(cat "$work/err")"
refused "override render.max_bounces: 2 here, 3 in the folder" \
	-n 4 --shard 1/2 -o "$work/s" --set render.max_bounces=2
refused "seed: 3 here, 0 in the folder" -n 4 --first 2 -o "$work/s" --seed 3

# An edited texture, mesh file or material file: refused on resume. Bytes
# appended (after a PNG's end, a comment in the material file) leave each
# file readable, so the refusal is the identity's.
for file in meshes/mug_glaze.png meshes/book.ply meshes/mug.mtl; do
	cp "$work/scene/$file" "$work/saved"
	printf '\n# edited\n' >> "$work/scene/$file"
	refused "file $file: its contents differ" -n 4 --shard 0/2 -o "$work/s" --resume
	cp "$work/saved" "$work/scene/$file"
done
run -n 4 --shard 0/2 -o "$work/s" --resume || fail "resume with the files restored: $(cat "$work/err")"

# No dataset.json beside the frames: what made them is unknown.
run -n 2 -o "$work/lost" || fail "lost: $(cat "$work/err")"
rm "$work/lost/dataset.json" "$work/lost/classes.json"
refused "but no dataset.json" -n 4 -o "$work/lost" --resume
run -n 2 -o "$work/lost" --force || fail "--force over a folder without dataset.json"

# sdgc-merge: a piece made with other overrides (after --force replaced
# the folder's dataset.json) is refused, naming what differs.
run -n 4 --shard 0/2 -o "$work/m" --set render.exposure=2 || fail "m shard 0"
run -n 4 --shard 1/2 -o "$work/m" --force || fail "m shard 1"
status=0
"$merge" -n 4 "$work/m" 2>"$work/err" || status=$?
[ "$status" -eq 73 ] || fail "merge of two identities: status $status: $(cat "$work/err")"
grep -qF "override render.exposure: 2 in frames.shard-00000-of-00002.dataset.json, not set (the default) in dataset.json" "$work/err" ||
	fail "merge did not say what differs: $(cat "$work/err")"
[ ! -e "$work/m/frames.jsonl" ] || fail "merge wrote frames.jsonl for two identities"
rm "$work/m/dataset.json"
status=0
"$merge" -n 4 "$work/m" 2>"$work/err" || status=$?
[ "$status" -eq 73 ] || fail "merge without dataset.json: status $status"

# The printed repair command carries the overrides, and its result is one
# uninterrupted run, byte for byte.
small+=(--set render.exposure=0.8)
run -n 8 --first 0 -n 3 -o "$work/p" || fail "piece 0"
run --first 5 -n 3 -o "$work/p" || fail "piece 5"
if "$merge" -n 8 "$work/p" 2>"$work/err"; then fail "merge of an incomplete dataset succeeded"; fi
repair=$(grep -- "--first 3 -n 2" "$work/err" | sed -e 's/^ *sdgc //')
case "$repair" in *"--set render.exposure=0.8"*) ;; *) fail "repair lacks the overrides: $repair" ;; esac
eval "\"$sdgc\" $repair -j 1" >/dev/null 2>&1 || fail "the repair command failed: sdgc $repair"
"$merge" -n 8 "$work/p" 2>/dev/null || fail "merge after the repair failed"
run -n 8 -o "$work/whole" || fail "whole run"
diff -r "$work/whole" "$work/p" -x 'frames.first-*' || fail "the repaired dataset differs from one run"
echo "PASS"
