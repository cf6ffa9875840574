# The renderer: Embree scenes, the path tracer and its BSDF and lights,
# the ground truth.
render_inc = include_directories('.')
render_lib = static_library('sdgc-render',
  'embree.c',
  'bsdf.c',
  'lights.c',
  'emitters.c',
  'dome.c',
  'truth.c',
  'coverage.c',
  'rays.c',
  'trace_only.c',
  'sobol.c',
  'surface.c',
  'path.c',
  'wave.c',
  'reference.c',
  'trace.c',
  'sensor.c',
  include_directories: render_inc,
  dependencies: [ring_dep, embree_dep, openmp_dep])
render_dep = declare_dependency(link_with: render_lib, include_directories: render_inc,
  dependencies: [ring_dep, embree_dep, openmp_dep])
