#!/usr/bin/env python3
"""yaml11_round_trip.py: a scene survives a YAML 1.1 reader.

Python's PyYAML reads YAML 1.1, where on, off, yes, no (and, by the
specification, y and n) are booleans. Tools that write or round-trip
scenes with it must not change what a scene means, so:
  - every example, loaded and dumped again by PyYAML, compiles to the very
    same --plan output as the original;
  - no key the schema (dsl/sdgc-scene.schema.json) names is a YAML 1.1
    boolean word.
Skipped (77) where PyYAML is not installed (scripts/setup installs it)."""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from schema_keys import schema_keys  # noqa: E402, found through the path above

try:
    import yaml
except ImportError:
    print("SKIP: PyYAML is not installed (scripts/setup installs it)")
    sys.exit(77)

SDGC = os.environ["SDGC"]
ROOT = os.environ["SDGC_SOURCE_ROOT"]
BOOLEAN_WORDS = {"on", "off", "yes", "no", "y", "n", "true", "false"}


def plan(scene):
    args = [SDGC, scene, "--plan", "-n", "3", "--seed", "5"]
    return subprocess.run(args, capture_output=True, text=True)


def main():
    problems = []
    with open(os.path.join(ROOT, "dsl/sdgc-scene.schema.json")) as f:
        keys = schema_keys(json.load(f), set())
    for key in sorted(keys):
        if key.lower() in BOOLEAN_WORDS:
            problems.append(f"the key '{key}' is a YAML 1.1 boolean word")
    examples = os.path.join(ROOT, "examples")
    for name in sorted(os.listdir(examples)):
        scene = os.path.join(examples, name, "scene.yaml")
        if not os.path.exists(scene):
            continue
        with open(scene) as f:
            tree = yaml.safe_load(f)
        # Beside the original, so paths relative to the scene still hold.
        fd, copy = tempfile.mkstemp(prefix=".pyyaml-", suffix=".yaml", dir=os.path.dirname(scene))
        try:
            with os.fdopen(fd, "w") as f:
                yaml.safe_dump(tree, f, sort_keys=False)
            before, after = plan(scene), plan(copy)
        finally:
            os.unlink(copy)
        if before.returncode or after.returncode:
            problems.append(f"{name}: --plan exits {before.returncode}, after PyYAML {after.returncode}: {after.stderr}")
        elif before.stdout != after.stdout:
            problems.append(f"{name}: the plan differs after a PyYAML round trip")
        else:
            print(f"{name}: the same {len(before.stdout.splitlines())} plan lines after a PyYAML round trip")
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
