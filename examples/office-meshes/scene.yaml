# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# office-meshes: the office example with props read from mesh files, one
# file format each (made by meshes/generate.py, so the repository carries
# no third-party models), and the randomizers a real dataset needs:
#
#   - one of three tables in every frame, the custom one in half of them;
#   - 3 to 10 props on whichever table it is, drawn from a folder of mesh
#     files, in their files' own colours, turned about Y and scaled a
#     little, never overlapping;
#   - a router on the table in a third of the frames;
#   - a ceiling lamp whose power is log-uniform and whose colour
#     temperature is normal around warm white;
#   - a camera on an orbit around the table top, with a 35 mm lens and a
#     little roll;
#   - only the table and the props annotated; everything else background.
#
#     sdgc examples/office-meshes/scene.yaml -n 100
#     sdgc examples/office-meshes/scene.yaml --check     # what was loaded
#
# Paths are relative to this file. Units: metres, degrees, watts, kelvin.

render:   {resolution: [512, 512], subframes: 16, max_bounces: 3}
output:   {folder: out/office-meshes, write: [rgb, semantic, instance, depth]}

# Ids are fixed here; the colours are for previews of the masks.
classes:
  background: 0
  table:      {id: 1, color: [0.9, 0.6, 0.2]}
  props:      {id: 2, color: [0.2, 0.6, 1.0]}
  router:     {id: 3, color: [1.0, 0.2, 0.2]}
  lamp:       4
  unlabeled:  255
# The lamp's class is declared but not annotated: it is written as background.
annotate: [table, props, router]

materials:
  wall:  {diffuse: [0.8, 0.8, 0.75]}
  floor: {diffuse: [0.45, 0.3, 0.2]}
  wood:  {diffuse: {choice: [[0.55, 0.4, 0.25], [0.3, 0.2, 0.12], [0.75, 0.7, 0.6]]}}
  prop:  {diffuse: {uniform: [[0.05, 0.05, 0.05], [0.95, 0.95, 0.95]]}}

assets:
  slab:      {box: [6.0, 0.02, 6.0]}
  wall_back: {box: [6.0, 3.0, 0.02]}
  wall_side: {box: [0.02, 3.0, 6.0]}
  # Three tables, each a top and its legs; the top surface is the highest
  # point of each, which is where `onto: {object: table}` puts the props.
  desk:
    class: table
    parts:
      - {box: [1.6, 0.04, 0.8], offset: [0, 0.73, 0]}
      - {cylinder: {radius: 0.03, height: 0.71}, offset: [-0.75, 0.355, -0.35]}
      - {cylinder: {radius: 0.03, height: 0.71}, offset: [0.75, 0.355, -0.35]}
      - {cylinder: {radius: 0.03, height: 0.71}, offset: [-0.75, 0.355, 0.35]}
      - {cylinder: {radius: 0.03, height: 0.71}, offset: [0.75, 0.355, 0.35]}
  bench:
    class: table
    parts:
      - {box: [1.2, 0.05, 0.6], offset: [0, 0.625, 0]}
      - {box: [0.05, 0.6, 0.5], offset: [-0.55, 0.3, 0]}
      - {box: [0.05, 0.6, 0.5], offset: [0.55, 0.3, 0]}
  custom:
    class: table
    parts:
      - {box: [1.4, 0.03, 0.9], offset: [0, 0.76, 0]}
      - {box: [1.3, 0.72, 0.05], offset: [0, 0.37, -0.4]}
  # Every mesh file in the folder, one asset each: a set named "props".
  # The keyboard was written Z up in millimetres, as CAD tools do, so it
  # is its own asset with its unit and up axis.
  props:     {mesh: meshes/, class: props}
  keyboard:  {mesh: meshes/cad/keyboard.stl, unit: mm, up: z, class: props}
  router:    {box: [0.18, 0.04, 0.12], class: router}
  lamp_bulb: {sphere: {radius: 0.06}, class: lamp}

objects:
  - {name: floor,      asset: slab,      position: [0, -0.01, 0], material: floor}
  - {name: back_wall,  asset: wall_back, position: [0, 1.5, -1.0], material: wall}
  - {name: left_wall,  asset: wall_side, position: [-3.0, 1.5, 0], material: wall}
  - {name: ceiling,    asset: slab,      position: [0, 3.0, 0],    material: wall}
  - {name: lamp_bulb,  asset: lamp_bulb, position: [0, 2.6, -0.4], material: wall}
  # One of three tables per frame: the custom one in half the frames.
  - name: table
    asset: {choice: [desk, bench, custom], weights: [1, 1, 2]}
    position: {uniform: [[-0.1, 0, -0.45], [0.1, 0, -0.35]]}
    rotation: {uniform: [[0, -5, 0], [0, 5, 0]]}
    material: wood

scatter:
  - name: props
    assets: {choice: [props, keyboard], weights: [6, 1]}
    count: {uniform_int: [3, 10]}
    onto: {object: table, margin: 0.05}
    rotation_y: {uniform: [0, 360]}
    scale: {normal: {mean: 1.0, std: 0.1, clamp: [0.8, 1.2]}}
    no_overlap: true
    # No material: each prop keeps the base colour its file gives it
    # (the STL keyboard has none, and is grey).
  - name: router
    assets: [router]
    count: 1
    probability: 0.33
    onto: {object: table, margin: 0.05}
    rotation_y: {uniform: [0, 360]}
    no_overlap: true
    material: prop

lights:
  - sphere: {position: [0, 2.6, -0.4], radius: 0.08, power: {log_uniform: [30, 300]}, temperature: {normal: {mean: 3500, std: 400, clamp: [2500, 5000]}}}
  - dome: {radiance: {uniform: [0.02, 0.15]}}

# An orbit around the table top: anywhere in front of it, 30 to 55 degrees
# up, 1.4 to 2.2 m away, with a 35 mm lens and up to 4 degrees of roll.
camera:
  focal_length: {uniform: [28, 40]}
  orbit:
    target: {uniform: [[-0.1, 0.7, -0.5], [0.1, 0.8, -0.3]]}
    azimuth: {uniform: [-50, 50]}
    elevation: {uniform: [30, 55]}
    distance: {uniform: [1.4, 2.2]}
  roll: {normal: {mean: 0, std: 2, clamp: [-4, 4]}}
