classes: {background: 0, unlabeled: 255}
camera:
  position: [0, 1, 3]
  look_at: [0, 0, 0]
  fisheye: {k1: 0.02, p1: 0.001}
