/* sample.h: plan + seed + index -> frame, a pure function.
 *
 * sample_frame() draws every random value of one frame from the counter-
 * based generator of rng.h, keyed by (seed, index, the value's stream). It
 * reads nothing but its arguments and writes nothing but `frame`, so the
 * same (plan, seed, index) always gives the same frame, on any machine, in
 * any order (docs/design.md, decision 1). */
#ifndef SDGC_SAMPLE_H
#define SDGC_SAMPLE_H

#include <stdint.h>

#include "frame.h"
#include "plan.h"

/* `frame` must have been set up with frame_init() for this plan. The
 * frame is seen from the plan's first camera (view 0). */
void sample_frame(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame);

/* Draw `draw` of frame `index`: draw 0 is sample_frame's frame; each
 * later one draws every value again, from keys with the draw's number
 * folded into the seed, so it is as much a pure function of (plan, seed,
 * index, draw) as the first (docs/design.md, decision 20). */
void sample_frame_draw(const struct plan *plan, uint64_t seed, int64_t index, int draw,
		       struct frame *frame);

/* See the same sampled frame from plan->cameras[view] instead: only
 * frame->view and frame->camera change. Each camera draws from streams of
 * its own, so a view is the same whatever other cameras the scene has. */
void sample_view(const struct plan *plan, int view, struct frame *frame);

/* One draw of a distribution; `sub` selects an independent copy (an
 * instance of a group), 0 for values drawn once per frame. Scalars use .x. */
vec3 sample_dist(const struct plan_dist *dist, uint64_t seed, int64_t index, uint64_t sub);

/* The index drawn by u in [0, 1) from a running sum of weights ending in 1. */
int sample_pick(const float *cumulative, int count, float u);

#endif
