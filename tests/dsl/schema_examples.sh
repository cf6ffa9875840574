#!/bin/sh
# schema_examples.sh: every example scene validates against the JSON Schema
# of the language, and a scene with a misspelt key does not.
#
# Uses check-jsonschema (PyPI), which reads YAML 1.2 as editors do (so a
# key `on:` is a string, not YAML 1.1's boolean). Where it is not
# installed the test is skipped (exit 77) with a message saying so; the
# keys of the schema and the compiler are compared by test_dsl_schema
# either way. The schema's draft (7) is the one it declares. Runs from
# the project root.
set -eu
schema=dsl/sdgc-scene.schema.json
# pip install --user puts the command in ~/.local/bin, often not on PATH;
# the module runs from wherever pip put it.
if command -v check-jsonschema >/dev/null 2>&1; then
	check_jsonschema() { check-jsonschema "$@"; }
elif python3 -m check_jsonschema --version >/dev/null 2>&1; then
	check_jsonschema() { python3 -m check_jsonschema "$@"; }
else
	echo "check-jsonschema is not installed (pip install check-jsonschema): skipping"
	exit 77
fi
check_jsonschema --schemafile "$schema" examples/*/scene.yaml
bad=$(mktemp --suffix=.yaml)
trap 'rm -f "$bad"' EXIT
printf 'classes: {background: 0, unlabeled: 255}\ncamera: {postion: [0, 1, 3], look_at: [0, 0, 0]}\n' > "$bad"
if check_jsonschema --schemafile "$schema" "$bad" >/dev/null 2>&1; then
	echo "a scene with 'postion' validated: the schema lets unknown keys through" >&2
	exit 1
fi
printf 'classes: {background: 0, unlabeled: 255}\ncameras:\n  - {name: left, postion: [0, 1, 3], look_at: [0, 0, 0]}\n' > "$bad"
if check_jsonschema --schemafile "$schema" "$bad" >/dev/null 2>&1; then
	echo "a camera of 'cameras' with 'postion' validated: the schema lets unknown keys through" >&2
	exit 1
fi
echo "examples validate; a misspelt key does not"
