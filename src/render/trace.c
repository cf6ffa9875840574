/* trace.c: the path tracer and the ground-truth pass (see render.h).
 *
 * Per pixel, in this order:
 *   1. Ground truth: one ray through the pixel centre. Its closest hit gives
 *      the instance id, the class id, and the depth along the optical axis.
 *   2. Colour: `subframes` rays jittered over the pixel, each followed as a
 *      diffuse path. At every vertex the sphere lights are sampled directly
 *      (next-event estimation: pick a direction in the cone the sphere
 *      subtends, trace a shadow ray); then the path continues in a cosine-
 *      distributed direction. A path that escapes sees the dome.
 *   3. Resolve: the mean of the subframes, clipped to [0, 1], sRGB-encoded.
 *
 * The lamps are not Embree geometry: they light the scene but are never hit
 * by a camera or bounce ray, so their light is counted exactly once (by
 * next-event estimation) and they never appear in the masks. */
#include "render.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "embree.h"
#include "rng.h"

enum { TILE = 16 };

/* Counters within one sample's stream: two for the pixel jitter, then a
 * block of RNG_PER_BOUNCE per path vertex (two for the bounce direction,
 * two per sphere light). */
enum { RNG_PER_BOUNCE = 2 + 2 * PLAN_MAX_SPHERE_LIGHTS };

/* The pixel stream of a frame: stream numbers below 2^16 are reserved for
 * the renderer; scene streams are 64-bit hashes of names. */
enum { STREAM_PIXELS = 1 };

/* Surface offset along the normal for rays leaving a surface, in metres:
 * far above float rounding at room scale, far below any scene detail. */
static const float RAY_EPSILON = 1e-4f;

struct render_scene {
	struct embree_scene *embree;
	int threads;
};

/* What every pixel of one frame needs to know. */
struct frame_context {
	const struct embree_scene *embree;
	const struct frame *frame;
	const struct plan *plan;
	struct slot *slot;
	uint64_t pixel_key;
};

struct render_scene *render_scene_create(const struct plan *plan, int threads, char *err,
					 size_t err_size)
{
	struct render_scene *scene = calloc(1, sizeof(*scene));
	if (!scene) {
		snprintf(err, err_size, "out of memory");
		return NULL;
	}
	scene->threads = threads > 0 ? threads : omp_get_num_procs();
	scene->embree = embree_scene_create(plan, plan_max_instances(plan), scene->threads, err,
					    err_size);
	if (!scene->embree) {
		free(scene);
		return NULL;
	}
	return scene;
}

void render_scene_destroy(struct render_scene *scene)
{
	if (!scene)
		return;
	embree_scene_destroy(scene->embree);
	free(scene);
}

/* ---- Camera ------------------------------------------------------------- */

/* Direction of the ray through image point (px, py), in pixels from the
 * top-left corner: the pinhole looks down -back, +y of the image is down. */
static vec3 camera_ray(const struct frame_camera *cam, float px, float py)
{
	vec3 d = v3_sub(v3_add(v3_scale(cam->right, (px - cam->cx) / cam->fx),
			       v3_scale(cam->true_up, (cam->cy - py) / cam->fy)),
			cam->back);
	return v3_norm(d);
}

/* ---- Sampling helpers --------------------------------------------------- */

/* An orthonormal basis around n (Duff et al., "Building an Orthonormal
 * Basis, Revisited", JCGT 2017): branch-free and continuous. */
static void basis_around(vec3 n, vec3 *t, vec3 *b)
{
	float sign = copysignf(1.0f, n.z);
	float a = -1.0f / (sign + n.z);
	float c = n.x * n.y * a;
	*t = v3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
	*b = v3(c, sign + n.y * n.y * a, -n.y);
}

static vec3 from_local(vec3 n, float x, float y, float z)
{
	vec3 t, b;
	basis_around(n, &t, &b);
	return v3_add(v3_add(v3_scale(t, x), v3_scale(b, y)), v3_scale(n, z));
}

/* Cosine-weighted direction about n: pdf = cos(theta) / pi, which cancels
 * the Lambertian BRDF's cosine and 1/pi, so the throughput just picks up
 * the albedo. */
