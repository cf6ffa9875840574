# Elevation is between -90 and 90 degrees.
classes: {background: 0, unlabeled: 255}
camera:
  orbit: {target: [0, 0, 0], azimuth: {uniform: [0, 360]}, elevation: {uniform: [10, 100]}, distance: 2}
