/* test_reference.c: the fast renderer gives the reference integrator's
 * bytes.
 *
 * reference.c follows each path alone, step by step, as a textbook does;
 * the waves (wave.c) follow a thousand at a time through the same steps,
 * in sorted packets, with lanes computed sixteen at once. Both must give
 * the same linear colour, float for float, on every example: sized down
 * to 40x24 (edge tiles and blocks cut short) with 5 subframes (a wave of
 * 4 and one of 1), for two frames each, with Sobol points and with
 * independent numbers, on a scene of glowing boxes on gold, on one of
 * glass, on glass tumblers a scatter group stands on a table, on office
 * through a thin lens, and on office and real-lens with adaptive
 * subframes, where each pixel must also stop at the same count. Runs
 * from the project root. */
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

/* A scene no example has: a glowing box, ball and cylinder on a glossy
 * metal floor, lit by a sphere lamp and a constant dome as well, at 2
 * bounces and 4 after roulette begins, so the glowing surfaces' light
 * samples of both kinds of piece, the segment after the last vertex, the
 * metal lobe and the dome's strategy are all compared too. */
static const char glowing_scene[] =
	"render: {max_bounces: %d}\n"
	"classes: {background: 0, unlabeled: 255, box: 1}\n"
	"materials: {glow: {diffuse: [0.5, 0.4, 0.3], emission: [2, 1, 0.5]},\n"
	"            gold: {diffuse: [1, 0.71, 0.29], roughness: 0.4, metallic: 1}}\n"
	"assets: {cube: {box: [0.5, 0.5, 0.5], class: box}, floor: {plane: [6, 6]},\n"
	"         ball: {sphere: {radius: 0.3}}, tube: {cylinder: {radius: 0.1, height: 0.8}}}\n"
	"objects: [{name: floor, asset: floor, material: gold},\n"
	"          {name: a, asset: cube, material: glow, position: [0, 0.25, 0]},\n"
	"          {name: b, asset: ball, material: glow, position: [1, 0.3, -0.5]},\n"
	"          {name: c, asset: tube, material: glow, position: [-1, 0.4, -0.3]}]\n"
	"lights: [{sphere: {position: [0, 2, 1], radius: 0.2, power: 50}}, {dome: {radiance: 0.2}}]\n"
	"camera: {position: [0, 1.5, 3], look_at: [0, 0.25, 0], fov_y: 50}\n";

/* Glass of every kind on a floor under a lamp and a dome: a smooth ball,
 * a rough block mixed half and half over a coat, a thin-walled pane, at
 * 6 bounces, so paths refract in and out, reflect inside and pass
 * Russian roulette. */
static const char glass_scene[] =
	"render: {max_bounces: 6}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {clear: {diffuse: [0.9, 1, 0.95], transmission: 1, ior: 1.5},\n"
	"            frosted: {diffuse: [1, 1, 1], transmission: 0.5, ior: 1.33, roughness: 0.3},\n"
	"            window: {diffuse: [1, 1, 1], transmission: 1, thin_walled: true},\n"
	"            floor: {diffuse: [0.6, 0.5, 0.4]}}\n"
	"assets: {floor: {plane: [6, 6]}, ball: {sphere: {radius: 0.4}}, block: {box: [0.6, 0.6, 0.6]},\n"
	"         pane: {box: [1.5, 1, 0.01]}}\n"
	"objects: [{name: floor, asset: floor, material: floor},\n"
	"          {name: ball, asset: ball, material: clear, position: [-0.6, 0.4, 0]},\n"
	"          {name: block, asset: block, material: frosted, position: [0.7, 0.3, -0.2]},\n"
	"          {name: pane, asset: pane, material: window, position: [0, 0.5, 1]}]\n"
	"lights: [{sphere: {position: [0, 2, 1], radius: 0.2, power: 50}}, {dome: {radiance: 0.2}}]\n"
	"camera: {position: [0, 1.2, 3], look_at: [0, 0.3, 0], fov_y: 50}\n";

/* Glass tumblers standing on a table, placed there by `onto`, seen from
 * just above the table top under a lamp: paths refracted down through a
 * tumbler meet its bottom and the table top where the two would be one
 * plane, were the gap not kept under glass. */
