classes: {background: 0, unlabeled: 255}
camera: [0, 1, 3]
