/* test_distributions.c: every distribution of the scene language, drawn
 * 100 000 times through the real compiler and the real sampler.
 *
 * Each test compiles a small scene with dsl_compile_string, samples frames
 * 0..N-1 with sample_frame, and reads the value back from the frame (a
 * light's power, an object's position, how many props, which asset). The
 * observed mean, spread, bounds and frequencies are compared with the
 * law's definition, within 5 standard errors: a correct sampler fails
 * about once in 3.5 million runs, a wrong formula fails every time.
 *
 * Last, stream independence: adding a randomized light to the office scene
 * leaves the camera and every object of every frame as it was. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "dsl.h"
#include "compile_text.h"
#include "frame.h"
#include "sample.h"

enum { N = 100000 };

#define BASE                                                                                  \
	"classes: {background: 0, prop: 1, unlabeled: 255}\n"                                 \
	"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"                                 \
	"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"                                     \
	"assets: {cube: {box: [0.1, 0.1, 0.1]}, ball: {sphere: {radius: 0.05}},\n"            \
	"         can: {cylinder: {radius: 0.05, height: 0.1}}}\n"

/* Running moments of a sample. */
struct stats {
	double n, sum, sum2, min, max;
};

static void add(struct stats *s, double x)
{
	if (s->n == 0)
		s->min = s->max = x;
	s->n++, s->sum += x, s->sum2 += x * x;
	s->min = x < s->min ? x : s->min;
	s->max = x > s->max ? x : s->max;
}

static double mean(const struct stats *s) { return s->sum / s->n; }
static double sd(const struct stats *s) { return sqrt(s->sum2 / s->n - mean(s) * mean(s)); }

/* Mean within 5 standard errors of `mu`, deviation within 2% of `sigma`
 * (the standard error of a sample deviation is sigma / sqrt(2N): 0.22%). */
static void assert_moments(const struct stats *s, double mu, double sigma)
{
	double se = sigma / sqrt(s->n);
	if (fabs(mean(s) - mu) > 5 * se)
		fail_msg("mean %g, expected %g (+- %g)", mean(s), mu, 5 * se);
	if (fabs(sd(s) - sigma) > 0.02 * sigma)
		fail_msg("standard deviation %g, expected %g", sd(s), sigma);
}

/* An observed share within 5 standard errors of p. */
static void assert_share(double count, double n, double p, const char *what)
{
	double se = sqrt(p * (1 - p) / n);
	if (fabs(count / n - p) > 5 * se)
		fail_msg("%s: share %g, expected %g (+- %g)", what, count / n, p, 5 * se);
}

/* A scene whose one sphere light has `power` as written. */
static struct plan *power_scene(const char *power)
{
	char text[4096];
	snprintf(text, sizeof text, BASE "lights:\n  - sphere: {position: [0, 2, 0], radius: 0.1, power: %s}\n",
		 power);
	return compile(text);
}

/* N draws of the light's power, by the call sample_frame makes for it
 * (sample_frame would also turn each temperature into a colour, which
 * costs a hundred times more than the draw). One full frame checks that
 * the two agree. */
static struct stats draw_power(const char *power, double *values)
{
	struct plan *plan = power_scene(power);
	struct frame frame;
	struct stats s = {0};
	assert_true(frame_init(&frame, plan));
	sample_frame(plan, 11, 17, &frame);
	assert_true(frame.sphere_lights[0].power == sample_dist(&plan->sphere_lights[0].power, 11, 17, 0).x);
	for (int i = 0; i < N; i++) {
		double x = sample_dist(&plan->sphere_lights[0].power, 11, i, 0).x;
		add(&s, x);
		if (values)
			values[i] = x;
	}
	frame_finish(&frame);
	plan_destroy(plan);
	return s;
}

/* ---- Continuous laws ---------------------------------------------------- */

static void uniform_has_its_mean_spread_and_bounds(void **state)
{
	(void)state;
	struct stats s = draw_power("{uniform: [2, 5]}", NULL);
	assert_moments(&s, 3.5, 3 / sqrt(12));
	assert_true(s.min >= 2 && s.max < 5);
	assert_true(s.min < 2.001 && s.max > 4.999);
}

