classes: {background: 0, unlabeled: 255}
camera:
  position: {uniform: [[-1, 1, 3], [1, 0.5, 4]]}
  look_at: [0, 0, 0]
