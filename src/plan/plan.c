/* plan.c: the plan's lifecycle and a few lookups. dsl/ fills the plan;
 * everything here only reads it. */
#include "plan.h"

#include <stdlib.h>

struct plan *plan_create(void)
{
	struct plan *plan = calloc(1, sizeof(*plan));
	if (!plan)
		return NULL;
	arena_init(&plan->arena);
	plan->render = (struct plan_render){.width = 512, .height = 512, .subframes = 16, .subframes_min = 16,
					    .max_bounces = 4};
	plan->camera_count = 1;
	plan->cameras[0] = (struct plan_camera){
		.fov_y_deg = 60.0f,
		.position = {.kind = PLAN_DIST_CONST, .dim = 3, .lo = {0, 1, 3}},
		.look_at = {.kind = PLAN_DIST_CONST, .dim = 3},
		.up = {0, 1, 0},
		.follows = -1,
		.focus_object = -1,
	};
	plan->output.folder = "out";
	/* Normals and subframe counts are written only when asked for:
	 * existing scenes keep their four folders. */
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		plan->output.enabled[k] = k != PLAN_OUT_NORMAL && k != PLAN_OUT_SUBFRAMES;
	plan->output.format[PLAN_OUT_DEPTH] = PLAN_FILE_EXR;
	plan->output.png_compression = 1;
	plan->output.jpeg_quality = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .lo = {95, 0, 0}};
	plan->output.format[PLAN_OUT_NORMAL] = PLAN_FILE_EXR;
	plan->background_id = 0;
	plan->unlabeled_id = 255;
	return plan;
}

void plan_destroy(struct plan *plan)
{
	if (!plan)
		return;
	arena_finish(&plan->arena);
	free(plan);
}

float plan_dist_max(const struct plan_dist *dist)
{
	switch (dist->kind) {
	case PLAN_DIST_CONST: return dist->lo.x;
	case PLAN_DIST_NORMAL: return dist->clamp_hi.x;
	case PLAN_DIST_CHOICE: {
		float most = dist->choices[0].x;
		for (int i = 1; i < dist->choice_count; i++)
			most = dist->choices[i].x > most ? dist->choices[i].x : most;
		return most;
	}
	default: return dist->hi.x;
	}
}

int plan_max_instances(const struct plan *plan)
{
	int total = plan->object_count;
	for (int g = 0; g < plan->scatter_count; g++) {
		float most = plan_dist_max(&plan->scatters[g].count);
		total += most > 0 ? (int)most : 0;
	}
	return total;
}

const char *plan_class_name(const struct plan *plan, uint16_t id)
{
	for (int c = 0; c < plan->class_count; c++)
		if (plan->classes[c].id == id)
			return plan->classes[c].name;
	return NULL;
}

const char *plan_output_name(enum plan_output_kind kind)
{
	static const char *const names[PLAN_OUT_COUNT] = {
		[PLAN_OUT_RGB] = "rgb",
		[PLAN_OUT_SEMANTIC] = "semantic",
		[PLAN_OUT_INSTANCE] = "instance",
		[PLAN_OUT_DEPTH] = "depth",
		[PLAN_OUT_NORMAL] = "normal",
		[PLAN_OUT_SUBFRAMES] = "subframes",
	};
	return kind < PLAN_OUT_COUNT ? names[kind] : NULL;
}

bool plan_has_views(const struct plan *plan)
{
	return plan->cameras[0].name != NULL;
}
