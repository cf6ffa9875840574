# A resting prop needs a surface to lie on, not a volume.
classes: {background: 0, prop: 1, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {cube: {box: [1, 1, 1]}}
scatter: [{name: props, assets: [cube], count: 2, material: grey, in: {box: [[0, 0, 0], [1, 1, 1]]}, rotation: resting}]
