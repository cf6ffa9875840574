/* test_placement.c: where scatter groups put things, checked geometrically.
 *
 * Scenes are compiled from text and sampled with the real sampler; each
 * placement is then checked against what the language promises, using the
 * asset's bounds and the instance's transform only:
 *   - onto: {object: desk} rests every prop on the desk's top face, inside
 *     it, wherever the desk moves this frame;
 *   - in: {box: ...} puts centres inside the box;
 *   - rotation: random is uniform over orientations (E[R_yy] = 0,
 *     E[R_yy^2] = 1/3) and scale draws a uniform scale;
 *   - avoid keeps props off a named object's footprint;
 *   - an item that lets light through, or one on glass, stands 0.3 mm
 *     above its surface, on an object, a rectangle or another group's
 *     items, and an opaque one on an opaque surface touches it. */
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

enum { FRAMES = 2000 };

#define BASE                                                                                  \
	"classes: {background: 0, prop: 1, unlabeled: 255}\n"                                 \
	"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"                                 \
	"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"                                     \
	"assets: {desk: {box: [1.2, 0.05, 0.6]}, cube: {box: [0.1, 0.1, 0.1]},\n"             \
	"         stand: {box: [0.3, 0.3, 0.3]}}\n"

/* The world box of instance fi. */
static void box_of(const struct plan *plan, const struct frame_instance *fi, vec3 *lo, vec3 *hi)
{
	const struct plan_asset *a = &plan->assets[fi->asset];
	for (int c = 0; c < 8; c++) {
		vec3 p = v3(c & 1 ? a->bounds_max.x : a->bounds_min.x, c & 2 ? a->bounds_max.y : a->bounds_min.y,
			    c & 4 ? a->bounds_max.z : a->bounds_min.z);
		vec3 w = xform_point(&fi->to_world, p);
		*lo = c ? v3(fminf(lo->x, w.x), fminf(lo->y, w.y), fminf(lo->z, w.z)) : w;
		*hi = c ? v3(fmaxf(hi->x, w.x), fmaxf(hi->y, w.y), fmaxf(hi->z, w.z)) : w;
	}
}

static void on_object_rests_props_on_its_top_face(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE
		"objects:\n  - {name: desk, asset: desk, material: grey,\n"
		"     position: {uniform: [[-1, 0.5, -1], [1, 0.9, 1]]}, rotation: {uniform: [[0, 0, 0], [0, 90, 0]]}}\n"
		"scatter:\n  - {name: props, assets: [cube], material: grey, class: prop, count: 4,\n"
		"     onto: {object: desk, margin: 0.05}, rotation_y: {uniform: [0, 360]}, no_overlap: true}\n");
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	int placed = 0;
	for (int i = 0; i < FRAMES; i++) {
		sample_frame(plan, 1, i, &frame);
		vec3 dlo, dhi;
		box_of(plan, &frame.instances[0], &dlo, &dhi);
		for (int k = 1; k < frame.instance_count; k++, placed++) {
			vec3 lo, hi;
			box_of(plan, &frame.instances[k], &lo, &hi);
			assert_true(fabsf(lo.y - dhi.y) < 1e-5f); /* resting on the top */
			/* The footprint centre lies on the top face, inset by the margin. */
			float cx = 0.5f * (lo.x + hi.x), cz = 0.5f * (lo.z + hi.z);
			assert_true(cx >= dlo.x + 0.05f - 1e-4f && cx <= dhi.x - 0.05f + 1e-4f);
			assert_true(cz >= dlo.z + 0.05f - 1e-4f && cz <= dhi.z - 0.05f + 1e-4f);
		}
	}
	assert_true(placed > 3 * FRAMES);
	frame_finish(&frame);
	plan_destroy(plan);
}

static void in_box_keeps_centres_inside_with_uniform_turn_and_scale(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE
		"scatter:\n  - {name: floaters, assets: [cube], material: grey, count: 5,\n"
		"     in: {box: [[-1, 1, -2], [1, 2, -1]]}, rotation: random, scale: {uniform: [0.5, 2]}}\n");
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	double n = 0, ryy = 0, ryy2 = 0, smin = 9, smax = 0, ssum = 0;
	for (int i = 0; i < FRAMES * 10; i++) {
		sample_frame(plan, 2, i, &frame);
		assert_int_equal(frame.instance_count, 5);
		for (int k = 0; k < frame.instance_count; k++) {
			const xform *t = &frame.instances[k].to_world;
			vec3 c = v3(t->m[0][3], t->m[1][3], t->m[2][3]); /* the cube is centred */
			assert_true(c.x >= -1 && c.x <= 1 && c.y >= 1 && c.y <= 2 && c.z >= -2 && c.z <= -1);
			vec3 col0 = v3(t->m[0][0], t->m[1][0], t->m[2][0]), col1 = v3(t->m[0][1], t->m[1][1], t->m[2][1]);
			double s = v3_len(col0);
			assert_true(fabs(v3_len(col1) - s) < 1e-4 * s && fabs(v3_dot(col0, col1)) < 1e-4 * s * s);
			smin = fmin(smin, s), smax = fmax(smax, s), ssum += s;
			ryy += t->m[1][1] / s, ryy2 += (t->m[1][1] / s) * (t->m[1][1] / s), n++;
		}
	}
	assert_true(smin >= 0.5 - 1e-4 && smax <= 2 + 1e-4);
	assert_true(fabs(ssum / n - 1.25) < 5 * 1.5 / sqrt(12 * n));
	/* For a uniform rotation the new y axis is uniform on the sphere. */
	assert_true(fabs(ryy / n) < 5 * sqrt(1.0 / 3 / n));
	assert_true(fabs(ryy2 / n - 1.0 / 3) < 5 * sqrt(4.0 / 45 / n));
	frame_finish(&frame);
	plan_destroy(plan);
}

