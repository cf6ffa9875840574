/* trace.c: the path tracer (see render.h), and the frame's top-level
 * order: move the instances, shade the tiles, count the instances.
 *
 * Per 4x4 block of pixels (one 16-ray packet of camera rays), in order:
 *   1. Ground truth: one ray through each pixel centre (truth.c).
 *   2. Colour: `subframes` rays jittered over the pixel, each followed as a
 *      path. At every surface the path meets, each light is sampled once
 *      (next-event estimation, a shadow ray), and the path goes on in a
 *      direction drawn from the surface's BSDF (bsdf.h); a bounce that runs
 *      into a light counts it too. The two estimates of the same light are
 *      combined by multiple importance sampling with the power heuristic
 *      (Veach and Guibas, SIGGRAPH 1995), so small bright lamps and glossy
 *      reflections of big ones are both low in noise. At the last vertex
 *      (max_bounces) there is no bounce, so the light sample counts whole.
 *      A constant dome is the exception: the BSDF's own samples are the
 *      better strategy for it, so it is left to them (weight 1) but for
 *      the last vertex, which saves a shadow ray per vertex.
 *      After 3 bounces a path survives with probability q (its throughput,
 *      at most 0.95) and is divided by q if it does: Russian roulette,
 *      unbiased. Emitting surfaces are found by paths only, at full weight.
 *   3. Resolve: the mean of the subframes, times 2^exposure, kept linear in
 *      slot->rgb_linear, then clipped to [0, 1] and sRGB-encoded.
 * Camera rays see the lamps (lights.c) in colour, never in the masks.
 *
 * Random numbers are keyed by (seed, frame, pixel, subframe) and a
 * counter that names each use (RNG_* below), never by thread. */
#include "render.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bsdf.h"
#include "image_io.h"
#include "plan_limits.h"
#include "render_internal.h"
#include "rng.h"

enum { TILE = 16 };

/* Counters within one sample's stream: two for the pixel jitter, then a
 * block per path vertex: lobe choice, two for the bounce direction, one
 * for Russian roulette, two per light. */
enum {
	RNG_MAX_LIGHTS = PLAN_MAX_SPHERE_LIGHTS + PLAN_MAX_RECT_LIGHTS + PLAN_MAX_DISTANT_LIGHTS + 1,
	RNG_PER_BOUNCE = 4 + 2 * RNG_MAX_LIGHTS,
	ROULETTE_AFTER = 3,
};

/* The pixel stream of a frame: stream numbers below 2^16 are reserved for
 * the renderer; scene streams are 64-bit hashes of names. */
enum { STREAM_PIXELS = 1 };

/* The textures mesh files name (plan_part.texture), each read once. A
 * file that cannot be read fails the run, as a missing mesh would. */
static bool load_part_textures(struct render_scene *scene, const struct plan *plan, char *err,
			       size_t err_size)
{
	int parts = 0;
	scene->part_first = calloc((size_t)plan->asset_count + 1, sizeof(int));
	if (!scene->part_first)
		return false;
	for (int a = 0; a < plan->asset_count; a++) {
		scene->part_first[a] = parts;
		parts += plan->assets[a].part_count;
	}
	scene->part_first[plan->asset_count] = parts; /* the end, for free_part_textures */
	scene->part_textures = calloc((size_t)parts + 1, sizeof(struct plan_texture));
	if (!scene->part_textures)
		return false;
	for (int a = 0; a < plan->asset_count; a++)
		for (int p = 0; p < plan->assets[a].part_count; p++) {
			const struct plan_part *part = &plan->assets[a].parts[p];
			struct plan_texture *t = &scene->part_textures[scene->part_first[a] + p];
			if (!part->texture)
				continue;
			t->path = part->texture;
			if (!image_read_texture(part->texture, plan_limits.texture_pixels, &t->width,
						&t->height, &t->rgb, err, err_size))
				return false;
		}
	return true;
}

static void free_part_textures(struct render_scene *scene, const struct plan *plan)
{
	if (scene->part_textures && scene->part_first)
		for (int i = 0; i < scene->part_first[plan->asset_count]; i++)
			free(scene->part_textures[i].rgb);
	free(scene->part_textures);
	free(scene->part_first);
}

