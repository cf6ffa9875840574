#!/usr/bin/env python3
"""lens_focus.py: a lens focused on a named object, as the manifest says.

The real sdgc renders a few frames of a lamp on an orbiting camera
whose aperture is focused on the lamp (`focus_distance: {object:
lamp}`), the lamp present in some frames only. The lamp's centre is
the centre of its box, so its depth along the optical axis is the mean
of the depths of its box3d corners; each manifest line must give that
as its focus_distance where the lamp is there, and the look_at point's
distance along the axis (the default focus) where it is not. Only the
standard library: json and the manifest."""
import json
import os
import subprocess
import sys
import tempfile

SDGC = os.environ["SDGC"]
FRAMES = 8

SCENE = """\
render: {resolution: [64, 64], subframes: 1, max_bounces: 0}
output: {write: [rgb]}
classes: {background: 0, unlabeled: 255}
assets: {lamp: {box: [0.2, 0.5, 0.3]}, table: {box: [2, 0.1, 1]}}
objects:
  - {name: table, asset: table, position: [0, -0.05, 0]}
  - name: lamp
    asset: lamp
    probability: 0.6
    position: {uniform: [[-0.6, 0.25, -0.3], [0.6, 0.25, 0.3]]}
    rotation: {uniform: [[0, 0, 0], [0, 90, 0]]}
lights: [{dome: {radiance: 1}}]
camera:
  orbit: {target: [0, 0, 0], azimuth: {uniform: [-60, 60]}, elevation: {uniform: [15, 60]},
          distance: {uniform: [1.5, 3]}}
  aperture: {f_number: 2}
  focus_distance: {object: lamp}
"""


def depth_along_axis(camera, point):
    m = camera["cam_to_world"]
    back = [m[0][2], m[1][2], m[2][2]]
    return -sum((point[i] - camera["position"][i]) * back[i] for i in range(3))


def main():
    with tempfile.TemporaryDirectory() as root:
        scene = os.path.join(root, "scene.yaml")
        with open(scene, "w") as f:
            f.write(SCENE)
        out = os.path.join(root, "out")
        subprocess.run([SDGC, scene, "-n", str(FRAMES), "-j", "2", "-o", out], check=True,
                       stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "frames.jsonl")) as f:
            lines = [json.loads(line) for line in f]

    seen = {True: 0, False: 0}
    for line in lines:
        camera = line["camera"]
        lamp = next((i for i in line["instances"] if i["name"] == "lamp"), None)
        if lamp:
            want = sum(corner[2] for corner in lamp["box3d"]) / 8
        else:
            want = depth_along_axis(camera, camera["look_at"])
        got = camera["focus_distance"]
        seen[lamp is not None] += 1
        print(f"frame {line['index']}: lamp {'in' if lamp else 'absent'}, "
              f"focus {got:.5f} m, want {want:.5f} m")
        if abs(got - want) > 1e-4 * want:
            sys.exit(f"FAIL: frame {line['index']} focuses at {got} m, not {want} m")
    if not seen[True] or not seen[False]:
        sys.exit(f"FAIL: the lamp is present in {seen[True]} of {FRAMES} frames: need both cases")
    print("OK")


main()
