/* render.h: frame in, pixels out.
 *
 * render_frame() takes one sampled frame, moves the instances of the
 * top-level scene, and fills a slot's buffers:
 *   - ground truth (semantic id, instance id, depth, camera-space normal)
 *     from one unjittered ray through each pixel centre (DESIGN.md,
 *     decision 4), so labels are crisp; then per instance its pixel count,
 *     box, projected 3D box and visible fraction (truth.c);
 *   - colour from `subframes` jittered paths per pixel, averaged, scaled by
 *     the exposure, kept linear and encoded as 8-bit sRGB (trace.c).
 * Pixels are shaded in parallel tiles with OpenMP, camera rays 16 at a
 * time in Embree packets. Each pixel's random
 * numbers are keyed by (seed, frame, pixel, subframe), never by thread, so
 * the image is bit-identical for any -j. */
#ifndef SDGC_RENDER_H
#define SDGC_RENDER_H

#include <stdbool.h>
#include <stddef.h>

#include "frame.h"
#include "plan.h"
#include "slot.h"

struct render_scene;

/* Build every asset once; `threads` is -j (0 = all cores). */
struct render_scene *render_scene_create(const struct plan *plan, int threads, char *err,
					 size_t err_size);
void render_scene_destroy(struct render_scene *scene);

/* Trace camera rays in 16-wide packets (true, the default) or one by
 * one; the images agree, and tests compare the two. */
void render_scene_use_packets(struct render_scene *scene, bool packets);

/* Render `frame` into `slot` (whose frame must be a copy of it). */
bool render_frame(struct render_scene *scene, const struct plan *plan, struct slot *slot,
		  char *err, size_t err_size);

/* Linear sRGB colour of a blackbody at `kelvin`, scaled to luminance 1. */
vec3 render_blackbody_rgb(float kelvin);

#endif
