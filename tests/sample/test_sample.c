/* test_sample.c: a frame is a pure function of (plan, seed, index).
 *
 * The sampler is checked on a hand-built plan: the same index gives the
 * same frame whatever was sampled before it; different seeds and indices
 * give different frames; a later draw of an index (the visibility rules'
 * redraw) is its own pure function, and draw 0 is sample_frame's frame;
 * uniform draws stay in their ranges; a scatter
 * group with no_overlap never places two footprints on top of each other
 * (checked by rasterising the footprints, independently of the sampler's
 * separating-axis test). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "frame.h"
#include "plan_fixture.h"
#include "sample.h"

static struct plan *randomized_plan(void)
{
	struct plan *plan = fixture_plan(32, 32, v3(0.3f, 0.1f, 0.1f));
	plan->cameras[0].position = fixture_uniform(3, v3(-1, 1, 2), v3(1, 2, 3), "camera.position");
	plan->cameras[0].look_at = fixture_uniform(3, v3(-0.1f, 0, -0.1f), v3(0.1f, 0.2f, 0.1f), "camera.look_at");
	plan->scatter_count = 1;
	plan->scatters = arena_alloc(&plan->arena, sizeof(*plan->scatters));
	int *assets = arena_alloc(&plan->arena, sizeof(int));
	plan->scatters[0] = (struct plan_scatter){
		.name = "props", .asset_count = 1, .assets = assets, .material = 0, .class_id = 1,
		.count = {.kind = PLAN_DIST_UNIFORM_INT, .dim = 1, .lo = {3, 0, 0}, .hi = {12, 0, 0},
			  .stream = rng_stream_of("scatter.props.count")},
		.x0 = -0.75f, .x1 = 0.75f, .z0 = -0.75f, .z1 = -0.05f, .y = 0.75f,
		.rotation_y = fixture_uniform(1, v3(0, 0, 0), v3(360, 0, 0), "scatter.props.rotation_y"),
		.no_overlap = true, .max_tries = 100, .probability = 1.0f,
		.stream = rng_stream_of("scatter.props"),
	};
	return plan;
}

static void assert_frames_equal(const struct frame *a, const struct frame *b)
{
	assert_memory_equal(&a->camera, &b->camera, sizeof(a->camera));
	assert_int_equal(a->instance_count, b->instance_count);
	for (int i = 0; i < a->instance_count; i++)
		assert_memory_equal(&a->instances[i], &b->instances[i], sizeof(a->instances[i]));
}

static void same_index_same_frame_in_any_order(void **state)
{
	(void)state;
	struct plan *plan = randomized_plan();
	struct frame alone, after_others;
	assert_true(frame_init(&alone, plan));
	assert_true(frame_init(&after_others, plan));
	sample_frame(plan, 7, 3, &alone);
	for (int64_t i = 9; i >= 0; i--) /* backwards, and past frame 3 */
		sample_frame(plan, 7, i == 0 ? 3 : i, &after_others);
	assert_frames_equal(&alone, &after_others);
	frame_finish(&alone);
	frame_finish(&after_others);
	plan_destroy(plan);
}

static void seeds_and_indices_change_the_frame(void **state)
{
	(void)state;
	struct plan *plan = randomized_plan();
	struct frame a, b;
	assert_true(frame_init(&a, plan));
	assert_true(frame_init(&b, plan));
	sample_frame(plan, 1, 5, &a);
	sample_frame(plan, 2, 5, &b);
	assert_true(memcmp(&a.camera.position, &b.camera.position, sizeof(vec3)) != 0);
	sample_frame(plan, 1, 6, &b);
	assert_true(memcmp(&a.camera.position, &b.camera.position, sizeof(vec3)) != 0);
	frame_finish(&a);
	frame_finish(&b);
	plan_destroy(plan);
}

