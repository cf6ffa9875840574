classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
# A scene from elsewhere must not write outside the working directory.
output: {folder: /etc/sdgc}