static vec3 sample_cosine(vec3 n, float u1, float u2)
{
	float r = sqrtf(u1), phi = 2.0f * (float)M_PI * u2;
	return from_local(n, r * cosf(phi), r * sinf(phi), sqrtf(fmaxf(0.0f, 1.0f - u1)));
}

/* Direct light from one sphere lamp at point p with normal n: sample a
 * direction uniformly in the cone the sphere subtends (pdf = 1/solid angle)
 * and trace a shadow ray to the sphere's surface. */
static vec3 sphere_light_direct(const struct frame_context *fc, const struct frame_sphere_light *light,
				vec3 p, vec3 n, float u1, float u2)
{
	vec3 to_centre = v3_sub(light->position, p);
	float dist2 = v3_dot(to_centre, to_centre), r2 = light->radius * light->radius;
	if (dist2 <= r2)
		return v3(0, 0, 0);
	float dist = sqrtf(dist2);
	vec3 w = v3_scale(to_centre, 1.0f / dist);
	float sin2_max = r2 / dist2;
	float cos_max = sqrtf(1.0f - sin2_max);
	float one_minus_cos_max = sin2_max / (1.0f + cos_max); /* exact for small cones */
	float cos_t = 1.0f - u1 * one_minus_cos_max;
	float sin_t = sqrtf(fmaxf(0.0f, 1.0f - cos_t * cos_t));
	float phi = 2.0f * (float)M_PI * u2;
	vec3 dir = from_local(w, sin_t * cosf(phi), sin_t * sinf(phi), cos_t);
	float cos_surface = v3_dot(n, dir);
	if (cos_surface <= 0.0f)
		return v3(0, 0, 0);
	/* Distance to the near side of the sphere along dir. */
	float along = dist * cos_t;
	float t_light = along - sqrtf(fmaxf(0.0f, r2 - dist2 * sin_t * sin_t));
	if (embree_occluded(fc->embree, v3_add(p, v3_scale(n, RAY_EPSILON)), dir, t_light))
		return v3(0, 0, 0);
	float solid_angle = 2.0f * (float)M_PI * one_minus_cos_max;
	return v3_scale(light->radiance, cos_surface * solid_angle / (float)M_PI);
}

/* ---- One path ----------------------------------------------------------- */

static vec3 trace_path(const struct frame_context *fc, vec3 origin, vec3 dir, uint64_t key)
{
	const struct frame *frame = fc->frame;
	vec3 radiance = v3(0, 0, 0), throughput = v3(1, 1, 1);
	for (int bounce = 0;; bounce++) {
		struct embree_hit hit = embree_intersect(fc->embree, origin, dir, INFINITY);
		if (!hit.hit) {
			if (frame->has_dome)
				radiance = v3_add(radiance, v3_mul(throughput, frame->dome_radiance));
			break;
		}
		vec3 p = v3_add(origin, v3_scale(dir, hit.t));
		vec3 n = v3_dot(hit.normal, dir) < 0.0f ? hit.normal : v3_scale(hit.normal, -1.0f);
		vec3 albedo = frame->instances[hit.instance].albedo;
		uint32_t c = 2u + (uint32_t)bounce * RNG_PER_BOUNCE;

		/* Next-event estimation towards every lamp. */
		for (int l = 0; l < frame->sphere_light_count; l++) {
			vec3 direct = sphere_light_direct(fc, &frame->sphere_lights[l], p, n,
							  rng_float(key, c + 2 + 2 * (uint32_t)l),
							  rng_float(key, c + 3 + 2 * (uint32_t)l));
			radiance = v3_add(radiance, v3_mul(v3_mul(throughput, albedo), direct));
		}
		if (bounce >= fc->plan->render.max_bounces)
			break;

		/* Continue the path: diffuse bounce. */
		throughput = v3_mul(throughput, albedo);
		origin = v3_add(p, v3_scale(n, RAY_EPSILON));
		dir = sample_cosine(n, rng_float(key, c), rng_float(key, c + 1));
	}
	return radiance;
}

/* ---- Pixels ------------------------------------------------------------- */

