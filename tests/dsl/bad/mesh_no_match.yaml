# A folder or pattern must match at least one mesh file.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  props: {mesh: "../../../examples/office-meshes/meshes/*.blend"}
