/* test_sensor.c: the sensor model (src/render/sensor.c) against its own
 * formulas, on the flattest image there is.
 *
 * The camera sees nothing but a constant dome of radiance 0.25, so every
 * pixel of the ideal linear image is 0.25 exactly, and every difference
 * from it is the sensor's. With E photoelectrons to a linear 1 at the
 * frame's ISO, a pixel's value is (Poisson(0.25 E) + read noise) / E:
 *   - without a sensor section the image is 0.25 exactly;
 *   - many photons: mean 0.25 within 4 standard errors, variance
 *     0.25 / E + (read_noise / E)^2 within 6 of its standard errors;
 *   - few photons (E = 10, no read noise): the values are counts over E,
 *     and the share of black pixels is Poisson's e^-2.5;
 *   - vignetting takes 0.25 V (r / R)^2 off, pixel by pixel, r from the
 *     principal point and R half the diagonal (the noise made negligible
 *     with 10^9 electrons);
 *   - white balance multiplies each channel by its own gain;
 *   - the noise is the same bytes with 1 thread and with 2. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "diag.h"
#include "dsl.h"
#include "plan.h"
#include "render.h"
#include "sample.h"
#include "slot.h"

#define FLAT 0.25

static const char flat_scene[] =
	"render: {resolution: [64, 64], subframes: 1, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"lights: [{dome: {radiance: 0.25}}]\n"
	/* Embree needs something to build; this sits behind the camera. */
	"assets: {pebble: {box: [0.1, 0.1, 0.1]}}\n"
	"objects: [{name: pebble, asset: pebble, position: [0, 0, 10]}]\n"
	"camera: {position: [0, 0, 0], look_at: [0, 0, -1], fov_y: 60}\n"
	"%s\n";

struct render {
	struct plan *plan;
	struct slot slot;
};

/* Frame 0 of the flat scene with `sensor` (a section, or "") on `threads`. */
static struct render render_flat(const char *sensor, int threads)
{
	char text[2048];
	snprintf(text, sizeof text, flat_scene, sensor);
	struct diag diag;
	diag_init_stderr(&diag);
	struct render r;
	r.plan = dsl_compile_string("sensor.yaml", text, strlen(text), &diag);
	assert_non_null(r.plan);
	char err[256] = "";
	struct render_scene *scene = render_scene_create(r.plan, threads, err, sizeof err);
	if (!scene)
		fail_msg("%s", err);
	assert_true(slot_init(&r.slot, r.plan));
	sample_frame(r.plan, 7, 0, &r.slot.frame);
	assert_true(render_slot(scene, r.plan, &r.slot, err, sizeof err));
	render_scene_destroy(scene);
	return r;
}

static void finish(struct render *r)
{
	slot_finish(&r->slot);
	plan_destroy(r->plan);
}

static size_t values(const struct render *r)
{
	return 3 * (size_t)r->slot.width * (size_t)r->slot.height;
}

/* Mean and variance of every value of every channel. */
static void moments(const struct render *r, double *mean, double *variance)
{
	size_t n = values(r);
	double sum = 0, sum2 = 0;
	for (size_t i = 0; i < n; i++)
		sum += r->slot.rgb_linear[i];
	*mean = sum / (double)n;
	for (size_t i = 0; i < n; i++) {
		double d = r->slot.rgb_linear[i] - *mean;
		sum2 += d * d;
	}
	*variance = sum2 / (double)(n - 1);
}

static void without_a_sensor_the_image_is_the_light_itself(void **state)
{
	(void)state;
	struct render r = render_flat("", 2);
	assert_false(r.slot.frame.sensor.enabled);
	for (size_t i = 0; i < values(&r); i++)
		assert_true(r.slot.rgb_linear[i] == (float)FLAT);
	finish(&r);
}

static void many_photons_give_the_mean_and_variance_of_the_model(void **state)
{
	(void)state;
	/* E = 10000 * 100 / 400 = 2500 electrons to a linear 1. */
	struct render r = render_flat("sensor: {iso: 400, electrons: 10000, read_noise: 30}", 2);
	double e = 2500.0, want_var = FLAT / e + (30.0 / e) * (30.0 / e), mean, var;
	moments(&r, &mean, &var);
	double n = (double)values(&r), mean_se = sqrt(want_var / n), var_se = want_var * sqrt(2.0 / (n - 1));
	printf("mean %.6f (model %.6f, se %.2g), variance %.4g (model %.4g, se %.2g)\n", mean, FLAT,
	       mean_se, var, want_var, var_se);
	assert_true(fabs(mean - FLAT) < 4 * mean_se);
	assert_true(fabs(var - want_var) < 6 * var_se);
	finish(&r);
}

