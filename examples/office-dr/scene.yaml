# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# office-dr: the reference office, randomized for sim-to-real. A model
# trained on rendered frames works on photographs when the real world
# looks like one more sample of the frames' variety (domain
# randomization), so everything a photograph of such a room may vary
# is drawn anew each frame:
#
#   - the table top's wood, the floor and the walls from folders of images
#     (textures/, made by generate.py beside this file), the walls with a
#     plaster relief (a normal map), each with its own gloss;
#   - the sky seen through the open front from a folder of environments
#     (skies/), turned about the vertical, at a drawn brightness;
#   - props from the office-meshes folder and primitives, each in a paint
#     drawn from a material library (../materials/paints), most lying as a
#     dropped prop comes to rest (on a face of its convex hull, by the odds
#     of a drop), some stacked on others, and the monitor and lamp standing;
#   - clutter from a folder of meshes on the floor, in the masks as a
#     distractor class that is not one of the objects to find;
#   - the lamp's power and colour, the camera's place, lens and roll;
#   - and every frame must show the table and enough of the props: a frame
#     that does not is drawn again, whole, from its own stream.
#
# Every value drawn is in the manifest (sdgc-dataset(5)), so that
# sdgc-report shows each randomizer's distribution and a study can ask
# which one its accuracy depends on:
#
#     sdgc examples/office-dr/scene.yaml -n 100
#     sdgc-report -o out/office-dr/report.html out/office-dr
#
# The geometry and the classes are the office's (examples/office), so a
# model trained here is measured on the same job. Units: metres, degrees,
# watts, kelvin.

render:   {resolution: [512, 512], subframes: 16, max_bounces: 4}
output:   {folder: out/office-dr, write: [rgb, semantic, instance, depth]}

# Clutter on the floor is a distractor: in the masks by its own id, so a
# model learns it is there, but not an object to find (sdgc-coco leaves it
# out of the categories unless asked).
classes:  {background: 0, table: 1, props: 2, clutter: {id: 3, distractor: true}, unlabeled: 255}

materials:
  # A folder is every image in it, one drawn per instance per frame.
  wood:  {diffuse: [1, 1, 1], texture: textures/wood, roughness: {uniform: [0.3, 0.9]}}
  floor: {diffuse: {uniform: [[0.7, 0.7, 0.7], [1, 1, 1]]}, texture: textures/floor, roughness: {uniform: [0.4, 1.0]}}
  wall:  {diffuse: [1, 1, 1], texture: textures/wall, normal_map: maps/plaster_normal.png}
  metal: {diffuse: [0.6, 0.6, 0.62], metallic: 1, roughness: {uniform: [0.2, 0.6]}}
  # A library: each prop draws one of its materials (matte, gloss or
  # metal paint), and that material then draws its own colour and gloss.
  paints: {library: ../materials/paints}

assets:
  slab:        {box: [6.0, 0.02, 6.0]}
  wall_back:   {box: [6.0, 3.0, 0.02]}
  wall_side:   {box: [0.02, 3.0, 6.0]}
  table_top:   {box: [1.6, 0.04, 0.8]}
  table_leg:   {cylinder: {radius: 0.03, height: 0.71}}
  drawer_unit: {box: [0.4, 0.6, 0.5]}
  bin:         {cylinder: {radius: 0.15, height: 0.35}}
  # The office's primitive props and the office-meshes files.
  book:        {box: [0.20, 0.04, 0.28]}
  mug:         {cylinder: {radius: 0.04, height: 0.10}}
  ball:        {sphere: {radius: 0.05}}
  keyboard:    {box: [0.44, 0.02, 0.14]}
  router:      {box: [0.18, 0.04, 0.12]}
  paperback:   {mesh: ../office-meshes/meshes/book.ply}
  crate:       {mesh: ../office-meshes/meshes/crate.fbx}
  cup:         {mesh: ../office-meshes/meshes/mug.obj}
  stapler:     {mesh: ../office-meshes/meshes/stapler.glb}
  monitor:     {mesh: ../office-meshes/meshes/monitor.gltf}
  desk_lamp:   {mesh: ../office-meshes/meshes/lamp.dae}
  # Every mesh file of the folder, one asset each, drawn with equal odds.
  junk:        {mesh: ../office-meshes/meshes/}

