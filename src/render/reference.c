/* reference.c: the path tracer, one path at a time, as a textbook has it.
 *
 * This file is the renderer's colour written plainly. For each subframe
 * of a pixel a path leaves the camera through a jittered point of the
 * pixel and is followed from surface to surface:
 *
 *   1. Camera ray. What it hits is the path's first vertex; a lamp it
 *      runs into on the way is seen directly, counted whole.
 *   2. At every vertex, the light that arrives there:
 *      - its emission, if the surface glows;
 *      - next-event estimation: each light is sampled once and a shadow
 *        ray decides whether the sample is seen; the frame's glowing
 *        surfaces together are one of the lights (emitters.c);
 *      - the lamps and glowing surfaces that the bounce ray (step 3)
 *        runs into.
 *      The last two estimate the same light twice, so each is weighed by
 *      multiple importance sampling with the power heuristic (Veach and
 *      Guibas, SIGGRAPH 1995): small bright lamps are found by their
 *      samples, glossy reflections of big ones by the BSDF's. A constant
 *      dome is left to the BSDF's samples alone, the better strategy for
 *      it, but at the last vertex.
 *   3. Bounce: a direction drawn from the surface's BSDF (bsdf.h); the
 *      throughput is multiplied by f cos / pdf. After ROULETTE_AFTER
 *      bounces the path survives with probability q (its throughput, at
 *      most 0.95) and is divided by q if it does: Russian roulette,
 *      unbiased. At vertex max_bounces the lamps' samples count whole,
 *      and the path ends; where the frame has glowing surfaces, it first
 *      takes one more bounce that counts only the emission it ends on,
 *      shared by MIS with their light sample there, so that their light,
 *      like a lamp's, reaches the camera after up to max_bounces + 1
 *      reflections.
 *   4. The pixel's colour is the mean of its subframes.
 *
 * The steps themselves are path.c's, the same functions the fast
 * renderer (wave.c) calls for a thousand paths at a time, with the same
 * random numbers in the same order. So this file is also the fast one's
 * oracle: the tests render with both and compare the bytes
 * (render_scene_use_reference). It traces every ray alone, so it is
 * several times slower; sdgc --reference renders a dataset with it. */
#include "paths.h"

#include <math.h>

#include "rng.h"

/* A packet of one ray, at the path's time in the shutter. */
static void one_ray(struct embree_packet *ray, bool coherent, const struct path *path, vec3 origin,
		    vec3 dir, float t_max)
{
	embree_packet_start(ray, 1u, coherent);
	embree_packet_set(ray, 0, origin, dir, t_max);
	embree_packet_set_time(ray, 0, path->time);
}

/* The closest hit of one ray of the path, traced alone. */
static struct embree_hit trace_one(const struct render_ctx *ctx, enum render_ray_kind kind,
				   const struct path *path)
{
	struct embree_packet ray;
	one_ray(&ray, kind == RENDER_RAYS_CAMERA, path, path->origin, path->dir, INFINITY);
	struct embree_hit hits[16];
	render_trace(ctx, kind, &ray, hits);
	return hits[0];
}

/* Whether anything blocks the path's shadow ray from origin along dir. */
static bool blocked(const struct render_ctx *ctx, const struct path *path, vec3 origin, vec3 dir,
		    float t_max)
{
	struct embree_packet ray;
	one_ray(&ray, false, path, origin, dir, t_max);
	return render_occlude(ctx, RENDER_RAYS_SHADOW, &ray) & 1u;
}

/* Step 2's next-event estimation at vertex v: one sample of each light,
 * those that no surface blocks summed. */
static vec3 sample_lights(const struct render_ctx *ctx, const struct path *path,
			  const struct vertex *v, const struct counters *cs, bool last)
{
	vec3 direct = v3(0, 0, 0);
	for (int l = 0; l < ctx->light_count; l++) {
		if (!last && l == ctx->constant_dome)
			continue; /* found by the bounce alone */
		struct render_light_sample sample;
		int i = path_light_numbers(ctx, l);
		float u1 = path_random(ctx, path, cs, i), u2 = path_random(ctx, path, cs, i + 1);
		if (!render_light_sample(ctx, l, v->p, v->ns, u1, u2, &sample))
			continue;
		vec3 contribution, origin, dir;
		float t_max;
		if (path_light_contribution(v, &sample, path_light_whole(ctx, l, last), &contribution,
					    &origin, &dir, &t_max) &&
		    !blocked(ctx, path, origin, dir, t_max))
			direct = v3_add(direct, contribution);
	}
	return direct;
}

