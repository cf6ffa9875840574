# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# A stereo rig and an overview camera on one tabletop: every frame is
# sampled once and rendered from each of the three cameras, so the views
# of a frame show the very same props, colours and lamp, with the same
# instance ids and classes; only the camera differs. Try it:
#
#     sdgc examples/stereo/scene.yaml -n 10
#
# and look in out/stereo/: rgb/00000000.left.png, rgb/00000000.right.png,
# rgb/00000000.overview.png, the same names under semantic/, instance/
# and depth/, and three lines per frame in frames.jsonl, one per view, each
# with "view" and its own camera. See `cameras` in sdgc-scene(5).

# The colours are for previews: classes.json carries them, and
# sdgc-preview and sdgc-report paint the masks with them.
classes:
  background: 0
  table: {id: 1, color: [0.9, 0.6, 0.2]}
  props: {id: 2, color: [0.2, 0.6, 1.0]}
  unlabeled: 255

render:
  resolution: [320, 240]
  subframes: 16
output:
  folder: out/stereo

materials:
  floor: {diffuse: [0.45, 0.3, 0.2]}
  wood: {diffuse: [0.55, 0.4, 0.25]}
  paint: {diffuse: {uniform: [[0.05, 0.05, 0.05], [0.95, 0.95, 0.95]]}, roughness: {uniform: [0.2, 0.8]}}

assets:
  slab: {box: [6, 0.02, 6]}
  top: {box: [1.6, 0.04, 0.9]}
  leg: {cylinder: {radius: 0.03, height: 0.71}}
  book: {box: [0.20, 0.04, 0.28]}
  mug: {cylinder: {radius: 0.04, height: 0.10}}
  ball: {sphere: {radius: 0.05}}
  box: {box: [0.15, 0.12, 0.15]}

objects:
  - {name: floor, asset: slab, position: [0, -0.01, 0], material: floor}
  - {name: table_top, asset: top, position: [0, 0.73, 0], material: wood, class: table}
  - {name: leg_1, asset: leg, position: [-0.75, 0.355, -0.4], material: wood, class: table}
  - {name: leg_2, asset: leg, position: [0.75, 0.355, -0.4], material: wood, class: table}
  - {name: leg_3, asset: leg, position: [-0.75, 0.355, 0.4], material: wood, class: table}
  - {name: leg_4, asset: leg, position: [0.75, 0.355, 0.4], material: wood, class: table}

# The props on the table top, drawn anew every frame.
scatter:
  - name: props
    assets: [book, mug, ball, box]
    count: {uniform_int: [4, 10]}
    onto: {rectangle: {x: [-0.7, 0.7], z: [-0.4, 0.4], height: 0.75}}
    rotation_y: {uniform: [0, 360]}
    no_overlap: true
    material: paint
    class: props

lights:
  - sphere: {position: {uniform: [[-0.5, 2.4, -0.5], [0.5, 2.4, 0.5]]}, radius: 0.1, power: {uniform: [60, 160]}, temperature: {uniform: [2700, 6500]}}
  - dome: {radiance: 0.1}

# The cameras, each named: the name goes into every file of its view.
cameras:
  # The rig's left eye: somewhere in front of the table each frame,
  # looking at a point near its middle, tilted a little.
  - name: left
    fov_y: 55
    position: {uniform: [[-0.8, 1.2, 1.3], [0.8, 1.6, 1.8]]}
    look_at: {uniform: [[-0.2, 0.7, -0.1], [0.2, 0.8, 0.1]]}
    roll: {normal: {mean: 0, std: 2}}
  # The right eye rides on the left one, 12 cm to its right: the pair
  # moves as one rig, and stays rectified (the same axes, only shifted).
  - {name: right, follow: left, offset: [0.12, 0, 0], fov_y: 55}
  # An overview from above that circles the table on its own: its values
  # come from its own random streams, so removing it, or adding another
  # camera, changes nothing in the stereo pair's images.
  - name: overview
    focal_length: 24
    orbit:
      target: [0, 0.75, 0]
      azimuth: {uniform: [0, 360]}
      elevation: {uniform: [50, 70]}
      distance: 3
