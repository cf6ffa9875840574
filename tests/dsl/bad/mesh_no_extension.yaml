# A mesh file whose name ends in no format sdgc reads (here none at all):
# refused, even though its contents would import.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  thing: {mesh: meshes/triangle}
