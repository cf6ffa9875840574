# A glowing material cannot cut holes: its light is sampled over its whole area.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  sign: {diffuse: [1, 1, 1], emission: [1, 1, 1], texture: textures/eight.png, alpha_cutoff: 0.5}