static void ground_truth_pixel(const struct frame_context *fc, int x, int y)
{
	const struct frame_camera *cam = &fc->frame->camera;
	size_t i = (size_t)y * (size_t)cam->width + (size_t)x;
	vec3 dir = camera_ray(cam, (float)x + 0.5f, (float)y + 0.5f);
	struct embree_hit hit = embree_intersect(fc->embree, cam->position, dir, INFINITY);
	struct slot *slot = fc->slot;
	if (!hit.hit) {
		slot->instance[i] = 0;
		slot->semantic[i] = fc->plan->unlabeled_id;
		slot->depth[i] = INFINITY;
		return;
	}
	slot->instance[i] = (uint16_t)(hit.instance + 1);
	slot->semantic[i] = fc->frame->instances[hit.instance].class_id;
	/* Depth is the distance along the optical axis, not along the ray. */
	slot->depth[i] = hit.t * -v3_dot(dir, cam->back);
}

static uint8_t encode_srgb(float linear)
{
	if (!(linear > 0.0f))
		return 0; /* also maps NaN to black */
	if (linear >= 1.0f)
		return 255;
	float s = linear <= 0.0031308f ? 12.92f * linear : 1.055f * powf(linear, 1.0f / 2.4f) - 0.055f;
	return (uint8_t)(s * 255.0f + 0.5f);
}

static void colour_pixel(const struct frame_context *fc, int x, int y)
{
	const struct frame_camera *cam = &fc->frame->camera;
	size_t i = (size_t)y * (size_t)cam->width + (size_t)x;
	uint64_t pixel_key = rng_subkey(fc->pixel_key, i);
	int subframes = fc->plan->render.subframes;
	vec3 sum = v3(0, 0, 0);
	for (int s = 0; s < subframes; s++) {
		uint64_t key = rng_subkey(pixel_key, (uint64_t)s);
		vec3 dir = camera_ray(cam, (float)x + rng_float(key, 0), (float)y + rng_float(key, 1));
		sum = v3_add(sum, trace_path(fc, cam->position, dir, key));
	}
	sum = v3_scale(sum, 1.0f / (float)subframes);
	fc->slot->rgb[3 * i + 0] = encode_srgb(sum.x);
	fc->slot->rgb[3 * i + 1] = encode_srgb(sum.y);
	fc->slot->rgb[3 * i + 2] = encode_srgb(sum.z);
	float *linear = fc->slot->rgb_linear; /* rgb written as EXR: keep the radiance */
	if (linear)
		linear[3 * i] = sum.x, linear[3 * i + 1] = sum.y, linear[3 * i + 2] = sum.z;
}

static void render_tile(const struct frame_context *fc, int tile, int tiles_x)
{
	const struct frame_camera *cam = &fc->frame->camera;
	int x0 = (tile % tiles_x) * TILE, y0 = (tile / tiles_x) * TILE;
	int x1 = x0 + TILE < cam->width ? x0 + TILE : cam->width;
	int y1 = y0 + TILE < cam->height ? y0 + TILE : cam->height;
	for (int y = y0; y < y1; y++) {
		for (int x = x0; x < x1; x++) {
			ground_truth_pixel(fc, x, y);
			if (fc->plan->output.enabled[PLAN_OUT_RGB])
				colour_pixel(fc, x, y);
		}
	}
}

bool render_frame(struct render_scene *scene, const struct plan *plan, struct slot *slot,
		  char *err, size_t err_size)
{
	const struct frame *frame = &slot->frame;
	if (!embree_scene_update(scene->embree, frame, err, err_size))
		return false;
	struct frame_context fc = {
		.embree = scene->embree,
		.frame = frame,
		.plan = plan,
		.slot = slot,
		.pixel_key = rng_key(frame->seed, (uint64_t)frame->index, STREAM_PIXELS),
	};
	int tiles_x = (frame->camera.width + TILE - 1) / TILE;
	int tiles_y = (frame->camera.height + TILE - 1) / TILE;
	int tiles = tiles_x * tiles_y;
	/* Tiles are handed out dynamically: their cost varies with what they
	 * see. Which thread takes a tile changes nothing in its pixels. */
#pragma omp parallel for schedule(dynamic, 1) num_threads(scene->threads)
	for (int tile = 0; tile < tiles; tile++)
		render_tile(&fc, tile, tiles_x);
	slot_count_instances(slot);
	return true;
}
