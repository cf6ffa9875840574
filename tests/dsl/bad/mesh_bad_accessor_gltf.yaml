# A mesh file that is not a usable mesh: the scene names it, the compiler refuses it.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  thing: {mesh: meshes/bad_accessor.gltf}
