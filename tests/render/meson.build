# The renderer: exact ground truth, light with known answers, glowing
# surfaces sampled as lights, a thin lens's blur, motion blur over the
# shutter, normal and
# metallic-roughness maps by the cosine law (and a glTF's own maps by the
# bytes of the same maps named in the scene), holes a texture's alpha
# cuts for labels and light alike, the sensor's noise, vignetting and
# white balance, glass by Fresnel's closed forms and its labels both ways,
# the truth against an independent rasterization, the Sobol samples,
# adaptive subframes, the waves against the reference integrator, and no
# NaN from degenerate geometry.
foreach name : ['truth', 'light', 'raster', 'sobol', 'emitters', 'camera', 'motion', 'maps',
    'mesh_maps', 'cut_out', 'sensor', 'glass', 'adaptive']
  exe = executable('test_render_' + name, 'test_' + name + '.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep])
  test('render_' + name, exe, env: test_env, timeout: 120)
endforeach
# The waves give the reference integrator's bytes, on every example.
test('render_reference', executable('test_render_reference', 'test_reference.c',
    include_directories: test_inc, dependencies: [libsdgc_dep, cmocka_dep]),
  workdir: meson.project_source_root(), timeout: 300)
# A lamp's colour temperature against Planck's law over the CIE's own
# tabulated observer (colour-science, test side; skipped without it).
print_blackbody = executable('print_blackbody', 'print_blackbody.c', dependencies: libsdgc_dep)
python3_render = find_program('python3', required: false)
if python3_render.found()
  test('render_blackbody', python3_render, args: [files('blackbody.py'), print_blackbody],
    timeout: 60)
endif
test('nan', executable('test_nan', 'test_nan.c',
    include_directories: test_inc, dependencies: libsdgc_dep),
  env: test_env, depends: sdgc_exe, timeout: 120)
