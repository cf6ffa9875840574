# A misspelt key in a view gets a suggestion.
classes: {background: 0, unlabeled: 255}
cameras:
  - {name: left, position: [0, 1, 3], lookat: [0, 0, 0]}
