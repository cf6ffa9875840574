/* test_resting.c: `rotation: resting`, checked against physics and exact
 * answers.
 *
 * Scenes are compiled from text with the real compiler (its qhull hull
 * and face table) and sampled with the real sampler. Then:
 *   - a box's table is the closed form: six stable faces, each with the
 *     solid angle 4 asin(pq / sqrt((p^2 + r^2)(q^2 + r^2))) of a p x q
 *     face seen from the centre of a box r deep;
 *   - an L of two boxes has unstable faces, each rolling to a stable one,
 *     and is never seen lying on one;
 *   - over hundreds of frames of boxes, an L and mesh props (scaled, on a
 *     rectangle and on a turning desk), every prop's lowest point is at
 *     the surface, its centre of mass is over the polygon it stands on,
 *     and no two props' shadows on the floor overlap;
 *   - how often each face is lain on matches its drop probability within
 *     five standard deviations;
 *   - props stacked two high on resting props touch the top of a prop of
 *     the group under them, their centre of mass over it, and meet no
 *     other prop. */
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

#define BASE                                                                                   \
	"classes: {background: 0, prop: 1, unlabeled: 255}\n"                                  \
	"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"                                  \
	"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"                                      \
	"assets:\n"                                                                            \
	"  book: {box: [0.2, 0.03, 0.14]}\n"                                                   \
	"  brick: {box: [0.1, 0.05, 0.07], offset: [0.3, 0.1, -0.2]}\n"                        \
	"  desk: {box: [1.6, 0.04, 0.8]}\n"                                                    \
	"  ell:\n"                                                                             \
	"    parts:\n"                                                                         \
	"      - {box: [0.3, 0.05, 0.1], offset: [0, 0.025, 0]}\n"                             \
	"      - {box: [0.05, 0.2, 0.1], offset: [-0.125, 0.15, 0]}\n"                         \
	"  mug: {mesh: examples/office-meshes/meshes/mug.obj}\n"                               \
	"  crate: {mesh: examples/office-meshes/meshes/crate.fbx}\n"                           \
	"  stapler: {mesh: examples/office-meshes/meshes/stapler.glb}\n"

static const struct plan_asset *asset_named(const struct plan *plan, const char *name)
{
	for (int a = 0; a < plan->asset_count; a++)
		if (strcmp(plan->assets[a].name, name) == 0)
			return &plan->assets[a];
	fail_msg("no asset %s", name);
	return NULL;
}

/* ---- Tables ------------------------------------------------------------ */

static double total_solid_angle(const struct plan_rest *rest)
{
	double sum = 0;
	for (int f = 0; f < rest->face_count; f++)
		sum += rest->faces[f].solid_angle;
	return sum;
}

static double total_probability(const struct plan_rest *rest)
{
	double sum = 0;
	for (int f = 0; f < rest->face_count; f++)
		sum += rest->faces[f].probability;
	return sum;
}

/* A p x q face seen from the centre of a box r deep. */
static double rectangle_solid_angle(double p, double q, double r)
{
	return 4 * asin(p * q / sqrt((p * p + r * r) * (q * q + r * r)));
}

