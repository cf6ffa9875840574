/* test_raster.c: the ground truth agrees with an independent
 * rasterization of the scene's triangles.
 *
 * For random camera poses over the office example, the test builds every
 * instance's triangles itself from the plan (a box's 12 triangles; a
 * cylinder as the 48-sided prism that embree.c documents, first vertex on
 * +X; a sphere analytically, ray against sphere, per pixel), moves them
 * with the frame's transforms into camera space, clips them against a
 * near plane, projects them with the frame's intrinsics, and rasterizes
 * pixel centres with a z-buffer in double precision, interpolating
 * 1/depth. Nothing of the renderer is used but its output: the instance
 * mask must agree everywhere except a one-pixel border around each
 * region of the reference, and depth within 1e-4 relative.
 *
 * It also checks the renderer's fast path against its plain one: camera
 * rays traced in 16-wide packets and one by one. */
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
#include "office_fixture.h"
#include "render.h"
#include "render_knobs.h"
#include "sample.h"
#include "slot.h"

enum { W = 160, H = 120, FRAMES = 6, SEGMENTS = 48 };
static const double NEAR = 1e-3;

typedef struct { double x, y, z; } dvec;

/* Camera space: x right, y up, depth forward (metres along the axis). */
static dvec to_camera(const struct frame_camera *cam, vec3 w)
{
	double px = w.x - cam->position.x, py = w.y - cam->position.y, pz = w.z - cam->position.z;
	return (dvec){px * cam->right.x + py * cam->right.y + pz * cam->right.z,
		      px * cam->true_up.x + py * cam->true_up.y + pz * cam->true_up.z,
		      -(px * cam->back.x + py * cam->back.y + pz * cam->back.z)};
}

struct raster {
	double depth[W * H];
	uint16_t id[W * H];
};

static double edge(double ax, double ay, double bx, double by, double px, double py)
{
	return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

/* One projected triangle with per-vertex depth, into the z-buffer. */
static void fill(struct raster *r, const struct frame_camera *cam, const dvec v[3], uint16_t id)
{
	double sx[3], sy[3];
	for (int k = 0; k < 3; k++) {
		sx[k] = cam->cx + cam->fx * v[k].x / v[k].z;
		sy[k] = cam->cy - cam->fy * v[k].y / v[k].z;
	}
	double area = edge(sx[0], sy[0], sx[1], sy[1], sx[2], sy[2]);
	if (area == 0)
		return;
	int x0 = (int)floor(fmin(sx[0], fmin(sx[1], sx[2]))), x1 = (int)ceil(fmax(sx[0], fmax(sx[1], sx[2])));
	int y0 = (int)floor(fmin(sy[0], fmin(sy[1], sy[2]))), y1 = (int)ceil(fmax(sy[0], fmax(sy[1], sy[2])));
	x0 = x0 < 0 ? 0 : x0, y0 = y0 < 0 ? 0 : y0;
	x1 = x1 > W ? W : x1, y1 = y1 > H ? H : y1;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++) {
			double px = x + 0.5, py = y + 0.5;
			double w0 = edge(sx[1], sy[1], sx[2], sy[2], px, py) / area;
			double w1 = edge(sx[2], sy[2], sx[0], sy[0], px, py) / area;
			double w2 = 1 - w0 - w1;
			if (w0 < 0 || w1 < 0 || w2 < 0)
				continue;
			/* 1/depth is linear in screen space. */
			double depth = 1 / (w0 / v[0].z + w1 / v[1].z + w2 / v[2].z);
			size_t i = (size_t)y * W + (size_t)x;
			if (depth < r->depth[i])
				r->depth[i] = depth, r->id[i] = id;
		}
}

/* Clip a triangle against depth >= NEAR (Sutherland-Hodgman) and fill
 * the fan of what is left. */
static void triangle(struct raster *r, const struct frame_camera *cam, const xform *t, vec3 a, vec3 b,
		     vec3 c, uint16_t id)
{
	dvec in[3] = {to_camera(cam, xform_point(t, a)), to_camera(cam, xform_point(t, b)),
		      to_camera(cam, xform_point(t, c))};
	dvec out[4];
	int n = 0;
	for (int k = 0; k < 3; k++) {
		dvec p = in[k], q = in[(k + 1) % 3];
		if (p.z >= NEAR)
			out[n++] = p;
		if ((p.z >= NEAR) != (q.z >= NEAR)) {
			double s = (NEAR - p.z) / (q.z - p.z);
			out[n++] = (dvec){p.x + s * (q.x - p.x), p.y + s * (q.y - p.y), NEAR};
		}
	}
	for (int k = 1; k + 1 < n; k++)
		fill(r, cam, (dvec[3]){out[0], out[k], out[k + 1]}, id);
}