static void uniform_vector_has_independent_uniform_components(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "objects:\n  - {name: probe, asset: cube, material: grey,\n"
				   "     position: {uniform: [[-1, 0, 10], [1, 4, 11]]}}\n");
	struct frame frame;
	struct stats x = {0}, y = {0}, z = {0};
	double xy = 0;
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < N; i++) {
		sample_frame(plan, 3, i, &frame);
		const xform *t = &frame.instances[0].to_world;
		add(&x, t->m[0][3]), add(&y, t->m[1][3]), add(&z, t->m[2][3]);
		xy += t->m[0][3] * (t->m[1][3] - 2);
	}
	assert_moments(&x, 0, 2 / sqrt(12));
	assert_moments(&y, 2, 4 / sqrt(12));
	assert_moments(&z, 10.5, 1 / sqrt(12));
	assert_true(x.min >= -1 && x.max < 1 && y.min >= 0 && y.max < 4 && z.min >= 10 && z.max < 11);
	/* Components are independent: their correlation is near 0. */
	double corr = xy / N / (sd(&x) * sd(&y));
	assert_true(fabs(corr) < 5 / sqrt((double)N));
	frame_finish(&frame);
	plan_destroy(plan);
}

static void normal_has_its_moments_and_sigma_shares(void **state)
{
	(void)state;
	double *values = malloc(N * sizeof(double));
	struct stats s = draw_power("{normal: {mean: 100, std: 10}}", values);
	assert_moments(&s, 100, 10);
	int within1 = 0, within2 = 0;
	for (int i = 0; i < N; i++)
		within1 += fabs(values[i] - 100) < 10, within2 += fabs(values[i] - 100) < 20;
	assert_share(within1, N, 0.682689, "within 1 sd");
	assert_share(within2, N, 0.954500, "within 2 sd");
	free(values);
}

static void clamped_normal_piles_its_tails_on_the_bounds(void **state)
{
	(void)state;
	double *values = malloc(N * sizeof(double));
	struct stats s = draw_power("{normal: {mean: 100, std: 10, clamp: [90, 120]}}", values);
	assert_true(s.min == 90 && s.max == 120);
	int low = 0, high = 0;
	for (int i = 0; i < N; i++)
		low += values[i] == 90, high += values[i] == 120;
	assert_share(low, N, 0.158655, "clamped to the minimum");  /* P(Z < -1) */
	assert_share(high, N, 0.022750, "clamped to the maximum"); /* P(Z > 2) */
	free(values);
}

/* Without a clamp a normal stays in the key's own range (power >= 0). */
static void unclamped_normal_stays_in_the_keys_range(void **state)
{
	(void)state;
	struct stats s = draw_power("{normal: {mean: 1, std: 2}}", NULL);
	assert_true(s.min == 0);
}

static void log_uniform_is_uniform_in_the_logarithm(void **state)
{
	(void)state;
	double *values = malloc(N * sizeof(double));
	struct stats s = draw_power("{log_uniform: [10, 1000]}", values);
	assert_true(s.min >= 10 && s.max <= 1000);
	struct stats decades = {0};
	int below100 = 0;
	for (int i = 0; i < N; i++)
		add(&decades, log10(values[i])), below100 += values[i] < 100;
	assert_moments(&decades, 2, 2 / sqrt(12)); /* log10 is uniform on [1, 3] */
	assert_share(below100, N, 0.5, "below the geometric middle");
	/* Its mean is (b - a) / ln(b / a). */
	assert_moments(&s, 990 / log(100), sd(&s));
	free(values);
}

/* ---- Discrete laws ------------------------------------------------------ */

