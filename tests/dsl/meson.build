# The scene compiler's tests. The first three use only the public header dsl.h; they
# run from the project root, where the examples, the manual and the corpus
# of bad scenes are found by their paths.
dsl_tests = {
  'dsl_compile': 'test_dsl_compile.c',
  'dsl_bad_scenes': 'test_dsl_bad.c',
  'dsl_schema': 'test_dsl_schema.c',
}
foreach name, source : dsl_tests
  exe = executable('test_' + name, source,
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
  test(name, exe, workdir: meson.project_source_root(), suite: 'dsl')
endforeach

# Real mesh files in every format sdgc reads, imported and rendered.
test('meshes', executable('test_meshes', 'test_meshes.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep]),
  env: test_env, workdir: meson.project_source_root(), timeout: 120)

# The examples against the schema, with check-jsonschema where installed
# (the test skips, saying why, where it is not).
test('dsl_schema_examples', find_program('sh'), args: [files('schema_examples.sh')],
  workdir: meson.project_source_root(), suite: 'dsl')
