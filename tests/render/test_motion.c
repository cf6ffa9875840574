/* test_motion.c: what moves while the shutter is open blurs by how far
 * it moves, and the labels stay where it is at the shutter's centre.
 *
 * A glowing wall fills the right half of the view on black, its left
 * edge at the image's centre column. Moved at v across the view for a
 * shutter of T seconds, its edge sweeps w = fx v T / d pixels at depth d,
 * so each row's profile is the sharp step spread by a box of width w.
 * The ramp is measured by its second moment: the differences of
 * neighbouring columns' light are the step's derivative spread by w's box
 * (variance w^2 / 12) and by the pixel's box twice, once for the pixel's
 * own area and once for the difference (1/12 each), so
 * w = sqrt(12 (variance - 1/6)). Checked:
 *   - a wall moving at v, or the camera at -v, blurs by fx v T / d
 *     within 1%;
 *   - a camera turning at omega blurs the edge at the centre by
 *     2 fx tan(omega T / 2), within 1%;
 *   - the reference integrator gives the waves' bytes, camera and
 *     objects moving and turning;
 *   - the labels are the ones of the same frame standing still, and a
 *     shutter with nothing moving changes no byte. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "render_harness.h"

/* The wall: 6 m wide, its left edge at x = 0, its face 1.999 m away and
 * 2 mm thick (moved right, its far corner is the edge the camera sees). */
static const char wall_scene[] =
	"render: {resolution: [64, 64], subframes: 256, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255, wall: 1, ball: 2}\n"
	"materials: {glow: {diffuse: [0, 0, 0], emission: [1, 1, 1]}}\n"
	"assets: {wall: {box: [6, 4, 0.002], class: wall},\n"
	"         ball: {sphere: {radius: 0.15}, class: ball}}\n"
	"objects:\n"
	"  - {name: wall, asset: wall, material: glow, position: [3, 0, -2]%s}\n"
	"  - {name: ball, asset: ball, material: glow, position: [-0.5, 0.4, -1.5]%s}\n"
	"camera: {position: [0, 0, 0], look_at: [0, 0, -1], fov_y: 40%s}\n";

static const double wall_depth = 1.999;

static void render_wall(const char *wall, const char *ball, const char *camera, bool reference,
			struct plan **plan, struct slot *slot)
{
	char text[2048];
	snprintf(text, sizeof text, wall_scene, wall, ball, camera);
	harness_render_by("motion.yaml", text, reference, plan, slot);
}

/* The width in pixels of the edge's ramp, from its second moment over
 * the rows' mean profile (rows clear of the ball, below it). */
static double ramp_width(const struct slot *slot)
{
	double profile[64] = {0};
	int rows = 0;
	for (int y = slot->height / 2; y < slot->height; y++, rows++)
		for (int x = 0; x < slot->width; x++)
			profile[x] += slot->rgb_linear[3 * ((size_t)y * (size_t)slot->width + (size_t)x) + 1];
	double sum = 0, first = 0, second = 0;
	for (int x = 0; x + 1 < slot->width; x++) {
		double d = (profile[x + 1] - profile[x]) / rows, at = x + 1;
		sum += d, first += d * at, second += d * at * at;
	}
	assert_true(sum > 0.9);
	double mean = first / sum, variance = second / sum - mean * mean;
	return sqrt(fmax(12.0 * (variance - 1.0 / 6.0), 0.0));
}

static double rendered_ramp(const char *wall, const char *camera, double *fx)
{
	struct plan *plan;
	struct slot slot;
	render_wall(wall, "", camera, false, &plan, &slot);
	double width = ramp_width(&slot);
	*fx = slot.frame.camera.fx;
	slot_finish(&slot);
	plan_destroy(plan);
	return width;
}

/* The ramp of the wall (its keys `wall`) seen by the camera (`camera`)
 * is per_fx x fx pixels wide, within 1%. */
static void assert_ramp(const char *what, const char *wall, const char *camera, double per_fx)
{
	double fx, got = rendered_ramp(wall, camera, &fx), want = per_fx * fx;
	printf("%s: ramp %.3f px, expected %.3f px\n", what, got, want);
	if (fabs(got - want) > 0.01 * want)
		fail_msg("%s: the edge's ramp is %.3f px wide, its motion gives %.3f px", what, got, want);
}

