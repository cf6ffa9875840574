# A dome whose image is a folder that holds meshes but no image.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
lights:
  - dome: {radiance: 1, image: meshes}
