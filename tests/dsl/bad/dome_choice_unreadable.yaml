# A dome that draws from two skies, the second of them not an image.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
lights:
  - dome: {radiance: 1, image: {choice: [textures/eight.png, textures/junk.png], weights: [1, 3]}}
