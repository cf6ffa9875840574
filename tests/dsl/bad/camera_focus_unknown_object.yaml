classes: {background: 0, unlabeled: 255}
assets: {lamp: {box: [0.2, 0.4, 0.2]}}
objects: [{name: desk_lamp, asset: lamp, position: [0, 0, 0]}]
camera:
  position: [0, 1, 3]
  look_at: [0, 0, 0]
  aperture: {f_number: 2}
  focus_distance: {object: desk_lamb}
