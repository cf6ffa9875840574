# A format assimp reads but sdgc neither documents nor tests: refused,
# with the list of those it reads.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  thing: {mesh: meshes/square.off}