static void box_has_six_stable_faces_with_closed_form_odds(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "scatter: [{name: props, assets: [book, brick], count: 1, "
				    "onto: {rectangle: {x: [0, 1], z: [0, 1], height: 0}}, rotation: resting}]\n");
	const char *names[] = {"book", "brick"};
	for (int b = 0; b < 2; b++) {
		const struct plan_asset *a = asset_named(plan, names[b]);
		const struct plan_rest *rest = a->rest;
		assert_non_null(rest);
		assert_int_equal(rest->face_count, 6);
		assert_int_equal(rest->stable_count, 6);
		assert_true(rest->solid);
		vec3 centre = v3_scale(v3_add(a->bounds_min, a->bounds_max), 0.5f), size = v3_sub(a->bounds_max, a->bounds_min);
		assert_float_equal(rest->centre_of_mass.x, centre.x, 1e-6);
		assert_float_equal(rest->centre_of_mass.y, centre.y, 1e-6);
		assert_float_equal(rest->centre_of_mass.z, centre.z, 1e-6);
		assert_float_equal(total_solid_angle(rest), 4 * M_PI, 1e-5);
		assert_float_equal(total_probability(rest), 1.0, 1e-5);
		for (int f = 0; f < 6; f++) {
			const struct plan_rest_face *face = &rest->faces[f];
			vec3 n = face->normal;
			/* the face across axis k: its two sides are the other two */
			double x = size.x, y = size.y, z = size.z;
			double want = fabsf(n.x) > 0.5f ? rectangle_solid_angle(y, z, x)
				    : fabsf(n.y) > 0.5f ? rectangle_solid_angle(x, z, y) : rectangle_solid_angle(x, y, z);
			assert_true(face->stable);
			assert_float_equal(face->solid_angle, want, 1e-5);
			assert_float_equal(face->probability, want / (4 * M_PI), 1e-6);
			/* laid down, the face's normal points down and the box's
			 * lowest point is its centre's height less half its depth */
			vec3 down = xform_vector(&face->down, n);
			assert_float_equal(down.y, -1.0, 1e-6);
			double half = fabsf(n.x) > 0.5f ? x / 2 : fabsf(n.y) > 0.5f ? y / 2 : z / 2;
			assert_float_equal(face->lowest, xform_vector(&face->down, centre).y - half, 1e-6);
		}
	}
	plan_destroy(plan);
}

static void ell_has_unstable_faces_that_roll_to_stable_ones(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "scatter: [{name: props, assets: [ell], count: 1, "
				    "onto: {rectangle: {x: [0, 1], z: [0, 1], height: 0}}, rotation: resting}]\n");
	const struct plan_rest *rest = asset_named(plan, "ell")->rest;
	assert_non_null(rest);
	assert_true(rest->solid);
	/* The L's hull is a pentagonal prism: its two ends, the bottom, the
	 * outer side, the top of the upright, the end of the foot and the
	 * slope between them. */
	assert_int_equal(rest->face_count, 7);
	assert_true(rest->stable_count < rest->face_count);
	assert_float_equal(total_solid_angle(rest), 4 * M_PI, 1e-5);
	assert_float_equal(total_probability(rest), 1.0, 1e-5);
	/* Volume-weighted: 0.3 x 0.05 at x 0 and 0.05 x 0.2 at x -0.125. */
	assert_float_equal(rest->centre_of_mass.x, (0.015 * 0 + 0.01 * -0.125) / 0.025, 1e-6);
	assert_float_equal(rest->centre_of_mass.y, (0.015 * 0.025 + 0.01 * 0.15) / 0.025, 1e-6);
	for (int f = 0; f < rest->face_count; f++) {
		const struct plan_rest_face *face = &rest->faces[f];
		assert_true(rest->faces[face->rolls_to].stable);
		if (!face->stable)
			assert_float_equal(face->probability, 0.0, 0.0);
		else
			assert_true(face->probability >= face->solid_angle / (4 * M_PI) - 1e-6);
	}
	plan_destroy(plan);
}

/* ---- Frames ------------------------------------------------------------ */

/* The points an asset's shape is the hull of: box corners and mesh
 * vertices (these scenes have no curved parts). */
