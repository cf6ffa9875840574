# Image files in and out: OpenImageIO behind image_io.h (the project's one
# C++ file; no exception crosses it), npy.c for numpy's .npy files, and
# png_check.c, which reads a PNG through libpng first so that a broken
# file is an error, not a message printed by the library. The scene compiler reads textures through it,
# the writer writes every image, the companion tools read them back.
image_inc = include_directories('.')
image_lib = static_library('sdgc-image', 'image_io.cpp', 'npy.c', 'png_check.c',
  include_directories: image_inc,
  dependencies: [base_dep, oiio_dep, png_dep])
image_dep = declare_dependency(link_with: image_lib, include_directories: image_inc,
  dependencies: base_dep)
