/* render.h: frame in, pixels out.
 *
 * render_slot() takes the sampled frame a slot holds (struct frame, from
 * the sampler), moves the instances of the top-level scene to it, and
 * fills the slot's buffers:
 *   - ground truth (semantic id, instance id, depth, camera-space normal)
 *     from one unjittered ray through each pixel centre (docs/design.md,
 *     decision 4), so labels are crisp; then per instance its pixel count,
 *     box, projected 3D box and visible fraction (truth.c);
 *   - colour from `subframes` jittered paths per pixel, averaged, scaled by
 *     the exposure, kept linear and encoded as 8-bit sRGB (reference.c says
 *     how, wave.c does it fast).
 * Pixels are shaded in parallel tiles with OpenMP. Rays reach Embree 16
 * at a time, in packets: the ground-truth and camera rays of a 4x4 block
 * of pixels, and the shadow and bounce rays of a wave of paths sorted by
 * direction (docs/design.md, decision 9). Each pixel's random numbers are
 * keyed by (seed, frame, pixel, subframe), never by thread, so the image
 * is bit-identical for any -j (docs/design.md, decision 1). */
#ifndef SDGC_RENDER_H
#define SDGC_RENDER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "frame.h"
#include "plan.h"
#include "slot.h"
#include "render_timing.h"

struct render_scene;

/* Build every asset once; `threads` is -j (0 = all cores). */
struct render_scene *render_scene_create(const struct plan *plan, int threads, char *err,
					 size_t err_size);
void render_scene_destroy(struct render_scene *scene);

/* The memory `threads` render threads hold for their paths (-j;
 * 0 or less: one per core), for the estimate of --check. */
size_t render_threads_bytes(int threads);

/* The bytes of the importance-sampling tables of a width x height dome
 * image (dome.c), for the estimate of --check. */
size_t render_dome_map_bytes(int width, int height);

/* The tables of every image the plan's dome may draw: one per entry of
 * its set, as the render scene builds them all before the first frame. */
size_t render_dome_maps_bytes(const struct plan *plan);

/* Where the last frame's render time went (render_timing.h). */
const struct render_timing *render_last_timing(const struct render_scene *scene);

/* What a coarse grid of pixel-centre rays sees of a frame (coverage.c):
 * per instance the cells whose centre ray hits it first, and the cells
 * whose ray escapes. `cells` has room for the plan's most instances
 * (plan_max_instances); the rest is filled in. */
struct render_coverage {
	uint32_t *cells;
	uint32_t missed;
	int columns, rows;
	double pixels_per_cell; /* of the image, each cell stands for */
};

/* Trace a grid of `columns` columns (at most the image's width; rows in
 * the image's aspect) over frame's camera; the instances move to `frame`,
 * as render_slot moves them. False, with a message, when they cannot. */
bool render_coverage(struct render_scene *scene, const struct frame *frame, int columns,
		     struct render_coverage *out, char *err, size_t err_size);

/* Render slot->frame into the slot's images and per-instance stats. */
bool render_slot(struct render_scene *scene, const struct plan *plan, struct slot *slot,
		 char *err, size_t err_size);

#endif
