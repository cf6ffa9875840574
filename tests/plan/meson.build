# Shards: contiguous, balanced ranges, and --shard auto from Slurm's and
# Kubernetes' variables.
test('shard', executable('test_shard', 'test_shard.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep]),
  env: test_env, timeout: 120)
