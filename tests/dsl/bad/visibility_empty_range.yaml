# min_fraction above max_fraction can never be met.
classes: {background: 0, prop: 1, hidden: 2, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {cube: {box: [1, 1, 1]}}
objects: [{name: stand, asset: cube, material: grey}]
visibility: {require: [{class: prop, min_fraction: 0.5, max_fraction: 0.2}]}
