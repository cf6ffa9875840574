#!/usr/bin/env python3
"""yolo_polygons_iou.py: sdgc-yolo --segment polygons against the masks.

Renders the minimal and office examples small, writes YOLO polygons with
sdgc-yolo --segment, rasterises every polygon (a pixel is inside when its
centre is) and compares it with the object's pixels in the instance mask:
the IoU of each object is reported, and an object in one 4-connected
piece without holes must be exact (IoU 1). Objects in several pieces are
the approximation sdgc-yolo(1) describes; their IoU is only reported."""
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

SDGC, TOOLS, ROOT = os.environ["SDGC"], os.environ["SDGC_TOOLS"], os.environ["SDGC_SOURCE_ROOT"]


def read_png(path):
    """A grey or RGB PNG of 8 or 16 bits: rows of channel-0 values."""
    data = open(path, "rb").read()
    pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    bpp = channels * depth // 8
    stride, raw, rows, prev = w * bpp, zlib.decompress(idat), [], bytearray(w * bpp)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            p = a + b - c
            pred = (0, a, b, (a + b) // 2,
                    a if abs(p - a) <= min(abs(p - b), abs(p - c)) else b if abs(p - b) <= abs(p - c) else c)[f]
            line[i] = (line[i] + pred) & 255
        if depth == 16:
            rows.append([line[x * bpp] << 8 | line[x * bpp + 1] for x in range(w)])
        else:
            rows.append([line[x * bpp] for x in range(w)])
        prev = line
    return rows


def inside(poly, x, y):
    """Even-odd rule for the point (x, y)."""
    hit, n = False, len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            hit = not hit
    return hit


def pieces(pixels):
    """How many 4-connected pieces the pixel set has."""
    seen, count = set(), 0
    for start in pixels:
        if start in seen:
            continue
        count += 1
        stack = [start]
        seen.add(start)
        while stack:
            x, y = stack.pop()
            for q in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if q in pixels and q not in seen:
                    seen.add(q)
                    stack.append(q)
    return count


def has_hole(pixels, w, h):
    """Does the background reach every pixel outside the set from the border?"""
    outside = {(x, y) for x in range(-1, w + 1) for y in range(-1, h + 1)} - pixels
    seen, stack = {(-1, -1)}, [(-1, -1)]
    while stack:
        x, y = stack.pop()
        for q in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if q in outside and q not in seen:
                seen.add(q)
                stack.append(q)
    return len(seen) != len(outside)


def check(example, work, problems):
    ds, yolo = os.path.join(work, example), os.path.join(work, example + "-yolo")
    subprocess.run([SDGC, os.path.join(ROOT, "examples", example, "scene.yaml"), "-n", "2", "-j", "1",
                    "--set", "render.resolution=[48, 36]", "--set", "render.subframes=1", "-o", ds],
                   check=True, capture_output=True)
    subprocess.run([os.path.join(TOOLS, "sdgc-yolo"), "--segment", "-o", yolo, ds], check=True, capture_output=True)
    for line in open(os.path.join(ds, "frames.jsonl")):
        frame = json.loads(line)
        mask = read_png(os.path.join(ds, frame["files"]["instance"]))
        h, w = len(mask), len(mask[0])
        base = os.path.splitext(os.path.basename(frame["files"]["rgb"]))[0]
        label = next(os.path.join(yolo, "labels", s, base + ".txt") for s in ("train", "val", "test")
                     if os.path.exists(os.path.join(yolo, "labels", s, base + ".txt")))
        lines = open(label).read().split("\n")
        objects = [i for i in frame["instances"] if i["pixels"] > 0 and i["bbox"] is not None
                   and i["class"] not in ("background", "unlabeled")]
        for inst, text in zip(objects, lines):
            values = [float(v) for v in text.split()[1:]]
            poly = [(values[k] * w, values[k + 1] * h) for k in range(0, len(values), 2)]
            drawn = {(x, y) for y in range(h) for x in range(w) if inside(poly, x + 0.5, y + 0.5)}
            truth = {(x, y) for y in range(h) for x in range(w) if mask[y][x] == inst["id"]}
            iou = len(drawn & truth) / len(drawn | truth)
            simple = pieces(truth) == 1 and not has_hole(truth, w, h)
            print(f"{example} frame {frame['index']} {inst['name']} ({inst['asset']}): IoU {iou:.3f}"
                  f"{'' if simple else ' (several pieces or holes)'}")
            if simple and iou != 1.0:
                problems.append(f"{example} frame {frame['index']} {inst['name']}: IoU {iou:.3f} for a simple shape")


def main():
    problems = []
    with tempfile.TemporaryDirectory(prefix="sdgc-yolo-iou-") as work:
        for example in ("minimal", "office"):
            check(example, work, problems)
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
