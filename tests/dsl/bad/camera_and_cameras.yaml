# One camera, or a list of them: not both.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
cameras:
  - {name: left, position: [0, 1, 3], look_at: [0, 0, 0]}
