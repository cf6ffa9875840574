# uniform_int draws whole numbers; a position is a vector of floats.
classes: {background: 0, unlabeled: 255}
camera:
  position: {uniform_int: [[0, 1, 3], [1, 2, 4]]}
  look_at: [0, 0, 0]
