# The sampler: purity of a frame, every distribution drawn through the real
# compiler, and where scatter groups put things.
test('sample', executable('test_sample', 'test_sample.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep]),
  env: test_env, timeout: 120)
foreach name : ['distributions', 'placement', 'resting']
  exe = executable('test_' + name, 'test_' + name + '.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
  test(name, exe, env: test_env, workdir: meson.project_source_root(), timeout: 120)
endforeach