struct render_scene *render_scene_create(const struct plan *plan, int threads, char *err,
					 size_t err_size)
{
	if (err_size > 0)
		err[0] = '\0';
	struct render_scene *scene = calloc(1, sizeof(*scene));
	if (!scene) {
		snprintf(err, err_size, "out of memory");
		return NULL;
	}
	scene->threads = threads > 0 ? threads : omp_get_num_procs();
	scene->packets = true;
	if (!render_dome_map_init(&scene->dome, plan->has_dome ? plan->dome.image : NULL)) {
		snprintf(err, err_size, "out of memory for the dome's sampling tables");
		free(scene);
		return NULL;
	}
	scene->plan = plan;
	if (!load_part_textures(scene, plan, err, err_size)) {
		if (!err[0])
			snprintf(err, err_size, "out of memory for the meshes' textures");
		render_scene_destroy(scene);
		return NULL;
	}
	scene->embree = embree_scene_create(plan, plan_max_instances(plan), scene->threads, err,
					    err_size);
	if (!scene->embree) {
		render_scene_destroy(scene);
		return NULL;
	}
	return scene;
}

void render_scene_destroy(struct render_scene *scene)
{
	if (!scene)
		return;
	embree_scene_destroy(scene->embree);
	render_dome_map_finish(&scene->dome);
	free_part_textures(scene, scene->plan);
	free(scene);
}

/* ---- Surfaces ----------------------------------------------------------- */

/* Texture coordinates (v up, OpenGL style) of a hit: a mesh's own UVs,
 * interpolated; for primitives, generated in the part's frame: a box face
 * spans [0, 1]^2, a cylinder's side wraps u around Y with v up its height
 * (caps planar), a sphere is equirectangular. */
static void surface_uv(const struct render_ctx *ctx, const struct embree_hit *hit, vec3 p, float *u,
		       float *v)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	if (part->shape == PLAN_SHAPE_MESH) {
		const struct plan_mesh *m = part->mesh;
		*u = *v = 0.0f;
		if (!m->uvs)
			return;
		const uint32_t *t = m->indices + 3 * hit->prim;
		float w0 = 1.0f - hit->u - hit->v;
		*u = w0 * m->uvs[2 * t[0]] + hit->u * m->uvs[2 * t[1]] + hit->v * m->uvs[2 * t[2]];
		*v = w0 * m->uvs[2 * t[0] + 1] + hit->u * m->uvs[2 * t[1] + 1] + hit->v * m->uvs[2 * t[2] + 1];
		return;
	}
	vec3 q = v3_sub(embree_to_local(ctx->embree, hit->instance, p), part->offset);
	vec3 s = part->size, n = hit->local_normal;
	float ax = fabsf(n.x), ay = fabsf(n.y), az = fabsf(n.z);
	float around = 0.5f + atan2f(q.x, q.z) / (2.0f * (float)M_PI);
	switch (part->shape) {
	case PLAN_SHAPE_BOX:
		if (ax >= ay && ax >= az)
			*u = q.z / s.z + 0.5f, *v = q.y / s.y + 0.5f;
		else if (ay >= az)
			*u = q.x / s.x + 0.5f, *v = q.z / s.z + 0.5f;
		else
			*u = q.x / s.x + 0.5f, *v = q.y / s.y + 0.5f;
		return;
	case PLAN_SHAPE_CYLINDER:
		if (ay > 0.9f * (ax + az + ay))
			*u = q.x / (2.0f * s.x) + 0.5f, *v = q.z / (2.0f * s.x) + 0.5f;
		else
			*u = around, *v = q.y / s.y + 0.5f;
		return;
	case PLAN_SHAPE_SPHERE:
		*u = around, *v = 1.0f - acosf(fmaxf(-1.0f, fminf(1.0f, q.y / s.x))) / (float)M_PI;
		return;
	case PLAN_SHAPE_MESH: return;
	}
}

/* Bilinear, repeating; texel rows run from the top, so v = 1 is row 0. */
static vec3 texture_at(const struct plan_texture *t, float u, float v)
{
	float x = (u - floorf(u)) * (float)t->width - 0.5f;
	float y = (1.0f - (v - floorf(v))) * (float)t->height - 0.5f;
	int x0 = (int)floorf(x), y0 = (int)floorf(y);
	float fx = x - (float)x0, fy = y - (float)y0;
	vec3 sum = v3(0, 0, 0);
	for (int j = 0; j < 2; j++)
		for (int i = 0; i < 2; i++) {
			int xi = ((x0 + i) % t->width + t->width) % t->width;
			int yj = ((y0 + j) % t->height + t->height) % t->height;
			const float *c = t->rgb + 3 * ((size_t)yj * (size_t)t->width + (size_t)xi);
			float w = (i ? fx : 1.0f - fx) * (j ? fy : 1.0f - fy);
			sum = v3_add(sum, v3_scale(v3(c[0], c[1], c[2]), w));
		}
	return sum;
}

