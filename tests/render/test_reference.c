/* test_reference.c: the fast renderer gives the reference integrator's
 * bytes.
 *
 * reference.c follows each path alone, step by step, as a textbook does;
 * the waves (wave.c) follow a thousand at a time through the same steps,
 * in sorted packets, with lanes computed sixteen at once. Both must give
 * the same linear colour, float for float, on every example: sized down
 * to 40x24 (edge tiles and blocks cut short) with 5 subframes (a wave of
 * 4 and one of 1), for two frames each, with Sobol points and with
 * independent numbers. Runs from the project root. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "diag.h"
#include "dsl.h"
#include "plan.h"
#include "render.h"
#include "render_knobs.h"
#include "sample.h"
#include "slot.h"

static struct plan *example_plan(const char *name)
{
	char path[256];
	snprintf(path, sizeof path, "examples/%s/scene.yaml", name);
	struct diag diag;
	diag_init_stderr(&diag);
	struct plan *plan = dsl_compile_file(path, &diag);
	assert_non_null(plan);
	plan->render.width = 40, plan->render.height = 24, plan->render.subframes = 5;
	return plan;
}

/* Frames 0 and 1 of `name`, rendered by waves and by the reference. */
static void waves_equal_reference(const char *name, bool sobol)
{
	struct plan *plan = example_plan(name);
	char err[256];
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	render_scene_use_sobol(scene, sobol);
	struct slot fast, reference;
	assert_true(slot_init(&fast, plan) && slot_init(&reference, plan));
	for (int f = 0; f < 2; f++) {
		sample_frame(plan, 11, f, &fast.frame);
		sample_frame(plan, 11, f, &reference.frame);
		render_scene_use_reference(scene, false);
		assert_true(render_slot(scene, plan, &fast, err, sizeof err));
		render_scene_use_reference(scene, true);
		assert_true(render_slot(scene, plan, &reference, err, sizeof err));
		size_t n = 3 * (size_t)fast.width * (size_t)fast.height;
		for (size_t i = 0; i < n; i++)
			if (memcmp(&fast.rgb_linear[i], &reference.rgb_linear[i], sizeof(float)) != 0)
				fail_msg("%s frame %d pixel %zu channel %zu: %.9g by waves, %.9g by the reference",
					 name, f, i / 3, i % 3, (double)fast.rgb_linear[i],
					 (double)reference.rgb_linear[i]);
		assert_memory_equal(fast.rgb, reference.rgb, n);
	}
	slot_finish(&fast);
	slot_finish(&reference);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

static void minimal_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("minimal", true);
}

static void office_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("office", true);
}

static void office_meshes_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("office-meshes", true);
}

static void stereo_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("stereo", true);
}

static void warehouse_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("warehouse", true);
}

static void independent_numbers_too(void **state)
{
	(void)state;
	waves_equal_reference("office", false);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(minimal_by_waves_is_the_reference),
		cmocka_unit_test(office_by_waves_is_the_reference),
		cmocka_unit_test(office_meshes_by_waves_is_the_reference),
		cmocka_unit_test(stereo_by_waves_is_the_reference),
		cmocka_unit_test(warehouse_by_waves_is_the_reference),
		cmocka_unit_test(independent_numbers_too),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
