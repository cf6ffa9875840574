#!/usr/bin/env bash
# test_import_noise.sh: what the mesh importer prints (assimp's own
# diagnostics, imitated by the shim import_noise.so) never reaches the
# terminal on its own: a file that fails to import gives one located
# error, the scene's file:line:col first, with the importer's first line
# folded into it; a file that imports gives no output at all.
set -euo pipefail
sdgc=${SDGC:?} shim=${IMPORT_NOISE:?} root=${SDGC_SOURCE_ROOT:?}
work=$(mktemp -d /tmp/sdgc-import-noise-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

printf 'solid\ngarbage\n' > "$work/junk.stl"
cp "$root"/examples/office-meshes/meshes/mug.* "$root"/examples/office-meshes/meshes/mug_glaze.png "$work/"
for mesh in junk.stl mug.obj; do
	cat > "$work/${mesh%.*}.yaml" <<YAML
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  thing: {mesh: $mesh}
objects: [{name: it, asset: thing}]
YAML
done

status=0
LD_PRELOAD=$shim "$sdgc" "$work/junk.yaml" --check > /dev/null 2> "$work/err" || status=$?
[ "$status" = 65 ] || fail "junk.stl: exit $status, not 65: $(cat "$work/err")"
head -n 1 "$work/err" | grep -q "^$work/junk.yaml:4:17: error: cannot import .*junk.stl" ||
	fail "the first line is not the located error: $(cat "$work/err")"
grep -q "(the importer said: ai_assert failure in TriangulateProcess.cpp(238)" "$work/err" ||
	fail "the importer's line is not in the message: $(cat "$work/err")"
[ "$(grep -c ai_assert "$work/err")" = 1 ] || fail "the importer's line was printed apart: $(cat "$work/err")"

LD_PRELOAD=$shim "$sdgc" "$work/mug.yaml" --check > /dev/null 2> "$work/err" ||
	fail "mug.obj: $(cat "$work/err")"
[ ! -s "$work/err" ] || fail "an import that worked printed: $(cat "$work/err")"
echo "PASS: the importer's output is folded into the error, or dropped"
