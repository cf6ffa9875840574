# A normal map that is not a readable image: the material names it, the compiler refuses it.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  embossed: {diffuse: [0.5, 0.5, 0.5], normal_map: textures/junk.png}
