# A PNG of 0 x 0 pixels.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  painted: {diffuse: [0.5, 0.5, 0.5], texture: textures/zero.png}
