classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  grey: {diffuse: [0.5, 0.5, 0.5]}
assets:
  cube: {box: [1, 1, 1]}
scatter:
  - name: crates
    assets: [cube]
    count: 3
    onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}
    no_overlap: yes
    material: grey
