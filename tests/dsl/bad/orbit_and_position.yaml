# A camera stands at a position or on an orbit, not both.
classes: {background: 0, unlabeled: 255}
camera:
  position: [0, 1, 3]
  look_at: [0, 0, 0]
  orbit: {target: [0, 0, 0], azimuth: 0, elevation: 30, distance: 2}
