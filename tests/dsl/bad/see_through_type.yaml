# see_through is true or false.
classes: {background: 0, unlabeled: 255, window: {id: 1, see_through: sometimes}}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
