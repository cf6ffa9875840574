/* test_camera.c: a thin lens blurs by the thin-lens formula and leaves
 * the labels alone.
 *
 * A small glowing ball is the only thing in view, on black. Through a
 * lens of aperture radius R focused at distance s, a point at depth d
 * is spread over a disc of radius rho = fx R |1/d - 1/s| pixels
 * (camera.h). The disc's light is measured by its second moment about
 * its centroid, in the linear image: a uniform disc of radius rho has
 * E[r^2] = rho^2 / 2, and what adds to it independently -- the ball's own
 * image, a disc of radius b, and the pixel's box, 1/12 per axis -- adds
 * its own moment, so rho^2 = 2 (E[r^2] - b^2 / 2 - 1/6). Checked:
 *   - out of focus, rho matches the formula within 3%;
 *   - in focus (d = s), the ball is as sharp as through a pinhole;
 *   - focused on a named object, the focus is its centre's distance
 *     along the optical axis: the ball named is sharp, and named another
 *     object 1 m away it blurs by the formula for s = 1;
 *   - the labels are the pinhole's: instance, class, depth and normals
 *     are the same bytes with and without the aperture. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "render_harness.h"

static const char ball_scene[] =
	"render: {resolution: [64, 64], subframes: 256, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255, ball: 1}\n"
	"materials: {glow: {diffuse: [0, 0, 0], emission: [1, 1, 1]}}\n"
	"assets: {ball: {sphere: {radius: %g}, class: ball}}\n"
	"objects: [{name: ball, asset: ball, material: glow, position: [0, 0, %g]}]\n"
	"camera: {position: [0, 0, 0], look_at: [0, 0, -1], fov_y: 20%s}\n";

static void render_ball(double radius, double depth, const char *lens, struct plan **plan,
			struct slot *slot)
{
	char text[1024];
	snprintf(text, sizeof text, ball_scene, radius, -depth, lens);
	harness_render("camera.yaml", text, plan, slot);
}

/* E[r^2] of the image's light about its centroid, in pixels squared. */
static double second_moment(const struct slot *slot)
{
	double sum = 0, sx = 0, sy = 0, sxx = 0;
	for (int y = 0; y < slot->height; y++)
		for (int x = 0; x < slot->width; x++) {
			double w = slot->rgb_linear[3 * ((size_t)y * (size_t)slot->width + (size_t)x) + 1];
			double px = x + 0.5, py = y + 0.5;
			sum += w, sx += w * px, sy += w * py, sxx += w * (px * px + py * py);
		}
	assert_true(sum > 0);
	double mx = sx / sum, my = sy / sum;
	return sxx / sum - mx * mx - my * my;
}

/* The blur disc's radius in pixels, from the second moment of a
 * rendered ball of `radius` at `depth`. */
static double blur_of(const struct slot *slot, double radius, double depth)
{
	double fx = slot->frame.camera.fx, b = fx * radius / depth; /* the ball's own image */
	double rho2 = 2.0 * (second_moment(slot) - b * b / 2.0 - 1.0 / 6.0);
	return sqrt(fmax(rho2, 0.0));
}

static double blur_radius(double radius, double depth, const char *lens)
{
	struct plan *plan;
	struct slot slot;
	render_ball(radius, depth, lens, &plan, &slot);
	double rho = blur_of(&slot, radius, depth);
	slot_finish(&slot);
	plan_destroy(plan);
	return rho;
}

static void out_of_focus_point_spreads_by_the_thin_lens_formula(void **state)
{
	(void)state;
	/* R = 5 cm focused at 1 m, the ball at 2 m: rho = fx 0.05 0.5. */
	struct plan *plan;
	struct slot slot;
	render_ball(0.01, 2, "", &plan, &slot);
	double fx = slot.frame.camera.fx;
	slot_finish(&slot);
	plan_destroy(plan);
	double want = fx * 0.05 * fabs(1.0 / 2.0 - 1.0 / 1.0);
	double got = blur_radius(0.01, 2, ", aperture: {radius: 0.05}, focus_distance: 1");
	printf("blur radius %.3f px, thin lens %.3f px\n", got, want);
	if (fabs(got - want) > 0.03 * want)
		fail_msg("blur radius %.3f px, the thin lens formula gives %.3f px", got, want);
}

