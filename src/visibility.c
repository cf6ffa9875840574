/* visibility.c: draw a frame again until it meets the scene's visibility
 * rules (see visibility.h, and docs/design.md, decision 20).
 *
 * The loop is short on purpose: draw d of the index (d = 0, 1, ...), each
 * view of it estimated on the grid, the first draw that passes kept. Every
 * draw is a pure function of (plan, seed, index, d) and the estimate of
 * the rays it traces, so the draw kept is the same for any -j, shard or
 * --first, and the loop ends after visibility.tries draws at most. */
#include "visibility.h"

#include <stdlib.h>

#include "clock.h"
#include "sample.h"

bool visibility_init(struct visibility_check *check, const struct plan *plan)
{
	*check = (struct visibility_check){0};
	if (plan->visibility.rule_count == 0)
		return true;
	int most = plan_max_instances(plan);
	check->cells = calloc((size_t)(most > 0 ? most : 1), sizeof(*check->cells));
	if (!check->cells || !frame_init(&check->view, plan)) {
		free(check->cells);
		check->cells = NULL;
		return false;
	}
	return true;
}

void visibility_finish(struct visibility_check *check)
{
	if (check->cells)
		frame_finish(&check->view);
	free(check->cells);
	check->cells = NULL;
}

/* The cells the rule's object, group or class covers. A class's cells are
 * its instances'; unlabeled's are also the rays that escape. */
static uint64_t rule_cells(const struct plan *plan, const struct plan_visibility_rule *rule,
			   const struct frame *view, const struct render_coverage *coverage)
{
	uint64_t cells = 0;
	for (int i = 0; i < view->instance_count; i++) {
		const struct frame_instance *fi = &view->instances[i];
		if (rule->object ? fi->name == rule->object : fi->class_id == rule->class_id)
			cells += coverage->cells[i];
	}
	if (!rule->object && rule->class_id == plan->unlabeled_id)
		cells += coverage->missed;
	return cells;
}

bool visibility_rule_met(const struct plan *plan, const struct plan_visibility_rule *rule,
			 const struct frame *view, const struct render_coverage *coverage)
{
	double cells = (double)rule_cells(plan, rule, view, coverage);
	double fraction = cells / ((double)coverage->columns * (double)coverage->rows);
	return cells * coverage->pixels_per_cell >= (double)rule->min_pixels &&
	       fraction >= (double)rule->min_fraction && fraction <= (double)rule->max_fraction;
}

/* Does every view of `frame` meet every rule? */
static bool draw_meets(struct visibility_check *check, const struct plan *plan,
		       struct render_scene *scene, const struct frame *frame, bool *met, char *err,
		       size_t err_size)
{
	struct render_coverage coverage = {.cells = check->cells};
	*met = true;
	for (int view = 0; view < plan->camera_count && *met; view++) {
		frame_copy(&check->view, frame);
		sample_view(plan, view, &check->view);
		if (!render_coverage(scene, &check->view, plan->visibility.grid, &coverage, err, err_size))
			return false;
		for (int r = 0; r < plan->visibility.rule_count && *met; r++)
			*met = visibility_rule_met(plan, &plan->visibility.rules[r], &check->view, &coverage);
	}
	return true;
}

bool visibility_sample(struct visibility_check *check, const struct plan *plan,
		       struct render_scene *scene, uint64_t seed, int64_t index, struct frame *frame,
		       char *err, size_t err_size)
{
	if (plan->visibility.rule_count == 0) {
		sample_frame(plan, seed, index, frame);
		return true;
	}
	double start = clock_seconds();
	bool met = false;
	for (int draw = 0; draw < plan->visibility.tries && !met; draw++) {
		sample_frame_draw(plan, seed, index, draw, frame);
		check->draws++;
		if (!draw_meets(check, plan, scene, frame, &met, err, err_size))
			return false;
	}
	frame->visibility = met ? FRAME_VISIBLE : FRAME_NOT_VISIBLE;
	check->seconds += clock_seconds() - start;
	return true;
}
