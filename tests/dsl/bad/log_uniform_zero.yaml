# log_uniform needs min > 0.
classes: {background: 0, prop: 1, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {cube: {box: [1, 1, 1]}}
lights: [{sphere: {position: [0, 2, 0], radius: 0.1, power: {log_uniform: [0, 100]}}}]
