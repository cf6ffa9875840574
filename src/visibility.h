/* visibility.h: a frame drawn until it shows what the scene requires.
 *
 * A scene's `visibility` rules (plan.h, struct plan_visibility) bound how
 * much of the image an object, a scatter group or a class covers. Before
 * a frame is rendered, visibility_sample() draws it (sample_frame_draw),
 * estimates what each of its views sees from a coarse grid of rays
 * (render_coverage), and draws it again, whole, until every view meets
 * every rule or the scene's tries are spent; the frame it hands on says
 * which draw it is and whether that draw meets them (docs/design.md,
 * decision 20). It sees the sampler and the renderer both, so it lives
 * above them, beside run.c. */
#ifndef SDGC_VISIBILITY_H
#define SDGC_VISIBILITY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "frame.h"
#include "plan.h"
#include "render.h"

/* What one check needs besides the frame, allocated once per run. */
struct visibility_check {
	struct frame view;    /* the frame seen from one camera */
	uint32_t *cells;      /* per instance, for render_coverage */
	int draws;            /* draws made so far in the run */
	double seconds;       /* spent drawing again and estimating */
};

bool visibility_init(struct visibility_check *check, const struct plan *plan);
void visibility_finish(struct visibility_check *check);

/* Frame `index` into `frame` (set up by frame_init): sample_frame's when
 * the plan has no rules; else the first draw whose every view meets
 * them, marked FRAME_VISIBLE, or the last draw, marked
 * FRAME_NOT_VISIBLE. False, with a message, when the renderer fails. */
bool visibility_sample(struct visibility_check *check, const struct plan *plan,
		       struct render_scene *scene, uint64_t seed, int64_t index, struct frame *frame,
		       char *err, size_t err_size);

/* The estimate's verdict on one rule for one view, from its coverage. */
bool visibility_rule_met(const struct plan *plan, const struct plan_visibility_rule *rule,
			 const struct frame *view, const struct render_coverage *coverage);

#endif