static void moving_edge_blurs_by_velocity_times_shutter(void **state)
{
	(void)state;
	double fx;
	assert_true(rendered_ramp("", ", shutter: 0.1", &fx) < 1.0); /* still: sharp */
	assert_ramp("moving edge", ", velocity: [2, 0, 0]", ", shutter: 0.1", 2.0 * 0.1 / wall_depth);
}

static void moving_camera_blurs_as_the_edge_moving_back(void **state)
{
	(void)state;
	assert_ramp("moving camera", "", ", shutter: 0.1, velocity: [-2, 0, 0]", 2.0 * 0.1 / wall_depth);
}

static void turning_camera_blurs_by_its_angle(void **state)
{
	(void)state;
	/* 30 degrees a second about +Y for 0.1 s: 3 degrees in all, the
	 * centre column's ray swept from -1.5 to +1.5 degrees. */
	assert_ramp("turning camera", "", ", shutter: 0.1, angular_velocity: [0, 30, 0]",
		    2.0 * tan(1.5 * M_PI / 180.0));
}

static void reference_gives_the_waves_bytes_in_motion(void **state)
{
	(void)state;
	const char *wall = ", velocity: [1, 0.5, 0], angular_velocity: [0, 0, 20]";
	const char *ball = ", velocity: [0, 0, 2], angular_velocity: [90, 0, 0]";
	const char *camera = ", shutter: 0.05, velocity: [0.2, 0, 0], angular_velocity: [0, 10, 5]";
	struct plan *wave_plan, *reference_plan;
	struct slot wave, reference;
	render_wall(wall, ball, camera, false, &wave_plan, &wave);
	render_wall(wall, ball, camera, true, &reference_plan, &reference);
	size_t n = (size_t)wave.width * (size_t)wave.height;
	assert_memory_equal(wave.rgb_linear, reference.rgb_linear, 3 * n * sizeof *wave.rgb_linear);
	slot_finish(&wave);
	slot_finish(&reference);
	plan_destroy(wave_plan);
	plan_destroy(reference_plan);
}

/* The masks, depth and normals of two renders are the same bytes; their
 * colour is (`same_colour`) or is not. */
static void assert_same_labels(const char *wall, const char *ball, const char *camera,
			       bool same_colour)
{
	struct plan *still_plan, *moving_plan;
	struct slot still, moving;
	render_wall("", "", "", false, &still_plan, &still);
	render_wall(wall, ball, camera, false, &moving_plan, &moving);
	size_t n = (size_t)still.width * (size_t)still.height;
	assert_memory_equal(still.instance, moving.instance, n * sizeof *still.instance);
	assert_memory_equal(still.semantic, moving.semantic, n * sizeof *still.semantic);
	assert_memory_equal(still.depth, moving.depth, n * sizeof *still.depth);
	assert_memory_equal(still.normal, moving.normal, 3 * n * sizeof *still.normal);
	if (same_colour)
		assert_memory_equal(still.rgb, moving.rgb, 3 * n);
	else
		assert_memory_not_equal(still.rgb, moving.rgb, 3 * n);
	slot_finish(&still);
	slot_finish(&moving);
	plan_destroy(still_plan);
	plan_destroy(moving_plan);
}

static void labels_are_the_shutter_centres(void **state)
{
	(void)state;
	assert_same_labels(", velocity: [1, 0, 0], angular_velocity: [0, 0, 20]",
			   ", velocity: [0, 1, 0], angular_velocity: [0, 90, 0]",
			   ", shutter: 0.05, velocity: [0.2, 0, 0], angular_velocity: [0, 10, 0]", false);
}

static void shutter_with_nothing_moving_changes_no_byte(void **state)
{
	(void)state;
	assert_same_labels("", "", ", shutter: 0.1", true);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(moving_edge_blurs_by_velocity_times_shutter),
		cmocka_unit_test(moving_camera_blurs_as_the_edge_moving_back),
		cmocka_unit_test(turning_camera_blurs_by_its_angle),
		cmocka_unit_test(reference_gives_the_waves_bytes_in_motion),
		cmocka_unit_test(labels_are_the_shutter_centres),
		cmocka_unit_test(shutter_with_nothing_moving_changes_no_byte),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
