# The scene compiler's tests. The first three use only the public header dsl.h; they
# run from the project root, where the examples, the manual and the corpus
# of bad scenes are found by their paths.
dsl_tests = {
  'dsl_compile': 'test_dsl_compile.c',
  'dsl_bad_scenes': 'test_dsl_bad.c',
  'dsl_schema': 'test_dsl_schema.c',
  'dsl_randomize': 'test_dsl_randomize.c',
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

# The mesh importer's own output: folded into the located error, never
# printed apart (import_noise.so makes aiImportFile print first).
import_noise = shared_module('import_noise', 'import_noise.c', name_prefix: '',
  dependencies: cc.find_library('dl', required: false))
noise_env = environment()
noise_env.set('SDGC', sdgc_exe.full_path())
noise_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
noise_env.set('IMPORT_NOISE', import_noise.full_path())
# Under scripts/sanitize asan the shim is preloaded ahead of ASan's runtime.
noise_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=0:verify_asan_link_order=0')
test('import_noise', find_program('test_import_noise.sh'), env: noise_env,
  depends: [sdgc_exe, import_noise], suite: 'dsl')

# The examples against the schema, with check-jsonschema where installed
# (the test skips, saying why, where it is not).
test('dsl_schema_examples', find_program('sh'), args: [files('schema_examples.sh')],
  workdir: meson.project_source_root(), suite: 'dsl')

# Every example survives PyYAML (YAML 1.1) and compiles to the same plan,
# and no key of the schema is a YAML 1.1 boolean word (the test skips,
# saying why, where PyYAML is not installed).
python3_dsl = find_program('python3', required: false)
if python3_dsl.found()
  test('dsl_yaml11_round_trip', python3_dsl, args: files('yaml11_round_trip.py'), env: test_env,
    depends: sdgc_exe, suite: 'dsl', timeout: 120)
endif

# Every path a diagnostic of the bad-scene corpus names is one --set can
# follow to a value of the scene (skips where PyYAML is not installed).
if python3_dsl.found()
  test('dsl_diagnostic_paths', python3_dsl, args: files('diagnostic_paths.py'), env: test_env,
    depends: sdgc_exe, suite: 'dsl', timeout: 300)
endif

# The schema in the editors' YAML language server itself, run headless
# over LSP (skips, saying why, where node or the server is not installed).
if python3_dsl.found()
  test('dsl_yaml_language_server', python3_dsl, args: files('yaml_language_server.py'),
    suite: 'dsl', timeout: 120)
endif
