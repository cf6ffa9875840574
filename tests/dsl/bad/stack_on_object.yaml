# onto.group names a scatter group; a static object is onto.object.
classes: {background: 0, prop: 1, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}
assets: {book: {box: [0.2, 0.03, 0.14]}}
objects: [{name: desk, asset: book, material: grey}]
scatter:
  - {name: books, assets: [book], count: 2, material: grey, onto: {rectangle: {x: [0, 1], z: [0, 1], height: 0}}}
  - {name: mugs, assets: [book], count: 2, material: grey, onto: {group: desk}}
