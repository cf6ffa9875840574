# A mesh file's texture that is a PNG cut short after its header.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  sign: {mesh: meshes/texture_truncated.obj}
