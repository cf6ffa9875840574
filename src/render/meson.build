# The renderer: Embree scenes, the path tracer and its BSDF and lights,
# the ground truth, colour temperature.
sdgc_sources += files(
  'embree.c',
  'bsdf.c',
  'lights.c',
  'dome.c',
  'truth.c',
  'color.c',
  'rays.c',
  'sobol.c',
  'trace.c',
)