static void weighted_choice_follows_its_weights(void **state)
{
	(void)state;
	double *values = malloc(N * sizeof(double));
	draw_power("{choice: [10, 20, 30], weights: [1, 2, 7]}", values);
	int counts[3] = {0};
	for (int i = 0; i < N; i++) {
		int k = (int)lround(values[i] / 10) - 1;
		assert_true(k >= 0 && k < 3 && values[i] == 10.0 * (k + 1));
		counts[k]++;
	}
	assert_share(counts[0], N, 0.1, "10");
	assert_share(counts[1], N, 0.2, "20");
	assert_share(counts[2], N, 0.7, "30");
	free(values);
}

static void unweighted_choice_is_equal(void **state)
{
	(void)state;
	double *values = malloc(N * sizeof(double));
	draw_power("{choice: [1, 2, 3, 4]}", values);
	int counts[4] = {0};
	for (int i = 0; i < N; i++)
		counts[(int)values[i] - 1]++;
	for (int k = 0; k < 4; k++)
		assert_share(counts[k], N, 0.25, "equal choice");
	free(values);
}

static void uniform_int_draws_each_count_equally(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "scatter:\n  - {name: props, assets: [cube], material: grey,\n"
				   "     count: {uniform_int: [3, 12]}, onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}\n");
	struct frame frame;
	int counts[16] = {0};
	struct stats s = {0};
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < N; i++) {
		sample_frame(plan, 5, i, &frame);
		assert_true(frame.instance_count >= 3 && frame.instance_count <= 12);
		counts[frame.instance_count]++;
		add(&s, frame.instance_count);
	}
	for (int k = 3; k <= 12; k++)
		assert_share(counts[k], N, 0.1, "uniform_int value");
	assert_moments(&s, 7.5, sqrt((100 - 1) / 12.0)); /* (n^2 - 1) / 12 for n values */
	frame_finish(&frame);
	plan_destroy(plan);
}

static void asset_choice_follows_its_weights(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "scatter:\n  - {name: props, material: grey, count: 1,\n"
				   "     assets: {choice: [cube, ball, can], weights: [0.5, 0.3, 0.2]},\n"
				   "     onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}\n"
				   "objects:\n  - {name: table, material: grey, asset: {choice: [ball, can], weights: [3, 1]}}\n");
	struct frame frame;
	int scattered[3] = {0}, tables[3] = {0};
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < N; i++) {
		sample_frame(plan, 9, i, &frame);
		assert_int_equal(frame.instance_count, 2);
		tables[frame.instances[0].asset]++;
		scattered[frame.instances[1].asset]++;
	}
	assert_share(scattered[0], N, 0.5, "cube");
	assert_share(scattered[1], N, 0.3, "ball");
	assert_share(scattered[2], N, 0.2, "can");
	assert_int_equal(tables[0], 0);
	assert_share(tables[1], N, 0.75, "ball table");
	frame_finish(&frame);
	plan_destroy(plan);
}

/* A material chosen per instance; a class from the asset when the object
 * or group gives none. */
static void material_is_drawn_per_instance_and_class_from_asset(void **state)
{
	(void)state;
	struct plan *plan = compile("classes: {background: 0, prop: 1, mug: 2, unlabeled: 255}\n"
		"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"materials: {red: {diffuse: [1, 0, 0]}, blue: {diffuse: [0, 0, 1]}}\n"
		"assets: {cup: {cylinder: {radius: 0.05, height: 0.1}, class: mug}, cube: {box: [0.1, 0.1, 0.1]}}\n"
		"objects:\n  - {name: a, asset: cup, material: {choice: [red, blue], weights: [1, 3]}}\n"
		"  - {name: b, asset: cup, material: red, class: prop}\n"
		"scatter:\n  - {name: s, assets: [cup, cube], count: 4, material: {choice: [red, blue]},\n"
		"     onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}\n");
	struct frame frame;
	int blue_objects = 0, blue_items = 0, items = 0;
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < N / 10; i++) {
		sample_frame(plan, 4, i, &frame);
		blue_objects += frame.instances[0].material == 1;
		assert_true(frame.instances[0].albedo.z == (frame.instances[0].material == 1 ? 1.0f : 0.0f));
		assert_int_equal(frame.instances[0].class_id, 2); /* the asset's */
		assert_int_equal(frame.instances[1].class_id, 1); /* its own */
		for (int k = 2; k < frame.instance_count; k++, items++) {
			blue_items += frame.instances[k].material == 1;
			assert_int_equal(frame.instances[k].class_id, frame.instances[k].asset == 0 ? 2 : 0);
		}
	}
	assert_share(blue_objects, N / 10, 0.75, "blue object");
	assert_share(blue_items, items, 0.5, "blue item");
	frame_finish(&frame);
	plan_destroy(plan);
}

