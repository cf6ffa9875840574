/* truth.c: the ground truth, from one unjittered ray per pixel centre
 * (docs/design.md, decision 4).
 *
 * Per pixel: the closest hit's instance id and class id, its depth along
 * the optical axis, and its geometric normal in camera space (OpenGL
 * convention: +X right, +Y up, +Z towards the camera, turned to face the
 * camera), or, when the scene asks, the normal it is shaded with. A ray that escapes is `unlabeled`, instance 0, depth +inf and
 * normal (0, 0, 0).
 *
 * Per instance, once the masks are done:
 *   - pixel count and tight box, counted from the instance mask;
 *   - the 8 corners of its asset's box, in the world and projected;
 *   - its visible fraction: the same pixel-centre rays are traced against
 *     the instance alone (its own one-instance Embree scene), which counts
 *     the pixels it would cover if nothing stood in front of it. Only the
 *     pixels inside its projected 3D box can be covered, so only those are
 *     traced (all of them when a corner is behind the camera). */
#include "render_internal.h"
#include "paths.h"

#include <math.h>

/* ---- Pixels ------------------------------------------------------------- */

/* Store what the centre ray of pixel i, along dir, hit. */
static void store(const struct render_ctx *ctx, size_t i, vec3 dir, const struct embree_hit *hit)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	struct slot *slot = ctx->slot;
	float *normal = slot->normal + 3 * i;
	if (!hit->hit) {
		slot->instance[i] = 0;
		slot->semantic[i] = ctx->plan->unlabeled_id;
		slot->depth[i] = INFINITY;
		normal[0] = normal[1] = normal[2] = 0.0f;
		return;
	}
	slot->instance[i] = (uint16_t)(hit->instance + 1);
	slot->semantic[i] = ctx->frame->instances[hit->instance].class_id;
	/* Depth is the distance along the optical axis, not along the ray. */
	slot->depth[i] = hit->t * -v3_dot(dir, cam->back);
	vec3 n = v3_dot(hit->normal, dir) < 0.0f ? hit->normal : v3_scale(hit->normal, -1.0f);
	if (ctx->plan->output.shading_normals && !ctx->looks[hit->instance].plain) {
		struct render_bsdf unused;
		surface_shade(ctx, hit, v3_add(cam->position, v3_scale(dir, hit->t)), n, &unused, &n);
	}
	normal[0] = v3_dot(n, cam->right);
	normal[1] = v3_dot(n, cam->true_up);
	normal[2] = v3_dot(n, cam->back);
}

void render_truth_block(const struct render_ctx *ctx, int x0, int y0, int x1, int y1)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	struct embree_packet rays = {.coherent = true};
	vec3 dirs[16];
	uint32_t n = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++, n++) {
			dirs[n] = camera_ray(cam, (float)x + 0.5f, (float)y + 0.5f);
			embree_packet_set(&rays, n, cam->position, dirs[n], INFINITY);
			rays.active |= 1u << n;
		}
	struct embree_hit hits[16];
	render_trace(ctx, RENDER_RAYS_TRUTH, &rays, hits);
	n = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++, n++)
			store(ctx, (size_t)y * (size_t)cam->width + (size_t)x, dirs[n], &hits[n]);
}

/* ---- Instances ---------------------------------------------------------- */

/* Corner c of the asset's box: x max if c & 1, y max if c & 2, z max if c & 4. */
static void project_box(const struct plan_asset *asset, const struct frame_instance *fi,
			const struct frame_camera *cam, struct slot_instance_stats *s)
{
	for (int c = 0; c < 8; c++) {
		vec3 local = v3((c & 1) ? asset->bounds_max.x : asset->bounds_min.x,
				(c & 2) ? asset->bounds_max.y : asset->bounds_min.y,
				(c & 4) ? asset->bounds_max.z : asset->bounds_min.z);
		vec3 w = xform_point(&fi->to_world, local);
		float u, v, depth;
		camera_project(cam, w, &u, &v, &depth);
		s->box3d_world[c] = w;
		s->box3d_image[c] = v3(u, v, depth);
	}
}

/* Through a distorting lens the box's straight edges are curves, which
 * may bulge past its corners' bounds: the bounds of EDGE_POINTS points
 * along each of its 12 edges as well, the corners included. False: one
 * is behind the camera. */
enum { EDGE_POINTS = 16 };

