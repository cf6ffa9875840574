classes: {background: 0, unlabeled: 255}
output: {write: [rgb, normal], normal: {format: exr, surface: shadin}}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
