#!/usr/bin/env python3
"""depth_readers.py: depth as TIFF and .npy opens in PIL, OpenCV and numpy
with the one-line loaders sdgc(1) gives, and holds the EXR's floats exactly.

The minimal example (it sees the sky, so some depth is +inf) is rendered
by the real sdgc with output.depth exr, tiff and npy. Each frame's EXR is
read with OpenEXR, the one reader that opens it; the TIFF with PIL and
with OpenCV, the .npy with numpy; every array must be float32, the image's
shape, and the EXR's floats bit for bit, infinities included. The other
files and the manifest lines (but for the depth file's name) must be the
same bytes in the three runs: the depth format changes nothing else.

Pillow, opencv-python-headless and OpenEXR come from PyPI (scripts/setup
installs them); when one is missing the test exits 77, which meson reports
as skipped, saying which."""
import json
import os
import subprocess
import sys
import tempfile

SKIP = 77
SDGC = os.environ["SDGC"]
SCENE = os.path.join(os.environ["SDGC_SOURCE_ROOT"], "examples", "minimal", "scene.yaml")
FRAMES = 3
WIDTH, HEIGHT = 64, 48

try:
    import cv2
    import numpy as np
    import OpenEXR
    from PIL import Image
except ImportError as error:
    print(f"SKIP: {error}; `pip install numpy Pillow opencv-python-headless OpenEXR` to run this test")
    sys.exit(SKIP)


def render(root, depth):
    folder = os.path.join(root, depth)
    subprocess.run([SDGC, SCENE, "-n", str(FRAMES), "-o", folder, "--set", f"output.depth={depth}",
                    "--set", f"render.resolution=[{WIDTH}, {HEIGHT}]", "--set", "render.subframes=1"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return folder


def same_floats(name, got, want):
    """float32, the image's shape, and bit for bit the EXR's values."""
    assert got.dtype == np.float32, (name, got.dtype)
    assert got.shape == (HEIGHT, WIDTH), (name, got.shape)
    assert np.array_equal(got.view(np.uint32), want.view(np.uint32)), f"{name}: not the EXR's floats"


def main():
    with tempfile.TemporaryDirectory() as root:
        exr, tiff, npy = (render(root, depth) for depth in ("exr", "tiff", "npy"))
        lines = {d: open(os.path.join(d, "frames.jsonl")).read().splitlines() for d in (exr, tiff, npy)}
        escaped = 0
        for i in range(FRAMES):
            frame = json.loads(lines[exr][i])
            want = OpenEXR.File(os.path.join(exr, frame["files"]["depth"])).channels()["Y"].pixels
            assert want.dtype == np.float32 and want.shape == (HEIGHT, WIDTH), (want.dtype, want.shape)
            escaped += int(np.isinf(want).sum())
            os.chdir(tiff)
            path = f"depth/{i:08d}.tiff"
            assert json.loads(lines[tiff][i])["files"]["depth"] == path
            same_floats("PIL", np.asarray(Image.open(path)), want)
            same_floats("OpenCV", cv2.imread(path, cv2.IMREAD_UNCHANGED), want)
            os.chdir(npy)
            path = f"depth/{i:08d}.npy"
            assert json.loads(lines[npy][i])["files"]["depth"] == path
            same_floats("numpy", np.load(path), want)
            for other in (tiff, npy):
                line = json.loads(lines[other][i])
                line["files"]["depth"] = frame["files"]["depth"]
                assert line == frame, f"{other}: frame {i}'s line differs beyond the depth file's name"
                for kind in ("rgb", "semantic", "instance"):
                    a, b = (open(os.path.join(d, frame["files"][kind]), "rb").read() for d in (exr, other))
                    assert a == b, f"{other}: {frame['files'][kind]} differs"
        os.chdir("/")
        assert 0 < escaped < FRAMES * WIDTH * HEIGHT, f"{escaped} escaped rays: the sky is not in view"
        print(f"PASS: {FRAMES} frames, PIL and OpenCV (TIFF) and numpy (.npy) read the EXR's floats, "
              f"{escaped} of them +inf")


if __name__ == "__main__":
    main()
