# A scene that is not UTF-8: a Latin-1 class name.
classes: {background: 0, unlabeled: 255, café: 1}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
