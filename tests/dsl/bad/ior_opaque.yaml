# ior describes glass: an opaque material cannot take it.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  paint: {diffuse: [1, 0, 0], roughness: 0.2, ior: 1.5}