/* The normal light is shaded with: a mesh's vertex normals interpolated
 * (smooth surfaces from few triangles), else the geometric one ng. It is
 * turned to ng's side, the side the ray came from; rays still leave from
 * that side, and trace.c drops any light or bounce direction below the
 * geometric surface, so smoothing never leaks light through it. The
 * ground truth keeps the geometric normal: it is the exact one. */
static vec3 shading_normal(const struct render_ctx *ctx, const struct embree_hit *hit, vec3 ng)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	if (part->shape != PLAN_SHAPE_MESH || !part->mesh->normals)
		return ng;
	const struct plan_mesh *m = part->mesh;
	const uint32_t *t = m->indices + 3 * hit->prim;
	float w0 = 1.0f - hit->u - hit->v, w[3] = {w0, hit->u, hit->v};
	vec3 sum = v3(0, 0, 0);
	for (int k = 0; k < 3; k++) {
		const float *n = m->normals + 3 * t[k];
		sum = v3_add(sum, v3_scale(v3(n[0], n[1], n[2]), w[k]));
	}
	if (v3_dot(sum, sum) <= 0.0f)
		return ng;
	vec3 ns = embree_normal_to_world(ctx->embree, hit->instance, sum);
	return v3_dot(ns, ng) < 0.0f ? v3_scale(ns, -1.0f) : ns;
}

static struct render_bsdf surface_bsdf(const struct render_ctx *ctx, const struct embree_hit *hit,
				       vec3 p)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	bool own_look = fi->material == PLAN_OWN_LOOK;
	const struct plan_material *m = own_look ? NULL : &ctx->plan->materials[fi->material];
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	vec3 base = fi->albedo;
	/* The material's texture, else the one the mesh file names; the
	 * material's colour (or the file's, for an asset's own look: as MTL
	 * has it, Kd times map_Kd) multiplies either. */
	const struct plan_texture *t = m ? m->texture : NULL;
	if (!t) {
		const struct render_scene *scene = ctx->scene;
		const struct plan_texture *own = &scene->part_textures[scene->part_first[fi->asset] + hit->part];
		t = own->width > 0 ? own : NULL;
		if (t && own_look && !part->has_color)
			base = v3(1, 1, 1);
	}
	if (t) {
		float u = 0.0f, v = 0.0f;
		surface_uv(ctx, hit, p, &u, &v);
		base = v3_mul(base, texture_at(t, u, v));
	}
	return render_bsdf_make(base, fi->roughness, fi->metallic, m && m->glossy);
}

/* ---- Light ---------------------------------------------------------------- */

/* The power heuristic's weight of a strategy of pdf a against one of b. */
static float mis(float a, float b)
{
	return a * a / (a * a + b * b);
}

/* Next-event estimation: one sample of every light, through a shadow ray. */
static vec3 direct_light(const struct render_ctx *ctx, const struct render_bsdf *b, vec3 p, vec3 n,
			 vec3 ns, vec3 wo, uint64_t key, uint32_t c, bool last)
{
	vec3 sum = v3(0, 0, 0);
	vec3 origin = v3_add(p, v3_scale(n, RENDER_RAY_EPSILON));
	for (int l = 0; l < ctx->light_count; l++) {
		struct render_light_sample s;
		uint32_t cl = c + 4 + 2 * (uint32_t)l;
		if (!last && l == ctx->constant_dome)
			continue; /* found by the bounce alone: see lights_along */
		if (!render_light_sample(ctx, l, p, ns, rng_float(key, cl), rng_float(key, cl + 1), &s))
			continue;
		float pdf_b;
		if (v3_dot(s.dir, n) <= 0.0f)
			continue; /* below the geometric surface */
		vec3 f = render_bsdf_eval(b, ns, wo, s.dir, &pdf_b);
		if (f.x + f.y + f.z <= 0.0f)
			continue;
		float t_max = isfinite(s.dist) ? s.dist * 0.9999f : INFINITY;
		if (embree_occluded(ctx->embree, origin, s.dir, t_max))
			continue;
		float w = last ? 1.0f : mis(s.pdf, pdf_b);
		sum = v3_add(sum, v3_scale(v3_mul(f, s.radiance), w / s.pdf));
	}
	return sum;
}

/* The lights a ray from p runs into before t_max, each weighed against
 * its own light sample by MIS (pdf_b < 0: a camera ray, counted whole). */
