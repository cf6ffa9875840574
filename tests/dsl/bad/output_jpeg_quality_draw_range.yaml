classes: {background: 0, unlabeled: 255}
output:
  rgb: {format: jpeg, quality: {uniform_int: [50, 101]}}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
