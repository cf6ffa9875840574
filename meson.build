# sdgc: a scene-specific synthetic data generator.
#
# The root only finds dependencies and calls subdir() in pipeline order;
# each stage's folder builds a library of its own that can see only the
# stages below it (src/meson.build). The `sdgc` program, the companion
# tools and the tests link them.
project('sdgc', ['c', 'cpp'],
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>=1.0',
  default_options: [
    'c_std=c17',
    'cpp_std=c++17',
    'warning_level=3',
    'werror=true',
    'buildtype=release',
    'b_ndebug=if-release',
    # Link-time optimisation lets the renderer's small functions across
    # files and stages (path.c, surface.c, bsdf.c, lights.c, sobol.c,
    # embree.c) inline into wave.c's loops: 9% less path-tracing time on
    # the office scene, the same
    # bytes (no fast-math; floating-point contraction stays off in C17).
    # To measure it again, compare sdgc-bench in a build configured with
    # -Db_lto=false.
    # The sanitizer and fuzz builds turn it off (scripts/sanitize, scripts/fuzz).
    'b_lto=true',
  ])

# POSIX and GNU interfaces (clock_gettime, M_PI, strdup) on top of strict C17.
add_project_arguments('-D_GNU_SOURCE', language: ['c', 'cpp'])
add_project_arguments('-DSDGC_VERSION="@0@"'.format(meson.project_version()), language: ['c', 'cpp'])
# Floating point stays IEEE (no fast-math, so no value depends on the compiler),
# but math functions need not set errno and operations are not assumed to
# trap, which is what lets GCC turn the renderer's loops over 16 lanes
# (lights.c) into vector instructions. Neither changes a computed value.
add_project_arguments('-fno-math-errno', '-fno-trapping-math', language: ['c', 'cpp'])

cc = meson.get_compiler('c')
m_dep = cc.find_library('m')
threads_dep = dependency('threads')
openmp_dep = dependency('openmp')
embree_dep = dependency('embree', method: 'cmake', version: '>=3.13')
oiio_dep = dependency('OpenImageIO')
png_dep = dependency('libpng') # already OpenImageIO's: png_check.c reads PNGs silently
yaml_dep = dependency('yaml-0.1')
jansson_dep = dependency('jansson')
archive_dep = dependency('libarchive')
assimp_dep = dependency('assimp')
# The hash of a dataset's inputs (src/base/content_hash.h).
xxhash_dep = dependency('libxxhash')
# Convex hulls for resting poses (dsl/rest.c), the reentrant library.
qhull_dep = dependency('qhull_r')
cmocka_dep = dependency('cmocka', required: get_option('tests'))

# The stages in pipeline order, each a library of its own that sees only
# the stages before it (src/meson.build says which); libsdgc_dep is all of
# them, for the programs and the tests.
subdir('src/base')
subdir('src/image')
subdir('src/plan')
subdir('dsl')
subdir('src/sample')
subdir('src/ring')
subdir('src/render')
subdir('src/write')
subdir('src')

sdgc_exe = executable('sdgc', 'src/main.c',
  dependencies: libsdgc_dep,
  install: true)

subdir('tools')
subdir('man')
# The JSON Schemas of the scene language and of a dataset's JSON files,
# for editors and for validating a dataset (sdgc-dataset(5)).
install_data('dsl/sdgc-scene.schema.json', 'schemas/sdgc-frame.schema.json',
  'schemas/sdgc-dataset.schema.json', 'schemas/sdgc-classes.schema.json',
  install_dir: get_option('datadir') / 'sdgc' / 'schemas')
# The examples, installed as data, so that an installed sdgc-bench finds
# the office scene and a user can start from them:
# PREFIX/share/sdgc/examples/office/scene.yaml.
install_subdir('examples', install_dir: get_option('datadir') / 'sdgc')
# Each example's modeline names ../../dsl/sdgc-scene.schema.json, as in
# the source tree; the link makes it hold for the installed examples too.
install_symlink('sdgc-scene.schema.json', pointing_to: '../schemas/sdgc-scene.schema.json',
  install_dir: get_option('datadir') / 'sdgc' / 'dsl')
if get_option('tests')
  subdir('tests')
endif
if get_option('fuzz')
  subdir('tests/fuzz')
endif

summary({
  'Embree': embree_dep.version(),
  'OpenImageIO': oiio_dep.version(),
  'assimp': assimp_dep.version(),
  'tests': get_option('tests'),
}, section: 'sdgc')
