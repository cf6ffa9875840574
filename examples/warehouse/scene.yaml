# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# warehouse: an aisle between two long shelf racks, boxes on every shelf
# level, a pallet with boxes in the aisle in most frames, and a camera that
# looks at one of several points of interest per frame.
#
#     sdgc examples/warehouse/scene.yaml -n 100
#
# Units: metres, degrees, watts, kelvin. Y up; the aisle runs along Z.

render:  {resolution: [512, 384], subframes: 16, max_bounces: 2}
output:  {folder: out/warehouse}

classes:
  background: 0
  rack:       {id: 1, color: [0.3, 0.3, 0.9]}
  box:        {id: 2, color: [0.9, 0.7, 0.2]}
  pallet:     {id: 3, color: [0.5, 0.3, 0.1]}
  unlabeled:  255

materials:
  concrete: {diffuse: [0.5, 0.5, 0.48]}
  steel:    {diffuse: [0.2, 0.3, 0.6]}
  pine:     {diffuse: [0.6, 0.45, 0.25]}
  # Cardboard browns, and now and then a white or a printed box.
  cardboard:
    diffuse: {choice: [[0.55, 0.4, 0.22], [0.45, 0.32, 0.18], [0.85, 0.85, 0.8], [0.2, 0.3, 0.6]],
              weights: [5, 3, 1, 1]}

# Anchors keep the repeated parts of a rack in one place.
assets:
  floor: {plane: [30, 30]}
  # A rack 12 m long: uprights every 3 m and three shelf boards whose tops
  # are at 0.1, 0.9 and 1.7 m.
  rack:
    class: rack
    parts:
      - &board {box: [1.0, 0.04, 12.0], offset: [0, 0.08, 0]}
      - {<<: *board, offset: [0, 0.88, 0]}
      - {<<: *board, offset: [0, 1.68, 0]}
      - &upright {box: [1.0, 2.2, 0.08], offset: [0, 1.1, -6.0]}
      - {<<: *upright, offset: [0, 1.1, -3.0]}
      - {<<: *upright, offset: [0, 1.1, 0]}
      - {<<: *upright, offset: [0, 1.1, 3.0]}
      - {<<: *upright, offset: [0, 1.1, 6.0]}
  small_box:  {box: [0.3, 0.25, 0.4], class: box}
  large_box:  {box: [0.5, 0.4, 0.6], class: box}
  flat_box:   {box: [0.6, 0.12, 0.4], class: box}
  pallet:
    class: pallet
    parts:
      - {box: [1.2, 0.03, 0.8], offset: [0, 0.13, 0]}
      - {box: [1.2, 0.1, 0.1], offset: [0, 0.05, -0.35]}
      - {box: [1.2, 0.1, 0.1], offset: [0, 0.05, 0]}
      - {box: [1.2, 0.1, 0.1], offset: [0, 0.05, 0.35]}

objects:
  - {name: floor,      asset: floor, material: concrete}
  - {name: rack_left,  asset: rack,  position: [-1.6, 0, 0], material: steel}
  - {name: rack_right, asset: rack,  position: [1.6, 0, 0],  material: steel}
  # A pallet somewhere in the aisle in 80% of the frames.
  - name: pallet
    asset: pallet
    probability: 0.8
    position: {uniform: [[-0.3, 0, -4], [0.3, 0, 4]]}
    rotation: {uniform: [[0, -10, 0], [0, 10, 0]]}
    material: pine

# Boxes on each shelf level of each rack (the board tops), and on the pallet.
scatter:
  - &shelf
    name: left_low
    assets: {choice: [small_box, large_box, flat_box], weights: [3, 2, 1]}
    count: {uniform_int: [6, 14]}
    onto: {rectangle: {x: [-1.95, -1.25], z: [-5.8, 5.8], height: 0.1}}
    rotation_y: {normal: {mean: 0, std: 5}}
    no_overlap: true
    material: cardboard
  - {<<: *shelf, name: left_mid, onto: {rectangle: {x: [-1.95, -1.25], z: [-5.8, 5.8], height: 0.9}}}
  - {<<: *shelf, name: left_top, onto: {rectangle: {x: [-1.95, -1.25], z: [-5.8, 5.8], height: 1.7}}}
  - {<<: *shelf, name: right_low, onto: {rectangle: {x: [1.25, 1.95], z: [-5.8, 5.8], height: 0.1}}}
  - {<<: *shelf, name: right_mid, onto: {rectangle: {x: [1.25, 1.95], z: [-5.8, 5.8], height: 0.9}}}
  - {<<: *shelf, name: right_top, onto: {rectangle: {x: [1.25, 1.95], z: [-5.8, 5.8], height: 1.7}}}
  - name: on_pallet
    assets: [small_box, large_box]
    count: {uniform_int: [1, 4]}
    onto: {object: pallet, margin: 0.02}
    rotation_y: {choice: [0, 90, 180, 270]}
    no_overlap: true
    material: cardboard

lights:
  - sphere: {position: [0, 4.5, -3], radius: 0.2, power: {log_uniform: [500, 3000]}, temperature: {uniform: [4000, 6500]}}
  - sphere: {position: [0, 4.5, 3], radius: 0.2, power: {log_uniform: [500, 3000]}, temperature: {uniform: [4000, 6500]}}
  - dome: {radiance: {uniform: [0.05, 0.3]}}

# One of three points of interest per frame, down the aisle -- the far
# top shelves, the pallet's place, the near low shelves -- seen from 2 to
# 4 m further along the aisle, never from inside a rack.
camera:
  fov_y: 65
  orbit:
    target: {choice: [[0, 1.4, -3.0], [0, 0.4, 0], [0, 0.8, 3.0]]}
    azimuth: {uniform: [-12, 12]}
    elevation: {uniform: [5, 25]}
    distance: {uniform: [2.0, 4.0]}
