# A metallic-roughness map chosen from nothing.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  worn: {diffuse: [0.5, 0.5, 0.5], metallic_roughness: {choice: []}}