static void presence_follows_probability_independently(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "objects:\n  - {name: router, asset: cube, material: grey, probability: 0.3}\n"
				   "scatter:\n  - {name: props, assets: [ball], material: grey, count: 2, probability: 0.25,\n"
				   "     onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}\n");
	struct frame frame;
	int routers = 0, groups = 0, both = 0;
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < N; i++) {
		sample_frame(plan, 1, i, &frame);
		bool router = false, group = false;
		for (int k = 0; k < frame.instance_count; k++)
			router |= strcmp(frame.instances[k].name, "router") == 0,
			group |= strcmp(frame.instances[k].name, "props") == 0;
		routers += router, groups += group, both += router && group;
	}
	assert_share(routers, N, 0.3, "object present");
	assert_share(groups, N, 0.25, "group present");
	assert_share(both, N, 0.075, "both present (independent)");
	frame_finish(&frame);
	plan_destroy(plan);
}

/* ---- Camera ------------------------------------------------------------- */

static struct plan *camera_scene(const char *camera)
{
	char text[2048];
	snprintf(text, sizeof text, "classes: {background: 0, unlabeled: 255}\ncamera: %s\n", camera);
	return compile(text);
}

/* An orbit: every position at a drawn distance and elevation from the
 * target, looking at it; azimuths cover the whole circle evenly. */
static void orbit_keeps_distance_elevation_and_aim(void **state)
{
	(void)state;
	struct plan *plan = camera_scene("{fov_y: 50, orbit: {target: [1, 0.5, -1], azimuth: {uniform: [0, 360]}, "
					 "elevation: {uniform: [10, 40]}, distance: {uniform: [2, 3]}}}");
	struct frame frame;
	struct stats d = {0}, el = {0};
	int quadrant[4] = {0};
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < N; i++) {
		sample_frame(plan, 2, i, &frame);
		vec3 off = v3_sub(frame.camera.position, v3(1, 0.5f, -1));
		add(&d, v3_len(off));
		add(&el, asin(off.y / v3_len(off)) * 180 / M_PI);
		double az = atan2(off.x, off.z) * 180 / M_PI;
		quadrant[(int)floor((az < 0 ? az + 360 : az) / 90) & 3]++;
		assert_true(frame.camera.look_at.x == 1 && frame.camera.look_at.y == 0.5f);
	}
	assert_true(d.min >= 2 - 1e-4 && d.max <= 3 + 1e-4);
	assert_moments(&d, 2.5, 1 / sqrt(12));
	assert_true(el.min >= 10 - 1e-3 && el.max <= 40 + 1e-3);
	assert_moments(&el, 25, 30 / sqrt(12));
	for (int q = 0; q < 4; q++)
		assert_share(quadrant[q], N, 0.25, "azimuth quadrant");
	frame_finish(&frame);
	plan_destroy(plan);
}

/* A 50 mm lens on a 24 mm sensor sees 2 atan(12 / 50) = 26.99 degrees;
 * a roll of 90 degrees turns the image's right into its old up. */
