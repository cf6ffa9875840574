# The writer: the slots it drains from the ring, encoders through
# image_io.h, atomic files, the tars of -o - and of tar files, the manifest
# and the threads.
write_inc = include_directories('.')
write_lib = static_library('sdgc-write',
  'archive.c',
  'formats.c',
  'fs.c',
  'identity.c',
  'manifest.c',
  'order.c',
  'resume.c',
  'samples.c',
  'tar.c',
  'prepare.c',
  'write.c',
  include_directories: write_inc,
  dependencies: [ring_dep, image_dep, jansson_dep, archive_dep])
write_dep = declare_dependency(link_with: write_lib, include_directories: write_inc,
  dependencies: [ring_dep, image_dep, jansson_dep, archive_dep])
