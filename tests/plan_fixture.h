/* plan_fixture.h: small plans built by hand for unit tests, so a test of
 * the sampler or renderer does not depend on the scene compiler. */
#ifndef SDGC_TESTS_PLAN_FIXTURE_H
#define SDGC_TESTS_PLAN_FIXTURE_H

#include "plan.h"
#include "rng.h"

static inline struct plan_dist fixture_const3(vec3 v)
{
	return (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 3, .lo = v, .hi = v};
}

static inline struct plan_dist fixture_uniform(int dim, vec3 lo, vec3 hi, const char *stream)
{
	return (struct plan_dist){.kind = PLAN_DIST_UNIFORM, .dim = dim, .lo = lo, .hi = hi,
				  .stream = rng_stream_of(stream)};
}

/* A plan of `width` x `height` with classes background 0, thing 1,
 * unlabeled 255; one grey material; one box asset of full size `box`; no
 * objects yet. The camera and objects are the test's to set. */
static inline struct plan *fixture_plan(int width, int height, vec3 box)
{
	struct plan *plan = plan_create();
	plan->scene_path = "fixture";
	plan->render = (struct plan_render){.width = width, .height = height, .subframes = 1, .max_bounces = 0};
	plan->class_count = 3;
	plan->classes = arena_alloc(&plan->arena, 3 * sizeof(*plan->classes));
	plan->classes[0] = (struct plan_class){.name = "background", .id = 0};
	plan->classes[1] = (struct plan_class){.name = "thing", .id = 1};
	plan->classes[2] = (struct plan_class){.name = "unlabeled", .id = 255};
	plan->material_count = 1;
	plan->materials = arena_alloc(&plan->arena, sizeof(*plan->materials));
	plan->materials[0] = (struct plan_material){.name = "grey", .diffuse = fixture_const3(v3(0.5f, 0.5f, 0.5f))};
	plan->asset_count = 1;
	plan->assets = arena_alloc(&plan->arena, sizeof(*plan->assets));
	struct plan_part *part = arena_alloc(&plan->arena, sizeof(*part));
	*part = (struct plan_part){.shape = PLAN_SHAPE_BOX, .size = box};
	plan->assets[0] = (struct plan_asset){.name = "box", .part_count = 1, .parts = part,
					      .bounds_min = v3_scale(box, -0.5f), .bounds_max = v3_scale(box, 0.5f)};
	return plan;
}

/* Add one static object of asset 0 and class 1 at `position`, rotated. */
static inline void fixture_add_object(struct plan *plan, const char *name, vec3 position, vec3 rotation)
{
	struct plan_object *objects = arena_alloc(&plan->arena, (size_t)(plan->object_count + 1) * sizeof(*objects));
	for (int i = 0; i < plan->object_count; i++)
		objects[i] = plan->objects[i];
	objects[plan->object_count++] = (struct plan_object){
		.name = name, .asset = 0, .material = 0, .class_id = 1,
		.position = fixture_const3(position), .rotation = fixture_const3(rotation),
		.probability = 1.0f,
	};
	plan->objects = objects;
}

#endif