/* One path of pixel (x, y), subframe s: the light it brings the camera. */
static vec3 trace_path(const struct render_ctx *ctx, uint64_t pixel_key,
		       const struct render_sobol_seeds *seeds, int x, int y, uint32_t s)
{
	struct path path = {
		.key = rng_subkey(pixel_key, (uint64_t)s),
		.sobol = seeds,
		.throughput = v3(1, 1, 1),
		.radiance = v3(0, 0, 0),
		.pdf_b = -1.0f, /* a camera ray: no BSDF chose it */
		.subframe = s,
	};
	/* 1. The camera ray, through a jittered point of the pixel. */
	struct counters jitter;
	path_make_counters(ctx, 0, &jitter);
	float jx = path_random(ctx, &path, &jitter, 0), jy = path_random(ctx, &path, &jitter, 1);
	path.time = path_shutter_time(ctx, &path, &jitter); /* when in the shutter */
	float lens_u = 0.0f, lens_v = 0.0f;
	if (ctx->lens) /* where on the aperture the ray leaves, for a thin lens */
		lens_u = path_random(ctx, &path, &jitter, RNG_LENS),
		lens_v = path_random(ctx, &path, &jitter, RNG_LENS + 1);
	path_camera_ray(ctx, &path, (float)x + jx, (float)y + jy, lens_u, lens_v);
	struct embree_hit hit = trace_one(ctx, RENDER_RAYS_CAMERA, &path);
	struct vertex v;
	if (!path_arrive(ctx, &path, &hit, &v))
		return path.radiance;
	for (int depth = 0;; depth++) {
		struct counters cs;
		path_make_counters(ctx, 2u + (uint32_t)depth * RNG_PER_BOUNCE, &cs);
		bool last = depth >= ctx->plan->render.max_bounces;
		/* 2. The lights, sampled. */
		path_gather(&path, sample_lights(ctx, &path, &v, &cs, last));
		if (last && !path_bounces_after_last(ctx))
			return path.radiance;
		/* 3. The bounce, and what it arrives at. */
		float u1 = path_random(ctx, &path, &cs, 1), u2 = path_random(ctx, &path, &cs, 2);
		if (!path_choose_bounce(ctx, &path, &v, depth, &cs, u1, u2))
			return path.radiance;
		hit = trace_one(ctx, RENDER_RAYS_BOUNCE, &path);
		if (last) {
			path_arrive_last(ctx, &path, &hit);
			return path.radiance;
		}
		if (!path_arrive(ctx, &path, &hit, &v))
			return path.radiance;
	}
}

/* 4. Pixel (x, y): its subframes, as many as render_tally_done asks
 * for, tallied (their mean times 2^exposure is its colour). */
static struct render_tally pixel_colour(const struct render_ctx *ctx, int x, int y)
{
	uint64_t pixel_key = rng_subkey(ctx->pixel_key, (size_t)y * (size_t)ctx->frame->camera.width + (size_t)x);
	struct render_sobol_seeds seeds[SOBOL_GROUPS];
	if (ctx->sobol)
		path_sobol_seeds(ctx, pixel_key, seeds);
	struct render_tally tally;
	render_tally_start(&tally);
	for (int s = 0; !render_tally_done(ctx, &tally); s++)
		render_tally_add(ctx, &tally, trace_path(ctx, pixel_key, seeds, x, y, (uint32_t)s));
	return tally;
}

void render_reference_tile(const struct render_ctx *ctx, const struct block blocks[], int n)
{
	int width = ctx->frame->camera.width;
	for (int b = 0; b < n; b++)
		for (int y = blocks[b].y0; y < blocks[b].y1; y++)
			for (int x = blocks[b].x0; x < blocks[b].x1; x++) {
				struct render_tally tally = pixel_colour(ctx, x, y);
				render_tally_write(ctx, &tally, (size_t)y * (size_t)width + (size_t)x);
			}
}
