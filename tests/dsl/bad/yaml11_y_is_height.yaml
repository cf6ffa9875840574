# y: is read as true by YAML 1.1 readers: the rectangle's key is height,
# and the message says so.
classes: {background: 0, unlabeled: 255}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {cube: {box: [1, 1, 1]}}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
scatter: [{name: props, assets: [cube], count: 2, material: grey, onto: {rectangle: {x: [0, 1], z: [0, 1], y: 0}}}]
