# A brushed metal, grey to brass (one of the paints library's materials).
diffuse: {uniform: [[0.5, 0.5, 0.5], [0.95, 0.8, 0.5]]}
roughness: {uniform: [0.2, 0.5]}
metallic: 1
