# A glossy paint of any hue: one material of the library of paints in
# this folder, which a scene names with
#   materials: {paints: {library: ../materials/paints}}
# so that each prop draws one of them, see sdgc-scene(5).
diffuse: {uniform: [[0.05, 0.05, 0.05], [0.9, 0.9, 0.9]]}
roughness: {uniform: [0.05, 0.3]}
