#!/usr/bin/env python3
"""dataset_reference.py: sdgc-dataset(5) and the JSON Schemas in schemas/
describe what a run really writes, every file and every key.

Each example scene, and every_kind.py's scene of every light, camera and
asset kind with every output and a class colour, is rendered small
(16 x 12, 1 subframe, 2 frames), into a folder and as one shard of two;
then
  - every line of its manifest validates against sdgc-frame.schema.json,
    its classes.json against sdgc-classes.schema.json, and its
    dataset.json (and a shard's own) against sdgc-dataset.schema.json;
    the schemas are closed, so a key the writer adds and they do not list
    fails here;
  - the folder holds nothing but the files sdgc-dataset(5) lists: the
    class table, the identity, the manifest (and a piece's identity) and
    the images the manifest's lines name;
  - the keys sdgc-dataset(5) describes under frames.jsonl, dataset.json
    and classes.json are exactly the keys of the matching schema.
The schemas are read with the jsonschema package (PyPI, a dependency of
check-jsonschema, which scripts/setup installs); without it the test
skips with exit status 77, saying why."""
import json
import os
import re
import subprocess
import sys
import tempfile

from every_kind import every_kind_scene

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from schema_keys import schema_keys  # noqa: E402, found through the path above

SDGC = os.environ["SDGC"]
ROOT = os.environ["SDGC_SOURCE_ROOT"]
SMALL = ["--set", "render.resolution=[16, 12]", "--set", "render.subframes=1", "-n", "2", "-j", "1"]
# What the every-kind scene adds to SMALL: every output, and a class with
# a preview colour, so that no optional key goes unseen.
EVERY_OUTPUT = ["--set", "output.write=[rgb, semantic, instance, depth, normal]",
                "--set", "classes.thing={id: 1, color: [1, 0.5, 0]}"]
# A schema that went wrong fails on every line: the first problems say it.
SHOWN = 40
# Each JSON file of a dataset, its schema, and the section of
# sdgc-dataset(5) that describes its keys.
SCHEMAS = {"frames.jsonl": "sdgc-frame.schema.json",
           "dataset.json": "sdgc-dataset.schema.json",
           "classes.json": "sdgc-classes.schema.json"}


def manual_keys(page):
    """The keys each of the three sections of the page describes: the
    words of every .TP entry's .BR line, but its closing "(type)" part."""
    keys = {}
    section = None
    lines = page.splitlines()
    for i, line in enumerate(lines):
        if line.startswith(".SS ") or line.startswith(".SH "):
            section = line[4:].strip()
            continue
        if section in SCHEMAS and line == ".TP" and lines[i + 1].startswith(".BR "):
            words = re.findall(r'"[^"]*"|\S+', lines[i + 1][4:])
            for word in words:
                word = word.strip('"').strip()
                if word.startswith("(") or not word:
                    break
                keys.setdefault(section, set()).update(w for w in word.split(", ") if w and w != ",")
    return keys


def validate(validator, document, where, problems):
    for error in validator.iter_errors(document):
        path = "/".join(str(p) for p in error.absolute_path)
        problems.append(f"{where}: {path or '(top)'}: {error.message}")


def check_folder(out, manifest, piece_identity, validators, problems):
    """Validates every JSON file of one run's folder, and that it holds
    nothing else but the images its manifest names. Returns the lines."""
    with open(os.path.join(out, manifest)) as f:
        lines = [json.loads(line) for line in f]
    if not lines:
        problems.append(f"{out}: {manifest} is empty")
    listed = {"classes.json", "dataset.json", manifest} | ({piece_identity} if piece_identity else set())
    for n, line in enumerate(lines, 1):
        validate(validators["frames.jsonl"], line, f"{out}/{manifest}:{n}", problems)
        listed.update(line.get("files", {}).values())
    for name in ("dataset.json", piece_identity):
        if name:
            with open(os.path.join(out, name)) as f:
                validate(validators["dataset.json"], json.load(f), f"{out}/{name}", problems)
    with open(os.path.join(out, "classes.json")) as f:
        validate(validators["classes.json"], json.load(f), f"{out}/classes.json", problems)
    written = {os.path.relpath(os.path.join(d, name), out) for d, _, names in os.walk(out) for name in names}
    for name in sorted(written - listed):
        problems.append(f"{out}: {name} is no file sdgc-dataset(5) lists, nor one a manifest line names")
    for name in sorted(listed - written):
        problems.append(f"{out}: {name} is named but was not written")
    return lines


def render(scene, out, extra, problems):
    run = subprocess.run([SDGC, scene, "-o", out, *SMALL, *extra], capture_output=True, text=True)
    if run.returncode:
        problems.append(f"{scene} {' '.join(extra)}: exit status {run.returncode}: {run.stderr}")
    return run.returncode == 0


def check_scene(scene, extra, work, validators, problems):
    """The scene rendered whole, and as shard 0 of 2, both checked."""
    name = os.path.basename(os.path.dirname(scene))
    whole, shard = os.path.join(work, "out", name), os.path.join(work, "out", name + "-shard")
    count = 0
    if render(scene, whole, extra, problems):
        count += len(check_folder(whole, "frames.jsonl", None, validators, problems))
    if render(scene, shard, ["--shard", "0/2", *extra], problems):
        piece = "frames.shard-00000-of-00002"
        count += len(check_folder(shard, piece + ".jsonl", piece + ".dataset.json", validators, problems))
    return count


def main():
    try:
        import jsonschema
    except ImportError:
        print("the jsonschema package is not installed (pip install check-jsonschema): skipping")
        return 77
    problems = []
    validators, keys = {}, {}
    for document, name in SCHEMAS.items():
        with open(os.path.join(ROOT, "schemas", name)) as f:
            schema = json.load(f)
        jsonschema.Draft7Validator.check_schema(schema)
        validators[document] = jsonschema.Draft7Validator(schema)
        keys[document] = schema_keys(schema, set())
    with open(os.path.join(ROOT, "man", "sdgc-dataset.5")) as f:
        described = manual_keys(f.read())
    for document in SCHEMAS:
        got = described.get(document, set())
        for key in sorted(keys[document] - got):
            problems.append(f"sdgc-dataset(5) does not describe the key {key} of {document}")
        for key in sorted(got - keys[document]):
            problems.append(f"sdgc-dataset(5) describes a key {key} of {document} that its schema lacks")
    examples = os.path.join(ROOT, "examples")
    scenes = [(os.path.join(examples, d, "scene.yaml"), []) for d in sorted(os.listdir(examples))
              if os.path.exists(os.path.join(examples, d, "scene.yaml"))]
    with tempfile.TemporaryDirectory(prefix="sdgc-dataset-") as work:
        scenes.append((every_kind_scene(ROOT, work), EVERY_OUTPUT))
        for scene, extra in scenes:
            count = check_scene(scene, extra, work, validators, problems)
            print(f"{scene}: {count} manifest lines validated")
    for problem in problems[:SHOWN]:
        print("FAIL:", problem)
    if len(problems) > SHOWN:
        print(f"FAIL: and {len(problems) - SHOWN} more")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