static void box(struct raster *r, const struct frame_camera *cam, const xform *t, vec3 s, vec3 o,
		uint16_t id)
{
	vec3 v[8];
	for (int i = 0; i < 8; i++)
		v[i] = v3(o.x + ((i & 1) ? 0.5f : -0.5f) * s.x, o.y + ((i & 2) ? 0.5f : -0.5f) * s.y,
			  o.z + ((i & 4) ? 0.5f : -0.5f) * s.z);
	/* Two triangles per face, the quads of the cube's six faces. */
	static const int quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
					{2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
	for (int f = 0; f < 6; f++) {
		triangle(r, cam, t, v[quads[f][0]], v[quads[f][1]], v[quads[f][2]], id);
		triangle(r, cam, t, v[quads[f][0]], v[quads[f][2]], v[quads[f][3]], id);
	}
}

static void cylinder(struct raster *r, const struct frame_camera *cam, const xform *t, float radius,
		     float height, vec3 o, uint16_t id)
{
	for (int i = 0; i < SEGMENTS; i++) {
		double a0 = 2 * M_PI * i / SEGMENTS, a1 = 2 * M_PI * (i + 1) / SEGMENTS;
		vec3 p0 = v3(o.x + radius * (float)cos(a0), 0, o.z - radius * (float)sin(a0));
		vec3 p1 = v3(o.x + radius * (float)cos(a1), 0, o.z - radius * (float)sin(a1));
		float lo = o.y - 0.5f * height, hi = o.y + 0.5f * height;
		vec3 b0 = v3(p0.x, lo, p0.z), b1 = v3(p1.x, lo, p1.z);
		vec3 t0 = v3(p0.x, hi, p0.z), t1 = v3(p1.x, hi, p1.z);
		triangle(r, cam, t, b0, b1, t1, id);
		triangle(r, cam, t, b0, t1, t0, id);
		triangle(r, cam, t, v3(o.x, lo, o.z), b1, b0, id);
		triangle(r, cam, t, v3(o.x, hi, o.z), t0, t1, id);
	}
}

/* A sphere: per pixel, the ray from the camera against the sphere. */
static void sphere(struct raster *r, const struct frame_camera *cam, const xform *t, float radius,
		   vec3 o, uint16_t id)
{
	dvec c = to_camera(cam, xform_point(t, o));
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			dvec d = {(x + 0.5 - cam->cx) / cam->fx, (cam->cy - (y + 0.5)) / cam->fy, 1};
			double dd = d.x * d.x + d.y * d.y + 1, b = d.x * c.x + d.y * c.y + d.z * c.z;
			double cc = c.x * c.x + c.y * c.y + c.z * c.z - (double)radius * radius;
			double disc = b * b - dd * cc;
			if (disc < 0)
				continue;
			double s = (b - sqrt(disc)) / dd; /* depth, since d.z = 1 */
			size_t i = (size_t)y * W + (size_t)x;
			if (s > NEAR && s < r->depth[i])
				r->depth[i] = s, r->id[i] = id;
		}
}

static void rasterize(const struct plan *plan, const struct frame *frame, struct raster *r)
{
	for (int i = 0; i < W * H; i++)
		r->depth[i] = INFINITY, r->id[i] = 0;
	for (int k = 0; k < frame->instance_count; k++) {
		const struct frame_instance *fi = &frame->instances[k];
		const struct plan_asset *asset = &plan->assets[fi->asset];
		for (int p = 0; p < asset->part_count; p++) {
			const struct plan_part *part = &asset->parts[p];
			uint16_t id = (uint16_t)(k + 1);
			switch (part->shape) {
			case PLAN_SHAPE_BOX: box(r, &frame->camera, &fi->to_world, part->size, part->offset, id); break;
			case PLAN_SHAPE_CYLINDER:
				cylinder(r, &frame->camera, &fi->to_world, part->size.x, part->size.y, part->offset, id);
				break;
			case PLAN_SHAPE_SPHERE:
				sphere(r, &frame->camera, &fi->to_world, part->size.x, part->offset, id);
				break;
			case PLAN_SHAPE_MESH: fail_msg("the office has no meshes"); break;
			}
		}
	}
}

/* Every pixel of the 3x3 neighbourhood has the same reference id. */
static bool interior(const struct raster *r, int x, int y)
{
	uint16_t id = r->id[(size_t)y * W + (size_t)x];
	for (int dy = -1; dy <= 1; dy++)
		for (int dx = -1; dx <= 1; dx++) {
			int u = x + dx, v = y + dy;
			if (u >= 0 && u < W && v >= 0 && v < H && r->id[(size_t)v * W + (size_t)u] != id)
				return false;
		}
	return true;
}

