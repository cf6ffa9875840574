# Preview colours are sRGB in [0, 1].
classes: {background: 0, prop: {id: 1, color: [1, 0.5, 2]}, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
