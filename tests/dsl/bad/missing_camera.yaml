classes: {background: 0, unlabeled: 255}
render: {subframes: 4}
