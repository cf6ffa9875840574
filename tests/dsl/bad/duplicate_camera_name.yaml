# Two views of one name would write the same files.
classes: {background: 0, unlabeled: 255}
cameras:
  - {name: left, position: [-0.1, 1, 3], look_at: [0, 0, 0]}
  - {name: left, position: [0.1, 1, 3], look_at: [0, 0, 0]}
