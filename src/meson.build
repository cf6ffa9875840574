# The generator proper, in pipeline order: the plan the compiler fills, the
# sampler, the renderer, the ring and the writer.
sdgc_sources += files(
  'arena.c',
  'diag.c',
  'plan_limits.c',
  'plan.c',
  'input_file.c',
  'assets.c',
  'frame.c',
  'sample.c',
  'inspect.c',
  'slot.c',
  'run.c',
  'shard.c',
)
subdir('render')
subdir('write')
