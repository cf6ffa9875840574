# cameras lists at least one camera.
classes: {background: 0, unlabeled: 255}
cameras: []
