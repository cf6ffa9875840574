# alpha_cutoff without a texture whose alpha it could read.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  leaf: {diffuse: [1, 1, 1], alpha_cutoff: 0.5}