static void few_photons_follow_poissons_law(void **state)
{
	(void)state;
	/* E = 10: the counts have mean 2.5, and none is negative. */
	struct render r = render_flat("sensor: {electrons: 10, read_noise: 0}", 2);
	size_t n = values(&r), black = 0;
	for (size_t i = 0; i < n; i++) {
		double count = r.slot.rgb_linear[i] * 10.0;
		assert_true(fabs(count - round(count)) < 1e-4 && count >= 0);
		black += count < 0.5;
	}
	double mean, var, share = (double)black / (double)n, want = exp(-2.5);
	moments(&r, &mean, &var);
	double share_se = sqrt(want * (1 - want) / (double)n);
	printf("black %.4f (Poisson %.4f, se %.2g), mean %.4f, variance %.4f (Poisson 0.025)\n", share,
	       want, share_se, mean, var);
	assert_true(fabs(share - want) < 4 * share_se);
	assert_true(fabs(mean - FLAT) < 4 * sqrt(0.025 / (double)n));
	/* The sample variance's standard error, with Poisson's excess
	 * kurtosis 1 / 2.5 beside the Gaussian's 2. */
	assert_true(fabs(var - 0.025) < 6 * 0.025 * sqrt(2.4 / (double)n));
	finish(&r);
}

/* Noise far below the tolerances: 2.5e8 electrons a pixel. */
#define NOISELESS "electrons: 1e9, read_noise: 0"

static void vignetting_falls_off_with_the_square_of_the_radius(void **state)
{
	(void)state;
	struct render r = render_flat("sensor: {" NOISELESS ", vignetting: 0.4}", 2);
	int w = r.slot.width, h = r.slot.height;
	double half_diagonal2 = 0.25 * (w * w + h * h);
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			double dx = x + 0.5 - w / 2.0, dy = y + 0.5 - h / 2.0;
			double want = FLAT * (1 - 0.4 * (dx * dx + dy * dy) / half_diagonal2);
			for (int c = 0; c < 3; c++) {
				double got = r.slot.rgb_linear[3 * (y * w + x) + c];
				if (fabs(got - want) > 2e-4)
					fail_msg("pixel (%d, %d): %.6f, the falloff gives %.6f", x, y, got, want);
			}
		}
	finish(&r);
}

static void white_balance_multiplies_each_channel_by_its_gain(void **state)
{
	(void)state;
	struct render r = render_flat("sensor: {" NOISELESS ", white_balance: [0.8, 1, 1.25]}", 2);
	const double gain[3] = {0.8, 1, 1.25};
	for (size_t i = 0; i < values(&r); i++)
		if (fabs(r.slot.rgb_linear[i] - FLAT * gain[i % 3]) > 2e-4)
			fail_msg("value %zu: %.6f, the gain gives %.6f", i, r.slot.rgb_linear[i], FLAT * gain[i % 3]);
	finish(&r);
}

static void noise_is_the_same_with_one_thread_or_two(void **state)
{
	(void)state;
	const char *sensor = "sensor: {iso: 1600, vignetting: 0.3, white_balance: [0.9, 1, 1.1]}";
	struct render one = render_flat(sensor, 1), two = render_flat(sensor, 2);
	assert_memory_equal(one.slot.rgb_linear, two.slot.rgb_linear, values(&one) * sizeof(float));
	assert_memory_equal(one.slot.rgb, two.slot.rgb, values(&one));
	finish(&one);
	finish(&two);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(without_a_sensor_the_image_is_the_light_itself),
		cmocka_unit_test(many_photons_give_the_mean_and_variance_of_the_model),
		cmocka_unit_test(few_photons_follow_poissons_law),
		cmocka_unit_test(vignetting_falls_off_with_the_square_of_the_radius),
		cmocka_unit_test(white_balance_multiplies_each_channel_by_its_gain),
		cmocka_unit_test(noise_is_the_same_with_one_thread_or_two),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
