# The writer: encoders behind image_io.h (the project's one C++ file, with
# png_check.c, which reads PNGs through libpng before it does), the
# slot ring it drains, atomic files, the manifest and the threads.
sdgc_sources += files(
  '../ring.c',
  '../image_io.cpp',
  '../png_check.c',
  'formats.c',
  'fs.c',
  'manifest.c',
  'order.c',
  'resume.c',
  'tar.c',
  'write.c',
)
