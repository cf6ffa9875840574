# An alias must name an anchor defined before it.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  grey: {diffuse: [0.5, 0.5, 0.5]}
  also_grey: *grey
