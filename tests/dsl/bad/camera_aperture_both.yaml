classes: {background: 0, unlabeled: 255}
camera:
  position: [0, 1, 3]
  look_at: [0, 0, 0]
  aperture: {f_number: 2, radius: 0.01}
