# The texture a mesh file's MTL names is read when the scene is compiled: here it is missing.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  sign: {mesh: meshes/texture_missing.obj}