static int asset_points(const struct plan_asset *a, vec3 **points)
{
	int count = 0;
	for (int i = 0; i < a->part_count; i++)
		count += a->parts[i].shape == PLAN_SHAPE_MESH ? a->parts[i].mesh->vertex_count : 8;
	*points = malloc((size_t)count * sizeof(**points));
	int n = 0;
	for (int i = 0; i < a->part_count; i++) {
		const struct plan_part *p = &a->parts[i];
		if (p->shape == PLAN_SHAPE_MESH) {
			for (int v = 0; v < p->mesh->vertex_count; v++)
				(*points)[n++] = v3_add(p->offset, v3(p->mesh->positions[3 * v], p->mesh->positions[3 * v + 1],
								      p->mesh->positions[3 * v + 2]));
			continue;
		}
		for (int k = 0; k < 8; k++)
			(*points)[n++] = v3(p->offset.x + (k & 1 ? 0.5f : -0.5f) * p->size.x,
					    p->offset.y + (k & 2 ? 0.5f : -0.5f) * p->size.y,
					    p->offset.z + (k & 4 ? 0.5f : -0.5f) * p->size.z);
	}
	return n;
}

/* A convex polygon in the floor plane, counter-clockwise (x, z). */
struct polygon {
	int count;
	double x[4096], z[4096];
};

static double turn(double ax, double az, double bx, double bz, double cx, double cz)
{
	return (bx - ax) * (cz - az) - (bz - az) * (cx - ax);
}

static int compare_xz(const void *a, const void *b)
{
	const double *p = a, *q = b;
	return p[0] != q[0] ? (p[0] < q[0] ? -1 : 1) : (p[1] < q[1] ? -1 : p[1] > q[1]);
}

/* Andrew's monotone chain over n points (x, z) pairs. */
static void hull_2d(double *xz, int n, struct polygon *out)
{
	qsort(xz, (size_t)n, 2 * sizeof(double), compare_xz);
	int k = 0;
	double hx[8192], hz[8192];
	for (int pass = 0; pass < 2; pass++) {
		int start = k;
		for (int j = 0; j < n; j++) {
			int i = pass ? n - 1 - j : j;
			while (k >= start + 2 && turn(hx[k - 2], hz[k - 2], hx[k - 1], hz[k - 1], xz[2 * i], xz[2 * i + 1]) <= 0)
				k--;
			hx[k] = xz[2 * i], hz[k] = xz[2 * i + 1], k++;
		}
		k--; /* the last point starts the other chain */
	}
	out->count = k;
	for (int i = 0; i < k; i++)
		out->x[i] = hx[i], out->z[i] = hz[i];
}

/* The floor-plane shadow of world points, and of those at most `above`
 * over `height` (the polygon it stands on). */
static void shadow(const vec3 *w, int n, double height, double above, struct polygon *out)
{
	double *xz = malloc((size_t)n * 2 * sizeof(*xz));
	int m = 0;
	for (int i = 0; i < n; i++)
		if (w[i].y <= height + above)
			xz[2 * m] = w[i].x, xz[2 * m + 1] = w[i].z, m++;
	hull_2d(xz, m, out);
	free(xz);
}

static bool inside(const struct polygon *p, double x, double z, double margin)
{
	for (int i = 0; i < p->count; i++) {
		int j = (i + 1) % p->count;
		double len = hypot(p->x[j] - p->x[i], p->z[j] - p->z[i]);
		if (turn(p->x[i], p->z[i], p->x[j], p->z[j], x, z) / len < margin)
			return false;
	}
	return p->count >= 3;
}

/* Separating axes: touching (within `slack`) is not overlapping. */
static bool separated_along_edges_of(const struct polygon *a, const struct polygon *b, double slack)
{
	for (int i = 0; i < a->count; i++) {
		int j = (i + 1) % a->count;
		double nx = a->z[j] - a->z[i], nz = a->x[i] - a->x[j], len = hypot(nx, nz);
		double amax = -INFINITY, bmin = INFINITY;
		for (int k = 0; k < a->count; k++)
			amax = fmax(amax, (a->x[k] * nx + a->z[k] * nz) / len);
		for (int k = 0; k < b->count; k++)
			bmin = fmin(bmin, (b->x[k] * nx + b->z[k] * nz) / len);
		if (bmin >= amax - slack)
			return true;
	}
	return false;
}

