/* test_glass.c: glass, against closed forms and both ways of labelling.
 *
 * A camera looks straight at a glowing panel of radiance 1, behind glass
 * of index 3, chosen for its Fresnel reflectance at normal incidence,
 * F = ((3 - 1) / (3 + 1))^2 = 1/4, large enough that the answers below
 * lie well apart:
 *   - a slab at 1 bounce, where no light reflected inside it can come
 *     back out: each boundary passes 1 - F, so the panel is seen at
 *     (1 - F)^2 = 0.5625;
 *   - the same slab at 16 bounces, where the light reflected back and
 *     forth inside it comes out too: the geometric series
 *     (1 - F)^2 (1 + F^2 + F^4 + ...) = (1 - F) / (1 + F) = 0.6;
 *   - seen from inside a block of it, straight on: one boundary, and the
 *     radiance crowded by n^2 into the denser side, (1 - F) n^2 = 6.75;
 *   - from inside, at 60 degrees to the wall, beyond the critical angle
 *     asin(1/3) = 19.5 degrees: total internal reflection, nothing.
 * The BSDF itself reflects, from inside glass of index 1.5, the exact
 * Fresnel share at 30 degrees, and all of it beyond 41.8 degrees.
 * The labels, for one glass pane before a box: the pane's own class
 * shows the pane, and a class that is see_through shows the box, its
 * depth and normal. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "bsdf.h"
#include "render_harness.h"

enum { SIZE = 64 };

/* The panel, 40 m wide at z = -6, and the glass: a slab 0.5 m thick
 * across the view, or a block around the camera whose wall at z = -2 is
 * the first it meets at 60 degrees too (its sides are 20 m away). */
static const char panel_scene[] =
	"render: {resolution: [64, 64], subframes: 16, max_bounces: %d}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials:\n"
	"  glow: {diffuse: [0, 0, 0], emission: [1, 1, 1]}\n"
	"  glass: {diffuse: [1, 1, 1], transmission: 1, ior: 3}\n"
	"assets:\n"
	"  panel: {box: [40, 40, 0.1]}\n"
	"  glass: %s\n"
	"objects:\n"
	"  - {name: panel, asset: panel, material: glow, position: [0, 0, -6]}\n"
	"  - {name: glass, asset: glass, material: glass, position: %s}\n"
	"camera: {position: [0, 0, 0], look_at: [%s, 0, -1], fov_y: 4}\n";

/* The mean of the linear image's green channel. */
static double mean_green(const struct slot *slot)
{
	double sum = 0;
	for (size_t i = 0; i < (size_t)SIZE * SIZE; i++)
		sum += slot->rgb_linear[3 * i + 1];
	return sum / (SIZE * SIZE);
}

/* The panel's mean brightness through the glass. */
static double panel_through(int bounces, const char *glass_asset, const char *glass_at,
			    const char *look_x)
{
	char text[2048];
	struct plan *plan;
	struct slot slot;
	snprintf(text, sizeof text, panel_scene, bounces, glass_asset, glass_at, look_x);
	harness_render("glass.yaml", text, &plan, &slot);
	double mean = mean_green(&slot);
	slot_finish(&slot);
	plan_destroy(plan);
	return mean;
}

static const char slab[] = "{box: [6, 6, 0.5]}", slab_at[] = "[0, 0, -3]";
static const char block[] = "{box: [40, 4, 4]}", block_at[] = "[0, 0, 0]";
/* A ball and a tube around the camera, met from inside straight on. */
static const char ball[] = "{sphere: {radius: 2}}", tube[] = "{cylinder: {radius: 2, height: 4}}";

/* The panel seen through the asset `glass_asset` at `glass_at`, looking along
 * (look_x, 0, -1), within 1% of `expect` (0: exactly nothing). */
static void panel_seen_as(const char *what, int bounces, const char *glass_asset, const char *glass_at,
			  const char *look_x, double expect)
{
	double seen = panel_through(bounces, glass_asset, glass_at, look_x);
	printf("%s: %.5f, expected %.5f\n", what, seen, expect);
	assert_true(expect == 0.0 ? seen == 0.0 : fabs(seen - expect) < 0.01 * expect);
}

