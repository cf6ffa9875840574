# An index of refraction below 1 (faster than light in air) is refused.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  glass: {diffuse: [1, 1, 1], transmission: 1, ior: 0.5}
