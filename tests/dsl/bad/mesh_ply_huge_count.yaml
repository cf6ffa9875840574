# A PLY whose header claims 10^12 vertices: refused from the header, at once.
classes: {background: 0, unlabeled: 255}
camera: {position: [0, 1, 3], look_at: [0, 0, 0]}
assets:
  thing: {mesh: meshes/huge_count.ply}
