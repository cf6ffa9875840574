# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# This is the smallest scene that shows everything sdgc does: a floor, a
# box, a lamp and a camera. Every frame, the box turns and the camera moves,
# and sdgc writes what the camera saw together with the labels a vision
# model learns from: which class and which object each pixel belongs to, and
# how far away it is. Try it:
#
#     sdgc examples/minimal/scene.yaml -n 10
#
# and look in out/minimal/. The scene language is in sdgc-scene(5). Units
# are metres and degrees; Y is up.

# First we name the semantic classes, each with the id it will have in the
# masks. The ids are ours to choose, and they never change from run to run.
# Two names are special and must always be here: `background` is what any
# object without a class of its own is, and `unlabeled` is what a pixel is
# when its ray flies off into the sky without hitting anything.
classes:
  background: 0
  box: 1
  unlabeled: 255

# A few samples per pixel are plenty for a first look; raise subframes for
# less noise. The frames go to out/minimal/, one folder per output.
render:
  resolution: [256, 256]
  subframes: 8
output:
  folder: out/minimal

# Materials say how a surface reflects light. Ours are plain matte colours
# in linear RGB. The box's colour is not a number but a distribution: sdgc
# draws a new colour from it every frame, so a model trained on these
# images learns the box's shape rather than its paint.
materials:
  concrete: {diffuse: [0.6, 0.6, 0.6]}
  painted: {diffuse: {uniform: [[0.1, 0.1, 0.1], [0.9, 0.9, 0.9]]}}

# Assets are shapes, built once when sdgc starts. A box gives its full size
# along x, y and z, centred on its own origin.
assets:
  slab: {box: [4, 0.1, 4]}
  crate: {box: [0.5, 0.5, 0.5]}

# Objects put an asset in the world. The floor's top is at y = 0, and the
# crate sits on it (its centre half its height up), turned about the vertical
# axis by an angle drawn anew each frame. The floor names no class, so it is
# background.
objects:
  - name: floor
    asset: slab
    position: [0, -0.05, 0]
    material: concrete
  - name: crate
    asset: crate
    position: [0, 0.25, 0]
    rotation: {uniform: [[0, 0, 0], [0, 360, 0]]}
    material: painted
    class: box

# One lamp above the crate: a small glowing sphere, with its power in watts
# and its colour given as a temperature in kelvin, as a light bulb's is.
# A faint dome of sky light keeps the shadows from being pitch black.
lights:
  - sphere: {position: [1, 3, 1], radius: 0.1, power: 100, temperature: 4000}
  - dome: {radiance: 0.05}

# Last, the camera. It stands somewhere in a box of positions in front of
# the crate, a different place each frame, and always looks at the crate.
camera:
  fov_y: 50
  position: {uniform: [[-1.5, 1.0, 2.0], [1.5, 2.0, 3.0]]}
  look_at: [0, 0.25, 0]
