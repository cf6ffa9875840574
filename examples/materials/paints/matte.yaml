# A matte paint of any hue (one of the paints library's materials).
diffuse: {uniform: [[0.05, 0.05, 0.05], [0.9, 0.9, 0.9]]}
