# The lock-free queue and the slot ring, under contention (scripts/sanitize
# tsan runs it under ThreadSanitizer too).
test('ring', executable('test_ring', 'test_ring.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep]),
  timeout: 60)
