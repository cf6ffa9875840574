/* slot.h: the buffers of one rendered frame, passed from renderer to writer.
 *
 * A slot is allocated once, at the start of a run, for the plan's image
 * size; the ring (ring.h) cycles a fixed number of them between the render
 * loop and the writer threads, so memory does not grow with the number of
 * frames (DESIGN.md, decision 5).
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

/* Per-instance ground truth, counted from the instance mask. */
struct slot_instance_stats {
	uint32_t pixels;            /* visible pixels                       */
	int x_min, y_min, x_max, y_max; /* tight box, inclusive; valid if pixels > 0 */
};

struct slot {
	int width, height;
	struct frame frame;          /* the sampled frame these buffers show */

	uint8_t *rgb;                /* width*height*3, sRGB 8-bit          */
	float *rgb_linear;           /* width*height*3 linear RGB, only when rgb
	                                is written as EXR; else NULL          */
	uint16_t *semantic;          /* width*height class ids                */
	uint16_t *instance;          /* width*height instance ids, 0 = none  */
	float *depth;                /* width*height metres; +inf = escaped  */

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