static void uniform_draws_stay_in_range(void **state)
{
	(void)state;
	struct plan *plan = randomized_plan();
	struct frame f;
	assert_true(frame_init(&f, plan));
	int count_seen[13] = {0};
	for (int64_t i = 0; i < 2000; i++) {
		sample_frame(plan, 0, i, &f);
		vec3 p = f.camera.position;
		assert_true(p.x >= -1 && p.x < 1 && p.y >= 1 && p.y < 2 && p.z >= 2 && p.z < 3);
		int placed = f.instance_count + f.dropped_placements;
		assert_in_range(placed, 3, 12);
		count_seen[placed]++;
	}
	for (int n = 3; n <= 12; n++) /* every integer of [3, 12] occurs, about 200 times each */
		assert_in_range(count_seen[n], 120, 280);
	frame_finish(&f);
	plan_destroy(plan);
}

/* Is world point (x, z) inside instance fi's footprint? */
static bool footprint_contains(const struct plan *plan, const struct frame_instance *fi, float x, float z)
{
	const struct plan_asset *a = &plan->assets[fi->asset];
	const float(*m)[4] = (const float(*)[4])fi->to_world.m;
	/* Invert the rotation about Y: local = R^T (p - t). */
	float dx = x - m[0][3], dz = z - m[2][3];
	float lx = m[0][0] * dx + m[2][0] * dz, lz = m[0][2] * dx + m[2][2] * dz;
	return lx > a->bounds_min.x && lx < a->bounds_max.x && lz > a->bounds_min.z && lz < a->bounds_max.z;
}

static void scatter_never_overlaps(void **state)
{
	(void)state;
	struct plan *plan = randomized_plan();
	struct frame f;
	assert_true(frame_init(&f, plan));
	for (int64_t i = 0; i < 50; i++) {
		sample_frame(plan, 0, i, &f);
		for (int k = 0; k < f.instance_count; k++) {
			const float(*m)[4] = (const float(*)[4])f.instances[k].to_world.m;
			assert_float_equal(m[1][3], 0.75f + 0.05f, 1e-6); /* resting on y = 0.75 */
		}
		/* Rasterise on a 4 mm grid: no grid point lies in two footprints. */
		for (float x = -1.0f; x <= 1.0f; x += 0.004f) {
			for (float z = -1.0f; z <= 0.2f; z += 0.004f) {
				int inside = 0;
				for (int k = 0; k < f.instance_count; k++)
					inside += footprint_contains(plan, &f.instances[k], x, z);
				assert_true(inside <= 1);
			}
		}
	}
	frame_finish(&f);
	plan_destroy(plan);
}

static void draw_zero_is_the_frame_and_later_draws_differ(void **state)
{
	(void)state;
	struct plan *plan = randomized_plan();
	struct frame first, zero, later, again;
	assert_true(frame_init(&first, plan) && frame_init(&zero, plan));
	assert_true(frame_init(&later, plan) && frame_init(&again, plan));
	sample_frame(plan, 7, 3, &first);
	sample_frame_draw(plan, 7, 3, 0, &zero);
	assert_frames_equal(&first, &zero);
	sample_frame_draw(plan, 7, 3, 1, &later);
	sample_frame_draw(plan, 7, 3, 2, &again); /* another draw in between */
	sample_frame_draw(plan, 7, 3, 1, &again);
	assert_frames_equal(&later, &again);
	assert_int_equal(later.draw, 1);
	assert_false(later.camera.position.x == first.camera.position.x);
	/* A view of a later draw is drawn from that draw's values. */
	struct frame_camera drawn = later.camera;
	sample_view(plan, 0, &later);
	assert_memory_equal(&drawn, &later.camera, sizeof drawn);
	frame_finish(&first), frame_finish(&zero), frame_finish(&later), frame_finish(&again);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(same_index_same_frame_in_any_order),
		cmocka_unit_test(seeds_and_indices_change_the_frame),
		cmocka_unit_test(draw_zero_is_the_frame_and_later_draws_differ),
		cmocka_unit_test(uniform_draws_stay_in_range),
		cmocka_unit_test(scatter_never_overlaps),
	};
	return cmocka_run_group_tests_name("sample", tests, NULL, NULL);
}