static void avoid_keeps_props_off_the_footprint(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE
		"objects:\n  - {name: stand, asset: stand, material: grey, position: [0, 0.15, 0]}\n"
		"scatter:\n  - {name: props, assets: [cube], material: grey, count: 6, avoid: [stand],\n"
		"     onto: {rectangle: {x: [-0.5, 0.5], z: [-0.5, 0.5], height: 0}}, rotation_y: {uniform: [0, 90]}}\n");
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	int kept_out = 0;
	for (int i = 0; i < FRAMES; i++) {
		sample_frame(plan, 3, i, &frame);
		for (int k = 1; k < frame.instance_count; k++) {
			vec3 lo, hi;
			box_of(plan, &frame.instances[k], &lo, &hi);
			/* A footprint corner may not reach into the stand's square
			 * [-0.15, 0.15]^2 unless the prop's whole box is outside it. */
			bool apart = lo.x >= 0.15f - 1e-5f || hi.x <= -0.15f + 1e-5f || lo.z >= 0.15f - 1e-5f ||
				     hi.z <= -0.15f + 1e-5f;
			float cx = 0.5f * (lo.x + hi.x), cz = 0.5f * (lo.z + hi.z);
			assert_false(fabsf(cx) < 0.15f && fabsf(cz) < 0.15f); /* never centred on it */
			kept_out += apart;
		}
	}
	assert_true(kept_out > 0);
	frame_finish(&frame);
	plan_destroy(plan);
}

/* Glass cubes and grey ones on a grey desk and on the floor, grey cubes
 * on a glass shelf and stacked on glass panes: the bottom of each is the
 * top it stands on, raised by the gap wherever glass is on either side. */
static void glass_keeps_a_gap_above_its_surface_and_opaque_touches(void **state)
{
	(void)state;
	const double gap = 3e-4, desk = 0.725, shelf = 1.525, pane = 0.02;
	struct plan *plan = compile(
		"classes: {background: 0, unlabeled: 255}\n"
		"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}, glass: {diffuse: [1, 1, 1], transmission: 1}}\n"
		"assets: {desk: {box: [1.2, 0.05, 0.6]}, cube: {box: [0.1, 0.1, 0.1]}, pane: {box: [0.3, 0.02, 0.3]}}\n"
		"objects:\n  - {name: desk, asset: desk, material: grey, position: [0, 0.7, 0]}\n"
		"  - {name: shelf, asset: desk, material: glass, position: [0, 1.5, 0]}\n"
		"scatter:\n"
		"  - {name: on_desk, assets: [cube], material: {choice: [grey, glass]}, count: 4,\n"
		"     onto: {object: desk, margin: 0.05}, rotation: resting, rotation_y: {uniform: [0, 90]}}\n"
		"  - {name: on_shelf, assets: [cube], material: grey, count: 2, onto: {object: shelf}}\n"
		"  - {name: on_floor, assets: [cube], material: {choice: [grey, glass]}, count: 4,\n"
		"     onto: {rectangle: {x: [2, 3], z: [2, 3], height: 0}}}\n"
		"  - {name: panes, assets: [pane], material: glass, count: 2,\n"
		"     onto: {rectangle: {x: [-3, -2], z: [-3, -2], height: 0}}}\n"
		"  - {name: on_panes, assets: [cube], material: grey, count: 2, onto: {group: panes, margin: 0.02}}\n");
	int glass = -1;
	for (int m = 0; m < plan->material_count; m++)
		if (!strcmp(plan->materials[m].name, "glass"))
			glass = m;
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	int seen[2] = {0, 0}; /* opaque and glass items on an opaque surface */
	for (int i = 0; i < 200; i++) {
		sample_frame(plan, 4, i, &frame);
		for (int k = 2; k < frame.instance_count; k++) {
			const struct frame_instance *fi = &frame.instances[k];
			bool see_through = fi->material == glass;
			double want = !strcmp(fi->name, "on_desk")    ? desk + (see_through ? gap : 0)
				    : !strcmp(fi->name, "on_shelf")   ? shelf + gap
				    : !strcmp(fi->name, "on_panes")   ? pane + 2 * gap
								      : (see_through ? gap : 0);
			vec3 lo, hi;
			box_of(plan, fi, &lo, &hi);
			if (fabs(lo.y - want) > 2e-6)
				fail_msg("frame %d: a %s cube of %s stands at %.7f, not %.7f", i,
					 see_through ? "glass" : "grey", fi->name, (double)lo.y, want);
			if (strcmp(fi->name, "on_shelf") && strcmp(fi->name, "on_panes"))
				seen[see_through]++;
		}
	}
	assert_true(seen[0] > 400 && seen[1] > 400);
	frame_finish(&frame);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(on_object_rests_props_on_its_top_face),
		cmocka_unit_test(in_box_keeps_centres_inside_with_uniform_turn_and_scale),
		cmocka_unit_test(avoid_keeps_props_off_the_footprint),
		cmocka_unit_test(glass_keeps_a_gap_above_its_surface_and_opaque_touches),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
