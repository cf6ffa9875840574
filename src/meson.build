# The generator proper, one folder a stage; the root's meson.build calls
# them in pipeline order, the scene compiler (dsl/) after plan. Each folder
# builds its own static library against the include folders of the stages
# below it only, so a header of a later stage cannot be included by
# mistake (docs/design.md, "Layout"):
#
#   base    arena, diagnostics, input files, vectors, hashes, colour
#   image   image files in and out (OpenImageIO, behind a C header)
#   plan    the render plan, its limits, shards          <- base
#   dsl/    (top level) the scene compiler                <- plan, image
#   sample  one frame drawn from the plan                 <- plan
#   ring    the slots and the lock-free ring              <- sample
#   render  Embree scenes, ground truth, the path tracer  <- ring
#   write   encoders, files, the manifest, writer threads <- ring, image
#   .       run.c and inspect.c: the stages joined into a run; visibility.c,
#           which sees the sampler and the renderer both
# The stage above all others: one run, and the views of a plan for --check
# and --plan. main.c (the command line) links it; so do the benchmark and
# the tests, through libsdgc_dep.
run_inc = include_directories('.')
run_lib = static_library('sdgc-run', 'run.c', 'visibility.c', 'progress.c', 'inspect.c',
  include_directories: run_inc,
  dependencies: [dsl_dep, render_dep, write_dep, jansson_dep])
libsdgc_dep = declare_dependency(link_with: run_lib,
  include_directories: run_inc,
  dependencies: [dsl_dep, render_dep, write_dep, jansson_dep])
