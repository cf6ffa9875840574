# The scene compiler, in the order a scene goes through it: read and parse
# (libyaml events -> node tree), typed access and names, then lowering each
# section into the plan. It includes the plan and image stages only (and
# imports mesh files with assimp in a child process, import.c); qhull
# finds the convex hulls resting poses lie on (rest.c).
dsl_inc = include_directories('.')
dsl_lib = static_library('sdgc-dsl',
  'compile.c',
  'parse.c',
  'override.c',
  'access.c',
  'dist.c',
  'names.c',
  'lower.c',
  'settings.c',
  'classes.c',
  'asset_store.c',
  'inputs.c',
  'geometry.c',
  'meshes.c',
  'import.c',
  'placement.c',
  'rest.c',
  'lights.c',
  'cameras.c',
  'visibility.c',
  'sensor.c',
  include_directories: dsl_inc,
  dependencies: [plan_dep, image_dep, yaml_dep, assimp_dep, qhull_dep])
dsl_dep = declare_dependency(link_with: dsl_lib, include_directories: dsl_inc,
  dependencies: [plan_dep, image_dep, yaml_dep, assimp_dep, qhull_dep])
