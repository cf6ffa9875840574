# Tests, one folder a stage, in pipeline order: the scene compiler, the
# plan's shards, the sampler, the ring, the renderer, the writer, the
# companion tools, then the whole program end to end (e2e/). The fixtures
# that several stages share (a hand-built plan, the office scene sized
# down, whole-file helpers) sit here, beside the folders.
test_inc = include_directories('.')
test_env = environment()
test_env.set('SDGC', sdgc_exe.full_path())
test_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
test_env.set('SDGC_MERGE', sdgc_merge_exe.full_path())

subdir('dsl')
subdir('docs')
subdir('plan')
subdir('sample')
subdir('ring')
subdir('render')
subdir('write')
subdir('tools')
subdir('e2e')
