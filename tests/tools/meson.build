# The companion tools, run as real programs: sdgc-eval on hand-made masks
# with a known confusion, and the dataset tools on a small dataset that the
# real sdgc renders in the test; pycocotools checks the COCO file and
# headless Chromium the report where they are installed (each check is
# skipped, with the reason, where its program is not).
tools_env = environment()
tools_env.set('SDGC', sdgc_exe.full_path())
tools_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
tools_env.set('SDGC_TOOLS', meson.project_build_root() / 'tools')
tool_exes = [sdgc_exe] + sdgc_tool_exes

foreach name : ['eval', 'tools']
  exe = executable('test_' + name, 'test_' + name + '.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep, jansson_dep])
  test('tools_' + name, exe, env: tools_env, depends: tool_exes, timeout: 120)
endforeach

# The benchmark, by behaviour only: the report's keys and values on a tiny
# run, --compare, --json -, and run()'s trace-only pass writing nothing.
test_bench = executable('test_bench', 'test_bench.c', include_directories: test_inc,
  dependencies: [libsdgc_dep, cmocka_dep, jansson_dep])
test('tools_bench', test_bench, env: tools_env, depends: sdgc_bench_exe, timeout: 120)

# sdgc-yolo's folder and its dataset, moved together, still load.
test('tools_yolo_move', find_program('test_yolo_move.sh'), env: tools_env,
  depends: tool_exes, timeout: 120)

# sdgc-merge joins shards into the single run's manifest, and refuses what
# does not join.
test('merge', find_program('test_merge.sh'), env: test_env,
  depends: [sdgc_exe, sdgc_merge_exe], timeout: 300)

# A dataset's identity (overrides, the hashes of the files it reads) is
# recorded, compared by resume, shards, pieces and sdgc-merge, and carried
# by the repair commands.
test('identity', find_program('test_identity.sh'), env: test_env,
  depends: [sdgc_exe, sdgc_merge_exe], timeout: 300)

# What sdgc never writes is refused by the tools, named, with 65: FIFOs
# for masks and manifests, a frame listed twice, one file named twice.
test('tool_inputs', find_program('test_tool_inputs.sh'), env: tools_env, depends: tool_exes,
  timeout: 120)

python3 = find_program('python3', required: false)
if python3.found()
  # sdgc-yolo --segment polygons, rasterised, against the instance masks:
  # IoU per object reported, exact for objects in one piece without holes.
  test('tools_yolo_iou', python3, args: files('yolo_polygons_iou.py'), env: tools_env,
    depends: tool_exes, timeout: 300)
  # sdgc-preview draws escaped rays as no depth from an EXR and a PNG alike.
  test('tools_preview_depth', find_program('test_preview_depth.sh'), env: tools_env,
    depends: tool_exes, timeout: 120)
  foreach check : ['coco', 'coco-distractors', 'chromium']
    test('tools_' + check, python3,
      args: [files('checks.py'), check],
      env: tools_env, depends: tool_exes, timeout: 120)
  endforeach
endif

# Each tool's man page is clean under mandoc's linter (warnings fail).
mandoc = find_program('mandoc', required: false)
if mandoc.found()
  foreach page : ['sdgc-eval.1', 'sdgc-coco.1', 'sdgc-yolo.1', 'sdgc-preview.1', 'sdgc-report.1', 'sdgc-split.1',
      'sdgc-bench.1']
    test('man_' + page, mandoc,
      args: ['-Tlint', '-W', 'warning', meson.project_source_root() / 'man' / page])
  endforeach
endif

# One suite: every program's --version, --help and usage errors alike, one
# meaning for each short letter, one exit-status table in every man page,
# and sdgc(1)'s SEE ALSO naming every tool.
suite_env = environment()
suite_env.set('SDGC', sdgc_exe.full_path())
suite_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
suite_env.set('SDGC_TOOLS', meson.project_build_root() / 'tools')
suite_env.set('SDGC_VERSION', meson.project_version())
all_programs = tool_exes + [sdgc_merge_exe, sdgc_bench_exe]
if python3.found()
  test('suite', python3, args: files('suite.py'), env: suite_env, depends: all_programs, timeout: 120)
endif

# `meson install --destdir` into a folder, then every installed program run
# from another one; sdgc-bench finds the installed office example.
meson_prog = find_program('meson', required: false)
installed_env = environment()
installed_env.set('SDGC_BUILD_ROOT', meson.project_build_root())
installed_env.set('SDGC_PREFIX', get_option('prefix'))
installed_env.set('SDGC_BINDIR', get_option('bindir'))
installed_env.set('SDGC_DATADIR', get_option('datadir'))
installed_env.set('SDGC_MANDIR', get_option('mandir'))
installed_env.set('SDGC_VERSION', meson.project_version())
if meson_prog.found()
  installed_env.set('MESON', meson_prog.full_path())
endif
test('installed', find_program('test_installed.sh'), env: installed_env, depends: all_programs,
  timeout: 300)
