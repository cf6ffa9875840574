#!/usr/bin/env python3
# generate.py: writes the office-meshes props, one mesh file format each.
#
# The props of examples/office-meshes are made here, by the project, so the
# repository carries no third-party models: a mug (OBJ + MTL), a book
# (PLY), a keyboard (cad/keyboard.stl: millimetres and Z up, as CAD tools
# write it),
# a monitor (glTF 2.0 with its buffer inline), a stapler (binary glTF,
# .glb), a lamp (COLLADA .dae) and a box (FBX 7.4, ASCII); the mug's MTL
# also names a texture (mug_glaze.png, written here too) for its UVs. Each file keeps a base colour where its format has
# one. The output is committed; run this again only to change the props:
#     python3 examples/office-meshes/meshes/generate.py
import base64
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def box(sx, sy, sz, offset=(0, 0, 0)):
    """A box of full size (sx, sy, sz) centred on offset: 8 vertices, 12 triangles."""
    ox, oy, oz = offset
    v = [(ox + x * sx / 2, oy + y * sy / 2, oz + z * sz / 2)
         for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    # vertex index = 4*(x>0) + 2*(y>0) + (z>0); faces wound outwards
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = []
    for a, b, c, d in quads:
        tris += [(a, b, c), (a, c, d)]
    return v, tris


def cylinder(r, h, n=16):
    """A closed cylinder along Y, centred: n sides, two caps."""
    v = []
    for i in range(n):
        t = 2 * math.pi * i / n
        v += [(r * math.cos(t), -h / 2, r * math.sin(t)), (r * math.cos(t), h / 2, r * math.sin(t))]
    v += [(0, -h / 2, 0), (0, h / 2, 0)]
    bottom, top = 2 * n, 2 * n + 1
    tris = []
    for i in range(n):
        a, b = 2 * i, 2 * ((i + 1) % n)
        tris += [(a, a + 1, b + 1), (a, b + 1, b), (bottom, a, b), (top, b + 1, a + 1)]
    return v, tris


def merge(*meshes):
    v, t = [], []
    for mv, mt in meshes:
        base = len(v)
        v += mv
        t += [(a + base, b + base, c + base) for a, b, c in mt]
    return v, t


def write(name, text):
    os.makedirs(os.path.dirname(os.path.join(HERE, name)), exist_ok=True)
    with open(os.path.join(HERE, name), "w") as f:
        f.write(text)


def png(name, width, height, pixels):
    """An 8-bit RGB PNG: pixels is a list of rows of (r, g, b)."""
    raw = b"".join(b"\0" + bytes(c for px in row for c in px) for row in pixels)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


def obj(name, mesh, color):
    """OBJ + MTL with a diffuse colour, a texture (stripes) and UVs wrapped around Y."""
    v, t = mesh
    png(name + "_glaze.png", 8, 8, [[(200, 40, 30) if (x // 2) % 2 else (240, 220, 200) for x in range(8)]
                                     for y in range(8)])
    write(name + ".mtl", "# %s.mtl: the mug's glaze\nnewmtl glaze\nKd %g %g %g\nmap_Kd %s_glaze.png\n"
          % ((name,) + color + (name,)))
    lines = ["# %s.obj: made by generate.py" % name, "mtllib %s.mtl" % name, "usemtl glaze"]
    lines += ["v %.6g %.6g %.6g" % p for p in v]
    lines += ["vt %.6g %.6g" % (0.5 + math.atan2(p[2], p[0]) / (2 * math.pi), 0.5 + p[1] * 5) for p in v]
    lines += ["f %d/%d %d/%d %d/%d" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1) for a, b, c in t]
    write(name + ".obj", "\n".join(lines) + "\n")


def ply(name, mesh, color):
    v, t = mesh
    r, g, b = (int(round(255 * c)) for c in color)
    head = ["ply", "format ascii 1.0", "comment made by generate.py", "element vertex %d" % len(v),
            "property float x", "property float y", "property float z",
            "property uchar red", "property uchar green", "property uchar blue",
            "element face %d" % len(t), "property list uchar int vertex_indices", "end_header"]
    body = ["%.6g %.6g %.6g %d %d %d" % (p + (r, g, b)) for p in v] + ["3 %d %d %d" % f for f in t]
    write(name + ".ply", "\n".join(head + body) + "\n")


def stl_z_up_mm(name, mesh):
    """Y-up metres -> Z-up millimetres: (x, y, z) -> 1000 (x, -z, y)."""
    v, t = mesh
    w = [(1000 * x, -1000 * z, 1000 * y) for x, y, z in v]
    lines = ["solid %s" % os.path.basename(name)]
    for a, b, c in t:
        pa, pb, pc = w[a], w[b], w[c]
        u = [pb[i] - pa[i] for i in range(3)]
        s = [pc[i] - pa[i] for i in range(3)]
        n = (u[1] * s[2] - u[2] * s[1], u[2] * s[0] - u[0] * s[2], u[0] * s[1] - u[1] * s[0])
        ln = math.sqrt(sum(x * x for x in n)) or 1
        lines.append("  facet normal %.6g %.6g %.6g" % tuple(x / ln for x in n))
        lines.append("    outer loop")
        lines += ["      vertex %.6g %.6g %.6g" % p for p in (pa, pb, pc)]
        lines += ["    endloop", "  endfacet"]
    lines.append("endsolid %s" % os.path.basename(name))
    write(name + ".stl", "\n".join(lines) + "\n")


def gltf(name, mesh, color):
    v, t = mesh
    positions = b"".join(struct.pack("<3f", *p) for p in v)
    indices = b"".join(struct.pack("<3H", *f) for f in t)
    data = positions + indices
    lo = [min(p[i] for p in v) for i in range(3)]
    hi = [max(p[i] for p in v) for i in range(3)]
    doc = """{
  "asset": {"version": "2.0", "generator": "sdgc generate.py"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "name": "%s"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [%g, %g, %g, 1.0], "metallicFactor": 0.0}}],
  "buffers": [{"byteLength": %d, "uri": "data:application/octet-stream;base64,%s"}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": %d, "target": 34962},
    {"buffer": 0, "byteOffset": %d, "byteLength": %d, "target": 34963}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": %d, "type": "VEC3", "min": [%g, %g, %g], "max": [%g, %g, %g]},
    {"bufferView": 1, "componentType": 5123, "count": %d, "type": "SCALAR"}
  ]
}
""" % (name, color[0], color[1], color[2], len(data), base64.b64encode(data).decode(), len(positions),
       len(positions), len(indices), len(v), lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], 3 * len(t))
    write(name + ".gltf", doc)


def glb(name, mesh, color):
    """The binary form of glTF: a 12-byte header, a JSON chunk, a BIN chunk."""
    v, t = mesh
    positions = b"".join(struct.pack("<3f", *p) for p in v)
    indices = b"".join(struct.pack("<3H", *f) for f in t)
    data = positions + indices
    data += b"\0" * (-len(data) % 4)
    lo = [min(p[i] for p in v) for i in range(3)]
    hi = [max(p[i] for p in v) for i in range(3)]
    doc = ('{"asset": {"version": "2.0", "generator": "sdgc generate.py"}, "scene": 0, '
           '"scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}], '
           '"meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}], '
           '"materials": [{"pbrMetallicRoughness": {"baseColorFactor": [%g, %g, %g, 1.0]}}], '
           '"buffers": [{"byteLength": %d}], '
           '"bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": %d}, '
           '{"buffer": 0, "byteOffset": %d, "byteLength": %d}], '
           '"accessors": [{"bufferView": 0, "componentType": 5126, "count": %d, "type": "VEC3", '
           '"min": [%g, %g, %g], "max": [%g, %g, %g]}, '
           '{"bufferView": 1, "componentType": 5123, "count": %d, "type": "SCALAR"}]}'
           % (color + (len(data), len(positions), len(positions), len(indices), len(v)) + tuple(lo) + tuple(hi)
              + (3 * len(t),))).encode()
    doc += b" " * (-len(doc) % 4)
    body = struct.pack("<II", len(doc), 0x4E4F534A) + doc + struct.pack("<II", len(data), 0x004E4942) + data
    with open(os.path.join(HERE, name + ".glb"), "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)


def dae(name, mesh, color):
    v, t = mesh
    pos = " ".join("%.6g %.6g %.6g" % p for p in v)
    idx = " ".join("%d %d %d" % f for f in t)
    doc = """<?xml version="1.0" encoding="utf-8"?>
<!-- %s.dae: made by generate.py -->
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_effects>
    <effect id="shade"><profile_COMMON><technique sid="common"><lambert>
      <diffuse><color>%g %g %g 1</color></diffuse>
    </lambert></technique></profile_COMMON></effect>
  </library_effects>
  <library_materials><material id="paint"><instance_effect url="#shade"/></material></library_materials>
  <library_geometries>
    <geometry id="shape"><mesh>
      <source id="shape-pos"><float_array id="shape-pos-array" count="%d">%s</float_array>
        <technique_common><accessor source="#shape-pos-array" count="%d" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="shape-vtx"><input semantic="POSITION" source="#shape-pos"/></vertices>
      <triangles material="paint" count="%d"><input semantic="VERTEX" source="#shape-vtx" offset="0"/>
        <p>%s</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="%s">
    <instance_geometry url="#shape"><bind_material><technique_common>
      <instance_material symbol="paint" target="#paint"/>
    </technique_common></bind_material></instance_geometry>
  </node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""" % (name, color[0], color[1], color[2], 3 * len(v), pos, len(v), len(t), idx, name)
    write(name + ".dae", doc)


def fbx(name, mesh, color):
    """FBX 7.4 ASCII: one Model with one Geometry and one Material."""
    v, t = mesh
    pos = ",".join("%.6g,%.6g,%.6g" % p for p in v)
    # FBX marks the last index of each polygon by writing it as -(i + 1).
    idx = ",".join("%d,%d,%d" % (a, b, -(c + 1)) for a, b, c in t)
    doc = """; FBX 7.4.0 project file
; %s.fbx: made by generate.py
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",1
		P: "UpAxisSign", "int", "Integer", "",1
		P: "FrontAxis", "int", "Integer", "",2
		P: "FrontAxisSign", "int", "Integer", "",1
		P: "CoordAxis", "int", "Integer", "",0
		P: "CoordAxisSign", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",100
	}
}
Objects:  {
	Geometry: 1000, "Geometry::%s", "Mesh" {
		Vertices: *%d {
			a: %s
		}
		PolygonVertexIndex: *%d {
			a: %s
		}
		GeometryVersion: 124
		LayerElementMaterial: 0 {
			Version: 101
			Name: ""
			MappingInformationType: "AllSame"
			ReferenceInformationType: "IndexToDirect"
			Materials: *1 {
				a: 0
			}
		}
		Layer: 0 {
			Version: 100
			LayerElement:  {
				Type: "LayerElementMaterial"
				TypedIndex: 0
			}
		}
	}
	Model: 2000, "Model::%s", "Mesh" {
		Version: 232
	}
	Material: 3000, "Material::paint", "" {
		Version: 102
		ShadingModel: "lambert"
		Properties70:  {
			P: "DiffuseColor", "Color", "", "A",%g,%g,%g
		}
	}
}
Connections:  {
	C: "OO",2000,0
	C: "OO",1000,2000
	C: "OO",3000,2000
}
""" % (name, name, 3 * len(v), pos, 3 * len(t), idx, name, color[0], color[1], color[2])
    write(name + ".fbx", doc)


def main():
    obj("mug", cylinder(0.04, 0.10), (0.8, 0.15, 0.1))
    ply("book", box(0.20, 0.04, 0.28), (0.1, 0.3, 0.7))
    # In its own folder: a folder set assumes one unit and up axis.
    stl_z_up_mm("cad/keyboard", box(0.44, 0.02, 0.14))
    gltf("monitor", merge(box(0.20, 0.02, 0.15, (0, 0.01, 0)), box(0.55, 0.33, 0.03, (0, 0.185, 0))),
         (0.1, 0.1, 0.12))
    dae("lamp", merge(cylinder(0.06, 0.02, 12), box(0.03, 0.24, 0.03, (0, 0.13, 0)),
                      box(0.16, 0.08, 0.16, (0, 0.28, 0))), (0.9, 0.8, 0.2))
    fbx("crate", box(0.12, 0.12, 0.12), (0.6, 0.45, 0.25))
    glb("stapler", merge(box(0.04, 0.02, 0.16, (0, 0.01, 0)), box(0.035, 0.02, 0.14, (0, 0.035, 0.005))),
        (0.15, 0.15, 0.15))


if __name__ == "__main__":
    main()
