/* test_emitters.c: glowing surfaces sampled as a light keep the picture
 * and take away its noise.
 *
 * A room lit only by glowing surfaces is rendered frame after frame
 * (each frame index draws new random numbers over the same layout), once
 * with the glowing surfaces sampled as a light (the default) and once
 * left to the bounces that happen to hit them
 * (render_scene_sample_emitters(false)), which is how the renderer found
 * them before it sampled them. Over the frames, each pixel's mean and
 * variance are measured:
 *   - the two means agree within four standard errors, channel by
 *     channel: sampling the light changes the estimator, not what it
 *     estimates;
 *   - under a glowing ceiling panel the variance per pixel falls by at
 *     least half at equal subframes;
 *   - a room lit by a glowing ball and a glowing cylinder, whose sphere
 *     and triangles are pieces of different kinds (emitters.c), keeps
 *     its mean too, with at most three quarters of the variance: a
 *     sphere is sampled over its whole area, half of it out of sight,
 *     and the camera sees both lights directly, which no strategy
 *     changes;
 *   - a black glowing ball over a grey floor, seen from below it, lights
 *     the floor by the closed form a L R^2 h / D^3 (the irradiance of a
 *     sphere of radiance L, exact while it is wholly above the horizon),
 *     within 1%: the light samples alone are right, not only the same
 *     as the bounces. */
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
#include "render_knobs.h"
#include "sample.h"
#include "slot.h"

enum { FRAMES = 64 };

/* A floor and walls lit by a glowing ceiling panel, nothing else. */
static const char panel_scene[] =
	"render: {resolution: [32, 32], subframes: 4, max_bounces: 3}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {wall: {diffuse: [0.6, 0.6, 0.6]},\n"
	"            glow: {diffuse: [0.1, 0.1, 0.1], emission: [6, 5, 4]}}\n"
	"assets: {floor: {box: [4, 0.1, 4]}, wall: {box: [0.1, 3, 4]}, panel: {box: [0.8, 0.02, 0.8]}}\n"
	"objects: [{name: floor, asset: floor, material: wall},\n"
	"          {name: left, asset: wall, material: wall, position: [-2, 1.5, 0]},\n"
	"          {name: right, asset: wall, material: wall, position: [2, 1.5, 0]},\n"
	"          {name: panel, asset: panel, material: glow, position: [0, 2.5, 0]}]\n"
	"camera: {position: [0, 1.2, 3.5], look_at: [0, 0.5, 0], fov_y: 60}\n";

/* The same room lit by a glowing ball (an analytic sphere) and a glowing
 * cylinder (triangles) of different colours. */
static const char shapes_scene[] =
	"render: {resolution: [32, 32], subframes: 4, max_bounces: 3}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {wall: {diffuse: [0.6, 0.6, 0.6]},\n"
	"            warm: {diffuse: [0.2, 0.2, 0.2], emission: [8, 3, 1]},\n"
	"            cold: {diffuse: [0.2, 0.2, 0.2], emission: [1, 3, 8]}}\n"
	"assets: {floor: {box: [4, 0.1, 4]}, wall: {box: [0.1, 3, 4]},\n"
	"         ball: {sphere: {radius: 0.2}}, tube: {cylinder: {radius: 0.1, height: 0.6}}}\n"
	"objects: [{name: floor, asset: floor, material: wall},\n"
	"          {name: left, asset: wall, material: wall, position: [-2, 1.5, 0]},\n"
	"          {name: ball, asset: ball, material: warm, position: [-0.6, 1.6, -0.5]},\n"
	"          {name: tube, asset: tube, material: cold, position: [0.7, 1.2, -0.3], rotation: [0, 0, 30]}]\n"
	"camera: {position: [0, 1.2, 3.5], look_at: [0, 0.5, 0], fov_y: 60}\n";

/* A black ball of radius 0.2 glowing with radiance 1, its centre 1 m
 * above a floor of albedo 0.5, and a camera between them looking down
 * through a 2-degree field at the floor point below the centre. */
static const char ball_over_floor[] =
	"render: {resolution: [16, 16], subframes: 16, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {grey: {diffuse: [0.5, 0.5, 0.5]},\n"
	"            glow: {diffuse: [0, 0, 0], emission: [1, 1, 1]}}\n"
	"assets: {floor: {box: [40, 0.01, 40]}, ball: {sphere: {radius: 0.2}}}\n"
	"objects: [{name: floor, asset: floor, material: grey, position: [0, -0.005, 0]},\n"
	"          {name: ball, asset: ball, material: glow, position: [0, 1, 0]}]\n"
	"camera: {position: [0, 0.5, 0.0001], look_at: [0, 0, 0], fov_y: 2}\n";

