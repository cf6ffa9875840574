# A thin-walled sheet is smooth: roughness is refused with it.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
materials:
  pane: {diffuse: [1, 1, 1], transmission: 1, thin_walled: true, roughness: 0.3}
