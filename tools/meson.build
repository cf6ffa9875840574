# The companion tools: small programs that read what sdgc writes (through
# frames.jsonl and classes.json) and turn it into metrics, other formats
# and pictures. They share toolkit.c (and toolkit_image.c, for those that
# read images) and link the image stage for image_io.h.
tool_lib = static_library('sdgc_toolkit', 'toolkit.c', 'toolkit_image.c',
  dependencies: [image_dep, jansson_dep, m_dep])
tool_dep = declare_dependency(link_with: tool_lib, dependencies: [image_dep, jansson_dep],
  include_directories: include_directories('.'))

sdgc_tools = {}
sdgc_tool_exes = []
foreach name : ['eval', 'coco', 'yolo', 'preview', 'report', 'split']
  exe = executable('sdgc-' + name, name + '.c',
    dependencies: tool_dep,
    install: true)
  sdgc_tools += {name: exe}
  sdgc_tool_exes += exe
endforeach

# Joins the shards of a dataset rendered by many processes (sdgc-merge(1)).
# It reads manifests only, so it links jansson and, of the generator, only
# base (the suite's cli.c) and the writer's comparison of two datasets'
# identities.
sdgc_merge_exe = executable('sdgc-merge', 'merge.c',
  meson.project_source_root() / 'src/write/identity.c',
  include_directories: write_inc,
  dependencies: [base_dep, jansson_dep],
  install: true)

# The benchmark (sdgc-bench(1)): runs the pipeline itself, through run(),
# so it links libsdgc only. With no scene given it renders the office
# example: the installed one (the examples are installed beside the
# programs, in the datadir, by the root meson.build) when it runs from the
# bindir, else this source tree's.
prefix = get_option('prefix')
sdgc_bench_exe = executable('sdgc-bench', 'bench.c', 'bench_scaling.c', 'bench_quality.c',
  dependencies: [libsdgc_dep, m_dep],
  c_args: [
    '-DSDGC_BINDIR="@0@"'.format(prefix / get_option('bindir')),
    '-DSDGC_DATADIR="@0@"'.format(prefix / get_option('datadir') / 'sdgc'),
    '-DSDGC_SOURCE_ROOT="@0@"'.format(meson.project_source_root()),
  ],
  install: true)