static bool overlap(const struct polygon *a, const struct polygon *b)
{
	return !separated_along_edges_of(a, b, 1e-5) && !separated_along_edges_of(b, a, 1e-5);
}

/* The face of the asset's table the instance lies on: the one whose
 * normal the instance turns straight down. */
static int face_lain_on(const struct plan_rest *rest, const xform *t)
{
	vec3 down = v3_norm(v3(-t->m[1][0], -t->m[1][1], -t->m[1][2])); /* world -Y in the asset */
	for (int f = 0; f < rest->face_count; f++)
		if (v3_dot(down, rest->faces[f].normal) > 0.99999f)
			return f;
	fail_msg("the instance lies on no face of its hull (down %g %g %g)", down.x, down.y, down.z);
	return -1;
}

enum { PHYSICS_FRAMES = 300, MAX_PLACED = 64 };

struct placed {
	struct polygon shadow;
};

/* Lowest point at the surface, centre of mass over the support polygon,
 * and the face lain on is a stable one; the instance's shadow in *out. */
static void check_resting(const struct plan *plan, const struct frame_instance *fi, double height,
			  struct polygon *out)
{
	const struct plan_asset *a = &plan->assets[fi->asset];
	vec3 *points;
	int n = asset_points(a, &points);
	double lowest = INFINITY;
	for (int i = 0; i < n; i++) {
		points[i] = xform_point(&fi->to_world, points[i]);
		lowest = fmin(lowest, points[i].y);
	}
	if (fabs(lowest - height) > 2e-5)
		fail_msg("%s lies %g above its surface", a->name, lowest - height);
	struct polygon *support = malloc(sizeof(*support));
	shadow(points, n, height, 2e-5, support);
	vec3 com = xform_point(&fi->to_world, a->rest->centre_of_mass);
	if (!inside(support, com.x, com.z, 1e-7))
		fail_msg("%s's centre of mass is not over the %d-gon it stands on", a->name, support->count);
	assert_true(a->rest->faces[face_lain_on(a->rest, &fi->to_world)].stable);
	shadow(points, n, INFINITY, 0, out);
	free(support), free(points);
}

static void check_frame(const struct plan *plan, const struct frame *frame, int first, double height,
			struct placed *placed, int *props)
{
	for (int k = first; k < frame->instance_count; k++) {
		const struct frame_instance *fi = &frame->instances[k];
		if (!plan->assets[fi->asset].rest)
			continue;
		assert_true(*props < MAX_PLACED);
		check_resting(plan, fi, height, &placed[*props].shadow);
		for (int j = 0; j < *props; j++)
			if (overlap(&placed[j].shadow, &placed[*props].shadow))
				fail_msg("frame %lld: two resting props overlap", (long long)frame->index);
		(*props)++;
	}
}

static void resting_props_touch_stand_and_keep_apart(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE
		"scatter:\n"
		"  - {name: floor_props, assets: [book, brick, ell, mug, crate, stapler], material: grey, count: 6,\n"
		"     onto: {rectangle: {x: [-1.5, 1.5], z: [-1.5, 1.5], height: 0.25}}, rotation: resting,\n"
		"     rotation_y: {uniform: [0, 360]}, scale: {uniform: [0.8, 1.2]}, no_overlap: true}\n");
	struct plan *on_desk = compile(BASE
		"objects:\n"
		"  - {name: desk, asset: desk, material: grey, position: {uniform: [[-1, 0.7, -1], [1, 0.7, 1]]},\n"
		"     rotation: {uniform: [[0, 0, 0], [0, 180, 0]]}}\n"
		"scatter:\n"
		"  - {name: desk_props, assets: [book, ell, mug, stapler], material: grey, count: 4,\n"
		"     onto: {object: desk, margin: 0.1}, rotation: resting, rotation_y: {uniform: [0, 360]},\n"
		"     no_overlap: true}\n");
	struct frame frame;
	struct placed *placed = malloc(MAX_PLACED * sizeof(*placed));
	int total = 0;
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < PHYSICS_FRAMES; i++) {
		int props = 0;
		sample_frame(plan, 7, i, &frame);
		check_frame(plan, &frame, 0, 0.25, placed, &props);
		total += props;
	}
	frame_finish(&frame);
	assert_true(frame_init(&frame, on_desk));
	for (int i = 0; i < PHYSICS_FRAMES; i++) {
		int props = 0;
		sample_frame(on_desk, 7, i, &frame);
		const struct frame_instance *desk = &frame.instances[0];
		double top = xform_point(&desk->to_world, on_desk->assets[desk->asset].bounds_max).y;
		check_frame(on_desk, &frame, 1, top, placed, &props);
		total += props;
	}
	frame_finish(&frame);
	assert_true(total > PHYSICS_FRAMES * 6); /* most props placed */
	free(placed);
	plan_destroy(plan);
	plan_destroy(on_desk);
}