static vec3 lights_along(const struct render_ctx *ctx, vec3 p, vec3 dir, float t_max, float pdf_b)
{
	vec3 sum = v3(0, 0, 0);
	for (int l = 0; l < ctx->light_count; l++) {
		vec3 radiance;
		float pdf_l;
		if (!render_light_hit(ctx, l, p, dir, t_max, &radiance, &pdf_l))
			continue;
		/* A constant dome is left to the BSDF's own samples, which are
		 * the better strategy for it (for a diffuse surface, exactly
		 * proportional to what it contributes): weight 1 here and 0 for
		 * its light sample, except at the last vertex, where no bounce is
		 * traced and the light sample counts whole. */
		bool bsdf_only = l == ctx->constant_dome;
		float w = pdf_b < 0.0f || bsdf_only ? 1.0f : mis(pdf_b, pdf_l);
		sum = v3_add(sum, v3_scale(radiance, w));
	}
	return sum;
}

static float max3(vec3 v)
{
	return fmaxf(v.x, fmaxf(v.y, v.z));
}

/* ---- One path ------------------------------------------------------------- */

/* The path of a camera ray whose first hit is `hit`. */
static vec3 trace_path(const struct render_ctx *ctx, vec3 origin, vec3 dir, struct embree_hit hit,
		       uint64_t key)
{
	const struct frame *frame = ctx->frame;
	vec3 throughput = v3(1, 1, 1);
	/* What the camera sees of the lights directly, counted whole. */
	vec3 radiance = lights_along(ctx, origin, dir, hit.hit ? hit.t : INFINITY, -1.0f);
	for (int bounce = 0; hit.hit; bounce++) {
		/* The surface: where, which way it faces, what it emits and how
		 * it reflects; then light from every lamp, sampled. */
		vec3 p = v3_add(origin, v3_scale(dir, hit.t));
		vec3 n = v3_dot(hit.normal, dir) < 0.0f ? hit.normal : v3_scale(hit.normal, -1.0f);
		vec3 wo = v3_scale(dir, -1.0f);
		radiance = v3_add(radiance, v3_mul(throughput, frame->instances[hit.instance].emission));
		struct render_bsdf b = surface_bsdf(ctx, &hit, p);
		vec3 ns = shading_normal(ctx, &hit, n);
		uint32_t c = 2u + (uint32_t)bounce * RNG_PER_BOUNCE;
		bool last = bounce >= ctx->plan->render.max_bounces;
		vec3 direct = direct_light(ctx, &b, p, n, ns, wo, key, c, last);
		radiance = v3_add(radiance, v3_mul(throughput, direct));
		if (last)
			break;

		/* Continue the path in a direction drawn from the BSDF. */
		vec3 weight;
		float pdf_b;
		if (!render_bsdf_sample(&b, ns, wo, rng_float(key, c), rng_float(key, c + 1),
					rng_float(key, c + 2), &dir, &weight, &pdf_b) ||
		    v3_dot(dir, n) <= 0.0f)
			break;
		throughput = v3_mul(throughput, weight);
		/* Russian roulette: end some paths, weigh up the others. */
		if (bounce >= ROULETTE_AFTER) {
			float q = fminf(0.95f, max3(throughput));
			if (!(rng_float(key, c + 3) < q))
				break;
			throughput = v3_scale(throughput, 1.0f / q);
		}
		/* The next segment, and any light it runs into on the way. */
		origin = v3_add(p, v3_scale(n, RENDER_RAY_EPSILON));
		hit = embree_intersect(ctx->embree, origin, dir, INFINITY);
		vec3 seen = lights_along(ctx, origin, dir, hit.hit ? hit.t : INFINITY, pdf_b);
		radiance = v3_add(radiance, v3_mul(throughput, seen));
	}
	return radiance;
}

/* ---- Pixels --------------------------------------------------------------- */

static uint8_t encode_srgb(float linear)
{
	if (!(linear > 0.0f))
		return 0; /* also maps NaN to black */
	if (linear >= 1.0f)
		return 255;
	float s = linear <= 0.0031308f ? 12.92f * linear : 1.055f * powf(linear, 1.0f / 2.4f) - 0.055f;
	return (uint8_t)(s * 255.0f + 0.5f);
}

/* The colour of the pixels [x0, x1) x [y0, y1), at most 16: for each
 * subframe, the block's jittered camera rays are traced together (one
 * packet), then each path goes on alone. Per pixel, the subframes are
 * summed in the same order either way. */
