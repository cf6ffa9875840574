classes: {background: 0, unlabeled: 255}
assets: {cup: {cylinder: {radius: 0.04, height: 0.1}}}
scatter:
  - {name: cups, assets: [cup], count: 3, onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}
camera:
  position: [0, 1, 3]
  look_at: [0, 0, 0]
  aperture: {f_number: 2}
  focus_distance: {object: cups}
