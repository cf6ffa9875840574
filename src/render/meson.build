# The renderer: Embree scenes, the path tracer, colour temperature.
sdgc_sources += files(
  'embree.c',
  'color.c',
  'trace.c',
)
