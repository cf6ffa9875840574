# A view follows only a camera listed before it.
classes: {background: 0, unlabeled: 255}
cameras:
  - {name: right, follow: left, offset: [0.12, 0, 0]}
  - {name: left, position: [0, 1, 3], look_at: [0, 0, 0]}
