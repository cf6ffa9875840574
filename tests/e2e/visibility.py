#!/usr/bin/env python3
"""visibility.py: frames drawn again until they show what the scene requires.

A scene whose camera looks at a random point of the floor, so that its
one target cube is out of view in most first draws, requires the target
to cover at least MIN_PIXELS pixels and the sky (unlabeled) at most
MAX_SKY of the image, estimated on a grid of 16 x 16 rays of its 64 x 64
images (a cell is 16 pixels). Rendered by the real sdgc:
  - every frame written meets both rules on its full-resolution masks,
    within the estimate's tolerance: a rule is met by the grid's cells, and
    the cells an outline crosses may hold a few pixels more or less than
    they stand for; the test allows a quarter of MIN_PIXELS and 0.05 of
    the image (sdgc-scene(5), "visibility");
  - most frames needed more than one draw (the rule does something), and
    the frames that no draw mends are skipped: their lines say so, name no
    files and none of theirs exist;
  - the draws kept are the same bytes for -j 1 and -j 2, for a --first
    piece and for a shard, and sdgc-merge joins the shards, skipped frames
    and all, into the single run's manifest;
  - an impossible rule ends after `tries` draws of every frame: reported,
    each line says draw tries - 1 and met false, and the files are there.
numpy and Pillow come from PyPI (scripts/setup installs them); without
them the test exits 77, which meson reports as skipped."""
import json
import os
import subprocess
import sys
import tempfile

SKIP = 77
SDGC = os.environ["SDGC"]
MERGE = os.environ["SDGC_MERGE"]

try:
    import numpy as np
    from PIL import Image
except ImportError as error:
    print(f"SKIP: {error}; `pip install numpy pillow` to run this test")
    sys.exit(SKIP)

FRAMES = 60
MIN_PIXELS = 60
MAX_SKY = 0.4
PIXEL_TOLERANCE = MIN_PIXELS // 4
FRACTION_TOLERANCE = 0.05
TRIES = 12

SCENE = f"""
classes: {{background: 0, target: 1, unlabeled: 255}}
render: {{resolution: [64, 64], subframes: 1, max_bounces: 1}}
output: {{folder: out}}
materials: {{grey: {{diffuse: [0.5, 0.5, 0.5]}}}}
assets:
  floor: {{box: [8, 0.1, 8]}}
  cube: {{box: [0.4, 0.4, 0.4]}}
objects:
  - {{name: floor, asset: floor, material: grey, position: [0, -0.05, 0]}}
  - {{name: target, asset: cube, material: grey, class: target, position: [0, 0.2, 0]}}
lights:
  - sphere: {{position: [0, 3, 0], radius: 0.2, power: 200}}
camera:
  position: [0, 1.5, 3]
  look_at: {{uniform: [[-3, 0, -3], [3, 0.6, 3]]}}
visibility:
  require:
    - {{object: target, min_pixels: {MIN_PIXELS}}}
    - {{class: unlabeled, max_fraction: {MAX_SKY}}}
  tries: {TRIES}
  grid: 16
  unmet: skip
"""


def sdgc(*args):
    subprocess.run([SDGC, *args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def lines(folder, name="frames.jsonl"):
    with open(os.path.join(folder, name)) as f:
        return f.read().splitlines()


def mask(folder, frame, kind):
    return np.asarray(Image.open(os.path.join(folder, frame["files"][kind])))


def check_frame(folder, frame):
    """A written frame's masks against the rules, within the tolerance."""
    target = [i["id"] for i in frame["instances"] if i["name"] == "target"]
    pixels = int((mask(folder, frame, "instance") == target[0]).sum()) if target else 0
    sky = float((mask(folder, frame, "semantic") == 255).mean())
    assert pixels >= MIN_PIXELS - PIXEL_TOLERANCE, (frame["index"], pixels)
    assert sky <= MAX_SKY + FRACTION_TOLERANCE, (frame["index"], sky)


def check_run(folder):
    """Every written frame meets the rules; skipped ones have no files."""
    frames = [json.loads(line) for line in lines(folder)]
    assert [f["index"] for f in frames] == list(range(FRAMES))
    redrawn = skipped = 0
    for frame in frames:
        v = frame["visibility"]
        redrawn += v["draw"] > 0
        if v["skipped"]:
            skipped += 1
            assert not v["met"] and v["draw"] == TRIES - 1 and frame["files"] == {}
            assert frame["instances"] == []
            assert not os.path.exists(os.path.join(folder, "rgb", "%08d.png" % frame["index"]))
        else:
            assert v["met"], frame["index"]
            check_frame(folder, frame)
    assert redrawn >= FRAMES // 2, f"only {redrawn} of {FRAMES} frames were drawn again"
    assert 0 < skipped < FRAMES // 4, f"{skipped} of {FRAMES} frames skipped"
    print(f"{redrawn} of {FRAMES} frames drawn again, {skipped} skipped")


def same_files(a, b, names):
    for name in names:
        with open(os.path.join(a, name), "rb") as x, open(os.path.join(b, name), "rb") as y:
            assert x.read() == y.read(), name


def written(folder, name="frames.jsonl"):
    return [p for f in map(json.loads, lines(folder, name)) for p in f["files"].values()]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, "scene.yaml")
        with open(scene, "w") as f:
            f.write(SCENE)
        one, two = os.path.join(tmp, "j1"), os.path.join(tmp, "j2")
        sdgc(scene, "-n", str(FRAMES), "-o", one, "-j", "1")
        check_run(one)

        sdgc(scene, "-n", str(FRAMES), "-o", two, "-j", "2")
        same_files(one, two, ["frames.jsonl"] + written(one))

        piece = os.path.join(tmp, "piece")
        sdgc(scene, "-n", "10", "--first", "20", "-o", piece, "-j", "2")
        assert lines(piece, "frames.first-00000020.jsonl") == lines(one)[20:30]
        same_files(one, piece, written(piece, "frames.first-00000020.jsonl"))

        shards = os.path.join(tmp, "shards")
        for k in range(3):
            sdgc(scene, "-n", str(FRAMES), "--shard", f"{k}/3", "-o", shards)
        subprocess.run([MERGE, shards, "-n", str(FRAMES)], check=True, stderr=subprocess.DEVNULL)
        same_files(one, shards, ["frames.jsonl"] + written(one))

        impossible = os.path.join(tmp, "impossible")
        sdgc(scene, "-n", "4", "-o", impossible, "--set", "visibility.tries=5",
             "--set", "visibility.unmet=report", "--set", "visibility.require[0].min_pixels=5000")
        for frame in map(json.loads, lines(impossible)):
            assert frame["visibility"] == {"draw": 4, "met": False, "skipped": False}, frame["visibility"]
            for path in frame["files"].values():
                assert os.path.exists(os.path.join(impossible, path)), path
    print("ok")


if __name__ == "__main__":
    main()
