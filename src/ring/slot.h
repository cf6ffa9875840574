/* slot.h: the buffers of one rendered frame, passed from renderer to writer.
 *
 * A slot is allocated once, at the start of a run, for the plan's image
 * size; the ring (ring.h) cycles a fixed number of them between the render
 * loop and the writer threads, so memory does not grow with the number of
 * frames (docs/design.md, decision 5).
 *
 * Lifecycle of a slot (one producer, several consumers):
 *   1. free      -- in the ring's free queue; nobody touches its buffers.
 *   2. rendering -- the render loop took it from the free queue and owns it;
 *                   it fills `frame`, the images and `stats`.
 *   3. ready     -- pushed to the ready queue; ownership passes to whichever
 *                   writer pops it. The renderer must not touch it.
 *   4. writing   -- one writer encodes and writes its files, records any
 *                   error in `write_errno`/`write_error`, then pushes it back
 *                   to the free queue (step 1).
 * A slot is never owned by two threads at once, so its contents need no
 * locks: the queue operations are the only synchronisation. */
#ifndef SDGC_SLOT_H
#define SDGC_SLOT_H

#include <stdbool.h>
#include <stdint.h>

#include "frame.h"

/* Per-instance ground truth. `pixels` and the box are counted from the
 * instance mask; `unoccluded_pixels` by the renderer's second pass, which
 * traces the same pixel-centre rays against this instance alone, so
 * visible_fraction = pixels / unoccluded_pixels is exact (0 when the
 * instance is out of view). box3d are the 8 corners of the asset's box
 * (corner c has x max if c & 1, y max if c & 2, z max if c & 4, in the
 * asset's frame): world position, and image position (u, v in pixels from
 * the top-left corner, depth in metres along the optical axis; negative
 * depth means behind the camera). */
struct slot_instance_stats {
	uint32_t pixels;            /* visible pixels                       */
	int x_min, y_min, x_max, y_max; /* tight box, inclusive; valid if pixels > 0 */
	uint32_t unoccluded_pixels;
	float visible_fraction;
	vec3 box3d_world[8];
	vec3 box3d_image[8];
};

struct slot {
	int width, height;
	struct frame frame;          /* the sampled frame these buffers show */

	uint8_t *rgb;                /* width*height*3, sRGB 8-bit          */
	/* width*height*3 linear RGB after exposure, before clipping and sRGB:
	 * what rgb encodes, what an EXR rgb output writes, and what the
	 * known-answer tests of the light read. */
	float *rgb_linear;
	uint16_t *semantic;          /* width*height class ids                */
	uint16_t *instance;          /* width*height instance ids, 0 = none  */
	float *depth;                /* width*height metres; +inf = escaped  */
	/* width*height*3 camera-space unit normals, OpenGL convention: +X
	 * right, +Y up, +Z towards the camera; turned to face the camera;
	 * (0, 0, 0) where the ray escaped. */
	float *normal;
	/* width*height subframes each pixel took (65535 for more); only
	 * when the subframes output is written, else NULL. */
	uint16_t *subframes;

	struct slot_instance_stats *stats; /* frame.instance_capacity entries */

	double render_seconds;
	int write_errno;             /* set by the writer; 0 = success       */
	char write_error[256];
};

bool slot_init(struct slot *slot, const struct plan *plan);
void slot_finish(struct slot *slot);

/* Count pixels and tight boxes per instance from slot->instance. */
void slot_count_instances(struct slot *slot);

#endif
