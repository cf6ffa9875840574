# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# The reference scene "office", as its reference page defines it: a
# table near a wall, 3 to 12 props on the table top, one ceiling lamp, and
# a camera that moves around the table. Every number below comes from that
# page, so this scene, the benchmark, and any other renderer measured
# against it render the same job.
#
# Units are metres, degrees, watts and kelvin. Right-handed, Y up; the
# camera looks down its local -Z. The language is described in
# sdgc-scene(5).
#
#     sdgc examples/office/scene.yaml -n 100

# 512 x 512 pixels, 25 jittered samples per pixel, at most 4 diffuse bounces.
render:   {resolution: [512, 512], subframes: 25, max_bounces: 4}

# One folder per output under out/office; depth is metres along the camera
# axis.
output:   {folder: out/office, write: [rgb, semantic, instance, depth]}

# Class ids are fixed here, so they are the same in every run. Geometry
# without a class is `background`; rays that escape are `unlabeled`.
classes:  {background: 0, table: 1, props: 2, unlabeled: 255}

# Lambertian albedo in linear RGB. A distribution is drawn again for each
# instance, so every prop gets its own colour.
materials:
  wall:  {diffuse: [0.8, 0.8, 0.75]}
  floor: {diffuse: [0.45, 0.3, 0.2]}
  table: {diffuse: [0.55, 0.4, 0.25]}
  dark:  {diffuse: [0.2, 0.2, 0.2]}      # the drawer unit and the bin
  prop:  {diffuse: {uniform: [[0.05, 0.05, 0.05], [0.95, 0.95, 0.95]]}}

# Shapes, each centred on its own origin unless a part has an offset. A box
# gives its full extents (x, y, z); a cylinder stands along Y.
assets:
  slab:        {box: [6.0, 0.02, 6.0]}   # the floor and the ceiling
  wall_back:   {box: [6.0, 3.0, 0.02]}
  wall_side:   {box: [0.02, 3.0, 6.0]}
  table_top:   {box: [1.6, 0.04, 0.8]}
  table_leg:   {cylinder: {radius: 0.03, height: 0.71}}
  drawer_unit: {box: [0.4, 0.6, 0.5]}
  bin:         {cylinder: {radius: 0.15, height: 0.35}}
  # The props. Scattered assets rest on the surface by their lowest point.
  book:        {box: [0.20, 0.04, 0.28]}
  mug:         {cylinder: {radius: 0.04, height: 0.10}}
  ball:        {sphere: {radius: 0.05}}
  monitor:                      # several primitives with offsets
    parts:
      - {box: [0.20, 0.02, 0.15], offset: [0, 0.01, 0]}     # stand
      - {box: [0.55, 0.33, 0.03], offset: [0, 0.185, 0]}    # screen, on the stand
  keyboard:    {box: [0.44, 0.02, 0.14]}
  router:      {box: [0.18, 0.04, 0.12]}

# The room and the furniture: present in every frame, placed by the centre
# of their asset. Names key the random streams, so they must be unique.
objects:
  - {name: floor,       asset: slab,        position: [0, -0.01, 0],     material: floor, class: background}
  - {name: back_wall,   asset: wall_back,   position: [0, 1.5, -1.0],    material: wall,  class: background}
  - {name: left_wall,   asset: wall_side,   position: [-3.0, 1.5, 0],    material: wall,  class: background}
  - {name: right_wall,  asset: wall_side,   position: [3.0, 1.5, 0],     material: wall,  class: background}
  - {name: ceiling,     asset: slab,        position: [0, 3.0, 0],       material: wall,  class: background}
  # The table: its top surface is at y = 0.75, where the props rest.
  - {name: table_top,   asset: table_top,   position: [0, 0.73, -0.4],   material: table, class: table}
  - {name: leg_front_left,  asset: table_leg, position: [-0.75, 0.355, -0.05], material: table, class: table}
  - {name: leg_front_right, asset: table_leg, position: [0.75, 0.355, -0.05],  material: table, class: table}
  - {name: leg_back_left,   asset: table_leg, position: [-0.75, 0.355, -0.75], material: table, class: table}
  - {name: leg_back_right,  asset: table_leg, position: [0.75, 0.355, -0.75],  material: table, class: table}
  - {name: drawer_unit, asset: drawer_unit, position: [1.2, 0.3, -0.6],  material: dark,  class: background}
  - {name: bin,         asset: bin,         position: [-1.1, 0.175, -0.5], material: dark, class: background}

# Props, drawn anew each frame: how many, which shapes (equal weight), where
# on the table top, and how they are turned. With no_overlap, a prop whose
# footprint overlaps one already placed is redrawn (max_tries, default 100)
# and then dropped.
scatter:
  - name: props
    assets: [book, mug, ball, monitor, keyboard]
    count: {uniform_int: [3, 12]}
    onto: {rectangle: {x: [-0.75, 0.75], z: [-0.75, -0.05], height: 0.75}}
    rotation_y: {uniform: [0, 360]}
    no_overlap: true
    material: prop
    class: props
  # The router is there in half the frames, in addition to the props above.
  - name: router
    assets: [router]
    count: 1
    probability: 0.5
    onto: {rectangle: {x: [-0.75, 0.75], z: [-0.75, -0.05], height: 0.75}}
    rotation_y: {uniform: [0, 360]}
    no_overlap: true
    material: prop
    class: props

# A ceiling lamp that moves a little, with a random power (radiant flux in
# watts) and colour temperature (kelvin), and a dim white environment.
lights:
  - sphere: {position: {uniform: [[-0.3, 2.6, -0.3], [0.3, 2.6, 0.3]]}, radius: 0.1, power: {uniform: [40, 160]}, temperature: {uniform: [2700, 6500]}}
  - dome: {radiance: {uniform: [0.02, 0.2]}, color: [1, 1, 1]}

# A pinhole camera anywhere in a box in front of the table, looking at the
# table top's centre (0, 0.75, -0.4) give or take 0.1 on each axis.
camera:
  fov_y: 60
  position: {uniform: [[-1.2, 1.0, 1.0], [1.2, 1.8, 2.2]]}
  look_at: {uniform: [[-0.1, 0.65, -0.5], [0.1, 0.85, -0.3]]}
  up: [0, 1, 0]
