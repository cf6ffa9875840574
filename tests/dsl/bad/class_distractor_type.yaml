# distractor is true or false.
classes: {background: 0, clutter: {id: 3, distractor: maybe}, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
