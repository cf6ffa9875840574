# yaml-language-server: $schema=../../dsl/sdgc-scene.schema.json
# real-lens: the office table as a real camera photographs it, close up.
# A detector trained on ideal pinhole images meets, in the field, lenses
# with a finite aperture and a little distortion, sensors with noise and
# a white balance that is a few per cent off, and JPEG files. Each is
# drawn per frame here, so a model learns to ignore them:
#
#   - a 35 to 50 mm lens on a full-frame sensor at f/1.8 to f/8, seen low
#     over the table top and focused on the desk lamp wherever the
#     camera stands: the lamp is sharp, the wall behind and the props
#     nearer or farther blur (a thin lens, sdgc-scene(5));
#   - OpenCV's distortion model, a little barrel and a principal point a
#     few pixels off the centre, which the manifest gives as OpenCV's K and
#     coefficients (cv2.undistort with them gives the pinhole image);
#   - a shutter open for 1/250 to 1/50 s while the hand-held camera drifts
#     and shakes a little and a ball rolls across the table, both blurred
#     by how far they move meanwhile (the labels are the instant at the
#     shutter's centre);
#   - photon and read noise at ISO 100 to 3200, vignetting, white balance;
#   - JPEG at quality 70 to 95;
#   - a glass tumbler on the table, which refracts and reflects what is
#     around it and is labelled as itself (a class with see_through: true
#     would label what lies behind it instead).
#   - a plaster wall whose relief is a tangent-space normal map, an oak
#     table top, and a plant whose leaves are cards cut out by their
#     texture's alpha, for the light and the labels alike (the images are
#     examples/office-dr's).
#
# The labels are the pinhole camera's at each pixel centre, through the
# same distortion, at the shutter's centre: masks, boxes and depth are
# sharp and exact however blurred or noisy the colour is.
#
#     sdgc examples/real-lens/scene.yaml -n 100
#
# The table and props are the office's (examples/office). Units: metres,
# degrees, watts, kelvin.

render:   {resolution: [640, 480], subframes: 32, max_bounces: 3}
output:
  folder: out/real-lens
  write: [rgb, semantic, instance, depth]
  rgb: {format: jpeg, quality: {uniform_int: [70, 95]}}

classes:  {background: 0, table: 1, props: 2, glassware: 3, unlabeled: 255}

materials:
  wall:  {diffuse: [0.8, 0.8, 0.75], normal_map: ../office-dr/maps/plaster_normal.png}
  floor: {diffuse: [0.45, 0.3, 0.2]}
  table: {diffuse: [1, 1, 1], texture: ../office-dr/textures/wood/oak.png, roughness: 0.6}
  prop:  {diffuse: {uniform: [[0.05, 0.05, 0.05], [0.95, 0.95, 0.95]]}, roughness: {uniform: [0.2, 1]}}
  glass: {diffuse: [0.97, 1, 0.98], transmission: 1, ior: 1.5}
  pot:   {diffuse: [0.6, 0.3, 0.2], roughness: 0.8}
  leaf:  {diffuse: [1, 1, 1], texture: ../office-dr/textures/leaf.png, alpha_cutoff: 0.5}

assets:
  slab:      {box: [6.0, 0.02, 6.0]}
  wall_back: {box: [6.0, 3.0, 0.02]}
  table_top: {box: [1.6, 0.04, 0.8]}
  table_leg: {cylinder: {radius: 0.03, height: 0.71}}
  book:      {box: [0.20, 0.04, 0.28]}
  mug:       {cylinder: {radius: 0.04, height: 0.10}}
  ball:      {sphere: {radius: 0.05}}
  keyboard:  {box: [0.44, 0.02, 0.14]}
  lamp:      {cylinder: {radius: 0.07, height: 0.35}}
  tumbler:   {cylinder: {radius: 0.04, height: 0.12}}
  pot:       {cylinder: {radius: 0.05, height: 0.10}}
  leaf_card: {plane: [0.16, 0.22]}