static void colour_block(const struct render_ctx *ctx, int x0, int y0, int x1, int y1, bool packets)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	int subframes = ctx->plan->render.subframes;
	uint64_t pixel_keys[16];
	vec3 sums[16], dirs[16];
	struct embree_hit hits[16];
	int n = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++, n++) {
			pixel_keys[n] = rng_subkey(ctx->pixel_key, (size_t)y * (size_t)cam->width + (size_t)x);
			sums[n] = v3(0, 0, 0);
		}
	for (int s = 0; s < subframes; s++) {
		uint64_t keys[16];
		int k = 0;
		for (int y = y0; y < y1; y++)
			for (int x = x0; x < x1; x++, k++) {
				keys[k] = rng_subkey(pixel_keys[k], (uint64_t)s);
				dirs[k] = render_camera_ray(cam, (float)x + rng_float(keys[k], 0),
							    (float)y + rng_float(keys[k], 1));
			}
		if (packets)
			embree_intersect16(ctx->embree, cam->position, dirs, n, hits);
		else
			for (k = 0; k < n; k++)
				hits[k] = embree_intersect(ctx->embree, cam->position, dirs[k], INFINITY);
		for (k = 0; k < n; k++)
			sums[k] = v3_add(sums[k], trace_path(ctx, cam->position, dirs[k], hits[k], keys[k]));
	}
	n = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++, n++) {
			size_t i = (size_t)y * (size_t)cam->width + (size_t)x;
			vec3 c = v3_scale(sums[n], ctx->exposure_scale / (float)subframes);
			float *linear = ctx->slot->rgb_linear + 3 * i;
			linear[0] = c.x, linear[1] = c.y, linear[2] = c.z;
			ctx->slot->rgb[3 * i + 0] = encode_srgb(c.x);
			ctx->slot->rgb[3 * i + 1] = encode_srgb(c.y);
			ctx->slot->rgb[3 * i + 2] = encode_srgb(c.z);
		}
}

/* A tile is done in 4x4 blocks, the shape of a 16-ray packet. */
static void render_tile(const struct render_ctx *ctx, int tile, int tiles_x, bool packets)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	int tx = (tile % tiles_x) * TILE, ty = (tile / tiles_x) * TILE;
	int tx1 = tx + TILE < cam->width ? tx + TILE : cam->width;
	int ty1 = ty + TILE < cam->height ? ty + TILE : cam->height;
	for (int y0 = ty; y0 < ty1; y0 += 4) {
		for (int x0 = tx; x0 < tx1; x0 += 4) {
			int x1 = x0 + 4 < tx1 ? x0 + 4 : tx1, y1 = y0 + 4 < ty1 ? y0 + 4 : ty1;
			render_truth_block(ctx, x0, y0, x1, y1, packets);
			if (ctx->plan->output.enabled[PLAN_OUT_RGB])
				colour_block(ctx, x0, y0, x1, y1, packets);
		}
	}
}

void render_scene_use_packets(struct render_scene *scene, bool packets)
{
	scene->packets = packets;
}

void render_scene_measure_trace_only(struct render_scene *scene, bool on)
{
	scene->measure_trace_only = on;
}

const struct render_timing *render_last_timing(const struct render_scene *scene)
{
	return &scene->timing;
}

static double seconds_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

bool render_frame(struct render_scene *scene, const struct plan *plan, struct slot *slot,
		  char *err, size_t err_size)
{
	const struct frame *frame = &slot->frame;
	struct render_timing *timing = &scene->timing;
	*timing = (struct render_timing){0};
	double t0 = seconds_now();
	if (!embree_scene_update(scene->embree, frame, err, err_size))
		return false;
	double t1 = seconds_now();
	timing->commit_s = t1 - t0;
	struct render_ctx ctx = {
		.embree = scene->embree,
		.frame = frame,
		.plan = plan,
		.dome = &scene->dome,
		.scene = scene,
		.slot = slot,
		.pixel_key = rng_key(frame->seed, (uint64_t)frame->index, STREAM_PIXELS),
		.exposure_scale = exp2f(plan->render.exposure),
		.light_count = render_light_count(frame),
		.constant_dome = frame->has_dome && scene->dome.width == 0 ? render_light_count(frame) - 1 : -1,
	};
	int tiles_x = (frame->camera.width + TILE - 1) / TILE;
	int tiles_y = (frame->camera.height + TILE - 1) / TILE;
	int tiles = tiles_x * tiles_y;
	/* Tiles are handed out dynamically: their cost varies with what they
	 * see. Which thread takes a tile changes nothing in its pixels. */
#pragma omp parallel for schedule(dynamic, 1) num_threads(scene->threads)
	for (int tile = 0; tile < tiles; tile++)
		render_tile(&ctx, tile, tiles_x, scene->packets);
	double t2 = seconds_now();
	timing->paths_s = t2 - t1;
	render_truth_instances(&ctx, scene->threads);
	timing->instances_s = seconds_now() - t2;
	return true;
}
