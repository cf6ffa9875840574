# A group cannot stand on another group.
classes: {background: 0, prop: 1, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {cube: {box: [1, 1, 1]}}
scatter:
  - {name: base, assets: [cube], count: 1, material: grey, onto: {rectangle: {x: [0, 1], z: [0, 1], height: 0}}}
  - {name: props, assets: [cube], count: 2, material: grey, onto: {object: base}}