/* ---- Stacks ------------------------------------------------------------ */

/* A placed prop's world points, heights and shadow, for stacks. */
struct prop {
	const struct frame_instance *fi;
	vec3 *points;
	int count;
	double low, high;
	struct polygon shadow, top; /* the top: the shadow of its highest points */
};

static void prop_of(const struct plan *plan, const struct frame_instance *fi, struct prop *p)
{
	p->fi = fi;
	p->count = asset_points(&plan->assets[fi->asset], &p->points);
	p->low = INFINITY, p->high = -INFINITY;
	for (int i = 0; i < p->count; i++) {
		p->points[i] = xform_point(&fi->to_world, p->points[i]);
		p->low = fmin(p->low, p->points[i].y), p->high = fmax(p->high, p->points[i].y);
	}
	shadow(p->points, p->count, INFINITY, 0, &p->shadow);
	vec3 *top = malloc((size_t)p->count * sizeof(*top));
	int n = 0;
	for (int i = 0; i < p->count; i++)
		if (p->points[i].y >= p->high - 2e-5)
			top[n++] = p->points[i];
	shadow(top, n, INFINITY, 0, &p->top);
	free(top);
}

/* A stacked prop stands on an item of the group under it: its lowest
 * point at that item's top, its centre of mass over that top (and, by
 * check_resting, over its own face: so over where the two meet). */
static bool stands_on(const struct plan *plan, const struct prop *p, const struct prop *under)
{
	vec3 com = xform_point(&p->fi->to_world, plan->assets[p->fi->asset].rest->centre_of_mass);
	return fabs(p->low - under->high) < 2e-5 && inside(&under->top, com.x, com.z, 1e-7);
}

enum { STACK_FRAMES = 200, STACK_MOST = 32 };

