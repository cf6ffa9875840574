#!/usr/bin/env python3
"""diagnostic_paths.py: every path a diagnostic names is one --set takes.

Over the bad-scene corpus (tests/dsl/bad/*.yaml and the first line of
each .expect), each path in a message ("lights[0].sphere.power",
"scatter.props.onto.rectangle.x") must lead, the way --set walks a path
(keys joined by '.', [i] for a list item, a name for an item of a named
list), to a value of the scene, and `sdgc --check --set PATH=VALUE` with
that value must not be refused as a path --set cannot follow. A user can
then fix what the message names from the command line.
Skipped (77) where PyYAML is not installed."""
import os
import re
import subprocess
import sys

try:
    import yaml
except ImportError:
    print("SKIP: PyYAML is not installed (scripts/setup installs it)")
    sys.exit(77)

SDGC = os.environ["SDGC"]
ROOT = os.environ["SDGC_SOURCE_ROOT"]
BAD = os.path.join(ROOT, "tests/dsl/bad")
SECTIONS = ("render", "output", "classes", "materials", "assets", "objects", "scatter", "lights",
            "camera", "cameras")
PATH = re.compile(r"(?<![\w./'-])((?:%s)(?:\[\d+\])*(?:\.[\w/.-]+?(?:\[\d+\])*)+)(?=[\s,:;)']|$)" % "|".join(SECTIONS))
REFUSED = ("there is no mapping to hold", "no item of the list is named", "there is no list item")


def step(node, segment):
    """One step of --set's walk, or a KeyError."""
    key, *indexes = re.split(r"\[", segment)
    if key:
        if isinstance(node, dict):
            node = node[key]
        elif isinstance(node, list):
            node = next(item for item in node if isinstance(item, dict) and item.get("name") == key)
        else:
            raise KeyError(segment)
    for index in indexes:
        node = node[int(index.rstrip("]"))]
    return node


def walk(tree, path):
    node = tree
    # A set's member ("props/mug.obj") holds a dot: split only before a key.
    for segment in re.split(r"\.(?=[A-Za-z_])", path):
        node = step(node, segment)
    return node


def paths_of(message):
    body = message.split(": error: ", 1)[-1]
    return [m.group(1).rstrip(".") for m in PATH.finditer(body)]


def main():
    problems, checked = [], 0
    for name in sorted(os.listdir(BAD)):
        if not name.endswith(".expect"):
            continue
        scene = os.path.join(BAD, name[:-len(".expect")] + ".yaml")
        with open(os.path.join(BAD, name)) as f:
            message = f.readline().strip()
        paths = paths_of(message)
        if not paths or not os.path.exists(scene):
            continue
        try:
            with open(scene) as f:
                tree = yaml.safe_load(f)
        except yaml.YAMLError:
            continue  # a syntax error: no tree to follow
        for path in paths:
            try:
                value = walk(tree, path)
            except (KeyError, IndexError, StopIteration, TypeError, ValueError):
                problems.append(f"{name}: '{path}' leads to no value of the scene: {message}")
                continue
            text = yaml.safe_dump(value, default_flow_style=True, width=1 << 20).strip()
            if text.endswith("\n..."):
                text = text[:-4].strip()
            run = subprocess.run([SDGC, scene, "--check", "--set", f"{path}={text}"],
                                 capture_output=True, text=True, cwd=ROOT)
            if any(r in run.stderr for r in REFUSED):
                problems.append(f"{name}: --set refuses '{path}': {run.stderr.splitlines()[0]}")
            checked += 1
    print(f"{checked} paths in diagnostics followed by --set")
    for p in problems:
        print("FAIL:", p)
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