static void masks_match_rasterized_office(void **state)
{
	(void)state;
	struct plan *plan = office_plan(W, H, 0);
	plan->output.enabled[PLAN_OUT_RGB] = false;
	char err[256];
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	struct slot slot;
	assert_true(slot_init(&slot, plan));
	static struct raster ref;
	long compared = 0;
	for (int f = 0; f < FRAMES; f++) {
		sample_frame(plan, 42, f, &slot.frame);
		assert_true(render_slot(scene, plan, &slot, err, sizeof err));
		rasterize(plan, &slot.frame, &ref);
		for (int y = 0; y < H; y++)
			for (int x = 0; x < W; x++) {
				if (!interior(&ref, x, y))
					continue;
				size_t i = (size_t)y * W + (size_t)x;
				if (slot.instance[i] != ref.id[i])
					fail_msg("frame %d pixel (%d, %d): instance %d, the raster has %d", f, x, y,
						 slot.instance[i], ref.id[i]);
				if (isinf(ref.depth[i]) != isinf(slot.depth[i]) ||
				    (isfinite(ref.depth[i]) &&
				     fabs(slot.depth[i] - ref.depth[i]) > 1e-4 * ref.depth[i]))
					fail_msg("frame %d pixel (%d, %d): depth %.7f, the raster has %.7f", f, x,
						 y, slot.depth[i], ref.depth[i]);
				compared++;
			}
	}
	/* Most pixels are interior; the test is not vacuous. */
	assert_true(compared > (long)FRAMES * W * H * 8 / 10);
	slot_finish(&slot);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

/* Rays in 16-wide packets (the fast path: camera, truth, bounce and
 * shadow rays) and one by one (the plain one) give the same masks and
 * depth, and the same colour but for the last bits of a float. */
static void packets_match_single_rays(void **state)
{
	(void)state;
	struct plan *plan = office_plan(64, 48, 2);
	char err[256];
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	struct slot a, b;
	assert_true(slot_init(&a, plan) && slot_init(&b, plan));
	for (int f = 0; f < 3; f++) {
		sample_frame(plan, 7, f, &a.frame);
		sample_frame(plan, 7, f, &b.frame);
		render_scene_use_packets(scene, true);
		assert_true(render_slot(scene, plan, &a, err, sizeof err));
		render_scene_use_packets(scene, false);
		assert_true(render_slot(scene, plan, &b, err, sizeof err));
		size_t n = (size_t)a.width * (size_t)a.height;
		assert_memory_equal(a.instance, b.instance, n * sizeof(uint16_t));
		assert_memory_equal(a.semantic, b.semantic, n);
		for (size_t i = 0; i < n; i++) {
			if (!(fabsf(a.depth[i] - b.depth[i]) <= 1e-5f * a.depth[i]) && a.depth[i] != b.depth[i])
				fail_msg("frame %d pixel %zu: depth %.7f (packet) %.7f (single)", f, i, a.depth[i],
					 b.depth[i]);
			for (int c = 0; c < 3; c++)
				if (fabsf(a.rgb_linear[3 * i + c] - b.rgb_linear[3 * i + c]) > 1e-3f * (1 + a.rgb_linear[3 * i + c]))
					fail_msg("frame %d pixel %zu: colour %.6f (packet) %.6f (single)", f, i,
						 a.rgb_linear[3 * i + c], b.rgb_linear[3 * i + c]);
		}
	}
	slot_finish(&a);
	slot_finish(&b);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

/* The benchmark's trace-only measure logs every packet and traces it
 * again; the frame it measures must be the very frame it would render
 * otherwise, byte for byte, and the ray counts must add up: one truth ray
 * and `subframes` camera rays per pixel, and the replay traces them all. */
static void trace_only_changes_nothing(void **state)
{
	(void)state;
	struct plan *plan = office_plan(48, 32, 3);
	char err[256];
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	struct slot a, b;
	assert_true(slot_init(&a, plan) && slot_init(&b, plan));
	sample_frame(plan, 3, 5, &a.frame);
	sample_frame(plan, 3, 5, &b.frame);
	assert_true(render_slot(scene, plan, &a, err, sizeof err));
	struct render_timing plain = *render_last_timing(scene);
	render_scene_measure_trace_only(scene, true);
	assert_true(render_slot(scene, plan, &b, err, sizeof err));
	struct render_timing measured = *render_last_timing(scene);
	size_t n = (size_t)a.width * (size_t)a.height;
	assert_memory_equal(a.rgb, b.rgb, 3 * n);
	assert_memory_equal(a.rgb_linear, b.rgb_linear, 3 * n * sizeof(float));
	assert_memory_equal(a.instance, b.instance, n * sizeof(uint16_t));
	assert_memory_equal(a.depth, b.depth, n * sizeof(float));
	assert_int_equal(plain.rays[RENDER_RAYS_TRUTH], n);
	assert_int_equal(plain.rays[RENDER_RAYS_CAMERA], 3 * n);
	for (int k = 0; k < RENDER_RAY_KINDS; k++)
		assert_int_equal(plain.rays[k], measured.rays[k]);
	assert_true(plain.rays[RENDER_RAYS_BOUNCE] > 0 && plain.rays[RENDER_RAYS_SHADOW] > 0);
	assert_true(plain.trace_only_s == 0.0 && measured.trace_only_s > 0.0);
	slot_finish(&a);
	slot_finish(&b);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(masks_match_rasterized_office),
		cmocka_unit_test(packets_match_single_rays),
		cmocka_unit_test(trace_only_changes_nothing),
	};
	return cmocka_run_group_tests_name("render_raster", tests, NULL, NULL);
}
