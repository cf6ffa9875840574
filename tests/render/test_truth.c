/* test_truth.c: the ground truth is exact.
 *
 * Known-answer tests of the renderer's ground-truth pass against geometry
 * computed by hand: a box seen head-on covers exactly the pixels whose
 * centres its analytic projection contains (away from a one-pixel border,
 * where a centre may lie on the edge), and depth along the optical axis of
 * a plane facing the camera is the plane's distance in every pixel, even
 * when the plane and camera are rotated. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "frame.h"
#include "plan_fixture.h"
#include "render.h"
#include "sample.h"
#include "slot.h"

enum { W = 64, H = 48 };

/* Render the plan's frame 0 into a fresh slot; the caller finishes it. */
static void render_ground_truth(struct plan *plan, struct slot *slot)
{
	char err[256] = "";
	plan->output.enabled[PLAN_OUT_RGB] = false; /* ground truth only */
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	assert_true(slot_init(slot, plan));
	sample_frame(plan, 0, 0, &slot->frame);
	assert_true(render_slot(scene, plan, slot, err, sizeof err));
	render_scene_destroy(scene);
}

static void box_covers_its_analytic_projection(void **state)
{
	(void)state;
	/* A unit cube at the origin, seen from (0, 0, 5) along -Z: its front
	 * face is the square |x|, |y| < 0.5 at distance 4.5. */
	struct plan *plan = fixture_plan(W, H, v3(1, 1, 1));
	fixture_add_object(plan, "cube", v3(0, 0, 0), v3(0, 0, 0));
	plan->cameras[0].position = fixture_const3(v3(0, 0, 5));
	plan->cameras[0].look_at = fixture_const3(v3(0, 0, 0));
	plan->cameras[0].fov_y_deg = 40.0f;
	struct slot slot;
	render_ground_truth(plan, &slot);

	const float fy = 0.5f * H / tanf(20.0f * (float)M_PI / 180.0f), fx = fy;
	const float distance = 4.5f;
	int inside_pixels = 0, checked = 0;
	for (int y = 0; y < H; y++) {
		for (int x = 0; x < W; x++) {
			/* Where the pixel centre's ray meets the face's plane. */
			float X = ((float)x + 0.5f - 0.5f * W) / fx * distance;
			float Y = (0.5f * H - ((float)y + 0.5f)) / fy * distance;
			float pixel_x = 1.0f / fx * distance, pixel_y = 1.0f / fy * distance;
			bool inside = fabsf(X) < 0.5f && fabsf(Y) < 0.5f;
			bool near_edge = fabsf(fabsf(X) - 0.5f) < pixel_x && fabsf(Y) < 0.5f + pixel_y;
			near_edge |= fabsf(fabsf(Y) - 0.5f) < pixel_y && fabsf(X) < 0.5f + pixel_x;
			if (near_edge)
				continue;
			size_t i = (size_t)y * W + (size_t)x;
			checked++;
			if (inside) {
				inside_pixels++;
				assert_int_equal(slot.instance[i], 1);
				assert_int_equal(slot.semantic[i], 1);
				assert_float_equal(slot.depth[i], distance, 1e-4);
			} else {
				assert_int_equal(slot.instance[i], 0);
				assert_int_equal(slot.semantic[i], 255);
				assert_true(isinf(slot.depth[i]));
			}
		}
	}
	assert_true(inside_pixels > 100);
	assert_true(checked > W * H * 3 / 4);
	/* The manifest's numbers come from the same mask. */
	assert_int_equal(slot.frame.instance_count, 1);
	assert_true(slot.stats[0].pixels >= (uint32_t)inside_pixels);
	slot_finish(&slot);
	plan_destroy(plan);
}

static void depth_of_a_facing_plane_is_its_distance(void **state)
{
	(void)state;
	/* A thin wide slab rotated by (30, 40, 0) degrees; the camera stands 3 m
	 * in front of its front face, on the face's normal, looking at it. */
	const float thickness = 0.01f, distance = 3.0f;
	struct plan *plan = fixture_plan(W, H, v3(40, 40, thickness));
	vec3 rotation = v3(30, 40, 0), centre = v3(0.3f, 1.2f, -0.7f);
	fixture_add_object(plan, "slab", centre, rotation);
	xform t = xform_from_euler(rotation, centre);
	vec3 normal = v3_norm(xform_vector(&t, v3(0, 0, 1)));
	plan->cameras[0].position = fixture_const3(v3_add(centre, v3_scale(normal, distance + 0.5f * thickness)));
	plan->cameras[0].look_at = fixture_const3(centre);
	struct slot slot;
	render_ground_truth(plan, &slot);
	for (size_t i = 0; i < (size_t)W * H; i++) {
		assert_int_equal(slot.instance[i], 1);
		assert_float_equal(slot.depth[i], distance, 1e-3);
	}
	slot_finish(&slot);
	plan_destroy(plan);
}

static void ground_truth_does_not_depend_on_subframes(void **state)
{
	(void)state;
	struct plan *plan = fixture_plan(W, H, v3(1, 1, 1));
	fixture_add_object(plan, "cube", v3(0, 0, 0), v3(10, 20, 30));
	plan->cameras[0].position = fixture_const3(v3(1, 2, 4));
	plan->cameras[0].look_at = fixture_const3(v3(0, 0, 0));
	struct slot a, b;
	render_ground_truth(plan, &a);
	plan->render.subframes = 7;
	render_ground_truth(plan, &b);
	assert_memory_equal(a.instance, b.instance, sizeof(uint16_t) * W * H);
	assert_memory_equal(a.depth, b.depth, sizeof(float) * W * H);
	slot_finish(&a);
	slot_finish(&b);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(box_covers_its_analytic_projection),
		cmocka_unit_test(depth_of_a_facing_plane_is_its_distance),
		cmocka_unit_test(ground_truth_does_not_depend_on_subframes),
	};
	return cmocka_run_group_tests_name("render_truth", tests, NULL, NULL);
}
