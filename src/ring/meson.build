# The slots a rendered frame travels in, and the lock-free ring that
# cycles them between the render loop and the writer threads.
ring_inc = include_directories('.')
ring_lib = static_library('sdgc-ring', 'slot.c', 'ring.c',
  include_directories: ring_inc,
  dependencies: [sample_dep, threads_dep])
ring_dep = declare_dependency(link_with: ring_lib, include_directories: ring_inc,
  dependencies: [sample_dep, threads_dep])
