# A field of view or a focal length, not both.
classes: {background: 0, unlabeled: 255}
camera: {fov_y: 60, focal_length: 35, position: [0, 1, 3], look_at: [0, 0, 0]}
