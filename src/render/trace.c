/* trace.c: the path tracer (see render.h), and the frame's top-level
 * order: move the instances, shade the tiles, count the instances.
 *
 * Per 16x16 tile, in 4x4 blocks (one 16-ray packet each), in order:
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
 *      The paths go on in waves, the tile's blocks for 4 subframes at
 *      once, and the wave's shadow and bounce rays reach Embree sorted
 *      by direction, in full packets (see "Waves").
 *   3. Resolve: the mean of the subframes, times 2^exposure, kept linear in
 *      slot->rgb_linear, then clipped to [0, 1] and sRGB-encoded.
 * Every ray goes through rays.c, which counts it and, for the benchmark's
 * trace-only measure, logs it and replays it.
 * Camera rays see the lamps (lights.c) in colour, never in the masks.
 *
 * Random numbers are keyed by (seed, frame, pixel, subframe) and a
 * counter that names each use (RNG_* below), never by thread; those of
 * the jitter and the first vertex come from scrambled Sobol points
 * (sobol.c), the rest are independent (rng.h). */
#include "render.h"
#include "render_knobs.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "bsdf.h"
#include "render_internal.h"
#include "rng.h"
#include "sobol.h"

enum { TILE = 16 };

/* Counters within one sample's stream: two for the pixel jitter, then a
 * block per path vertex: lobe choice, two for the bounce direction, one
 * for Russian roulette, two per light. */
enum {
	RNG_MAX_LIGHTS = PLAN_MAX_SPHERE_LIGHTS + PLAN_MAX_RECT_LIGHTS + PLAN_MAX_DISTANT_LIGHTS + 1,
	RNG_PER_BOUNCE = 4 + 2 * RNG_MAX_LIGHTS,
	ROULETTE_AFTER = 3,
	/* Sobol points for the pixel jitter and the first vertex's numbers
	 * (its light samples and the first bounce), independent ones after:
	 * beyond the first bounce the integral has too many dimensions for
	 * 25 points to beat chance. Measured on test_render_sobol's frames:
	 * the same 27% lower RMSE as Sobol points everywhere, at a fraction
	 * of their cost. */
	SOBOL_COUNTERS = 2 + RNG_PER_BOUNCE,
};

/* The pixel stream of a frame: stream numbers below 2^16 are reserved for
 * the renderer; scene streams are 64-bit hashes of names. */