static void smooth_slab_transmits_one_minus_f_squared(void **state)
{
	(void)state;
	panel_seen_as("slab at 1 bounce, (1 - F)^2", 1, slab, slab_at, "0", 0.5625);
}

static void slab_with_its_inner_reflections_transmits_one_minus_f_over_one_plus_f(void **state)
{
	(void)state;
	panel_seen_as("slab at 16 bounces, (1 - F) / (1 + F)", 16, slab, slab_at, "0", 0.6);
}

static void inside_glass_the_panel_is_n_squared_brighter(void **state)
{
	(void)state;
	panel_seen_as("from inside, straight on, (1 - F) n^2", 0, block, block_at, "0", 6.75);
	/* Every shape's outside is where its normals point. */
	panel_seen_as("from inside a ball", 0, ball, block_at, "0", 6.75);
	panel_seen_as("from inside a tube", 0, tube, block_at, "0", 6.75);
}

static void beyond_the_critical_angle_no_light_leaves_the_glass(void **state)
{
	(void)state;
	/* look_at x = tan(60 degrees): the wall at z = -2 is met at 60
	 * degrees, give or take the field of view's 2 and a bit. */
	panel_seen_as("from inside, at 60 degrees", 0, block, block_at, "1.7320508", 0.0);
}

/* ---- The BSDF, from inside glass of index 1.5 ----------------------------- */

/* The share of N evenly spread choice numbers that reflect, for a view
 * direction at `degrees` to the normal, inside glass of index 1.5. */
static double reflected_share(double degrees)
{
	struct render_bsdf b = render_bsdf_make(v3(1, 1, 1), 0.0f, 0.0f, false);
	render_bsdf_transmit(&b, 1.0f, 1.5f, 0.0f, false);
	b.eta = 1.0f / 1.5f; /* leaving the glass */
	double a = degrees * M_PI / 180.0;
	vec3 n = v3(0, 0, 1), wo = v3((float)sin(a), 0, (float)cos(a));
	enum { N = 10000 };
	int reflected = 0;
	for (int i = 0; i < N; i++) {
		vec3 wi, weight;
		float pdf;
		assert_true(render_bsdf_sample(&b, n, wo, ((float)i + 0.5f) / N, 0.5f, 0.5f, &wi, &weight, &pdf));
		assert_true(pdf < 0.0f); /* a delta direction, counted whole */
		if (wi.z > 0.0f) {
			reflected++;
			assert_true(fabsf(weight.x - 1.0f) < 1e-6f);
		}
	}
	return (double)reflected / N;
}

/* Fresnel's equations for light from index n1 into n2 at angle i. */
static double fresnel(double n1, double n2, double i)
{
	double s = n1 / n2 * sin(i), ci = cos(i), ct = sqrt(1 - s * s);
	double rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct);
	double rp = (n1 * ct - n2 * ci) / (n1 * ct + n2 * ci);
	return 0.5 * (rs * rs + rp * rp);
}

static void inside_glass_reflects_the_fresnel_share_then_everything(void **state)
{
	(void)state;
	double at30 = reflected_share(30), expect = fresnel(1.5, 1.0, 30 * M_PI / 180);
	printf("reflected from inside at 30 degrees: %.4f, Fresnel %.4f\n", at30, expect);
	assert_true(fabs(at30 - expect) < 2e-4);
	assert_true(reflected_share(42) == 1.0);
	assert_true(reflected_share(75) == 1.0);
}

static void rough_glass_never_gains_light(void **state)
{
	(void)state;
	struct render_bsdf b = render_bsdf_make(v3(1, 1, 1), 0.5f, 0.0f, false);
	render_bsdf_transmit(&b, 1.0f, 1.5f, 0.5f, false);
	vec3 n = v3(0, 0, 1), wo = v3_norm(v3(0.5f, 0, 1));
	enum { N = 64 };
	double sum = 0;
	for (int i = 0; i < N; i++)
		for (int j = 0; j < N; j++)
			for (int k = 0; k < 4; k++) {
				vec3 wi, weight;
				float pdf;
				/* Weighted by 1 / eta^2 into the glass, which the
				 * light regains leaving it: count the light itself. */
				if (render_bsdf_sample(&b, n, wo, ((float)k + 0.5f) / 4, ((float)i + 0.5f) / N,
						       ((float)j + 0.5f) / N, &wi, &weight, &pdf))
					sum += weight.x * (wi.z < 0.0f ? 1.5 * 1.5 : 1.0);
			}
	double mean = sum / (4.0 * N * N);
	printf("rough glass keeps %.4f of the light\n", mean);
	assert_true(mean <= 1.0 + 1e-3 && mean > 0.85);
}