static void focal_length_sets_the_fov_and_roll_turns_the_image(void **state)
{
	(void)state;
	struct plan *level = camera_scene("{focal_length: 50, position: [0, 1, 3], look_at: [0, 1, 0]}");
	struct plan *rolled = camera_scene("{focal_length: 50, position: [0, 1, 3], look_at: [0, 1, 0], roll: 90}");
	struct frame a, b;
	assert_true(frame_init(&a, level) && frame_init(&b, rolled));
	sample_frame(level, 0, 0, &a);
	sample_frame(rolled, 0, 0, &b);
	assert_true(fabs(a.camera.fov_y_deg - 2 * atan(12.0 / 50) * 180 / M_PI) < 1e-4);
	assert_true(fabs(a.camera.fy - 0.5 * a.camera.height * 50 / 12) < 1e-3 * a.camera.fy); /* f / pixel pitch */
	assert_true(v3_len(v3_sub(b.camera.right, a.camera.true_up)) < 1e-5f);
	assert_true(v3_len(v3_sub(b.camera.true_up, v3_scale(a.camera.right, -1))) < 1e-5f);
	assert_memory_equal(&a.camera.back, &b.camera.back, sizeof(vec3));
	frame_finish(&a);
	frame_finish(&b);
	plan_destroy(level);
	plan_destroy(rolled);
}

/* ---- Stream independence ------------------------------------------------ */

static char *read_text(const char *path)
{
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	char *text = calloc(1, 1 << 20);
	size_t n = fread(text, 1, (1 << 20) - 1, f);
	fclose(f);
	text[n] = '\0';
	return text;
}

static void new_light_leaves_the_rest(void **state)
{
	(void)state;
	char *office = read_text("examples/office/scene.yaml");
	char *extended = malloc(strlen(office) + 512);
	/* The office scene ends with its camera; lights come before it. */
	char *camera = strstr(office, "\ncamera:");
	assert_non_null(camera);
	sprintf(extended, "%.*s\n  - sphere: {position: {uniform: [[-1, 2, -1], [1, 2.5, 1]]}, radius: 0.05, "
		"power: {log_uniform: [5, 50]}, temperature: {normal: {mean: 4000, std: 500}}}\n%s",
		(int)(camera - office), office, camera);
	struct plan *a = compile(office), *b = compile(extended);
	assert_int_equal(b->sphere_light_count, a->sphere_light_count + 1);
	struct frame fa, fb;
	assert_true(frame_init(&fa, a) && frame_init(&fb, b));
	for (int i = 0; i < 1000; i++) {
		sample_frame(a, 0, i, &fa);
		sample_frame(b, 0, i, &fb);
		assert_memory_equal(&fa.camera, &fb.camera, sizeof fa.camera);
		assert_memory_equal(&fa.sphere_lights[0], &fb.sphere_lights[0], sizeof fa.sphere_lights[0]);
		assert_int_equal(fa.instance_count, fb.instance_count);
		for (int k = 0; k < fa.instance_count; k++) {
			const struct frame_instance *x = &fa.instances[k], *y = &fb.instances[k];
			assert_int_equal(x->asset, y->asset);
			assert_string_equal(x->name, y->name);
			assert_memory_equal(&x->to_world, &y->to_world, sizeof x->to_world);
			assert_memory_equal(&x->albedo, &y->albedo, sizeof x->albedo);
		}
	}
	frame_finish(&fa);
	frame_finish(&fb);
	plan_destroy(a);
	plan_destroy(b);
	free(office);
	free(extended);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(uniform_has_its_mean_spread_and_bounds),
		cmocka_unit_test(uniform_vector_has_independent_uniform_components),
		cmocka_unit_test(normal_has_its_moments_and_sigma_shares),
		cmocka_unit_test(clamped_normal_piles_its_tails_on_the_bounds),
		cmocka_unit_test(unclamped_normal_stays_in_the_keys_range),
		cmocka_unit_test(log_uniform_is_uniform_in_the_logarithm),
		cmocka_unit_test(weighted_choice_follows_its_weights),
		cmocka_unit_test(unweighted_choice_is_equal),
		cmocka_unit_test(uniform_int_draws_each_count_equally),
		cmocka_unit_test(asset_choice_follows_its_weights),
		cmocka_unit_test(material_is_drawn_per_instance_and_class_from_asset),
		cmocka_unit_test(presence_follows_probability_independently),
		cmocka_unit_test(orbit_keeps_distance_elevation_and_aim),
		cmocka_unit_test(focal_length_sets_the_fov_and_roll_turns_the_image),
		cmocka_unit_test(new_light_leaves_the_rest),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
