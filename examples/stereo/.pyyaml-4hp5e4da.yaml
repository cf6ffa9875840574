classes:
  background: 0
  table:
    id: 1
    color:
    - 0.9
    - 0.6
    - 0.2
  props:
    id: 2
    color:
    - 0.2
    - 0.6
    - 1.0
  unlabeled: 255
render:
  resolution:
  - 320
  - 240
  subframes: 16
output:
  folder: out/stereo
materials:
  floor:
    diffuse:
    - 0.45
    - 0.3
    - 0.2
  wood:
    diffuse:
    - 0.55
    - 0.4
    - 0.25
  paint:
    diffuse:
      uniform:
      - - 0.05
        - 0.05
        - 0.05
      - - 0.95
        - 0.95
        - 0.95
    roughness:
      uniform:
      - 0.2
      - 0.8
assets:
  slab:
    box:
    - 6
    - 0.02
    - 6
  top:
    box:
    - 1.6
    - 0.04
    - 0.9
  leg:
    cylinder:
      radius: 0.03
      height: 0.71
  book:
    box:
    - 0.2
    - 0.04
    - 0.28
  mug:
    cylinder:
      radius: 0.04
      height: 0.1
  ball:
    sphere:
      radius: 0.05
  box:
    box:
    - 0.15
    - 0.12
    - 0.15
objects:
- name: floor
  asset: slab
  position:
  - 0
  - -0.01
  - 0
  material: floor
- name: table_top
  asset: top
  position:
  - 0
  - 0.73
  - 0
  material: wood
  class: table
- name: leg_1
  asset: leg
  position:
  - -0.75
  - 0.355
  - -0.4
  material: wood
  class: table
- name: leg_2
  asset: leg
  position:
  - 0.75
  - 0.355
  - -0.4
  material: wood
  class: table
- name: leg_3
  asset: leg
  position:
  - -0.75
  - 0.355
  - 0.4
  material: wood
  class: table
- name: leg_4
  asset: leg
  position:
  - 0.75
  - 0.355
  - 0.4
  material: wood
  class: table
scatter:
- name: props
  assets:
  - book
  - mug
  - ball
  - box
  count:
    uniform_int:
    - 4
    - 10
  onto:
    rectangle:
      x:
      - -0.7
      - 0.7
      z:
      - -0.4
      - 0.4
      height: 0.75
  rotation_y:
    uniform:
    - 0
    - 360
  no_overlap: true
  material: paint
  class: props
lights:
- sphere:
    position:
      uniform:
      - - -0.5
        - 2.4
        - -0.5
      - - 0.5
        - 2.4
        - 0.5
    radius: 0.1
    power:
      uniform:
      - 60
      - 160
    temperature:
      uniform:
      - 2700
      - 6500
- dome:
    radiance: 0.1
cameras:
- name: left
  fov_y: 55
  position:
    uniform:
    - - -0.8
      - 1.2
      - 1.3
    - - 0.8
      - 1.6
      - 1.8
  look_at:
    uniform:
    - - -0.2
      - 0.7
      - -0.1
    - - 0.2
      - 0.8
      - 0.1
  roll:
    normal:
      mean: 0
      std: 2
- name: right
  follow: left
  offset:
  - 0.12
  - 0
  - 0
  fov_y: 55
- name: overview
  focal_length: 24
  orbit:
    target:
    - 0
    - 0.75
    - 0
    azimuth:
      uniform:
      - 0
      - 360
    elevation:
      uniform:
      - 50
      - 70
    distance: 3
