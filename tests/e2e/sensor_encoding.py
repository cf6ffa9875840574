#!/usr/bin/env python3
"""sensor_encoding.py: the sensor and the JPEG quality drawn per frame, as
the files and the manifest show them.

The real sdgc renders a flat grey field (a constant dome, nothing else in
view) through a sensor whose ISO, vignetting and white balance, and a JPEG
quality, are all drawn per frame. Then, with PIL and numpy:
  - every JPEG was encoded at the quality its manifest line gives: its
    quantization tables are the ones PIL's own encoder (libjpeg) writes
    at that quality, and the qualities differ from frame to frame;
  - the manifest's sensor values are the ones the image went through, in
    a run of the same scene written as PNG (lossless, so that only the
    sensor and the 8-bit rounding are in the image): fitting each channel
    of the decoded linear image as a_c (1 - V (r / R)^2) gives the
    manifest's vignetting V, and a_c / 0.25 its white-balance gain on that
    channel, each within 0.01 (their ranges are 0.5 and 0.8 wide); and
    the two runs drew the same sensor values;
  - the frames are the same bytes, files and manifest lines, with 1
    thread and with 2, in two shards, and rendered alone with --first.

numpy and Pillow come from PyPI (scripts/setup installs them); without
them the test exits 77, which meson reports as skipped."""
import io
import json
import os
import subprocess
import sys
import tempfile

SKIP = 77
SDGC = os.environ["SDGC"]

try:
    import numpy as np
    from PIL import Image
except ImportError as error:
    print(f"SKIP: {error}; `pip install numpy pillow` to run this test")
    sys.exit(SKIP)

FRAMES = 6
FLAT = 0.25  # the dome's radiance: every pixel of the ideal linear image

SCENE = """\
render: {resolution: [64, 64], subframes: 1, max_bounces: 0}
output:
  write: [rgb]
  rgb: {format: jpeg, quality: {uniform_int: [50, 95]}}
classes: {background: 0, unlabeled: 255}
lights: [{dome: {radiance: 0.25}}]
# Embree needs something to build; this sits behind the camera.
assets: {pebble: {box: [0.1, 0.1, 0.1]}}
objects: [{name: pebble, asset: pebble, position: [0, 0, 10]}]
camera: {position: [0, 0, 0], look_at: [0, 0, -1], fov_y: 60}
sensor:
  iso: {log_uniform: [100, 800]}
  electrons: 1000000
  read_noise: 3
  vignetting: {uniform: [0, 0.5]}
  white_balance: {uniform: [[0.6, 1, 0.6], [1.4, 1, 1.4]]}
"""


def render(work, name, *options):
    out = os.path.join(work, name)
    subprocess.run([SDGC, os.path.join(work, "scene.yaml"), "-o", out, *options], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    lines = []
    for name in sorted(os.listdir(out)):  # a shard's manifest is named after it
        if name.startswith("frames") and name.endswith(".jsonl"):
            with open(os.path.join(out, name)) as f:
                lines += [json.loads(line) for line in f]
    return out, lines


def pil_tables(quality):
    """The quantization tables PIL's encoder writes at `quality`."""
    buffer = io.BytesIO()
    Image.new("RGB", (16, 16), (128, 128, 128)).save(buffer, "JPEG", quality=quality)
    buffer.seek(0)
    return Image.open(buffer).quantization


def srgb_to_linear(u8):
    s = u8.astype(np.float64) / 255.0
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)


def fit_sensor(path, camera):
    """Vignetting and the three gains that best explain the image."""
    image = srgb_to_linear(np.asarray(Image.open(path).convert("RGB")))
    h, w = image.shape[:2]
    y, x = np.mgrid[0:h, 0:w] + 0.5
    share = ((x - camera["cx"]) ** 2 + (y - camera["cy"]) ** 2) / (0.25 * (w * w + h * h))
    design = np.stack([np.ones(h * w), share.ravel()], axis=1)
    gains, vignettings = [], []
    for c in range(3):
        (a, b), *_ = np.linalg.lstsq(design, image[:, :, c].ravel(), rcond=None)
        gains.append(a / FLAT)
        vignettings.append(-b / a)
    return gains, vignettings


def check_quality(out, lines, problems):
    qualities = [line["jpeg_quality"] for line in lines]
    if len(set(qualities)) < 3:
        problems.append(f"the qualities hardly vary: {qualities}")
    for line, quality in zip(lines, qualities):
        tables = Image.open(os.path.join(out, line["files"]["rgb"])).quantization
        if tables != pil_tables(quality):
            problems.append(f"frame {line['index']}: its quantization tables are not those of "
                            f"quality {quality}, which its manifest line gives")


def check_sensor(out, lines, problems):
    for line in lines:
        sensor = line["sensor"]
        gains, vignettings = fit_sensor(os.path.join(out, line["files"]["rgb"]), line["camera"])
        print(f"frame {line['index']}: iso {sensor['iso']:.0f}, "
              f"vignetting {sensor['vignetting']:.3f} (fitted {np.mean(vignettings):.3f}), "
              f"white balance {sensor['white_balance']} (fitted {[round(float(g), 3) for g in gains]})")
        for c in range(3):
            if abs(gains[c] - sensor["white_balance"][c]) > 0.01:
                problems.append(f"frame {line['index']}: channel {c}'s gain is {gains[c]:.3f} in "
                                f"the image, {sensor['white_balance'][c]:.3f} in the manifest")
            if abs(vignettings[c] - sensor["vignetting"]) > 0.01:
                problems.append(f"frame {line['index']}: channel {c} loses {vignettings[c]:.3f} "
                                f"in the corners, the manifest says {sensor['vignetting']:.3f}")


def frame_bytes(out, lines):
    """Each frame's manifest line and JPEG, by index."""
    result = {}
    for line in lines:
        with open(os.path.join(out, line["files"]["rgb"]), "rb") as f:
            result[line["index"]] = (json.dumps(line, sort_keys=True), f.read())
    return result


def check_determinism(work, reference, problems):
    runs = {"-j 1": [render(work, "one", "-n", str(FRAMES), "-j", "1")]}
    runs["two shards"] = [render(work, f"shard{i}", "-n", str(FRAMES), "--shard", f"{i}/2")
                          for i in range(2)]
    runs["--first 4"] = [render(work, "alone", "--first", "4", "-n", "1")]
    for how, pieces in runs.items():
        for out, lines in pieces:
            for index, got in frame_bytes(out, lines).items():
                if got != reference[index]:
                    problems.append(f"frame {index} differs with {how} from the run with -j 2")


def main():
    problems = []
    with tempfile.TemporaryDirectory() as work:
        with open(os.path.join(work, "scene.yaml"), "w") as f:
            f.write(SCENE)
        out, lines = render(work, "run", "-n", str(FRAMES), "-j", "2")
        check_quality(out, lines, problems)
        png, png_lines = render(work, "png", "-n", str(FRAMES), "--set", "output.rgb=png")
        check_sensor(png, png_lines, problems)
        if [line["sensor"] for line in lines] != [line["sensor"] for line in png_lines]:
            problems.append("the sensor's values change with the colour's file format")
        check_determinism(work, frame_bytes(out, lines), problems)
    for problem in problems:
        print("FAIL:", problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