objects:
  - {name: floor,      asset: slab,      position: [0, -0.01, 0],   material: floor}
  - {name: back_wall,  asset: wall_back, position: [0, 1.5, -1.0],  material: wall}
  - {name: table_top,  asset: table_top, position: [0, 0.73, -0.4], material: table, class: table}
  - {name: leg_front_left,  asset: table_leg, position: [-0.75, 0.355, -0.05], material: table, class: table}
  - {name: leg_front_right, asset: table_leg, position: [0.75, 0.355, -0.05],  material: table, class: table}
  - {name: desk_lamp,  asset: lamp,      position: [0.1, 0.925, -0.6], material: prop, class: props}
  # A plant at the back of the table: two leaf cards crossed over a pot.
  - {name: plant_pot,    asset: pot,       position: [-0.55, 0.80, -0.65], material: pot,  class: props}
  - {name: plant_leaf_a, asset: leaf_card, position: [-0.55, 0.96, -0.65], rotation: [90, 30, 0],  material: leaf, class: props}
  - {name: plant_leaf_b, asset: leaf_card, position: [-0.55, 0.96, -0.65], rotation: [90, 120, 0], material: leaf, class: props}
  # Rolling across the table top at up to 1 m/s (of one plain colour, so
  # its spin would not show: only its velocity is given).
  - name: rolling_ball
    asset: ball
    position: {uniform: [[-0.5, 0.80, -0.45], [0.5, 0.80, -0.2]]}
    velocity: {uniform: [[-1, 0, -0.3], [1, 0, 0.3]]}
    material: prop
    class: props

scatter:
  - name: props
    assets: [book, mug, ball, keyboard]
    count: {uniform_int: [4, 10]}
    onto: {object: table_top, margin: 0.04}
    rotation_y: {uniform: [0, 360]}
    no_overlap: true
    avoid: [desk_lamp, rolling_ball, plant_pot]
    material: prop
    class: props
  # Solid glass, placed onto the table as the props are: it stands 0.3 mm
  # above the top, the gap sdgc keeps under glass so that no face of it
  # lies in the table's plane (sdgc-scene(5), transmission).
  - name: glassware
    assets: [tumbler]
    count: 1
    onto: {object: table_top, margin: 0.08}
    no_overlap: true
    avoid: [desk_lamp, rolling_ball, plant_pot]
    material: glass
    class: glassware

lights:
  - sphere: {position: {uniform: [[-0.3, 2.6, -0.3], [0.3, 2.6, 0.3]]}, radius: 0.1, power: {uniform: [60, 200]}, temperature: {uniform: [2700, 6500]}}
  - dome: {radiance: {uniform: [0.05, 0.3]}}

camera:
  focal_length: {uniform: [35, 50]}
  sensor_height: 24
  orbit:
    target: {uniform: [[-0.3, 0.75, -0.55], [0.3, 0.8, -0.25]]}
    azimuth: {uniform: [-40, 40]}
    elevation: {uniform: [12, 30]}
    distance: {uniform: [1.0, 1.6]}
  # The plane in focus passes through the lamp's centre, each frame.
  focus_distance: {object: desk_lamp}
  aperture: {f_number: {log_uniform: [1.8, 8]}}
  distortion: {k1: {uniform: [-0.12, 0]}, k2: {uniform: [0, 0.05]}, p1: {normal: {mean: 0, std: 0.001}}, p2: {normal: {mean: 0, std: 0.001}}}
  principal_point: {dx: {normal: {mean: 0, std: 3}}, dy: {normal: {mean: 0, std: 3}}}
  shutter: {log_uniform: [0.004, 0.02]}
  velocity: {uniform: [[-0.1, -0.05, -0.1], [0.1, 0.05, 0.1]]}
  angular_velocity: {uniform: [[-4, -4, -2], [4, 4, 2]]}

sensor:
  iso: {log_uniform: [100, 3200]}
  electrons: 8000
  read_noise: {uniform: [1.5, 4]}
  vignetting: {uniform: [0, 0.35]}
  white_balance: {uniform: [[0.93, 1, 0.93], [1.07, 1, 1.07]]}
