"""every_kind.py: one scene with every kind of light (sphere, rect,
distant, dome with an environment image), camera (a lens, an orbit, a
follower) and asset (box, cylinder, sphere, mesh file), and motion over a
shutter (a moving camera and rig, a moving and a turning object), for the end-to-end
tests that must see each kind's fields in a real run's output
(plan_matches_manifest.py, dataset_reference.py)."""
import os
import shutil

EVERY_KIND = """
classes: {background: 0, thing: 1, unlabeled: 255}
render: {resolution: [16, 12], subframes: 1}
materials:
  grey: {diffuse: [0.5, 0.5, 0.5]}
assets:
  slab: {box: [4, 0.1, 4]}
  crate: {box: [0.4, 0.4, 0.4], class: thing}
  post: {cylinder: {radius: 0.05, height: 1}}
  ball: {sphere: {radius: 0.1}}
  mug: {mesh: MESH, class: thing}
objects:
  - {name: floor, asset: slab, position: [0, -0.05, 0], material: grey}
  - {name: crate, asset: crate, position: [0, 0.2, 0], rotation: {uniform: [[0, 0, 0], [0, 360, 0]]},
     angular_velocity: [0, 90, 0]}
  - {name: post, asset: post, position: [0.6, 0.5, 0]}
  - {name: ball, asset: ball, position: {uniform: [[-0.5, 0.1, -0.5], [0.5, 0.1, 0.5]]},
     velocity: {uniform: [[-1, 0, 0], [1, 0, 0]]}}
  - {name: mug, asset: mug, position: [-0.4, 0, 0.3]}
lights:
  - sphere: {position: [1, 3, 1], radius: 0.1, power: {uniform: [50, 150]}, temperature: 4000}
  - rect: {position: [0, 2.5, 0], rotation: [10, 20, 0], size: [1, 0.5], power: {uniform: [10, 30]}, temperature: 4000}
  - distant: {direction: {uniform: [[-1, 0.3, 0.5], [1, 0.6, 1]]}, irradiance: 4}
  - dome: {radiance: {uniform: [0.05, 0.2]}, image: SKY, rotation_y: {uniform: [0, 360]}}
cameras:
  - {name: lens, focal_length: {uniform: [24, 50]}, position: {uniform: [[-1, 1, 2], [1, 2, 3]]}, look_at: [0, 0.2, 0],
     shutter: 0.02, velocity: [0.2, 0, 0], angular_velocity: [0, 5, 0]}
  - {name: orbit, orbit: {target: [0, 0.2, 0], azimuth: {uniform: [0, 360]}, elevation: 40, distance: 3}}
  - {name: follower, follow: lens, offset: [0.1, 0, 0], fov_y: 55}
"""


def every_kind_scene(root, work):
    """Writes the scene into work/kinds/, with the mesh and sky image it
    reads (copied from the office-meshes example), and returns its path."""
    kinds = os.path.join(work, "kinds")
    os.mkdir(kinds)
    meshes = os.path.join(root, "examples", "office-meshes", "meshes")
    for name in ("mug.obj", "mug.mtl", "mug_glaze.png"):
        shutil.copy(os.path.join(meshes, name), kinds)
    shutil.copy(os.path.join(meshes, "mug_glaze.png"), os.path.join(kinds, "sky.png"))
    path = os.path.join(kinds, "scene.yaml")
    with open(path, "w") as f:
        f.write(EVERY_KIND.replace("MESH", "mug.obj").replace("SKY", "sky.png"))
    return path
