# Fuzz targets, built only with -Dfuzz=true by clang (see scripts/fuzz, which
# configures the whole build with -fsanitize=fuzzer-no-link and ASan+UBSan,
# so libsdgc itself is instrumented for coverage).
fuzz_deps = {
  'scene': [libsdgc_dep],
  'manifest': [libsdgc_dep, tool_dep],
  'mesh': [libsdgc_dep],
}
foreach name, deps : fuzz_deps
  executable('fuzz_' + name, 'fuzz_' + name + '.c',
    dependencies: deps,
    link_args: ['-fsanitize=fuzzer'])
endforeach
