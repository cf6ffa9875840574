#!/usr/bin/env bash
# test_preview_depth.sh: sdgc-preview draws the depth of escaped rays as
# "no depth" (black) whether the depth is an EXR (+inf there) or a PNG of
# millimetres (0 there): the two sheets of one frame have the same black
# pixels, and a PNG's escaped rays are not drawn as the nearest (white).
set -euo pipefail
sdgc=${SDGC:?} tools=${SDGC_TOOLS:?} root=${SDGC_SOURCE_ROOT:?}
work=$(mktemp -d /tmp/sdgc-preview-XXXXXX)
trap 'rm -rf "$work"' EXIT
small=(--set 'render.resolution=[64, 48]' --set render.subframes=1 -n 1 -j 1)
"$sdgc" "$root/examples/minimal/scene.yaml" "${small[@]}" -o "$work/exr" >/dev/null 2>&1
"$sdgc" "$root/examples/minimal/scene.yaml" "${small[@]}" --set output.depth=png -o "$work/png" >/dev/null 2>&1
"$tools/sdgc-preview" -n 1 --tile 48 -o "$work/exr.png" "$work/exr"
"$tools/sdgc-preview" -n 1 --tile 48 -o "$work/png.png" "$work/png"
python3 - "$work/exr.png" "$work/png.png" <<'PY'
import struct, sys, zlib
def read(path):  # an 8-bit RGB or RGBA PNG, as rows of pixel tuples
    data = open(path, "rb").read()
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour in (2, 6), (depth, colour)
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w * bpp)
    stride = w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            p = a + b - c
            pred = {0: 0, 1: a, 2: b, 3: (a + b) // 2,
                    4: a if abs(p - a) <= min(abs(p - b), abs(p - c)) else b if abs(p - b) <= abs(p - c) else c}[f]
            line[i] = (line[i] + pred) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(w)])
        prev = line
    return rows
exr, png = read(sys.argv[1]), read(sys.argv[2])
assert len(exr) == len(png) and len(exr[0]) == len(png[0]), "sheets of different sizes"
w = len(exr[0])
# The depth tile is the last column of the row: compare its right quarter.
black_exr = {(x, y) for y in range(len(exr)) for x in range(3 * w // 4, w) if exr[y][x] == (0, 0, 0)}
black_png = {(x, y) for y in range(len(png)) for x in range(3 * w // 4, w) if png[y][x] == (0, 0, 0)}
if not black_exr:
    sys.exit("FAIL: the EXR sheet shows no escaped rays to compare")
if black_exr != black_png:
    sys.exit(f"FAIL: {len(black_exr ^ black_png)} pixels are black in one sheet only")
print(f"PASS: {len(black_exr)} escaped-ray pixels black in both sheets")
PY