static void stacked_props_stand_on_the_props_under_them_and_keep_apart(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE
		"scatter:\n"
		"  - {name: books, assets: [book, crate, brick], material: grey, count: 5,\n"
		"     onto: {rectangle: {x: [-0.5, 0.5], z: [-0.5, 0.5], height: 0.25}}, rotation: resting,\n"
		"     rotation_y: {uniform: [0, 360]}, no_overlap: true}\n"
		"  - {name: on_books, assets: [book, brick, ell, mug, stapler], material: grey, count: 6,\n"
		"     onto: {group: books, margin: 0.005}, rotation: resting, rotation_y: {uniform: [0, 360]},\n"
		"     scale: {uniform: [0.4, 1]}, no_overlap: true}\n"
		"  - {name: on_top, assets: [brick], material: grey, count: 2, onto: {group: on_books},\n"
		"     rotation: resting, scale: 0.3, no_overlap: true}\n");
	const char *groups[] = {"books", "on_books", "on_top"};
	int placed[3] = {0};
	struct frame frame;
	struct prop *props = malloc(STACK_MOST * sizeof(*props));
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < STACK_FRAMES; i++) {
		sample_frame(plan, 11, i, &frame);
		assert_true(frame.instance_count <= STACK_MOST);
		for (int k = 0; k < frame.instance_count; k++) {
			const struct frame_instance *fi = &frame.instances[k];
			int level = strcmp(fi->name, groups[0]) == 0 ? 0 : strcmp(fi->name, groups[1]) == 0 ? 1 : 2;
			struct polygon *unused = malloc(sizeof(*unused));
			prop_of(plan, fi, &props[k]);
			check_resting(plan, fi, level == 0 ? 0.25 : props[k].low, unused);
			free(unused);
			placed[level]++;
			bool supported = level == 0;
			for (int j = 0; j < k && !supported; j++)
				supported = strcmp(frame.instances[j].name, groups[level - 1]) == 0 &&
					    stands_on(plan, &props[k], &props[j]);
			if (!supported)
				fail_msg("frame %d: a prop of %s stands on nothing of %s", i, fi->name, groups[level - 1]);
			for (int j = 0; j < k; j++)
				if (props[j].high > props[k].low + 2e-5 && props[k].high > props[j].low + 2e-5 &&
				    overlap(&props[j].shadow, &props[k].shadow))
					fail_msg("frame %d: a prop of %s meets one of %s", i, fi->name, frame.instances[j].name);
		}
		for (int k = 0; k < frame.instance_count; k++)
			free(props[k].points);
	}
	/* most of each level placed, the top ones too */
	assert_true(placed[0] > STACK_FRAMES * 4);
	assert_true(placed[1] > STACK_FRAMES * 3);
	assert_true(placed[2] > STACK_FRAMES / 2);
	frame_finish(&frame);
	free(props);
	plan_destroy(plan);
}

enum { ODDS_FRAMES = 1500, ODDS_COUNT = 8 };

static void faces_are_lain_on_as_often_as_a_drop_lands_on_them(void **state)
{
	(void)state;
	struct plan *plan = compile(BASE "scatter: [{name: props, assets: [book, ell, mug, stapler], count: 8, "
				    "onto: {rectangle: {x: [0, 1], z: [0, 1], height: 0}}, rotation: resting}]\n");
	static int counts[8][4096];
	int drawn[8] = {0};
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	for (int i = 0; i < ODDS_FRAMES; i++) {
		sample_frame(plan, 3, i, &frame);
		for (int k = 0; k < frame.instance_count; k++) {
			const struct frame_instance *fi = &frame.instances[k];
			const struct plan_rest *rest = plan->assets[fi->asset].rest;
			assert_true(fi->asset < 8 && rest->face_count <= 4096);
			counts[fi->asset][face_lain_on(rest, &fi->to_world)]++;
			drawn[fi->asset]++;
		}
	}
	int unstable_seen = 0;
	for (int a = 0; a < plan->asset_count; a++) {
		const struct plan_rest *rest = plan->assets[a].rest;
		for (int f = 0; rest && f < rest->face_count; f++) {
			double n = drawn[a], p = rest->faces[f].probability, k = counts[a][f];
			unstable_seen += !rest->faces[f].stable && k > 0;
			if (fabs(k - n * p) > 5 * sqrt(n * p * (1 - p)) + 1)
				fail_msg("%s face %d: %g of %g, expected %g", plan->assets[a].name, f, k, n, n * p);
		}
	}
	assert_int_equal(unstable_seen, 0);
	frame_finish(&frame);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(box_has_six_stable_faces_with_closed_form_odds),
		cmocka_unit_test(ell_has_unstable_faces_that_roll_to_stable_ones),
		cmocka_unit_test(resting_props_touch_stand_and_keep_apart),
		cmocka_unit_test(faces_are_lain_on_as_often_as_a_drop_lands_on_them),
		cmocka_unit_test(stacked_props_stand_on_the_props_under_them_and_keep_apart),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
