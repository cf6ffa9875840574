# Each entry of cameras is named: the name is in its files.
classes: {background: 0, unlabeled: 255}
cameras:
  - {position: [0, 1, 3], look_at: [0, 0, 0]}
