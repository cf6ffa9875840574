classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
lights:
  - sphere: {position: [0, 3, 0], radius: 0.1, power: 10}
    dome: {radiance: 1}
