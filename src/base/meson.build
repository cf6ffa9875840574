# The small pieces every stage uses; it includes nothing of ours.
base_inc = include_directories('.')
base_lib = static_library('sdgc-base',
  'arena.c', 'cli.c', 'diag.c', 'input_file.c', 'content_hash.c', 'color.c',
  include_directories: base_inc,
  dependencies: [m_dep, xxhash_dep])
base_dep = declare_dependency(link_with: base_lib, include_directories: base_inc,
  dependencies: [m_dep, xxhash_dep])
