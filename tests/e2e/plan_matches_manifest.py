#!/usr/bin/env python3
"""plan_matches_manifest.py: what `sdgc --plan` shows is what the renderer gets.

For every example scene, and for every_kind.py's scene of every kind of
light (sphere, rect, distant, dome with an environment image), camera (a
lens, an orbit, a follower) and asset (box, cylinder, sphere, mesh file),
the same frames are printed with --plan and rendered small; each field of
a --plan line must equal the field of that name in the frame's manifest
line (the camera's, the lights', each object's name, asset, class,
matrix and albedo), so the two can never drift apart. Numbers match to the manifest's 7
significant digits. Also: --check counts every kind of light, and
--check --plan is refused as a usage error."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

from every_kind import every_kind_scene

SDGC = os.environ["SDGC"]
ROOT = os.environ["SDGC_SOURCE_ROOT"]
SMALL = ["--set", "render.resolution=[16, 12]", "--set", "render.subframes=1", "-n", "3", "--seed", "7"]


def close(a, b):
    """Equal, with numbers to the manifest's 7 significant digits."""
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None or isinstance(a, str):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=2e-6, abs_tol=2e-6)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k]) for k in a)
    return False


def compare_camera(where, planned, rendered, problems):
    shared = [k for k in planned if k in rendered]
    if len(shared) < 8:
        problems.append(f"{where}: the camera shares only {shared}")
    for key in shared:
        if not close(planned[key], rendered[key]):
            problems.append(f"{where}: camera.{key}: {planned[key]} planned, {rendered[key]} rendered")
    m = rendered["cam_to_world"]
    for axis, column in (("right", 0), ("true_up", 1), ("back", 2)):
        if not close(planned[axis], [m[r][column] for r in range(3)]):
            problems.append(f"{where}: camera.{axis} is not cam_to_world's column {column}")


def compare(where, planned, rendered, camera, problems):
    for key in ("index", "seed"):
        if planned[key] != rendered[key]:
            problems.append(f"{where}: {key}: {planned[key]} planned, {rendered[key]} rendered")
    compare_camera(where, camera, rendered["camera"], problems)
    if not close(planned["lights"], rendered["lights"]):
        problems.append(f"{where}: lights: {planned['lights']} planned, {rendered['lights']} rendered")
    if len(planned["objects"]) != len(rendered["instances"]):
        problems.append(f"{where}: {len(planned['objects'])} objects planned, {len(rendered['instances'])} rendered")
    for o, i in zip(planned["objects"], rendered["instances"]):
        if o["instance"] != i["id"]:
            problems.append(f"{where}: object {o['instance']} is instance {i['id']}")
        for key in ("name", "asset", "class", "class_id"):
            if o[key] != i[key]:
                problems.append(f"{where}: object {o['instance']} {key}: {o[key]} planned, {i[key]} rendered")
        if not close(o["matrix"], i["to_world"][:3]) or i["to_world"][3] != [0, 0, 0, 1]:
            problems.append(f"{where}: object {o['instance']} matrix: {o['matrix']} planned, {i['to_world']} rendered")
        if not close(o["albedo"], i["material"]["albedo"]):
            problems.append(f"{where}: object {o['instance']} albedo: {o['albedo']} planned, {i['material']} rendered")
    if planned["dropped"] != rendered["dropped_placements"]:
        problems.append(f"{where}: dropped: {planned['dropped']} planned, {rendered['dropped_placements']} rendered")


def check_scene(scene, work, problems):
    plan = subprocess.run([SDGC, scene, "--plan", *SMALL], capture_output=True, text=True)
    out = os.path.join(work, "out")
    shutil.rmtree(out, ignore_errors=True)
    run = subprocess.run([SDGC, scene, "-o", out, "-j", "1", *SMALL], capture_output=True, text=True)
    if plan.returncode or run.returncode:
        problems.append(f"{scene}: --plan {plan.returncode}, run {run.returncode}: {plan.stderr}{run.stderr}")
        return 0
    planned = [json.loads(line) for line in plan.stdout.splitlines()]
    with open(os.path.join(out, "frames.jsonl")) as f:
        rendered = [json.loads(line) for line in f]
    compared = 0
    for frame in planned:
        lines = [r for r in rendered if r["index"] == frame["index"]]
        views = frame.get("cameras") or {None: frame["camera"]}
        if len(lines) != len(views):
            problems.append(f"{scene}: frame {frame['index']}: {len(views)} views planned, {len(lines)} lines")
            continue
        for (name, camera), line in zip(views.items(), lines):
            if line.get("view") != name:
                problems.append(f"{scene}: frame {frame['index']}: view {name} planned, {line.get('view')} rendered")
            compare(f"{os.path.basename(os.path.dirname(scene))} frame {frame['index']} {name or ''}",
                    frame, line, camera, problems)
            compared += 1
    return compared


def main():
    problems = []
    with tempfile.TemporaryDirectory(prefix="sdgc-plan-") as work:
        scenes = sorted(os.path.join(ROOT, "examples", d, "scene.yaml") for d in os.listdir(os.path.join(ROOT, "examples"))
                        if os.path.exists(os.path.join(ROOT, "examples", d, "scene.yaml")))
        scenes.append(every_kind_scene(ROOT, work))
        for scene in scenes:
            n = check_scene(scene, work, problems)
            print(f"{scene}: {n} lines compared")
        # --check counts every kind of light; --check --plan is refused.
        check = subprocess.run([SDGC, scenes[-1], "--check"], capture_output=True, text=True)
        if "lights: 1 sphere, 1 rect, 1 distant, 1 dome\n" not in check.stdout:
            problems.append(f"--check: no line for every light kind: {check.stdout}{check.stderr}")
        both = subprocess.run([SDGC, scenes[-1], "--check", "--plan"], capture_output=True, text=True)
        if both.returncode != 2 or both.stdout or "exclude each other" not in both.stderr:
            problems.append(f"--check --plan: {both.returncode}, {both.stdout!r}, {both.stderr!r}")
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
