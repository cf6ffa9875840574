classes: {background: 0, unlabeled: 255}
cameras:
  - {name: left, position: [0, 1, 3], look_at: [0, 0, 0], shutter: 0.01}
  - {name: right, follow: left, offset: [0.1, 0, 0], velocity: [1, 0, 0]}