/* Per channel: the mean over all pixels and frames, the standard error
 * of that mean, and the variance of one frame's pixel about its own
 * pixel's mean, averaged over the pixels. */
struct estimate {
	double mean[3], standard_error[3], pixel_variance[3];
};

static struct estimate render_frames(const char *text, bool sample_emitters)
{
	struct diag diag;
	diag_init_stderr(&diag);
	struct plan *plan = dsl_compile_string("emitters.yaml", text, strlen(text), &diag);
	assert_non_null(plan);
	char err[256] = "";
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	render_scene_sample_emitters(scene, sample_emitters);
	struct slot slot;
	assert_true(slot_init(&slot, plan));
	size_t values = 3 * (size_t)plan->render.width * (size_t)plan->render.height;
	double *sum = calloc(values, sizeof *sum), *sum2 = calloc(values, sizeof *sum2);
	assert_non_null(sum);
	assert_non_null(sum2);
	for (int f = 0; f < FRAMES; f++) {
		sample_frame(plan, 0, f, &slot.frame);
		assert_true(render_slot(scene, plan, &slot, err, sizeof err));
		for (size_t i = 0; i < values; i++)
			sum[i] += slot.rgb_linear[i], sum2[i] += (double)slot.rgb_linear[i] * slot.rgb_linear[i];
	}
	struct estimate e = {0};
	size_t pixels = values / 3;
	for (size_t i = 0; i < values; i++) {
		double mean = sum[i] / FRAMES, variance = (sum2[i] / FRAMES - mean * mean) * FRAMES / (FRAMES - 1);
		e.mean[i % 3] += mean / (double)pixels;
		e.pixel_variance[i % 3] += variance / (double)pixels;
	}
	/* Pixels are independent of each other, frames of each other. */
	for (int c = 0; c < 3; c++)
		e.standard_error[c] = sqrt(e.pixel_variance[c] / (double)(FRAMES * pixels));
	free(sum);
	free(sum2);
	slot_finish(&slot);
	render_scene_destroy(scene);
	plan_destroy(plan);
	return e;
}

/* The two ways agree in the mean, and sampling has at most `most` of
 * the bounces' variance in every channel. */
static void sampled_agrees_and_has_less_noise(const char *text, double most)
{
	struct estimate sampled = render_frames(text, true), bounced = render_frames(text, false);
	for (int c = 0; c < 3; c++) {
		double se = hypot(sampled.standard_error[c], bounced.standard_error[c]);
		double ratio = sampled.pixel_variance[c] / bounced.pixel_variance[c];
		printf("channel %d: mean %.5f sampled, %.5f bounced (4 SE = %.5f); variance ratio %.3f\n",
		       c, sampled.mean[c], bounced.mean[c], 4 * se, ratio);
		assert_true(sampled.mean[c] > 0.01);
		if (fabs(sampled.mean[c] - bounced.mean[c]) > 4 * se)
			fail_msg("channel %d: means %.5f and %.5f differ by more than 4 standard errors (%.5f)",
				 c, sampled.mean[c], bounced.mean[c], 4 * se);
		if (!(ratio <= most))
			fail_msg("channel %d: sampling keeps %.3f of the variance, want at most %.2f", c, ratio,
				 most);
	}
}

static void panel_sampled_as_light_keeps_the_mean_and_halves_the_variance(void **state)
{
	(void)state;
	sampled_agrees_and_has_less_noise(panel_scene, 0.5);
}

static void ball_and_cylinder_sampled_as_lights_keep_the_mean_with_less_noise(void **state)
{
	(void)state;
	sampled_agrees_and_has_less_noise(shapes_scene, 0.75);
}

static void glowing_ball_lights_the_floor_by_the_closed_form(void **state)
{
	(void)state;
	/* The pixels see the floor within 0.009 m of the point below the
	 * centre, where D differs from h by under 0.01%. */
	const double albedo = 0.5, radiance = 1, radius = 0.2, h = 1;
	double want = albedo * radiance * radius * radius * h / (h * h * h);
	struct estimate sampled = render_frames(ball_over_floor, true);
	for (int c = 0; c < 3; c++)
		if (fabs(sampled.mean[c] - want) > 0.01 * want)
			fail_msg("channel %d: %.6f, want %.6f within 1%%", c, sampled.mean[c], want);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(panel_sampled_as_light_keeps_the_mean_and_halves_the_variance),
		cmocka_unit_test(ball_and_cylinder_sampled_as_lights_keep_the_mean_with_less_noise),
		cmocka_unit_test(glowing_ball_lights_the_floor_by_the_closed_form),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
