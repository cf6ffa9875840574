# The whole program, end to end: every test here runs the real `sdgc`
# (and sdgc-merge, the tools, a real Slurm) and judges what it wrote.
e2e = executable('test_e2e', 'test_e2e.c',
  include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
test('e2e', e2e, env: test_env, depends: sdgc_exe, timeout: 900, is_parallel: false)

# Domain randomization: shared class files, and what the scenes that use
# them write.
randomize = executable('test_randomize', 'test_randomize.c',
  include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep, jansson_dep])
test('randomize', randomize, env: test_env, depends: sdgc_exe, timeout: 300)

# `sdgc --plan`, `--check` and `--set`.
plan_cli = executable('test_plan_cli', 'test_plan_cli.c',
  include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
test('plan_cli', plan_cli, env: test_env, workdir: meson.project_source_root(), depends: sdgc_exe,
  timeout: 120)

# Each field of a --plan line equals the same field of the rendered frame's
# manifest line, for every example and a scene of every light, camera and
# asset kind.
python3_e2e = find_program('python3', required: false)
if python3_e2e.found()
  test('plan_matches_manifest', python3_e2e, args: files('plan_matches_manifest.py'), env: test_env,
    depends: sdgc_exe, timeout: 300)
  # Standard output quiet unless asked (--manifest-stdout), progress for a
  # terminal and for a log, and a stopped run's resume command, run as
  # printed, completing the folder into an uninterrupted run's bytes.
  test('quiet_logs', python3_e2e, args: files('quiet_logs.py'), env: test_env, depends: sdgc_exe,
    timeout: 300)
endif

# sdgc-dataset(5) and the schemas of schemas/ against what every example
# writes: each JSON file validates, the folder holds nothing the page does
# not list, and the page describes exactly the schemas' keys (skips where
# the jsonschema package is not installed).
if python3_e2e.found()
  test('dataset_reference', python3_e2e, args: files('dataset_reference.py'), env: test_env,
    depends: sdgc_exe, timeout: 300)
endif

# What readers from PyPI see, skipped where one is missing: depth as TIFF
# and .npy in PIL, OpenCV and numpy against the EXR as OpenEXR reads it;
# the stream and the tar files in the webdataset library, every sample
# the folder run's frame.
if python3_e2e.found()
  test('depth_readers', python3_e2e, args: files('depth_readers.py'), env: test_env,
    depends: sdgc_exe, timeout: 120)
  test('webdataset_reads', python3_e2e, args: files('webdataset_reads.py'), env: test_env,
    depends: [sdgc_exe, sdgc_merge_exe], timeout: 300)
  # A distorting lens against OpenCV's own undistortion and projection of
  # a rendered checkerboard (OpenCV from PyPI; skipped without it).
  test('lens_distortion', python3_e2e, args: files('lens_distortion.py'), env: test_env,
    depends: sdgc_exe, timeout: 120)
  # OpenCV's fisheye model against cv2.fisheye's own undistortion and
  # projection of the same checkerboard (skipped without OpenCV).
  test('lens_fisheye', python3_e2e, args: files('lens_fisheye.py'), env: test_env,
    depends: sdgc_exe, timeout: 120)
  # A lens focused on a named object: the manifest's focus distance is
  # that object's centre's depth each frame, the default where it is absent.
  test('lens_focus', python3_e2e, args: files('lens_focus.py'), env: test_env,
    depends: sdgc_exe, timeout: 120)
  # Visibility rules: every frame written meets them on its full masks,
  # unmet ones are skipped, the draws are the same for -j, --first and
  # shards, and an impossible rule ends after its tries.
  test('visibility', python3_e2e, args: files('visibility.py'), env: test_env,
    depends: [sdgc_exe, sdgc_merge_exe], timeout: 300)
  # The sensor's values and the JPEG quality drawn per frame, against
  # the images (PIL's own quantization tables at that quality), and the
  # same bytes with -j 1 and 2, in shards and with --first (PIL from
  # PyPI; skipped without it).
  test('sensor_encoding', python3_e2e, args: files('sensor_encoding.py'), env: test_env,
    depends: sdgc_exe, timeout: 120)
endif

# The memory estimate of --check against the measured peak, for 10 to
# 10 000 objects, and --max-memory refusing a run above it.
memory = executable('test_memory', 'test_memory.c',
  include_directories: test_inc, dependencies: [cmocka_dep])
test('memory', memory, env: test_env, depends: sdgc_exe, timeout: 120, is_parallel: false)

# A signal while the shared libraries initialise, before main: 130 or
# 143, not a death by the signal (early_signal.so raises it).
early_signal = shared_module('early_signal', 'early_signal.c', name_prefix: '')
early_env = environment()
early_env.set('SDGC', sdgc_exe.full_path())
early_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
early_env.set('EARLY_SIGNAL_SHIM', early_signal.full_path())
# Under scripts/sanitize asan the shim is preloaded ahead of ASan's runtime.
early_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=0:verify_asan_link_order=0')
test('early_signal', executable('test_early_signal', 'test_early_signal.c'), env: early_env,
  depends: [sdgc_exe, early_signal], timeout: 60)

# Two shards starting at once into one new folder: the second, held by
# slow_listing.so while the first writes dataset.json and its manifest,
# still runs.
slow_listing = shared_module('slow_listing', 'slow_listing.c', name_prefix: '',
  dependencies: cc.find_library('dl', required: false))
race_env = environment()
race_env.set('SDGC', sdgc_exe.full_path())
race_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
race_env.set('SDGC_MERGE', sdgc_merge_exe.full_path())
race_env.set('SLOW_LISTING', slow_listing.full_path())
# Under scripts/sanitize asan the shim is preloaded ahead of ASan's runtime.
race_env.set('ASAN_OPTIONS', 'detect_leaks=1:abort_on_error=0:verify_asan_link_order=0')
test('shard_race', find_program('test_shard_race.sh'), env: race_env,
  depends: [sdgc_exe, sdgc_merge_exe, slow_listing], timeout: 120)

# Scale-out against a real Slurm, started and stopped by the test itself;
# its tasks run the command of the Kubernetes example, read back by
# k8s_command.
k8s_command = executable('k8s_command', 'k8s_command.c', dependencies: libsdgc_dep)
slurm_env = environment()
slurm_env.set('SDGC', sdgc_exe.full_path())
slurm_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
slurm_env.set('SDGC_MERGE', sdgc_merge_exe.full_path())
slurm_env.set('SDGC_K8S_COMMAND', k8s_command.full_path())
test('slurm', find_program('test_slurm.sh'), env: slurm_env,
  depends: [sdgc_exe, sdgc_merge_exe, k8s_command], timeout: 600, is_parallel: false)

# The Containerfile's image, named as the Kubernetes example names it, and
# that example's command run in it as two pods, against this build (skips
# where podman is not installed; the first build of the image downloads
# Debian's packages and compiles sdgc, so it may take many minutes).
container_env = environment()
container_env.set('SDGC', sdgc_exe.full_path())
container_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
container_env.set('SDGC_K8S_COMMAND', k8s_command.full_path())
# A sanitizer build is no measure of the image's bytes, so it runs only in
# a plain build.
if get_option('b_sanitize') == 'none'
  test('container_image', find_program('test_container.sh'), env: container_env,
    depends: [sdgc_exe, k8s_command], timeout: 3600, is_parallel: false)
endif

# The writer's promises through the real program: SIGKILL and --resume,
# SIGINT/SIGTERM, a closed pipe, a file-size limit, a folder in use.
durability = executable('test_durability', 'test_durability.c',
  include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
test('durability', durability, env: test_env, depends: sdgc_exe, timeout: 300, is_parallel: false)

# Several cameras: views of one sampled scene, through the real programs.
views_env = environment()
views_env.set('SDGC', sdgc_exe.full_path())
views_env.set('SDGC_MERGE', sdgc_merge_exe.full_path())
views_env.set('SDGC_TOOLS', meson.project_build_root() / 'tools')
views = executable('test_views', 'test_views.c',
  include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep, jansson_dep])
test('views', views, env: views_env, depends: [sdgc_exe, sdgc_merge_exe] + sdgc_tool_exes,
  timeout: 300, is_parallel: false)

# Bad input of every kind, through the real programs: exit status and the
# first line of the error.
bad_env = environment()
bad_env.set('SDGC', sdgc_exe.full_path())
bad_env.set('SDGC_SPLIT', sdgc_tools['split'].full_path())
bad_env.set('SDGC_SOURCE_ROOT', meson.project_source_root())
test('bad_inputs', find_program('test_bad_inputs.sh'), env: bad_env,
  depends: [sdgc_exe, sdgc_tools['split']], timeout: 300)
test('readonly', find_program('test_readonly.sh'), env: test_env, depends: sdgc_exe, timeout: 120)
test('symlinks', find_program('test_symlinks.sh'), env: test_env, depends: sdgc_exe, timeout: 120)
