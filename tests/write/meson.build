# The writer, in pipeline order: image encoding, the writer end to end,
# and the writer with a full disk (write(2) wrapped at link time to fail on
# a chosen file). `scripts/sanitize tsan` runs these under
# ThreadSanitizer (build-tsan/).
write_fixture = files('fixture.c')

foreach name : ['image_io', 'write']
  exe = executable('test_' + name, 'test_' + name + '.c', write_fixture,
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
  test(name, exe, timeout: 60)
endforeach

write_faults = executable('test_write_faults', 'test_write_faults.c', write_fixture,
  include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep],
  link_args: ['-Wl,--wrap=write'])
test('write_faults', write_faults, timeout: 60)
