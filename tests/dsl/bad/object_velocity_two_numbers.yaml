classes: {background: 0, unlabeled: 255}
assets: {box: {box: [1, 1, 1]}}
objects:
  - {name: box, asset: box, velocity: [1, 2]}
camera: {position: [0, 1, 3], look_at: [0, 0, 0], shutter: 0.01}