static const char tumblers_scene[] =
	"render: {max_bounces: 6}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {glass: {diffuse: [1, 1, 1], transmission: 1, ior: 1.5},\n"
	"            table: {diffuse: [0.55, 0.4, 0.25], roughness: 0.6}}\n"
	"assets: {top: {box: [0.6, 0.04, 0.4]}, tumbler: {cylinder: {radius: 0.04, height: 0.12}}}\n"
	"objects: [{name: table, asset: top, material: table, position: [0, 0.73, 0]}]\n"
	"scatter: [{name: tumblers, assets: [tumbler], material: glass, count: 4, no_overlap: true,\n"
	"           onto: {object: table, margin: 0.05}}]\n"
	"lights: [{sphere: {position: [0.2, 1.6, 0.3], radius: 0.1, power: 60}}, {dome: {radiance: 0.2}}]\n"
	"camera: {position: [0, 0.9, 0.45], look_at: [0, 0.78, 0], fov_y: 45}\n";

static struct plan *example_plan(const char *name)
{
	struct diag diag;
	diag_init_stderr(&diag);
	struct plan *plan;
	int bounces;
	if (!strcmp(name, "glass")) {
		plan = dsl_compile_string(name, glass_scene, strlen(glass_scene), &diag);
	} else if (!strcmp(name, "tumblers")) {
		plan = dsl_compile_string(name, tumblers_scene, strlen(tumblers_scene), &diag);
	} else if (sscanf(name, "glowing-%d", &bounces) == 1) {
		char text[2048];
		snprintf(text, sizeof text, glowing_scene, bounces);
		plan = dsl_compile_string(name, text, strlen(text), &diag);
	} else {
		char path[256];
		const char *example = !strncmp(name, "lens-", 5) ? name + 5 : !strncmp(name, "adaptive-", 9) ? name + 9 : name;
		snprintf(path, sizeof path, "examples/%s/scene.yaml", example);
		plan = dsl_compile_file(path, &diag);
	}
	assert_non_null(plan);
	if (!strncmp(name, "lens-", 5)) /* the example through a thin lens of radius 3 cm */
		plan->cameras[0].aperture = PLAN_APERTURE_RADIUS,
		plan->cameras[0].aperture_value = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1,
								     .lo = {0.03f, 0, 0}};
	plan->render.width = 40, plan->render.height = 24, plan->render.subframes = 5;
	if (!strncmp(name, "adaptive-", 9)) /* stops from 4 to 13 subframes */
		plan->render.subframes = 13, plan->render.subframes_min = 4,
		plan->render.subframes_error = 0.04f, plan->output.enabled[PLAN_OUT_SUBFRAMES] = true;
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
		if (fast.subframes)
			assert_memory_equal(fast.subframes, reference.subframes,
					    (size_t)fast.width * (size_t)fast.height * sizeof(uint16_t));
	}
	slot_finish(&fast);
	slot_finish(&reference);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

static void every_example_by_waves_is_the_reference(void **state)
{
	(void)state;
	const char *const examples[] = {"minimal", "office", "office-meshes", "office-dr", "real-lens", "stereo", "warehouse"};
	for (size_t i = 0; i < sizeof examples / sizeof examples[0]; i++)
		waves_equal_reference(examples[i], true);
}

static void glowing_metal_scene_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("glowing-2", true);
	waves_equal_reference("glowing-5", true);
}

static void glass_scene_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("glass", true);
	waves_equal_reference("glass", false);
}

static void glass_standing_on_a_table_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("tumblers", true);
	waves_equal_reference("tumblers", false);
}

static void independent_numbers_too(void **state)
{
	(void)state;
	waves_equal_reference("office", false);
}

static void adaptive_subframes_by_waves_are_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("adaptive-office", true);
	waves_equal_reference("adaptive-real-lens", true); /* lens and motion too */
}

static void thin_lens_by_waves_is_the_reference(void **state)
{
	(void)state;
	waves_equal_reference("lens-office", true);
	waves_equal_reference("lens-office", false);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(every_example_by_waves_is_the_reference),
		cmocka_unit_test(glowing_metal_scene_by_waves_is_the_reference),
		cmocka_unit_test(glass_scene_by_waves_is_the_reference),
		cmocka_unit_test(glass_standing_on_a_table_by_waves_is_the_reference),
		cmocka_unit_test(independent_numbers_too),
		cmocka_unit_test(thin_lens_by_waves_is_the_reference),
		cmocka_unit_test(adaptive_subframes_by_waves_are_the_reference),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