static void point_in_focus_stays_sharp(void **state)
{
	(void)state;
	/* Focused on the ball by default (the look_at point's distance is
	 * 1 m, the ball's too); the ball must look as through a pinhole. */
	double sharp = blur_radius(0.01, 1, "");
	double focused = blur_radius(0.01, 1, ", aperture: {f_number: 1.4}");
	printf("in focus: %.3f px through the lens, %.3f px through a pinhole\n", focused, sharp);
	assert_true(fabs(focused - sharp) < 0.3);
}

/* The glowing ball off the axis at 2 m, and a dark post off the axis
 * at 1 m and out of view; the camera looks at a point 1.5 m away, so a
 * focus that ignored the named object would be at neither. */
static const char two_object_scene[] =
	"render: {resolution: [64, 64], subframes: 256, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255, ball: 1}\n"
	"materials: {glow: {diffuse: [0, 0, 0], emission: [1, 1, 1]}, dark: {diffuse: [0, 0, 0]}}\n"
	"assets: {ball: {sphere: {radius: 0.01}, class: ball}, post: {box: [0.1, 0.4, 0.1]}}\n"
	"objects: [{name: ball, asset: ball, material: glow, position: [0.1, 0.05, -2]},\n"
	"          {name: post, asset: post, material: dark, position: [0.6, 0.3, -1]}]\n"
	"camera: {position: [0, 0, 0], look_at: [0, 0, -1.5], fov_y: 20,\n"
	"         aperture: {radius: 0.05}, focus_distance: {object: %s}}\n";

/* The ball's blur with the lens focused on object `name`; *focus is the
 * focus distance the frame drew. */
static double blur_focused_on(const char *name, float *focus)
{
	char text[1024];
	struct plan *plan;
	struct slot slot;
	snprintf(text, sizeof text, two_object_scene, name);
	harness_render("focus.yaml", text, &plan, &slot);
	*focus = slot.frame.camera.focus_distance;
	double rho = blur_of(&slot, 0.01, 2);
	slot_finish(&slot);
	plan_destroy(plan);
	return rho;
}

static void focus_on_an_object_is_its_centre_along_the_axis_and_sharp(void **state)
{
	(void)state;
	float focus;
	double sharp = blur_radius(0.01, 2, "");
	double focused = blur_focused_on("ball", &focus);
	printf("focused on the ball: %.3f px, through a pinhole %.3f px\n", focused, sharp);
	assert_true(focus == 2.0f);
	assert_true(fabs(focused - sharp) < 0.3);
}

static void focus_on_another_object_blurs_by_its_distance(void **state)
{
	(void)state;
	float focus;
	struct plan *plan;
	struct slot slot;
	render_ball(0.01, 2, "", &plan, &slot);
	double want = slot.frame.camera.fx * 0.05 * fabs(1.0 / 2.0 - 1.0 / 1.0);
	slot_finish(&slot);
	plan_destroy(plan);
	double got = blur_focused_on("post", &focus);
	printf("focused on the post: %.3f px, thin lens %.3f px\n", got, want);
	assert_true(focus == 1.0f);
	if (fabs(got - want) > 0.03 * want)
		fail_msg("blur radius %.3f px, the thin lens formula gives %.3f px", got, want);
}

static void aperture_leaves_the_labels_as_the_pinhole_has_them(void **state)
{
	(void)state;
	struct plan *pinhole_plan, *lens_plan;
	struct slot pinhole, lens;
	render_ball(0.2, 2, "", &pinhole_plan, &pinhole);
	render_ball(0.2, 2, ", aperture: {radius: 0.05}, focus_distance: 1", &lens_plan, &lens);
	size_t n = (size_t)pinhole.width * (size_t)pinhole.height;
	assert_memory_equal(pinhole.instance, lens.instance, n * sizeof *pinhole.instance);
	assert_memory_equal(pinhole.semantic, lens.semantic, n * sizeof *pinhole.semantic);
	assert_memory_equal(pinhole.depth, lens.depth, n * sizeof *pinhole.depth);
	assert_memory_equal(pinhole.normal, lens.normal, 3 * n * sizeof *pinhole.normal);
	assert_memory_not_equal(pinhole.rgb, lens.rgb, 3 * n);
	slot_finish(&pinhole);
	slot_finish(&lens);
	plan_destroy(pinhole_plan);
	plan_destroy(lens_plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(out_of_focus_point_spreads_by_the_thin_lens_formula),
		cmocka_unit_test(point_in_focus_stays_sharp),
		cmocka_unit_test(focus_on_an_object_is_its_centre_along_the_axis_and_sharp),
		cmocka_unit_test(focus_on_another_object_blurs_by_its_distance),
		cmocka_unit_test(aperture_leaves_the_labels_as_the_pinhole_has_them),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