/* ---- Labels --------------------------------------------------------------- */

/* A glass pane 1 m before a box 3 m away, filling the view. */
static const char pane_scene[] =
	"render: {resolution: [64, 64], subframes: 1, max_bounces: 1}\n"
	"classes: {background: 0, unlabeled: 255, box: 1, window: {id: 2, see_through: %s}}\n"
	"materials: {glass: {diffuse: [1, 1, 1], transmission: 1, thin_walled: true}}\n"
	"assets: {box: {box: [8, 8, 1], class: box}, pane: {box: [8, 8, 0.01], class: window}}\n"
	"objects:\n"
	"  - {name: box, asset: box, position: [0, 0, -3.5]}\n"
	"  - {name: pane, asset: pane, material: glass, position: [0, 0, -1]}\n"
	"lights: [{dome: {radiance: 1}}]\n"
	"camera: {position: [0, 0, 0], look_at: [0, 0, -1], fov_y: 30}\n";

static void render_pane(const char *see_through, struct plan **plan, struct slot *slot)
{
	char text[2048];
	snprintf(text, sizeof text, pane_scene, see_through);
	harness_render("pane.yaml", text, plan, slot);
}

static void glass_is_labelled_as_itself_by_default(void **state)
{
	(void)state;
	struct plan *plan;
	struct slot slot;
	render_pane("false", &plan, &slot);
	for (size_t i = 0; i < (size_t)SIZE * SIZE; i++) {
		assert_int_equal(slot.semantic[i], 2);
		assert_int_equal(slot.instance[i], 2);
	}
	size_t centre = (size_t)(SIZE / 2) * SIZE + SIZE / 2;
	assert_true(fabsf(slot.depth[centre] - 0.995f) < 1e-4f); /* the pane's near face */
	slot_finish(&slot);
	plan_destroy(plan);
}

static void a_see_through_class_shows_what_lies_behind(void **state)
{
	(void)state;
	struct plan *plan;
	struct slot slot;
	render_pane("true", &plan, &slot);
	for (size_t i = 0; i < (size_t)SIZE * SIZE; i++) {
		assert_int_equal(slot.semantic[i], 1);
		assert_int_equal(slot.instance[i], 1);
		assert_true(slot.normal[3 * i + 2] > 0.999f); /* the box's face, towards the camera */
	}
	size_t centre = (size_t)(SIZE / 2) * SIZE + SIZE / 2;
	assert_true(fabsf(slot.depth[centre] - 3.0f) < 1e-4f);
	/* The colour meets the glass either way: the same bytes. */
	struct plan *own_plan;
	struct slot own;
	render_pane("false", &own_plan, &own);
	assert_memory_equal(slot.rgb_linear, own.rgb_linear, sizeof(float) * 3 * SIZE * SIZE);
	slot_finish(&own);
	plan_destroy(own_plan);
	slot_finish(&slot);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(smooth_slab_transmits_one_minus_f_squared),
		cmocka_unit_test(slab_with_its_inner_reflections_transmits_one_minus_f_over_one_plus_f),
		cmocka_unit_test(inside_glass_the_panel_is_n_squared_brighter),
		cmocka_unit_test(beyond_the_critical_angle_no_light_leaves_the_glass),
		cmocka_unit_test(inside_glass_reflects_the_fresnel_share_then_everything),
		cmocka_unit_test(rough_glass_never_gains_light),
		cmocka_unit_test(glass_is_labelled_as_itself_by_default),
		cmocka_unit_test(a_see_through_class_shows_what_lies_behind),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
