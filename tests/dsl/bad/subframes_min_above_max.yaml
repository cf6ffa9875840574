classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
render: {subframes: {min: 32, max: 16, error: 0.01}}
