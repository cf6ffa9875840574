classes: {background: 0, unlabeled: 255}
output:
  rgb: {format: jpeg, quality: {uniform: [60, 95]}}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
