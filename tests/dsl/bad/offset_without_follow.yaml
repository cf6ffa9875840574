# An offset is from the camera a view follows.
classes: {background: 0, unlabeled: 255}
cameras:
  - {name: left, position: [0, 1, 3], look_at: [0, 0, 0], offset: [0.1, 0, 0]}
