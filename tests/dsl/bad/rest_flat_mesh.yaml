# A resting prop lies on a face of its hull: a flat mesh has none.
classes: {background: 0, prop: 1, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {sheet: {mesh: meshes/flat_square.obj}}
scatter: [{name: props, assets: [sheet], count: 2, material: grey, onto: {rectangle: {x: [0, 1], z: [0, 1], height: 0}}, rotation: resting}]
