#!/usr/bin/env python3
# generate.py: writes the office-dr example's textures, maps and skies.
#
# Domain randomization draws a table's, a floor's and a wall's look from a
# folder of images each frame, and the sky from a folder of environments.
# The images are made here, by the project, from formulas alone, so the
# repository carries no third-party pictures and a reader can see how each
# one is made: wood grain from bent sine waves, floor planks and tiles,
# wall paper stripes, a plaster normal map, a leaf cut out by its alpha
# (for examples/real-lens), and three equirectangular skies
# (clear noon, evening, overcast) as Radiance HDR files, since a sky needs
# values above 1 (the sun). They are small on purpose (64 to 128 pixels a
# side, smooth patterns that PNG compresses well): the point is the variety
# between images, not the detail within one. The output is committed; run
# this again only to change the images:
#     python3 examples/office-dr/generate.py
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write_png(path, width, height, pixel):
    """An 8-bit PNG whose pixel (x, y) is pixel(x, y), each channel 0..1:
    RGB, or RGBA where pixel gives four."""
    channels = len(pixel(0, 0))
    rows = bytearray()
    for y in range(height):
        rows.append(0)  # filter type None
        for x in range(width):
            for c in pixel(x, y):
                rows.append(max(0, min(255, round(255 * c))))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 6 if channels == 4 else 2, 0, 0, 0)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
    png += chunk(b"IDAT", zlib.compress(bytes(rows), 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def rgbe(r, g, b):
    """One pixel in Radiance's shared-exponent encoding."""
    v = max(r, g, b)
    if v < 1e-32:
        return bytes(4)
    mantissa, exponent = math.frexp(v)
    scale = mantissa * 256.0 / v
    return bytes((int(r * scale), int(g * scale), int(b * scale), exponent + 128))


def write_hdr(path, width, height, radiance):
    """A flat (not run-length encoded) Radiance HDR file, top row first."""
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(b"-Y %d +X %d\n" % (height, width))
        for y in range(height):
            f.write(b"".join(rgbe(*radiance(x, y)) for x in range(width)))


def mix(a, b, t):
    return [a[i] + (b[i] - a[i]) * t for i in range(3)]


def folder(*parts):
    path = os.path.join(HERE, *parts)
    os.makedirs(path, exist_ok=True)
    return path


# ---- Table tops: wood grain along u, four species ----------------------------

def wood(light, dark, rings, bend):
    def pixel(x, y):
        u, v = x / 64, y / 64
        grain = 0.5 + 0.5 * math.sin(2 * math.pi * (rings * v + bend * math.sin(2 * math.pi * u)))
        return mix(light, dark, grain ** 3)
    return pixel


WOODS = {
    "ash": ([0.80, 0.70, 0.55], [0.62, 0.50, 0.36], 6, 0.15),
    "oak": ([0.66, 0.48, 0.30], [0.45, 0.30, 0.17], 9, 0.25),
    "walnut": ([0.42, 0.28, 0.18], [0.22, 0.14, 0.09], 7, 0.35),
    "white": ([0.86, 0.86, 0.83], [0.80, 0.80, 0.77], 2, 0.05),
}

# ---- Floors: planks, tiles, concrete ------------------------------------------

def planks(x, y):
    u, v = x / 128, y / 128
    row = int(v * 12)
    shade = 0.85 + 0.15 * math.sin(row * 2.7)
    seam = (v * 12) % 1 < 0.06
    base = [0.55 * shade, 0.38 * shade, 0.22 * shade]
    return [0.2, 0.14, 0.08] if seam else mix(base, [c * 0.8 for c in base], 0.5 + 0.5 * math.sin(40 * u + row))


def tiles(x, y):
    u, v = x / 128, y / 128
    grout = (u * 10) % 1 < 0.05 or (v * 10) % 1 < 0.05
    check = (int(u * 10) + int(v * 10)) % 2
    return [0.55, 0.55, 0.52] if grout else ([0.85, 0.84, 0.80] if check else [0.25, 0.25, 0.27])


def concrete(x, y):
    u, v = x / 128, y / 128
    wave = 0.5 + 0.25 * math.sin(7 * u + 3 * math.sin(5 * v)) + 0.25 * math.sin(11 * v + 2 * u)
    return mix([0.52, 0.51, 0.49], [0.66, 0.65, 0.62], wave)


# ---- Walls: paints and wallpapers, and a plaster relief ------------------------

def stripes(a, b, count):
    def pixel(x, y):
        return a if (x * count // 64) % 2 == 0 else b
    return pixel


def paint(colour):
    return lambda x, y: colour


def plaster(x, y):
    """A tangent-space normal map (glTF: r, g, b = (n + 1) / 2, green up) of
    soft bumps: the height h = sin(a u) sin(b v), its normal (-dh/du, -dh/dv, 1)."""
    u, v = 2 * math.pi * x / 64, 2 * math.pi * y / 64
    dhdu = 0.1 * 4 * math.cos(4 * u) * math.sin(3 * v)
    dhdv = 0.1 * 3 * math.sin(4 * u) * math.cos(3 * v)
    n = [-dhdu, dhdv, 1.0]  # image rows go down, v goes up
    length = math.sqrt(sum(c * c for c in n))
    return [(c / length + 1) / 2 for c in n]


def leaf(x, y):
    """A leaf for a cut-out (real-lens's plant): green, veined, its outline
    in the alpha channel, the stem at the bottom row and the tip at the top."""
    u, v = (x + 0.5) / 32 - 1, 1 - (y + 0.5) / 32  # -1..1, v up the leaf
    half_width = 0.6 * math.sin(math.pi * (v + 1) / 2) ** 0.7 if -1 < v < 1 else 0
    inside = abs(u) < half_width or (abs(u) < 0.05 and v < -0.7)
    vein = math.exp(-(u / 0.04) ** 2) + 0.5 * max(0.0, math.sin(14 * (v - 0.8 * abs(u)))) ** 16
    shade = 0.75 + 0.25 * v - 0.3 * min(1.0, vein)
    return [0.12 * shade, 0.45 * shade, 0.1 * shade, 1.0 if inside else 0.0]


# ---- Skies: equirectangular, left edge along -Z, top row straight up ------------

def sky(zenith, horizon, ground, sun_dir, sun_radiance, sun_size):
    sun_length = math.sqrt(sum(c * c for c in sun_dir))
    sun = [c / sun_length for c in sun_dir]

    def radiance(x, y):
        phi = 2 * math.pi * (x + 0.5) / 64
        theta = math.pi * (y + 0.5) / 32
        d = [math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)]
        if d[1] < 0:
            return ground
        colour = mix(horizon, zenith, d[1] ** 0.5)
        if sum(d[i] * sun[i] for i in range(3)) > math.cos(sun_size):
            colour = [c + sun_radiance[i] for i, c in enumerate(colour)]
        return colour
    return radiance


SKIES = {
    "clear_noon": ([0.25, 0.45, 0.9], [0.7, 0.8, 0.95], [0.25, 0.22, 0.2], [0.3, 1.0, 0.6], [60, 57, 52], 0.1),
    "evening": ([0.2, 0.25, 0.5], [1.0, 0.55, 0.3], [0.15, 0.12, 0.1], [-0.8, 0.15, 0.5], [40, 22, 10], 0.12),
    "overcast": ([0.75, 0.77, 0.8], [0.85, 0.86, 0.88], [0.3, 0.3, 0.3], [0.0, 1.0, 0.0], [0, 0, 0], 0.0),
}


def main():
    for name, (light, dark, rings, bend) in WOODS.items():
        write_png(os.path.join(folder("textures", "wood"), name + ".png"), 64, 64, wood(light, dark, rings, bend))
    for name, pixel in (("planks", planks), ("tiles", tiles), ("concrete", concrete)):
        write_png(os.path.join(folder("textures", "floor"), name + ".png"), 128, 128, pixel)
    walls = {
        "cream": paint([0.85, 0.82, 0.72]),
        "sage": paint([0.55, 0.62, 0.5]),
        "stripes": stripes([0.8, 0.8, 0.78], [0.65, 0.7, 0.78], 8),
    }
    for name, pixel in walls.items():
        write_png(os.path.join(folder("textures", "wall"), name + ".png"), 64, 64, pixel)
    write_png(os.path.join(folder("maps"), "plaster_normal.png"), 64, 64, plaster)
    write_png(os.path.join(folder("textures"), "leaf.png"), 64, 64, leaf)
    for name, args in SKIES.items():
        write_hdr(os.path.join(folder("skies"), name + ".hdr"), 64, 32, sky(*args))


if __name__ == "__main__":
    main()
