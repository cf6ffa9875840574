/* render_knobs.h: switches of the renderer for the tests and the benchmark.
 *
 * None of them is needed to render a dataset. Packets and the reference
 * integrator give the same images another way, so tests can compare the
 * two; Sobol points off, or glowing surfaces left to the bounces, give
 * noisier ones, for the tests that measure what they gain; the
 * trace-only pass measures what the frame would cost if shading were
 * free. A run uses the defaults (packets, Sobol points, glowing surfaces
 * sampled, waves, no trace-only pass) unless asked. */
#ifndef SDGC_RENDER_KNOBS_H
#define SDGC_RENDER_KNOBS_H

#include <stdbool.h>

struct render_scene;

/* Trace rays in 16-wide packets (true, the default) or one by one; the
 * images agree, and tests compare the two. */
void render_scene_use_packets(struct render_scene *scene, bool packets);

/* Draw the paths' random numbers from scrambled Sobol points (true, the
 * default: less noise for the same subframes) or independently. */
void render_scene_use_sobol(struct render_scene *scene, bool sobol);

/* Colour each path alone, by the reference integrator (reference.c),
 * rather than in waves (false, the default): the same bytes, several
 * times slower. The tests hold the waves to it. */
void render_scene_use_reference(struct render_scene *scene, bool reference);

/* Sample the frame's glowing surfaces as a light (true, the default), or
 * leave them to the bounces that happen to hit them: the same mean, with
 * more noise. The tests measure what the light samples gain. */
void render_scene_sample_emitters(struct render_scene *scene, bool on);

/* Split path tracing's time by the stages of a wave
 * (render_timing.path_stage_s, zero otherwise), for the benchmark: a
 * clock read at the end of each stage. */
void render_scene_time_stages(struct render_scene *scene, bool on);

/* Also time the frame's rays traced alone (render_timing.trace_only_s):
 * what the frame would cost if shading, sampling and output were free.
 * The images are the same either way; the frame takes longer. */
void render_scene_measure_trace_only(struct render_scene *scene, bool on);

#endif
