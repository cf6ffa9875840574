# Fuzz targets, built only with -Dfuzz=true by clang (see tools/fuzz, which
# configures the whole build with -fsanitize=fuzzer-no-link and ASan+UBSan,
# so libsdgc itself is instrumented for coverage).
foreach name : ['scene']
  executable('fuzz_' + name, 'fuzz_' + name + '.c',
    dependencies: libsdgc_dep,
    link_args: ['-fsanitize=fuzzer'])
endforeach