objects:
  - {name: floor,       asset: slab,        position: [0, -0.01, 0],     material: floor}
  - {name: back_wall,   asset: wall_back,   position: [0, 1.5, -1.0],    material: wall}
  - {name: left_wall,   asset: wall_side,   position: [-3.0, 1.5, 0],    material: wall}
  - {name: right_wall,  asset: wall_side,   position: [3.0, 1.5, 0],     material: wall}
  - {name: ceiling,     asset: slab,        position: [0, 3.0, 0],       material: wall}
  - {name: table_top,   asset: table_top,   position: [0, 0.73, -0.4],   material: wood,  class: table}
  - {name: leg_front_left,  asset: table_leg, position: [-0.75, 0.355, -0.05], material: metal, class: table}
  - {name: leg_front_right, asset: table_leg, position: [0.75, 0.355, -0.05],  material: metal, class: table}
  - {name: leg_back_left,   asset: table_leg, position: [-0.75, 0.355, -0.75], material: metal, class: table}
  - {name: leg_back_right,  asset: table_leg, position: [0.75, 0.355, -0.75],  material: metal, class: table}
  - {name: drawer_unit, asset: drawer_unit, position: [1.2, 0.3, -0.6],  material: paints}
  - {name: bin,         asset: bin,         position: [-1.1, 0.175, -0.5], material: metal}

scatter:
  # Props a person puts down and leaves: they lie on a stable face.
  - name: props
    assets: [book, mug, ball, keyboard, paperback, crate, cup, stapler]
    count: {uniform_int: [3, 10]}
    onto: {object: table_top, margin: 0.04}
    rotation: resting
    rotation_y: {uniform: [0, 360]}
    scale: {normal: {mean: 1.0, std: 0.1, clamp: [0.8, 1.2]}}
    no_overlap: true
    material: paints
    class: props
  # A few small things put down on top of those props (a mug on a book,
  # a stapler on a crate): on an item's upward top, at rest there too.
  - name: stacked
    assets: [mug, cup, stapler, paperback]
    count: {uniform_int: [0, 3]}
    onto: {group: props, margin: 0.01}
    rotation: resting
    rotation_y: {uniform: [0, 360]}
    no_overlap: true
    material: paints
    class: props
  # What stands upright whatever the odds of a drop would say.
  - name: standing
    assets: [monitor, desk_lamp, router]
    count: {uniform_int: [0, 2]}
    onto: {object: table_top, margin: 0.04}
    rotation_y: {uniform: [-40, 40]}
    no_overlap: true
    material: paints
    class: props

  # Clutter from a folder of meshes, dropped on the floor around the table.
  - name: clutter
    assets: [junk]
    count: {uniform_int: [0, 6]}
    onto: {rectangle: {x: [-1.4, 1.4], z: [-0.1, 0.8], height: 0}}
    rotation: resting
    rotation_y: {uniform: [0, 360]}
    scale: {uniform: [1, 2]}
    no_overlap: true
    avoid: [leg_front_left, leg_front_right, leg_back_left, leg_back_right, drawer_unit, bin]
    material: paints
    class: clutter

lights:
  - sphere: {position: {uniform: [[-0.3, 2.6, -0.3], [0.3, 2.6, 0.3]]}, radius: 0.1, power: {log_uniform: [30, 200]}, temperature: {normal: {mean: 3800, std: 700, clamp: [2700, 6500]}}}
  - dome: {radiance: {log_uniform: [0.01, 0.1]}, image: skies, rotation_y: {uniform: [0, 360]}}

camera:
  focal_length: {uniform: [24, 40]}
  position: {uniform: [[-1.2, 1.0, 1.0], [1.2, 1.8, 2.2]]}
  look_at: {uniform: [[-0.2, 0.6, -0.55], [0.2, 0.9, -0.25]]}
  roll: {normal: {mean: 0, std: 2, clamp: [-5, 5]}}

# The table and at least a few props in every frame (estimated from one
# ray per cell of a 64-column grid before the frame is rendered).
visibility:
  require:
    - {object: table_top, min_fraction: 0.05}
    - {class: props, min_fraction: 0.006}
  tries: 20
