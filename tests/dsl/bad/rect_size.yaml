classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
lights:
  - rect: {position: [0, 3, 0], size: [1], power: 50}
