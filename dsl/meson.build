# The scene compiler, in the order a scene goes through it: read and parse
# (libyaml events -> node tree), typed access and names, then lowering each
# section into the plan.
sdgc_sources += files(
  'compile.c',
  'parse.c',
  'override.c',
  'check.c',
  'dist.c',
  'names.c',
  'lower.c',
  'geometry.c',
  'meshes.c',
  'placement.c',
)
