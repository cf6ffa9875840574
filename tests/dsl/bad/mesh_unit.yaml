# Units are m, cm, mm, in and ft.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  mug: {mesh: ../../../examples/office-meshes/meshes/mug.obj, unit: km}
