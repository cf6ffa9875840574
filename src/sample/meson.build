# The sampler: one frame, a pure function of (plan, seed, index).
sample_inc = include_directories('.')
sample_lib = static_library('sdgc-sample', 'frame.c', 'sample.c', 'camera.c',
  include_directories: sample_inc,
  dependencies: plan_dep)
sample_dep = declare_dependency(link_with: sample_lib, include_directories: sample_inc,
  dependencies: plan_dep)
