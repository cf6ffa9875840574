# A view name becomes part of file names: no slashes.
classes: {background: 0, unlabeled: 255}
cameras:
  - {name: ../left, position: [0, 1, 3], look_at: [0, 0, 0]}
