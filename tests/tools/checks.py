#!/usr/bin/env python3
"""checks.py: the tools' output judged by the programs their users open it
with, where those are installed.

  checks.py coco      sdgc-coco's file as pycocotools (PyPI; what Detectron2
                      and MMDetection use) sees it: it loads with COCO(),
                      every annotation's annToMask equals its instance in
                      the instance mask pixel for pixel, area and bbox agree
                      with pycocotools' own, category ids are the class
                      table's. test_tools.c checks the RLE with a decoder of
                      its own; this is the second opinion.
  checks.py coco-distractors  the same with the office's props marked
                      distractor: classes.json marks them, the masks keep
                      their id, and the file lists them (categories and
                      annotations) only with --distractors.
  checks.py chromium  sdgc-report's page in headless Chromium (Debian's
                      chromium): no console messages, and the screenshot
                      shows the charts (the histogram blue and the class
                      colours are on it).

Neither program is a dependency of sdgc: when one is missing the check
exits 77, which meson reports as skipped, and says how to install it.
The dataset is rendered here by the real sdgc ($SDGC), 32x32, 4 frames.
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

import shutil

SKIP = 77


def skip(message):
    print(f"SKIP: {message}")
    sys.exit(SKIP)


def read_png(path):
    """A non-interlaced 8- or 16-bit grey, RGB or RGBA PNG as (width,
    height, channels, depth, rows of bytes), decoded here (zlib plus PNG's
    five row filters) so the checks need no imaging package."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    channels = {0: 1, 2: 3, 6: 4}[colour]
    assert interlace == 0 and depth in (8, 16), (path, header)
    bpp = channels * depth // 8
    stride = width * bpp
    raw = zlib.decompress(idat)
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        row = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            left = row[i - bpp] if i >= bpp else 0
            up = previous[i]
            corner = previous[i - bpp] if i >= bpp else 0
            if kind == 1:
                row[i] = (row[i] + left) & 255
            elif kind == 2:
                row[i] = (row[i] + up) & 255
            elif kind == 3:
                row[i] = (row[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                best = left if pa <= pb and pa <= pc else up if pb <= pc else corner
                row[i] = (row[i] + best) & 255
        rows.append(bytes(row))
        previous = row
    return width, height, channels, depth, rows


def read_ids(path):
    """An 8- or 16-bit id mask as a numpy array."""
    import numpy as np
    width, height, channels, depth, rows = read_png(path)
    assert channels == 1, path
    dtype = ">u2" if depth == 16 else "u1"
    return np.frombuffer(b"".join(rows), dtype=dtype).reshape(height, width).astype(np.int64)


def render(root, changes=()):
    source = os.environ.get("SDGC_SOURCE_ROOT", ".")
    scene = open(os.path.join(source, "examples/office/scene.yaml")).read()
    for old, new in (("resolution: [512, 512]", "resolution: [32, 32]"), ("subframes: 25", "subframes: 1")) + changes:
        assert old in scene, "the office example changed: update this test"
        scene = scene.replace(old, new)
    path = os.path.join(root, "office.yaml")
    open(path, "w").write(scene)
    dataset = os.path.join(root, "ds")
    subprocess.run([os.environ["SDGC"], path, "-n", "4", "-o", dataset, "-j", "2"],
                   check=True, stderr=subprocess.DEVNULL)
    return dataset


def import_pycocotools():
    try:
        import numpy as np
        from pycocotools import mask as mask_utils
        from pycocotools.coco import COCO
    except ImportError as error:
        skip(f"pycocotools is not installed ({error}); `pip install pycocotools` to run this check")
    return np, mask_utils, COCO


def check_coco(root, dataset, options, left_out):
    """sdgc-coco's file with these options, as pycocotools loads it: its
    categories are the table's classes less `left_out` ids, and it has
    one annotation, equal to its instance mask, for each visible instance
    of those classes, and no other."""
    np, mask_utils, COCO = import_pycocotools()
    tools = os.environ["SDGC_TOOLS"]
    out = os.path.join(root, "coco.json")
    subprocess.run([os.path.join(tools, "sdgc-coco"), "-o", out] + options + [dataset], check=True)
    coco = COCO(out)
    table = json.load(open(os.path.join(dataset, "classes.json")))
    expected = {c["id"]: c["name"] for c in table["classes"] if c["id"] not in left_out}
    got = {c["id"]: c["name"] for c in coco.loadCats(coco.getCatIds())}
    assert got == expected, (got, expected)

    frames = {}
    for line in open(os.path.join(dataset, "frames.jsonl")):
        frame = json.loads(line)
        frames[frame["index"]] = frame
    objects = sum(1 for f in frames.values() for i in f["instances"]
                  if i["pixels"] > 0 and i["class_id"] not in left_out)
    checked = 0
    for image_id in coco.getImgIds():
        frame = frames[image_id]
        ids = read_ids(os.path.join(dataset, frame["files"]["instance"]))
        for ann in coco.loadAnns(coco.getAnnIds(imgIds=[image_id])):
            mask = coco.annToMask(ann).astype(bool)
            instance_id = int(ids[mask][0])
            assert np.array_equal(mask, ids == instance_id), ann["id"]
            instance = next(i for i in frame["instances"] if i["id"] == instance_id)
            assert ann["category_id"] == instance["class_id"]
            assert ann["area"] == mask.sum() == instance["pixels"]
            rle = coco.annToRLE(ann)
            assert list(mask_utils.toBbox(rle)) == ann["bbox"], (mask_utils.toBbox(rle), ann["bbox"])
            checked += 1
    assert checked == objects > 0, (checked, objects)
    print(f"pycocotools: {checked} annotations in {len(coco.getImgIds())} images match the instance masks "
          f"({' '.join(options) or 'no options'})")
    return checked


def pycocotools_sees_the_instance_masks(root):
    import_pycocotools()
    dataset = render(root)
    table = json.load(open(os.path.join(dataset, "classes.json")))
    check_coco(root, dataset, [], {table["background"], table["unlabeled"]})


def distractors_are_left_out_unless_asked_for(root):
    """The office's props marked distractor: classes.json says so, the
    masks keep their id, and sdgc-coco lists them only with
    --distractors."""
    import_pycocotools()
    dataset = render(root, (("props: 2", "props: {id: 2, distractor: true}"),))
    table = json.load(open(os.path.join(dataset, "classes.json")))
    marked = {c["id"] for c in table["classes"] if c.get("distractor")}
    assert marked == {2} and all(c.get("distractor") in (None, True) for c in table["classes"]), table
    props = 0
    for line in open(os.path.join(dataset, "frames.jsonl")):
        frame = json.loads(line)
        semantic = read_ids(os.path.join(dataset, frame["files"]["semantic"]))
        shown = sum(i["pixels"] for i in frame["instances"] if i["class_id"] == 2)
        assert (semantic == 2).sum() == shown
        props += shown
    assert props > 0, "no prop in view: the masks show nothing to leave out"
    not_objects = {table["background"], table["unlabeled"]}
    tables_only = check_coco(root, dataset, [], not_objects | {2})
    everything = check_coco(root, dataset, ["--distractors"], not_objects)
    assert everything > tables_only, (everything, tables_only)


def colour_pixels(path, colour):
    """How many pixels of a screenshot are exactly `colour` (r, g, b)."""
    width, _, channels, depth, rows = read_png(path)
    assert depth == 8
    target = bytes(colour)
    return sum(1 for row in rows for x in range(width)
               if row[x * channels:x * channels + 3] == target)


def chromium_shows_the_report_without_errors(root):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:
        skip("chromium is not installed; `apt-get install chromium` to run this check")
    dataset = render(root)
    page, shot = os.path.join(root, "report.html"), os.path.join(root, "report.png")
    subprocess.run([os.path.join(os.environ["SDGC_TOOLS"], "sdgc-report"), "-o", page, dataset],
                   check=True, stdout=subprocess.DEVNULL)
    # --enable-logging=stderr prints the page's console as "CONSOLE(line)".
    run = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                          "--window-size=1280,1600", f"--screenshot={shot}", "--enable-logging=stderr",
                          "--v=0", "file://" + page],
                         capture_output=True, text=True, timeout=90, cwd=root)
    assert run.returncode == 0, run.stderr
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line]
    assert not console, console
    blue = colour_pixels(shot, (0x4a, 0x90, 0xd9))  # the histograms' bars
    table = json.load(open(os.path.join(dataset, "classes.json")))
    print(f"chromium: screenshot {shot}: {blue} pixels of histogram bars")
    assert blue > 2000, blue
    # The class share chart's bars are the class colours (toolkit.c).
    assert colour_pixels(shot, (70, 70, 70)) > 500  # background's dark grey
    assert table["background"] == 0


def main():
    checks = {"coco": pycocotools_sees_the_instance_masks,
              "coco-distractors": distractors_are_left_out_unless_asked_for,
              "chromium": chromium_shows_the_report_without_errors}
    if len(sys.argv) != 2 or sys.argv[1] not in checks:
        print(f"usage: checks.py {'|'.join(checks)}", file=sys.stderr)
        sys.exit(2)
    with tempfile.TemporaryDirectory(prefix=f"sdgc-{sys.argv[1]}-") as root:
        checks[sys.argv[1]](root)


if __name__ == "__main__":
    main()
