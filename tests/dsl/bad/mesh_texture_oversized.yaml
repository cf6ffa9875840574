# A mesh file's texture above --limit texture_pixels (mesh_texture_oversized.args lowers it to 63).
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  sign: {mesh: meshes/texture_eight.obj}
