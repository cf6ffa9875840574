# A follower takes the pose of the camera it follows.
classes: {background: 0, unlabeled: 255}
cameras:
  - {name: left, position: [0, 1, 3], look_at: [0, 0, 0]}
  - {name: right, follow: left, position: [0.1, 1, 3]}
