classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
lights:
  - sphere: {position: [0, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [1, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [2, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [3, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [4, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [5, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [6, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [7, 3, 0], radius: 0.1, power: 50}
  - sphere: {position: [8, 3, 0], radius: 0.1, power: 50}