static bool distorted_box_bounds(const struct slot_instance_stats *s, const struct frame_camera *cam,
				 float *lo_u, float *lo_v, float *hi_u, float *hi_v)
{
	for (int a = 0; a < 8; a++)
		for (int axis = 1; axis < 8; axis <<= 1) {
			if (a & axis)
				continue; /* each edge once, from its lower corner */
			vec3 p0 = s->box3d_world[a], p1 = s->box3d_world[a | axis];
			for (int i = 0; i <= EDGE_POINTS; i++) {
				float t = (float)i / EDGE_POINTS, u, v, depth;
				camera_project(cam, v3_add(p0, v3_scale(v3_sub(p1, p0), t)), &u, &v, &depth);
				if (!(depth > 1e-6f))
					return false;
				*lo_u = fminf(*lo_u, u), *hi_u = fmaxf(*hi_u, u);
				*lo_v = fminf(*lo_v, v), *hi_v = fmaxf(*hi_v, v);
			}
		}
	return true;
}

/* The pixels whose centres the projected box can cover: [x0, x1) x [y0, y1). */
static void box_pixels(const struct slot_instance_stats *s, const struct frame_camera *cam, int *x0,
		       int *y0, int *x1, int *y1)
{
	float lo_u = INFINITY, lo_v = INFINITY, hi_u = -INFINITY, hi_v = -INFINITY;
	*x0 = 0, *y0 = 0, *x1 = cam->width, *y1 = cam->height;
	for (int c = 0; c < 8; c++) {
		vec3 p = s->box3d_image[c];
		if (!(p.z > 1e-6f))
			return; /* a corner behind the camera: the whole image */
		lo_u = fminf(lo_u, p.x), hi_u = fmaxf(hi_u, p.x);
		lo_v = fminf(lo_v, p.y), hi_v = fmaxf(hi_v, p.y);
	}
	if (cam->distorted && !distorted_box_bounds(s, cam, &lo_u, &lo_v, &hi_u, &hi_v))
		return;
	/* Held near the image before they become ints: a corner just in front
	 * of the camera projects further out than an int reaches. */
	float w = (float)cam->width, h = (float)cam->height;
	lo_u = fminf(fmaxf(lo_u, -2.0f), w + 2.0f), hi_u = fminf(fmaxf(hi_u, -2.0f), w + 2.0f);
	lo_v = fminf(fmaxf(lo_v, -2.0f), h + 2.0f), hi_v = fminf(fmaxf(hi_v, -2.0f), h + 2.0f);
	/* A pixel centre is at i + 0.5; one pixel of margin for rounding. */
	int a = (int)floorf(lo_u) - 1, b = (int)ceilf(hi_u) + 1;
	int c = (int)floorf(lo_v) - 1, d = (int)ceilf(hi_v) + 1;
	*x0 = a > 0 ? a : 0, *x1 = b < cam->width ? b : cam->width;
	*y0 = c > 0 ? c : 0, *y1 = d < cam->height ? d : cam->height;
	/* A box wholly off the image is no pixel, not a negative count. */
	*x1 = *x1 > *x0 ? *x1 : *x0, *y1 = *y1 > *y0 ? *y1 : *y0;
}

static uint32_t unoccluded_pixels(const struct render_ctx *ctx, int instance,
				  const struct slot_instance_stats *s)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	int x0, y0, x1, y1;
	box_pixels(s, cam, &x0, &y0, &x1, &y1);
	/* Sixteen neighbouring pixel-centre rays at a time, as one packet. */
	render_this_thread(ctx)->rays[RENDER_RAYS_VISIBLE] += (uint64_t)(x1 - x0) * (uint64_t)(y1 - y0);
	uint32_t count = 0;
	vec3 dirs[16];
	int n = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++) {
			dirs[n++] = camera_ray(cam, (float)x + 0.5f, (float)y + 0.5f);
			if (n == 16) {
				count += (uint32_t)embree_occluded16_solo(ctx->embree, instance, cam->position, dirs, n);
				n = 0;
			}
		}
	if (n > 0)
		count += (uint32_t)embree_occluded16_solo(ctx->embree, instance, cam->position, dirs, n);
	return count;
}

void render_truth_instances(const struct render_ctx *ctx, int threads)
{
	struct slot *slot = ctx->slot;
	const struct frame *frame = ctx->frame;
	slot_count_instances(slot);
	int n = frame->instance_count;
	/* One instance per task: each count is a sum over the same pixels
	 * whichever thread does it, so the result is the same for any -j. */
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
	for (int i = 0; i < n; i++) {
		struct slot_instance_stats *s = &slot->stats[i];
		const struct frame_instance *fi = &frame->instances[i];
		project_box(&ctx->plan->assets[fi->asset], fi, &frame->camera, s);
		s->unoccluded_pixels = unoccluded_pixels(ctx, i, s);
		/* A pixel the instance wins is one it covers alone; the guard
		 * only keeps a float corner case from reading above 1. */
		uint32_t covered = s->unoccluded_pixels > s->pixels ? s->unoccluded_pixels : s->pixels;
		s->visible_fraction = covered > 0 ? (float)s->pixels / (float)covered : 0.0f;
	}
}
