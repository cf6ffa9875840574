# alpha_cutoff must be above 0 (0 would cut nothing) and at most 1.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  leaf: {diffuse: [1, 1, 1], texture: textures/eight.png, alpha_cutoff: 0}