enum { STREAM_PIXELS = 1 };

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
	scene->sobol = true;
	scene->thread_state = aligned_alloc(64, sizeof(struct render_thread) * (size_t)scene->threads);
	if (!scene->thread_state) {
		snprintf(err, err_size, "out of memory");
		free(scene);
		return NULL;
	}
	bool made = true;
	for (int t = 0; t < scene->threads; t++) {
		scene->thread_state[t] = (struct render_thread){.wave = render_wave_create()};
		made = made && scene->thread_state[t].wave;
	}
	if (!made) {
		snprintf(err, err_size, "out of memory for the render threads' paths");
		render_threads_free(scene->thread_state, scene->threads);
		free(scene);
		return NULL;
	}
	if (!render_dome_map_init(&scene->dome, plan->has_dome ? plan->dome.image : NULL)) {
		snprintf(err, err_size, "out of memory for the dome's sampling tables");
		render_threads_free(scene->thread_state, scene->threads);
		free(scene);
		return NULL;
	}
	scene->plan = plan;
	scene->looks = calloc((size_t)plan_max_instances(plan) + 1, sizeof(*scene->looks));
	if (!scene->looks) {
		snprintf(err, err_size, "out of memory");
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
	render_threads_free(scene->thread_state, scene->threads);
	free(scene->looks);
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

/* An instance's material, or NULL for an asset's own look. */
static const struct plan_material *material_of(const struct plan *plan,
					       const struct frame_instance *fi)
{
	return fi->material == PLAN_OWN_LOOK ? NULL : &plan->materials[fi->material];
}

static struct render_bsdf surface_bsdf(const struct render_ctx *ctx, const struct embree_hit *hit,
				       vec3 p)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	bool own_look = fi->material == PLAN_OWN_LOOK;
	const struct plan_material *m = material_of(ctx->plan, fi);
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	vec3 base = fi->albedo;
	/* The material's texture, else the one the mesh file names; the
	 * material's colour (or the file's, for an asset's own look: as MTL
	 * has it, Kd times map_Kd) multiplies either. */
	const struct plan_texture *t = m ? m->texture : NULL;
	if (!t) {
		t = part->texture;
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

/* Instance i's look this frame: its material's BSDF, and whether that is
 * all there is to know -- no part textured (by the material or the mesh
 * file) and none with vertex normals -- so that reach_vertex can skip
 * the lookups of surface_bsdf and shading_normal. */
static struct render_look instance_look(const struct plan *plan, const struct frame_instance *fi)
{
	const struct plan_material *m = material_of(plan, fi);
	const struct plan_asset *asset = &plan->assets[fi->asset];
	bool plain = !(m && m->texture);
	for (int p = 0; p < asset->part_count; p++) {
		const struct plan_part *part = &asset->parts[p];
		plain = plain && !part->texture && !(part->shape == PLAN_SHAPE_MESH && part->mesh->normals);
	}
	return (struct render_look){render_bsdf_make(fi->albedo, fi->roughness, fi->metallic, m && m->glossy),
				    plain};
}

/* ---- Light ---------------------------------------------------------------- */

/* The power heuristic's weight of a strategy of pdf a against one of b. */
static float mis(float a, float b)
{
	return a * a / (a * a + b * b);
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

/* ---- Paths, sixteen at a time --------------------------------------------
 *
 * Paths are kept in packets of 16, a 4x4 block's paths of one subframe,
 * the width of an Embree packet: the block's camera rays are one packet,
 * coherent, since they leave one point in neighbouring directions. From
 * the first vertex on, paths go by waves of such packets (see "Waves"),
 * and sixteen live paths of the wave at a time get, each in one call
 * computed in vector loops over the lanes: their random numbers (Sobol
 * points or hashes), a sphere lamp's samples (render_light_sample16) and
 * their Lambertian bounces (render_lambert_sample16). Each loop is
 * compiled again for the wider vector instructions and chosen at run
 * time; every lane gives the bits of the one-path code. */

/* One path of a packet. */
struct path {
	uint64_t key;          /* its own stream: its pixel's, subframe's */
	const struct render_sobol_seeds *sobol; /* its pixel's, per group */
	vec3 throughput;       /* what the camera gets of light here      */
	vec3 radiance;         /* what it has gathered so far             */
	vec3 origin, dir;      /* the segment last traced                 */
	float pdf_b;           /* the pdf the BSDF chose `dir` with       */
	uint32_t subframe;     /* which of its pixel's samples it is      */
};

/* A path vertex: the surface a path has reached, ready to shade. */
struct vertex {
	vec3 p, n, ns, wo;     /* point, geometric and shading normals, to the eye */
	struct render_bsdf bsdf;
};

/* The group of Sobol dimensions (sobol.c) a path's random number
 * `counter` (< SOBOL_COUNTERS) belongs to, and its dimension there: the
 * pixel jitter is group 0, the first bounce group 1 -- its two direction
 * numbers first, the best stratified pair, then the lobe choice and
 * Russian roulette -- and each light's sample at the first vertex the
 * groups after. */
enum { SOBOL_GROUPS = 2 + RNG_MAX_LIGHTS };

static uint32_t sobol_group(uint32_t counter, int *dim)
{
	if (counter < 2) {
		*dim = (int)counter;
		return 0;
	}
	static const int bounce_dims[4] = {2, 0, 1, 3}; /* lobe, direction u, v, roulette */
	uint32_t within = counter - 2;
	if (within < 4) {
		*dim = bounce_dims[within];
		return 1;
	}
	*dim = (int)((within - 4) & 1u);
	return 2 + (within - 4) / 2;
}

/* The seeds of a pixel's groups (only those its lights use). */
static void sobol_seeds(const struct render_ctx *ctx, uint64_t pixel_key,
			struct render_sobol_seeds seeds[SOBOL_GROUPS])
{
	for (uint32_t g = 0; g < 2u + (uint32_t)ctx->light_count; g++)
		render_sobol_seeds(rng_mix64(pixel_key ^ (0x9e3779b97f4a7c15ull * (g + 1))), &seeds[g]);
}

/* The counters of one block of a path's numbers (a path vertex's, or
 * the jitter's; RNG_* above), each hashed once for a whole wave of paths
 * rather than once per number (rng_float_mixed). Random numbers were
 * about a tenth of office's time (measured by swapping in a trivial
 * hash), and this took off 4%. Only the counters in use are hashed: the
 * bounce's four and two per light. */
struct counters {
	uint32_t first;
	uint64_t mixed[RNG_PER_BOUNCE]; /* rng_mix64(first + i) */
};

static void make_counters(const struct render_ctx *ctx, uint32_t first, struct counters *out)
{
	out->first = first;
	int used = 4 + 2 * ctx->light_count;
	for (int i = 0; i < used; i++)
		out->mixed[i] = rng_mix64(first + (uint32_t)i);
}

/* Random number `first + i` of a path (the numbers are listed at RNG_*):
 * from the pixel's scrambled Sobol points (the default) or independent. */
static float path_random(const struct render_ctx *ctx, const struct path *path,
			 const struct counters *cs, int i)
{
	uint32_t counter = cs->first + (uint32_t)i;
	if (!ctx->sobol || counter >= SOBOL_COUNTERS)
		return rng_float_mixed(path->key, cs->mixed[i]);
	int dim;
	uint32_t group = sobol_group(counter, &dim);
	return render_sobol_sample(&path->sobol[group], path->subframe, dim);
}

/* Sixteen paths' independent pairs of numbers, rng_float_mixed of each
 * key with the two counters' hashes: loops over the lanes, compiled a
 * second time for AVX-512, whose 64-bit vector multiply (vpmullq) the
 * hash is made of, and chosen at run time. Integer arithmetic and one
 * exact conversion: the same bits everywhere. (AVX-512 also brings
 * fused multiply-adds, which GCC would use for float a * b + c and so
 * change its rounding; there is none here, but a float loop given this
 * target would need -ffp-contract=off.) */
static inline __attribute__((always_inline)) void hashed_lanes(const uint64_t keys[16], uint64_t m0,
							       uint64_t m1, float u0[16], float u1[16])
{
	for (int k = 0; k < 16; k++)
		u0[k] = rng_float_mixed(keys[k], m0), u1[k] = rng_float_mixed(keys[k], m1);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
__attribute__((target("avx512f,avx512dq"))) static void
hashed_pairs16_avx512(const uint64_t keys[16], uint64_t m0, uint64_t m1, float u0[16], float u1[16])
{
	hashed_lanes(keys, m0, m1, u0, u1);
}
#define HAVE_AVX512_VERSION 1
#endif

static void hashed_pairs16(const uint64_t keys[16], uint64_t m0, uint64_t m1, float u0[16],
			   float u1[16])
{
#ifdef HAVE_AVX512_VERSION
	if (__builtin_cpu_supports("avx512dq")) {
		hashed_pairs16_avx512(keys, m0, m1, u0, u1);
		return;
	}
#endif
	hashed_lanes(keys, m0, m1, u0, u1);
}

/* Random numbers `first + i` and the one after, which are always
 * dimensions 0 and 1 of one group (a pixel's jitter, a bounce's
 * direction, a light sample), for n <= 16 paths at once: the Sobol
 * points sixteen at a time (render_sobol_pair16), or the independent
 * ones (hashed_pairs16). Lanes past n repeat path 0's numbers. */
static void paths_random2(const struct render_ctx *ctx, const struct path *const paths[16], int n,
			  const struct counters *cs, int i, float u0[16], float u1[16])
{
	uint32_t counter = cs->first + (uint32_t)i;
	if (!ctx->sobol || counter >= SOBOL_COUNTERS) {
		uint64_t keys[16];
		for (int k = 0; k < 16; k++)
			keys[k] = paths[k < n ? k : 0]->key;
		hashed_pairs16(keys, cs->mixed[i], cs->mixed[i + 1], u0, u1);
		return;
	}
	int dim;
	uint32_t group = sobol_group(counter, &dim);
	const struct render_sobol_seeds *seeds[16];
	uint32_t index[16];
	for (int k = 0; k < 16; k++) {
		const struct path *path = paths[k < n ? k : 0];
		seeds[k] = &path->sobol[group], index[k] = path->subframe;
	}
	render_sobol_pair16(seeds, index, u0, u1);
}

/* Iterate over the set bits of a 16-lane mask. */
#define FOR_LANES(k, mask) \
	for (uint32_t rest_ = (mask), k; rest_ && (k = (uint32_t)__builtin_ctz(rest_), 1); \
	     rest_ &= rest_ - 1)

static uint32_t lane_bit(uint32_t k)
{
	return 1u << k;
}

/* The mask of lanes 0 .. n-1, n <= 16. */
static uint32_t first_lanes(int n)
{
	return n >= 16 ? 0xffffu : lane_bit((uint32_t)n) - 1u;
}

/* Light `light` reaching the path's current end goes to the camera as
 * far as the path's throughput lets it. */
static void gather(struct path *path, vec3 light)
{
	path->radiance = v3_add(path->radiance, v3_mul(path->throughput, light));
}

/* Where a path's last segment ended, `hit`, as a surface to shade; the
 * emission there counts at once. */
static void reach_vertex(const struct render_ctx *ctx, struct path *path,
			 const struct embree_hit *hit, struct vertex *v)
{
	v->p = v3_add(path->origin, v3_scale(path->dir, hit->t));
	v->n = v3_dot(hit->normal, path->dir) < 0.0f ? hit->normal : v3_scale(hit->normal, -1.0f);
	v->wo = v3_scale(path->dir, -1.0f);
	vec3 emission = ctx->frame->instances[hit->instance].emission;
	gather(path, emission);
	const struct render_look *look = &ctx->looks[hit->instance];
	if (look->plain) {
		v->bsdf = look->bsdf;
		v->ns = v->n;
		return;
	}
	v->bsdf = surface_bsdf(ctx, hit, v->p);
	v->ns = shading_normal(ctx, hit, v->n);
}

/* A path's segment has just been traced, ending at `hit`: the lights it
 * ran into on the way count, and where it met a surface, that is its
 * next vertex (v). Done as each packet's hits come back, so a path's
 * data is fetched once per segment, not once more for each of these
 * steps, and no hit is stored: path tracing took 0.88 of its time
 * before (office, 256x256, one thread). Returns whether the path goes
 * on. */
static bool arrive(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit,
		   struct vertex *v)
{
	vec3 seen = lights_along(ctx, path->origin, path->dir, hit->hit ? hit->t : INFINITY, path->pdf_b);
	gather(path, seen);
	if (!hit->hit)
		return false;
	reach_vertex(ctx, path, hit, v);
	return true;
}

/* What light sample s brings to vertex v if nothing is in the way, and
 * the shadow ray that decides it. False: it brings nothing. */
static bool light_contribution(const struct vertex *v, const struct render_light_sample *s,
			       bool last, vec3 *contribution, vec3 *origin, vec3 *dir, float *t_max)
{
	if (v3_dot(s->dir, v->n) <= 0.0f)
		return false; /* below the geometric surface */
	float pdf_b;
	vec3 f = render_bsdf_eval(&v->bsdf, v->ns, v->wo, s->dir, &pdf_b);
	if (f.x + f.y + f.z <= 0.0f)
		return false;
	/* The MIS weight over the pdf: a^2 / (a^2 + b^2) / a in one division. */
	float weight = last ? 1.0f / s->pdf : s->pdf / (s->pdf * s->pdf + pdf_b * pdf_b);
	*contribution = v3_scale(v3_mul(f, s->radiance), weight);
	*origin = v3_add(v->p, v3_scale(v->n, RENDER_RAY_EPSILON));
	*dir = s->dir;
	*t_max = isfinite(s->dist) ? s->dist * 0.9999f : INFINITY;
	return true;
}

/* A path whose BSDF has drawn its next direction (path->dir, with
 * path->pdf_b) and weight f cos / pdf: it goes on, unless the direction
 * is below the geometric surface or Russian roulette ends it. */
static bool go_on(const struct render_ctx *ctx, struct path *path, const struct vertex *v,
		  int bounce, const struct counters *cs, vec3 weight)
{
	if (v3_dot(path->dir, v->n) <= 0.0f)
		return false;
	path->throughput = v3_mul(path->throughput, weight);
	/* Russian roulette: end some paths, weigh up the others. */
	if (bounce >= ROULETTE_AFTER) {
		float q = fminf(0.95f, max3(path->throughput));
		if (!(path_random(ctx, path, cs, 3) < q))
			return false;
		path->throughput = v3_scale(path->throughput, 1.0f / q);
	}
	path->origin = v3_add(v->p, v3_scale(v->n, RENDER_RAY_EPSILON));
	return true;
}

/* Draw a path's next direction from its BSDF, with (u1, u2) its numbers
 * for the direction, and play Russian roulette. False: the path ends
 * here. */
static bool choose_bounce(const struct render_ctx *ctx, struct path *path, const struct vertex *v,
			  int bounce, const struct counters *cs, float u1, float u2)
{
	vec3 weight;
	/* The lobe choice only matters where there are two lobes. */
	float lobe = v->bsdf.glossy ? path_random(ctx, path, cs, 0) : 0.5f;
	if (!render_bsdf_sample(&v->bsdf, v->ns, v->wo, lobe, u1, u2, &path->dir, &weight,
				&path->pdf_b))
		return false;
	return go_on(ctx, path, v, bounce, cs, weight);
}

/* ---- Waves: a tile's paths, a thousand at a time ----------------------------
 *
 * Paths go on in waves: the paths of a tile's sixteen blocks for
 * WAVE_SUBFRAMES subframes, up to 1024 of them, advance one vertex at a
 * time together. At each depth every live path shades its vertex; then
 * the wave's shadow rays towards each light, and then its bounce rays,
 * are sorted by the octant of their direction and handed to Embree 16 at
 * a time. Rays that go the same way traverse the BVH alike, and the
 * packets stay full while paths die, so Embree traces the same rays in a
 * fifth less time than in the blocks' own packets (measured on office's
 * logged rays: the sort pays from about a thousand paths on, and a
 * quarter of that buys half as much). A path's own arithmetic is the same
 * as if it were traced alone, in the same order; only which rays share a
 * packet changes, never the numbers drawn. */

struct block {
	int x0, y0, x1, y1; /* pixels [x0, x1) x [y0, y1), at most 4x4, lanes in row order */
};

enum {
	WAVE_SUBFRAMES = 4,
	WAVE_BLOCKS = (TILE / 4) * (TILE / 4),
	WAVE_PACKETS = WAVE_BLOCKS * WAVE_SUBFRAMES,
	WAVE_PATHS = 16 * WAVE_PACKETS,
};

/* A path of a wave is named by packet * 16 + lane (path_id), which also
 * indexes the wave's per-path arrays. */
static uint16_t path_id(int packet, uint32_t lane)
{
	return (uint16_t)(16 * packet + (int)lane);
}

/* Rays of a wave waiting for Embree, each with its path's id. */
struct wave_rays {
	int count;
	vec3 origin[WAVE_PATHS], dir[WAVE_PATHS];
	float t_max[WAVE_PATHS];
	uint16_t path[WAVE_PATHS];
	uint8_t octant[WAVE_PATHS]; /* of dir: its signs' bits */
};

/* A render thread's wave, allocated once per run (render_scene_create):
 * 323 KiB, well within a core's L2 cache (2 MiB on the benchmark's Xeon). */
struct render_wave {
	int packets;                           /* in use: blocks x subframes      */
	struct path paths[WAVE_PACKETS][16];
	struct vertex vertices[WAVE_PACKETS][16];
	uint32_t live[WAVE_PACKETS];           /* lanes whose path goes on        */
	int live_count;                        /* and the same paths as a list    */
	uint16_t live_paths[WAVE_PATHS];
	vec3 direct[WAVE_PATHS];               /* this vertex's light samples     */
	struct wave_rays rays;
	vec3 contribution[WAVE_PATHS];         /* per shadow ray, if unblocked    */
	uint16_t order[WAVE_PATHS];            /* rays.path sorted by octant      */
	/* Per pixel of the tile, by block and lane: */
	uint64_t pixel_keys[WAVE_BLOCKS][16];
	struct render_sobol_seeds seeds[WAVE_BLOCKS][16][SOBOL_GROUPS];
	vec3 sums[WAVE_BLOCKS][16];
	double stage_s[RENDER_PATH_STAGES];    /* this frame's, for the benchmark */
};

struct render_wave *render_wave_create(void)
{
	return aligned_alloc(64, (sizeof(struct render_wave) + 63) / 64 * 64);
}

size_t render_threads_bytes(int threads)
{
	return (size_t)(threads > 0 ? threads : omp_get_num_procs()) * sizeof(struct render_wave);
}

/* The time since *mark goes to the wave's stage, and the mark moves on,
 * so each stage of a wave costs one clock read: about 280 000 a frame of
 * office, at 46 ns each here under 0.5% of it. */
static void stage_done(struct render_wave *w, enum render_path_stage stage, double *mark)
{
	double now = clock_seconds();
	w->stage_s[stage] += now - *mark;
	*mark = now;
}

static void add_ray(struct wave_rays *rays, uint16_t path, vec3 origin, vec3 dir, float t_max)
{
	int i = rays->count++;
	rays->origin[i] = origin, rays->dir[i] = dir, rays->t_max[i] = t_max;
	rays->path[i] = path;
	rays->octant[i] = (uint8_t)((dir.x < 0.0f) | (dir.y < 0.0f) << 1 | (dir.z < 0.0f) << 2);
}

/* The wave's rays in order of their direction's octant, by a stable
 * counting sort (so rays of neighbouring pixels stay neighbours within
 * an octant); starts[o] is where octant o begins, starts[8] the end. */
static void sort_by_octant(const struct wave_rays *rays, uint16_t order[], int starts[9])
{
	int count[8] = {0};
	for (int i = 0; i < rays->count; i++)
		count[rays->octant[i]]++;
	starts[0] = 0;
	for (int o = 0; o < 8; o++)
		starts[o + 1] = starts[o] + count[o];
	int next[8];
	for (int o = 0; o < 8; o++)
		next[o] = starts[o];
	for (int i = 0; i < rays->count; i++)
		order[next[rays->octant[i]]++] = (uint16_t)i;
}

/* Hand the wave's rays to Embree in packets of one octant each, at most
 * 16 rays: `on_packet` gets each packet and which rays (indices into
 * rays) its lanes are. */
typedef void on_packet_fn(const struct render_ctx *ctx, struct render_wave *w,
			  const struct embree_packet *packet, const uint16_t *which, int n);

static void trace_sorted(const struct render_ctx *ctx, struct render_wave *w, on_packet_fn *on_packet)
{
	int starts[9];
	sort_by_octant(&w->rays, w->order, starts);
	for (int o = 0; o < 8; o++)
		for (int i = starts[o]; i < starts[o + 1]; i += 16) {
			int n = starts[o + 1] - i < 16 ? starts[o + 1] - i : 16;
			struct embree_packet packet;
			embree_packet_start(&packet, first_lanes(n), false);
			for (int j = 0; j < n; j++) {
				int r = w->order[i + j];
				embree_packet_set(&packet, j, w->rays.origin[r], w->rays.dir[r], w->rays.t_max[r]);
			}
			on_packet(ctx, w, &packet, &w->order[i], n);
		}
}

static struct path *path_of(struct render_wave *w, uint16_t path)
{
	return &w->paths[path / 16][path % 16];
}

static struct vertex *vertex_of(struct render_wave *w, uint16_t path)
{
	return &w->vertices[path / 16][path % 16];
}

/* paths_random2 for the wave's live paths ids[0..n), n <= 16. */
static void live_random2(const struct render_ctx *ctx, struct render_wave *w, const uint16_t *ids,
			 int n, const struct counters *cs, int i, float u0[16], float u1[16])
{
	const struct path *paths[16];
	for (int j = 0; j < n; j++)
		paths[j] = path_of(w, ids[j]);
	paths_random2(ctx, paths, n, cs, i, u0, u1);
}

/* One sample of light l at the vertices of the live paths ids[0..n),
 * n <= 16, drawn for all of them in one call (render_light_sample16):
 * taken from the wave's list of live paths, the lanes are full but for
 * the last call of a depth. Lanes past n sample from the origin with
 * zeros and are left out. Returns the lanes with a sample. */
static uint32_t sample_light(const struct render_ctx *ctx, struct render_wave *w, int l,
			     const uint16_t *ids, int n, const struct counters *cs,
			     struct render_light_sample samples[16])
{
	vec3 p[16], ns[16];
	float u0[16], u1[16];
	live_random2(ctx, w, ids, n, cs, 4 + 2 * l, u0, u1);
	for (int j = 0; j < 16; j++) {
		if (j < n) {
			const struct vertex *v = vertex_of(w, ids[j]);
			p[j] = v->p, ns[j] = v->ns;
		} else {
			p[j] = ns[j] = v3(0, 0, 0), u0[j] = u1[j] = 0.0f;
		}
	}
	return render_light_sample16(ctx, l, first_lanes(n), p, ns, u0, u1, samples);
}

/* A packet of shadow rays: the unblocked ones bring their contribution. */
static void on_shadow_packet(const struct render_ctx *ctx, struct render_wave *w,
			     const struct embree_packet *packet, const uint16_t *which, int n)
{
	uint32_t blocked = render_occlude(ctx, RENDER_RAYS_SHADOW, packet);
	for (int j = 0; j < n; j++)
		if (!(blocked & lane_bit((uint32_t)j))) {
			vec3 *direct = &w->direct[w->rays.path[which[j]]];
			*direct = v3_add(*direct, w->contribution[which[j]]);
		}
}

/* A packet of bounce rays: each path arrives at its next hit, and those
 * that reached a surface are live again. */
static void on_bounce_packet(const struct render_ctx *ctx, struct render_wave *w,
			     const struct embree_packet *packet, const uint16_t *which, int n)
{
	struct embree_hit hits[16];
	render_trace(ctx, RENDER_RAYS_BOUNCE, packet, hits);
	for (int j = 0; j < n; j++) {
		uint16_t id = w->rays.path[which[j]];
		if (arrive(ctx, path_of(w, id), &hits[j], vertex_of(w, id)))
			w->live[id / 16] |= lane_bit(id % 16u);
	}
}

/* Next-event estimation at every live vertex of the wave: one sample of
 * each light, the wave's shadow rays towards it traced sorted, summed
 * in w->direct. At the last vertex it goes to the paths' radiance here;
 * before that, bounce() adds it as it passes each path anyway, before the
 * bounce changes the throughput. (*mark: see stage_done.) */
static void direct_light(const struct render_ctx *ctx, struct render_wave *w,
			 const struct counters *cs, bool last, double *mark)
{
	for (int i = 0; i < w->live_count; i++)
		w->direct[w->live_paths[i]] = v3(0, 0, 0);
	for (int l = 0; l < ctx->light_count; l++) {
		if (!last && l == ctx->constant_dome)
			continue; /* found by the bounce alone: see lights_along */
		w->rays.count = 0;
		for (int i = 0; i < w->live_count; i += 16) {
			const uint16_t *ids = &w->live_paths[i];
			struct render_light_sample samples[16];
			int n = w->live_count - i < 16 ? w->live_count - i : 16;
			uint32_t sampled = sample_light(ctx, w, l, ids, n, cs, samples);
			FOR_LANES(j, sampled) {
				vec3 origin, dir;
				float t_max;
				int r = w->rays.count;
				if (light_contribution(vertex_of(w, ids[j]), &samples[j], last,
						       &w->contribution[r], &origin, &dir, &t_max))
					add_ray(&w->rays, ids[j], origin, dir, t_max);
			}
		}
		stage_done(w, RENDER_PATHS_LIGHTS, mark);
		trace_sorted(ctx, w, on_shadow_packet);
		stage_done(w, RENDER_PATHS_SHADOW, mark);
	}
	for (int i = 0; last && i < w->live_count; i++)
		gather(path_of(w, w->live_paths[i]), w->direct[w->live_paths[i]]);
	stage_done(w, RENDER_PATHS_LIGHTS, mark);
}

/* The bounce directions of the live paths ids[0..n), n <= 16, drawn
 * sixteen at a time (render_lambert_sample16) when every one of their
 * vertices is Lambertian, as most are: true, with the lanes drawn in
 * *drawn. False: some vertex is glossy, and each path draws its own
 * (choose_bounce). lanes->u1 and u2 hold the paths' numbers; lanes past
 * n repeat path 0. */
static bool lambert_bounces(struct render_wave *w, const uint16_t *ids, int n,
			    struct render_lambert16 *lanes, uint32_t *drawn)
{
	for (int j = 0; j < n; j++)
		if (vertex_of(w, ids[j])->bsdf.glossy)
			return false;
	for (int j = 0; j < 16; j++) {
		const struct vertex *v = vertex_of(w, ids[j < n ? j : 0]);
		lanes->nx[j] = v->ns.x, lanes->ny[j] = v->ns.y, lanes->nz[j] = v->ns.z;
		lanes->wox[j] = v->wo.x, lanes->woy[j] = v->wo.y, lanes->woz[j] = v->wo.z;
		if (j >= n)
			lanes->u1[j] = lanes->u1[0], lanes->u2[j] = lanes->u2[0];
	}
	*drawn = render_lambert_sample16(lanes) & first_lanes(n);
	return true;
}

/* choose_bounce for lane j of lambert_bounces: the direction drawn
 * there, a Lambertian lobe's weight (its albedo), and Russian roulette. */
static bool lambert_bounce(const struct render_ctx *ctx, struct path *path, const struct vertex *v,
			   int bounce, const struct counters *cs, const struct render_lambert16 *lanes,
			   int j, uint32_t drawn)
{
	if (!(drawn & lane_bit((uint32_t)j)))
		return false;
	path->dir = v3(lanes->wix[j], lanes->wiy[j], lanes->wiz[j]);
	path->pdf_b = lanes->pdf[j];
	return go_on(ctx, path, v, bounce, cs, v->bsdf.base);
}

/* The live paths' next segments, traced sorted; each path arrives at its
 * hit as its packet comes back (on_bounce_packet). Each path's light
 * samples (w->direct) are added on the way. */
static void bounce(const struct render_ctx *ctx, struct render_wave *w, int depth,
		   const struct counters *cs, double *mark)
{
	w->rays.count = 0;
	for (int i = 0; i < w->live_count; i += 16) {
		const uint16_t *ids = &w->live_paths[i];
		int n = w->live_count - i < 16 ? w->live_count - i : 16;
		struct render_lambert16 lanes;
		live_random2(ctx, w, ids, n, cs, 1, lanes.u1, lanes.u2);
		uint32_t drawn;
		bool diffuse = lambert_bounces(w, ids, n, &lanes, &drawn);
		for (int j = 0; j < n; j++) {
			struct path *path = path_of(w, ids[j]);
			const struct vertex *v = vertex_of(w, ids[j]);
			gather(path, w->direct[ids[j]]);
			bool goes_on = diffuse ? lambert_bounce(ctx, path, v, depth, cs, &lanes, j, drawn)
					       : choose_bounce(ctx, path, v, depth, cs, lanes.u1[j], lanes.u2[j]);
			if (goes_on)
				add_ray(&w->rays, ids[j], path->origin, path->dir, INFINITY);
		}
	}
	for (int p = 0; p < w->packets; p++)
		w->live[p] = 0;
	stage_done(w, RENDER_PATHS_SCATTER, mark);
	trace_sorted(ctx, w, on_bounce_packet);
	stage_done(w, RENDER_PATHS_BOUNCE, mark);
}

/* Follow the wave's paths whose camera rays hit something to the end. */
static void trace_wave(const struct render_ctx *ctx, struct render_wave *w, double *mark)
{
	for (int depth = 0;; depth++) {
		w->live_count = 0;
		for (int p = 0; p < w->packets; p++)
			FOR_LANES(k, w->live[p])
				w->live_paths[w->live_count++] = path_id(p, k);
		if (!w->live_count)
			return;
		struct counters cs;
		make_counters(ctx, 2u + (uint32_t)depth * RNG_PER_BOUNCE, &cs);
		bool last = depth >= ctx->plan->render.max_bounces;
		direct_light(ctx, w, &cs, last, mark);
		if (last)
			return;
		bounce(ctx, w, depth, &cs, mark);
	}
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

static uint32_t block_lanes(const struct block *b)
{
	return first_lanes((b->x1 - b->x0) * (b->y1 - b->y0));
}

/* Start packet p of the wave: block b's paths of subframe s, their
 * jittered camera rays traced as one coherent packet, what the camera
 * sees of the lights directly (counted whole: no BSDF chose the ray),
 * and the first vertices. */
static void start_paths(const struct render_ctx *ctx, struct render_wave *w, int p, int b,
			const struct block *block, int s, const struct counters *jitter)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	struct path *paths = w->paths[p];
	uint32_t lanes = block_lanes(block);
	struct embree_packet rays;
	embree_packet_start(&rays, lanes, true);
	const struct path *started[16];
	int count = __builtin_popcount(lanes);
	for (int k = 0; k < count; k++) {
		struct path *path = &paths[k];
		uint64_t pixel_key = w->pixel_keys[b][k];
		/* Field by field: a compound literal would zero the whole
		 * struct first, its direction too, which is written below. */
		path->subframe = (uint32_t)s;
		path->sobol = w->seeds[b][k];
		path->key = rng_subkey(pixel_key, (uint64_t)s);
		path->throughput = v3(1, 1, 1), path->radiance = v3(0, 0, 0);
		path->origin = cam->position;
		path->pdf_b = -1.0f; /* a camera ray: no BSDF chose it */
		started[k] = path;
	}
	float jx[16], jy[16];
	paths_random2(ctx, started, count, jitter, 0, jx, jy);
	for (int y = block->y0, k = 0; y < block->y1; y++)
		for (int x = block->x0; x < block->x1; x++, k++) {
			struct path *path = &paths[k];
			path->dir = render_camera_ray(cam, (float)x + jx[k], (float)y + jy[k]);
			embree_packet_set(&rays, (int)k, cam->position, path->dir, INFINITY);
		}
	struct embree_hit hits[16];
	render_trace(ctx, RENDER_RAYS_CAMERA, &rays, hits);
	w->live[p] = 0;
	FOR_LANES(k, lanes)
		if (arrive(ctx, &paths[k], &hits[k], &w->vertices[p][k]))
			w->live[p] |= lane_bit(k);
}

/* The pixels' keys and Sobol seeds, and their sums set to zero. */
static void start_tile(const struct render_ctx *ctx, struct render_wave *w,
		       const struct block blocks[], int n)
{
	int width = ctx->frame->camera.width;
	for (int b = 0; b < n; b++)
		for (int y = blocks[b].y0, k = 0; y < blocks[b].y1; y++)
			for (int x = blocks[b].x0; x < blocks[b].x1; x++, k++) {
				uint64_t key = rng_subkey(ctx->pixel_key, (size_t)y * (size_t)width + (size_t)x);
				w->pixel_keys[b][k] = key;
				if (ctx->sobol)
					sobol_seeds(ctx, key, w->seeds[b][k]);
				w->sums[b][k] = v3(0, 0, 0);
			}
}

/* The linear colour of a tile's n blocks, WAVE_SUBFRAMES subframes per
 * wave. Per pixel the subframes are summed in order; the mean times
 * 2^exposure goes to slot->rgb_linear. */
static void colour_tile(const struct render_ctx *ctx, struct render_wave *w,
			const struct block blocks[], int n)
{
	int subframes = ctx->plan->render.subframes, width = ctx->frame->camera.width;
	start_tile(ctx, w, blocks, n);
	struct counters jitter;
	make_counters(ctx, 0, &jitter);
	for (int s0 = 0; s0 < subframes; s0 += WAVE_SUBFRAMES) {
		int group = subframes - s0 < WAVE_SUBFRAMES ? subframes - s0 : WAVE_SUBFRAMES;
		w->packets = group * n;
		double mark = clock_seconds();
		for (int i = 0; i < group; i++)
			for (int b = 0; b < n; b++)
				start_paths(ctx, w, i * n + b, b, &blocks[b], s0 + i, &jitter);
		stage_done(w, RENDER_PATHS_START, &mark);
		trace_wave(ctx, w, &mark);
		for (int i = 0; i < group; i++)
			for (int b = 0; b < n; b++)
				FOR_LANES(k, block_lanes(&blocks[b]))
					w->sums[b][k] = v3_add(w->sums[b][k], w->paths[i * n + b][k].radiance);
	}
	for (int b = 0; b < n; b++)
		for (int y = blocks[b].y0, k = 0; y < blocks[b].y1; y++)
			for (int x = blocks[b].x0; x < blocks[b].x1; x++, k++) {
				vec3 c = v3_scale(w->sums[b][k], ctx->exposure_scale / (float)subframes);
				float *linear = ctx->slot->rgb_linear + 3 * ((size_t)y * (size_t)width + (size_t)x);
				linear[0] = c.x, linear[1] = c.y, linear[2] = c.z;
			}
}

/* Clip to [0, 1] and encode as 8-bit sRGB. */
static void resolve_block(const struct render_ctx *ctx, const struct block *b)
{
	int width = ctx->frame->camera.width;
	for (int y = b->y0; y < b->y1; y++)
		for (int x = b->x0; x < b->x1; x++) {
			size_t i = 3 * ((size_t)y * (size_t)width + (size_t)x);
			for (int c = 0; c < 3; c++)
				ctx->slot->rgb[i + c] = encode_srgb(ctx->slot->rgb_linear[i + c]);
		}
}

/* The 4x4 blocks of a tile, the shape of a 16-ray packet, clipped to the
 * image; returns how many. */
static int tile_blocks(const struct render_ctx *ctx, int tile, int tiles_x, struct block out[16])
{
	const struct frame_camera *cam = &ctx->frame->camera;
	int tx = (tile % tiles_x) * TILE, ty = (tile / tiles_x) * TILE;
	int tx1 = tx + TILE < cam->width ? tx + TILE : cam->width;
	int ty1 = ty + TILE < cam->height ? ty + TILE : cam->height;
	int n = 0;
	for (int y0 = ty; y0 < ty1; y0 += 4)
		for (int x0 = tx; x0 < tx1; x0 += 4)
			out[n++] = (struct block){x0, y0, x0 + 4 < tx1 ? x0 + 4 : tx1,
						  y0 + 4 < ty1 ? y0 + 4 : ty1};
	return n;
}

/* A tile in three stages, each timed on the thread that does it: ground
 * truth, colour, resolve; then, when measuring, the replay of its rays. */
static void render_tile(const struct render_ctx *ctx, int tile, int tiles_x)
{
	struct block blocks[16];
	int n = tile_blocks(ctx, tile, tiles_x, blocks);
	struct render_thread *thread = render_this_thread(ctx);
	bool colour = ctx->plan->output.enabled[PLAN_OUT_RGB];
	double t0 = clock_seconds();
	for (int i = 0; i < n; i++)
		render_truth_block(ctx, blocks[i].x0, blocks[i].y0, blocks[i].x1, blocks[i].y1);
	double t1 = clock_seconds();
	if (colour)
		colour_tile(ctx, thread->wave, blocks, n);
	double t2 = clock_seconds();
	for (int i = 0; colour && i < n; i++)
		resolve_block(ctx, &blocks[i]);
	double t3 = clock_seconds();
	thread->truth_s += t1 - t0, thread->paths_s += t2 - t1, thread->resolve_s += t3 - t2;
	if (ctx->record)
		render_replay(ctx, thread);
}

void render_scene_use_packets(struct render_scene *scene, bool packets)
{
	scene->packets = packets;
}

void render_scene_use_sobol(struct render_scene *scene, bool sobol)
{
	scene->sobol = sobol;
}

void render_scene_measure_trace_only(struct render_scene *scene, bool on)
{
	scene->measure_trace_only = on;
}

const struct render_timing *render_last_timing(const struct render_scene *scene)
{
	return &scene->timing;
}


/* The frame's timing, from what each thread kept: a stage's threads'
 * time over their number is its share of the wall clock. */
static void sum_timing(struct render_scene *scene, double instances_s)
{
	struct render_timing *timing = &scene->timing;
	double per_thread = 1.0 / (double)scene->threads;
	for (int t = 0; t < scene->threads; t++) {
		const struct render_thread *thread = &scene->thread_state[t];
		for (int k = 0; k < RENDER_RAY_KINDS; k++)
			timing->rays[k] += thread->rays[k];
		timing->truth_s += thread->truth_s * per_thread;
		timing->paths_s += thread->paths_s * per_thread;
		for (int i = 0; i < RENDER_PATH_STAGES; i++)
			timing->path_stage_s[i] += thread->wave->stage_s[i] * per_thread;
		timing->resolve_s += thread->resolve_s * per_thread;
		timing->trace_only_s += thread->trace_only_s * per_thread;
	}
	timing->instances_s = instances_s;
	/* The visible-fraction pass is tracing and nothing else already. */
	if (scene->measure_trace_only)
		timing->trace_only_s += instances_s;
}

static void reset_threads(struct render_scene *scene)
{
	for (int t = 0; t < scene->threads; t++) {
		struct render_thread *thread = &scene->thread_state[t];
		for (int k = 0; k < RENDER_RAY_KINDS; k++)
			thread->rays[k] = 0;
		thread->truth_s = thread->paths_s = thread->resolve_s = thread->trace_only_s = 0.0;
		for (int i = 0; i < RENDER_PATH_STAGES; i++)
			thread->wave->stage_s[i] = 0.0;
	}
}

bool render_slot(struct render_scene *scene, const struct plan *plan, struct slot *slot,
		 char *err, size_t err_size)
{
	const struct frame *frame = &slot->frame;
	scene->timing = (struct render_timing){0};
	reset_threads(scene);
	double t0 = clock_seconds();
	if (!embree_scene_update(scene->embree, frame, err, err_size))
		return false;
	scene->timing.commit_s = clock_seconds() - t0;
	for (int i = 0; i < frame->instance_count; i++)
		scene->looks[i] = instance_look(plan, &frame->instances[i]);
	struct render_ctx ctx = {
		.embree = scene->embree,
		.frame = frame,
		.plan = plan,
		.dome = &scene->dome,
		.scene = scene,
		.looks = scene->looks,
		.slot = slot,
		.pixel_key = rng_key(frame->seed, (uint64_t)frame->index, STREAM_PIXELS),
		.exposure_scale = exp2f(plan->render.exposure),
		.light_count = render_light_count(frame),
		.constant_dome = frame->has_dome && scene->dome.width == 0 ? render_light_count(frame) - 1 : -1,
		.packets = scene->packets,
		.sobol = scene->sobol,
		.record = scene->measure_trace_only,
		.threads = scene->thread_state,
	};
	int tiles_x = (frame->camera.width + TILE - 1) / TILE;
	int tiles_y = (frame->camera.height + TILE - 1) / TILE;
	int tiles = tiles_x * tiles_y;
	/* Tiles are handed out dynamically: their cost varies with what they
	 * see. Which thread takes a tile changes nothing in its pixels. */
#pragma omp parallel for schedule(dynamic, 1) num_threads(scene->threads)
	for (int tile = 0; tile < tiles; tile++)
		render_tile(&ctx, tile, tiles_x);
	double t1 = clock_seconds();
	render_truth_instances(&ctx, scene->threads);
	sum_timing(scene, clock_seconds() - t1);
	return true;
}
