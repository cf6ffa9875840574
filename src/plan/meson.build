# The render plan: what the scene compiler fills and every later stage
# reads, its limits, and the shards a dataset is split into.
plan_inc = include_directories('.')
plan_lib = static_library('sdgc-plan', 'plan.c', 'plan_limits.c', 'shard.c',
  include_directories: plan_inc,
  dependencies: base_dep)
plan_dep = declare_dependency(link_with: plan_lib, include_directories: plan_inc,
  dependencies: base_dep)
