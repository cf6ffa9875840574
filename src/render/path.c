/* path.c: the steps of one path, from the camera ray's hit to its end.
 *
 * Each function here is one step of the textbook path tracer, for one
 * path: reach a vertex and count its emission (path_arrive), weigh a
 * light sample against the BSDF (path_light_contribution), draw the next
 * direction and play Russian roulette (path_choose_bounce, path_go_on),
 * and add light to what the camera gets (path_gather). The reference
 * integrator (reference.c) calls them one path at a time; the waves
 * (wave.c) call the very same functions for a thousand paths at a time,
 * and for the steps most vertices take alike, their sixteen-lane forms
 * (path_light_lanes, path_spheres_seen16, path_lambert_leave16): loops
 * over lanes whose body is the formula the one-path step itself calls
 * (light_lane, leave_lane), so the two compute each path alike, operand
 * for operand.
 *
 * The path's random numbers (path_random, path_random2) are keyed by
 * (seed, frame, pixel, subframe) and a counter that names each use
 * (RNG_* in paths.h), never by thread; those of the jitter and the first
 * vertex come from scrambled Sobol points (sobol.c), the rest are
 * independent (rng.h). */
#include "paths.h"

#include <math.h>

#include "lanes.h"
#include "rng.h"

/* ---- Light ---------------------------------------------------------------- */

/* The power heuristic's weight of a strategy of pdf a against one of b. */
static float mis(float a, float b)
{
	return a * a / (a * a + b * b);
}

/* The weight of what a ray whose BSDF chose it with pdf_b (< 0: a
 * camera ray, counted whole) finds of a light whose own sample would
 * have drawn it with pdf_l. A constant dome is left to the BSDF's own
 * samples (bsdf_only), which are the better strategy for it (for a
 * diffuse surface, exactly proportional to what it contributes): weight
 * 1 here and 0 for its light sample, except at the last vertex, where
 * no bounce is traced and the light sample counts whole. */
static inline __attribute__((always_inline)) float seen_weight(bool bsdf_only, float pdf_b,
							       float pdf_l)
{
	return pdf_b < 0.0f || bsdf_only ? 1.0f : mis(pdf_b, pdf_l);
}

/* The lamps from number `first` on that a ray from p runs into before
 * t_max, each weighed by seen_weight, added in order to `sum` (what the
 * lamps before `first` gave). A glowing surface it ends on is counted
 * where it ends (emission_seen). */
static inline __attribute__((always_inline)) vec3 lights_along(const struct render_ctx *ctx, int first,
							       vec3 sum, vec3 p, vec3 dir, float t_max,
							       float pdf_b)
{
	for (int l = first; l < ctx->light_count; l++) {
		vec3 radiance;
		float pdf_l;
		if (!render_light_hit(ctx, l, p, dir, t_max, &radiance, &pdf_l))
			continue;
		float w = seen_weight(l == ctx->constant_dome, pdf_b, pdf_l);
		sum = v3_add(sum, v3_scale(radiance, w));
	}
	return sum;
}

/* lights_along's sum over one sphere lamp for sixteen lanes, those in
 * `meets` finding it with pdfs pdf_l: the loop the compiler vectorises. */
LANES_LOOP void sphere_seen_loop(uint32_t meets, vec3 radiance, const float pdf_b[16],
				 const float pdf_l[16], float *restrict sx, float *restrict sy,
				 float *restrict sz)
{
	int lane_meets[16];
	for (int k = 0; k < 16; k++)
		lane_meets[k] = (int)(meets >> k & 1u);
	for (int k = 0; k < 16; k++) {
		float w = seen_weight(false, pdf_b[k], pdf_l[k]);
		vec3 sum = v3(sx[k], sy[k], sz[k]), more = v3_add(sum, v3_scale(radiance, w));
		sx[k] = lane_meets[k] ? more.x : sum.x;
		sy[k] = lane_meets[k] ? more.y : sum.y;
		sz[k] = lane_meets[k] ? more.z : sum.z;
	}
}

LANES_WIDE("avx2") static void sphere_seen_avx2(uint32_t meets, vec3 radiance, const float pdf_b[16],
						const float pdf_l[16], float *sx, float *sy, float *sz)
{
	sphere_seen_loop(meets, radiance, pdf_b, pdf_l, sx, sy, sz);
}

int path_spheres_seen16(const struct render_ctx *ctx, const struct embree_packet *rays,
			const float t_max[16], const float pdf_b[16], float seen[3][16])
{
	const struct frame *f = ctx->frame;
	const float *const o[3] = {rays->org_x, rays->org_y, rays->org_z};
	const float *const d[3] = {rays->dir_x, rays->dir_y, rays->dir_z};
	for (int k = 0; k < 16; k++)
		seen[0][k] = seen[1][k] = seen[2][k] = 0.0f;
	int spheres = f->sphere_light_count < ctx->light_count ? f->sphere_light_count : ctx->light_count;
	for (int l = 0; l < spheres; l++) {
		float pdf_l[16];
		uint32_t meets = render_sphere_hit16(ctx, l, o, d, t_max, pdf_l);
		if (meets)
			LANES_PICK("avx2", sphere_seen_avx2, sphere_seen_loop)(
				meets, f->sphere_lights[l].radiance, pdf_b, pdf_l, seen[0], seen[1], seen[2]);
	}
	return spheres;
}

static float max3(vec3 v)
{
	return fmaxf(v.x, fmaxf(v.y, v.z));
}

/* ---- Paths ----------------------------------------------------------------
 *
 * Paths are kept in packets of 16, a 4x4 block's paths of one subframe,
 * the width of an Embree packet: the block's camera rays are one packet,
 * coherent, since they leave one point in neighbouring directions. From
 * the first vertex on, paths go by waves of such packets (see "Waves"),
 * and sixteen of the wave's vertices at a time get, each in one call
 * computed in vector loops over the lanes: their random numbers (Sobol
 * points or hashes), a sphere lamp's samples (render_light_sample16), the
 * weight of a light sample at a Lambertian vertex (path_light_lanes) and
 * their Lambertian bounces (render_lambert_sample16, path_lambert_leave16);
 * each packet of arriving rays gets the sphere lamps it runs into
 * (path_spheres_seen16). Each loop is compiled again for the wider vector
 * instructions and chosen at run time; every lane gives the bits of the
 * one-path code. */

/* The group of Sobol dimensions (sobol.c) of random number `counter`
 * (< SOBOL_COUNTERS) and its dimension there: see SOBOL_GROUPS. */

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
void path_sobol_seeds(const struct render_ctx *ctx, uint64_t pixel_key,
		      struct render_sobol_seeds seeds[SOBOL_GROUPS])
{
	for (uint32_t g = 0; g < 2u + (uint32_t)ctx->light_count; g++)
		render_sobol_seeds(rng_mix64(pixel_key ^ (0x9e3779b97f4a7c15ull * (g + 1))), &seeds[g]);
	if (ctx->lens)
		render_sobol_seeds(rng_mix64(pixel_key ^ (0x9e3779b97f4a7c15ull * (SOBOL_LENS_GROUP + 1))),
				   &seeds[SOBOL_LENS_GROUP]);
	if (ctx->motion)
		render_sobol_seeds(rng_mix64(pixel_key ^ (0x9e3779b97f4a7c15ull * (SOBOL_TIME_GROUP + 1))),
				   &seeds[SOBOL_TIME_GROUP]);
}

void path_make_counters(const struct render_ctx *ctx, uint32_t first, struct counters *out)
{
	out->first = first;
	int lamps = ctx->light_count - (ctx->emitter_light >= 0);
	int used = 4 + 2 * (ctx->emitter_light >= 0 && lamps == 0 ? 1 : lamps);
	for (int i = 0; i < used; i++)
		out->mixed[i] = rng_mix64(first + (uint32_t)i);
}

/* Number i of a block as an entry of the block: its own, or, for the
 * pseudo-entries RNG_EMITTERS, RNG_LENS and RNG_TIME (paths.h), the
 * first lamp's pair or the jitter's, under a key of their own, *own_key
 * (0: the path's). */
static int block_entry(int i, uint64_t *own_key)
{
	*own_key = i >= RNG_TIME ? RNG_TIME : i >= RNG_LENS ? RNG_LENS : i >= RNG_EMITTERS ? RNG_EMITTERS : 0;
	return i >= RNG_TIME ? i - RNG_TIME : i >= RNG_LENS ? i - RNG_LENS
		: i >= RNG_EMITTERS ? 4 + (i - RNG_EMITTERS) : i;
}

static uint64_t key_of(const struct path *path, uint64_t own_key)
{
	return own_key ? rng_subkey(path->key, own_key) : path->key;
}

/* The Sobol group and dimension of number i of block cs. */
static uint32_t sobol_group_of(const struct render_ctx *ctx, const struct counters *cs, int i,
			       int *dim)
{
	uint64_t own_key;
	int entry = block_entry(i, &own_key);
	uint32_t group = sobol_group(cs->first + (uint32_t)entry, dim);
	if (own_key == RNG_LENS || own_key == RNG_TIME)
		return own_key == RNG_LENS ? SOBOL_LENS_GROUP : SOBOL_TIME_GROUP;
	return own_key == RNG_EMITTERS ? 2u + (uint32_t)ctx->emitter_light : group;
}

/* Random number `first + i` of a path (the numbers are listed at RNG_*):
 * from the pixel's scrambled Sobol points (the default) or independent. */
float path_random(const struct render_ctx *ctx, const struct path *path,
		  const struct counters *cs, int i)
{
	uint64_t own_key;
	int entry = block_entry(i, &own_key);
	uint32_t counter = cs->first + (uint32_t)entry;
	if (!ctx->sobol || counter >= SOBOL_COUNTERS)
		return rng_float_mixed(key_of(path, own_key), cs->mixed[entry]);
	int dim;
	uint32_t group = sobol_group_of(ctx, cs, i, &dim);
	return render_sobol_sample(&path->sobol[group], path->subframe, dim);
}

/* Sixteen paths' independent pairs of numbers, rng_float_mixed of each
 * key with the two counters' hashes: loops over the lanes, compiled a
 * second time for AVX-512, whose 64-bit vector multiply (vpmullq) the
 * hash is made of, and chosen at run time. Integer arithmetic and one
 * exact conversion: the same bits everywhere (docs/design.md,
 * decision 10). */
LANES_LOOP void hashed_lanes(const uint64_t keys[16], uint64_t m0,
			     uint64_t m1, float u0[16], float u1[16])
{
	for (int k = 0; k < 16; k++)
		u0[k] = rng_float_mixed(keys[k], m0), u1[k] = rng_float_mixed(keys[k], m1);
}

LANES_WIDE("avx512f,avx512dq") static void
hashed_lanes_avx512(const uint64_t keys[16], uint64_t m0, uint64_t m1, float u0[16], float u1[16])
{
	hashed_lanes(keys, m0, m1, u0, u1);
}

static void hashed_pairs16(const uint64_t keys[16], uint64_t m0, uint64_t m1, float u0[16],
			   float u1[16])
{
	LANES_PICK("avx512dq", hashed_lanes_avx512, hashed_lanes)(keys, m0, m1, u0, u1);
}

/* Random numbers `first + i` and the one after, which are always
 * dimensions 0 and 1 of one group (a pixel's jitter, a bounce's
 * direction, a light sample), for n <= 16 paths at once: the Sobol
 * points sixteen at a time (render_sobol_pair16), or the independent
 * ones (hashed_pairs16). Lanes past n repeat path 0's numbers. */
void path_random2(const struct render_ctx *ctx, const struct path *const paths[16], int n,
		  const struct counters *cs, int i, float u0[16], float u1[16])
{
	uint64_t own_key;
	int entry = block_entry(i, &own_key);
	uint32_t counter = cs->first + (uint32_t)entry;
	if (!ctx->sobol || counter >= SOBOL_COUNTERS) {
		uint64_t keys[16];
		for (int k = 0; k < 16; k++)
			keys[k] = key_of(paths[k < n ? k : 0], own_key);
		hashed_pairs16(keys, cs->mixed[entry], cs->mixed[entry + 1], u0, u1);
		return;
	}
	int dim;
	uint32_t group = sobol_group_of(ctx, cs, i, &dim);
	const struct render_sobol_seeds *seeds[16];
	uint32_t index[16];
	for (int k = 0; k < 16; k++) {
		const struct path *path = paths[k < n ? k : 0];
		seeds[k] = &path->sobol[group], index[k] = path->subframe;
	}
	render_sobol_pair16(seeds, index, u0, u1);
}


/* ---- Motion --------------------------------------------------------------
 *
 * A path lives at one time in the shutter, drawn with its pixel jitter:
 * dimension 0 of a Sobol group of its own (SOBOL_TIME_GROUP), so a
 * pixel's subframes are stratified over the shutter, independently of
 * where in the pixel and on the lens they fall. The geometry is Embree's
 * at the ray's time (embree.c); the camera is moved here. */

float path_shutter_time(const struct render_ctx *ctx, const struct path *path,
			const struct counters *jitter)
{
	return ctx->motion ? path_random(ctx, path, jitter, RNG_TIME) : 0.5f;
}

/* x turned by the angle whose sine and cosine are s and c about unit
 * axis k (Rodrigues' formula). */
static vec3 turn(vec3 x, vec3 k, float s, float c)
{
	vec3 along = v3_scale(k, v3_dot(k, x) * (1.0f - c));
	return v3_add(v3_add(v3_scale(x, c), v3_scale(v3_cross(k, x), s)), along);
}

/* The camera at shutter time `time` (0..1): moved by its velocity for
 * (time - 0.5) x shutter seconds, and turned meanwhile about its pivot by
 * its angular velocity, the sine and cosine from render_sincos_turns, so
 * the bits are the same on every machine (docs/design.md, decision 10). */
static void camera_at(const struct frame_camera *cam, float time, struct frame_camera *out)
{
	*out = *cam;
	float tau = (time - 0.5f) * cam->shutter;
	vec3 moved = v3_scale(cam->velocity, tau);
	out->position = v3_add(cam->position, moved);
	float rate = v3_len(cam->angular_velocity); /* degrees a second */
	if (rate == 0.0f)
		return;
	float turns = rate * tau / 360.0f, s, c;
	vec3 axis = v3_scale(cam->angular_velocity, (turns < 0.0f ? -1.0f : 1.0f) / rate);
	render_sincos_turns(fabsf(turns), &s, &c);
	out->right = turn(cam->right, axis, s, c);
	out->true_up = turn(cam->true_up, axis, s, c);
	out->back = turn(cam->back, axis, s, c);
	out->position = v3_add(v3_add(cam->pivot, moved), turn(v3_sub(cam->position, cam->pivot), axis, s, c));
}

void path_camera_ray(const struct render_ctx *ctx, struct path *path, float px, float py, float u1,
		     float u2)
{
	const struct frame_camera *cam = &ctx->frame->camera;
	struct frame_camera moved;
	if (ctx->motion) {
		camera_at(cam, path->time, &moved);
		cam = &moved;
	}
	if (!ctx->lens) {
		path->origin = cam->position;
		path->dir = camera_ray(cam, px, py);
		return;
	}
	camera_lens_ray(cam, px, py, u1, u2, &path->origin, &path->dir);
}

/* Light `light` reaching the path's current end goes to the camera as
 * far as the path's throughput lets it. */
void path_gather(struct path *path, vec3 light)
{
	path->radiance = v3_add(path->radiance, v3_mul(path->throughput, light));
}

/* The emission of the surface a path's segment ends on, `hit`. Where the
 * glowing surfaces are sampled as a light, a bounce's find is weighed
 * against that light's sample by MIS, as lights_along weighs a lamp's;
 * a camera ray's (pdf_b < 0) counts whole. */
static vec3 emission_seen(const struct render_ctx *ctx, const struct path *path,
			  const struct embree_hit *hit)
{
	vec3 emission = ctx->frame->instances[hit->instance].emission;
	if (path->pdf_b < 0.0f || ctx->emitter_light < 0 ||
	    !(emission.x > 0.0f || emission.y > 0.0f || emission.z > 0.0f))
		return emission;
	float pdf_l = render_emitters_pdf(ctx->emitter_table, hit->instance, hit->t,
					  v3_dot(hit->normal, path->dir));
	return v3_scale(emission, mis(path->pdf_b, pdf_l));
}

/* Where a path's last segment ended, `hit`, as a surface to shade; the
 * emission there counts at once. A solid that transmits is glass in air:
 * its geometric normals point out of it (Embree's, for triangles wound
 * counter-clockwise seen from outside as sdgc's boxes and cylinders and
 * mesh files are, and for spheres), so a path that meets one from
 * inside sees the index ratio turned over, 1 / ior (bsdf.h). */
static void reach_vertex(const struct render_ctx *ctx, struct path *path,
			 const struct embree_hit *hit, struct vertex *v)
{
	v->p = v3_add(path->origin, v3_scale(path->dir, hit->t));
	bool outside = v3_dot(hit->normal, path->dir) < 0.0f;
	v->n = outside ? hit->normal : v3_scale(hit->normal, -1.0f);
	v->wo = v3_scale(path->dir, -1.0f);
	path_gather(path, emission_seen(ctx, path, hit));
	const struct render_look *look = &ctx->looks[hit->instance];
	if (look->plain) {
		v->bsdf = look->bsdf;
		v->ns = v->n;
	} else {
		surface_shade(ctx, hit, v->p, v->n, &v->bsdf, &v->ns);
	}
	if (v->bsdf.transmission > 0.0f && !v->bsdf.thin && !outside)
		v->bsdf.eta = 1.0f / v->bsdf.eta;
}

/* A path's segment has just been traced, ending at `hit`: the lights it
 * ran into on the way count, and where it met a surface, that is its
 * next vertex (v). Done as each packet's hits come back, so a path's
 * data is fetched once per segment, not once more for each of these
 * steps, and no hit is stored (storing the hits for later passes costs
 * path tracing about an eighth more on office at 256x256, -j 1, in
 * sdgc-bench's path-tracing line). Returns whether the path goes on. */
bool path_arrive(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit,
		 struct vertex *v)
{
	return path_arrive_seeing(ctx, path, hit, v, 0, v3(0, 0, 0));
}

bool path_arrive_seeing(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit,
			struct vertex *v, int first, vec3 seen)
{
	seen = lights_along(ctx, first, seen, path->origin, path->dir, hit->hit ? hit->t : INFINITY,
			    path->pdf_b);
	path_gather(path, seen);
	if (!hit->hit)
		return false;
	reach_vertex(ctx, path, hit, v);
	return true;
}

/* The bounce ray from the last vertex has been traced to `hit`: the
 * lamps and the dome were sampled whole at that vertex, so only the
 * emission of a surface it ends on counts, shared by MIS with the glowing
 * surfaces' sample there (path_light_whole). Without this last segment
 * their light would be reflected once less than a lamp's (docs/design.md,
 * decision 13). */
void path_arrive_last(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit)
{
	if (hit->hit)
		path_gather(path, emission_seen(ctx, path, hit));
}

/* What light sample s brings to a vertex at p, geometric normal n, whose
 * BSDF gives f (times the cosine) and pdf_b for the sample's direction,
 * if nothing is in the way, and the shadow ray that decides it. False:
 * it brings nothing. Every value is computed and none branched on (a
 * test picks a value), so that sixteen lanes vectorise (path_light_lanes);
 * the tests are ints, as wide as the floats' lanes. */
static inline __attribute__((always_inline)) int
light_lane(vec3 p, vec3 n, vec3 f, float pdf_b, const struct render_light_sample *s, bool whole,
	   vec3 *contribution, vec3 *origin, vec3 *dir, float *t_max)
{
	int above = !(v3_dot(s->dir, n) <= 0.0f); /* the geometric surface */
	int brings = !(f.x + f.y + f.z <= 0.0f);
	/* The MIS weight over the pdf: a^2 / (a^2 + b^2) / a in one division. */
	float weight = whole ? 1.0f / s->pdf : s->pdf / (s->pdf * s->pdf + pdf_b * pdf_b);
	*contribution = v3_scale(v3_mul(f, s->radiance), weight);
	*origin = v3_add(p, v3_scale(n, RENDER_RAY_EPSILON));
	/* A point on a glowing surface, which the ray must reach but not
	 * hit: aimed at from the ray's own origin, so that the offset cannot
	 * make it graze the surface short of the point. */
	vec3 to_point = v3_sub(s->point, *origin);
	float length = v3_len(to_point);
	*dir = s->on_surface ? v3_scale(to_point, 1.0f / length) : s->dir;
	float lamp_t = isfinite(s->dist) ? s->dist * 0.9999f : INFINITY;
	*t_max = s->on_surface ? length * 0.9999f : lamp_t;
	int reaches = !s->on_surface | (length > 0.0f);
	return above & brings & reaches;
}

bool path_light_contribution(const struct vertex *v, const struct render_light_sample *s,
			     bool whole, vec3 *contribution, vec3 *origin, vec3 *dir, float *t_max)
{
	float pdf_b;
	vec3 f = render_bsdf_eval(&v->bsdf, v->ns, v->wo, s->dir, &pdf_b);
	return light_lane(v->p, v->n, f, pdf_b, s, whole, contribution, origin, dir, t_max);
}

/* path_light_contribution at block b's sixteen Lambertian vertices, each
 * from its lane of s: the loop the compiler vectorises. */
LANES_LOOP uint32_t light_loop(const struct vertex_block *restrict b,
				const struct render_light_samples16 *restrict s, bool whole,
				struct shadow_lanes *restrict out)
{
	int lit[16];
	for (int k = 0; k < 16; k++) {
		struct render_light_sample one = render_light_sample_lane(s, k);
		vec3 ns = v3(b->sx[k], b->sy[k], b->sz[k]);
		vec3 wo = v3(b->wox[k], b->woy[k], b->woz[k]);
		float pdf_b;
		vec3 f = render_lambert_eval(v3(b->bx[k], b->by[k], b->bz[k]), ns, wo, one.dir, &pdf_b);
		vec3 contribution, origin, dir;
		int ok = light_lane(v3(b->px[k], b->py[k], b->pz[k]),
				     v3(b->nx[k], b->ny[k], b->nz[k]), f, pdf_b, &one, whole,
				     &contribution, &origin, &dir, &out->t_max[k]);
		shadow_lane_set(out, k, contribution, origin, dir);
		lit[k] = ok;
	}
	uint32_t mask = 0;
	for (int k = 0; k < 16; k++)
		mask |= (uint32_t)(lit[k] != 0) << k;
	return mask;
}

/* light_loop once for each value of `whole`, each copy with it constant
 * (a choice by an invariant flag does not vectorise); compiled a second
 * time for AVX2 (lanes.h). */
LANES_LOOP uint32_t light_lanes(const struct vertex_block *b,
				const struct render_light_samples16 *s, bool whole,
				struct shadow_lanes *out)
{
	return whole ? light_loop(b, s, true, out) : light_loop(b, s, false, out);
}

LANES_WIDE("avx2") static uint32_t light_lanes_avx2(const struct vertex_block *b,
						    const struct render_light_samples16 *s,
						    bool whole, struct shadow_lanes *out)
{
	return light_lanes(b, s, whole, out);
}

uint32_t path_light_lanes(const struct vertex_block *b, uint32_t lanes,
			  const struct render_light_samples16 *s, bool whole, struct shadow_lanes *out)
{
	return LANES_PICK("avx2", light_lanes_avx2, light_lanes)(b, s, whole, out) & lanes;
}

/* A path leaving a vertex at p, geometric normal n and shading normal
 * ns, in direction dir drawn with weight f cos / pdf: whether it leaves
 * on a side it may -- above the geometric surface, or, where the surface
 * transmits, on the side of the shading normal it was drawn about, so
 * that a smooth normal sends no light through the wrong face -- its
 * throughput times the weight, and its next ray's origin, off the
 * surface on the side it goes. The formula of one lane, every value
 * computed and none branched on, so that sixteen of them vectorise
 * (path_lambert_leave16). */
static inline __attribute__((always_inline)) int
leave_lane(vec3 p, vec3 n, vec3 ns, int transmits, vec3 dir, vec3 weight, vec3 *throughput,
	   vec3 *origin)
{
	float side = v3_dot(dir, n);
	int opaque_leaves = !(side <= 0.0f);
	int glass_leaves = (side != 0.0f) & ((side > 0.0f) == (v3_dot(dir, ns) > 0.0f));
	*throughput = v3_mul(*throughput, weight);
	*origin = v3_add(p, v3_scale(n, side < 0.0f ? -RENDER_RAY_EPSILON : RENDER_RAY_EPSILON));
	return transmits ? glass_leaves : opaque_leaves;
}

/* Russian roulette after the bounce-th bounce: end some paths, weigh up
 * the others. False: the path ends. */
bool path_roulette(const struct render_ctx *ctx, struct path *path, int bounce,
		   const struct counters *cs)
{
	if (bounce < ROULETTE_AFTER)
		return true;
	float q = fminf(0.95f, max3(path->throughput));
	if (!(path_random(ctx, path, cs, 3) < q))
		return false;
	path->throughput = v3_scale(path->throughput, 1.0f / q);
	return true;
}

/* A path whose BSDF has drawn its next direction (path->dir, with
 * path->pdf_b) and weight f cos / pdf: it goes on, unless the direction
 * leaves on a side it may not (leave_lane) or Russian roulette ends it. */
bool path_go_on(const struct render_ctx *ctx, struct path *path, const struct vertex *v,
		int bounce, const struct counters *cs, vec3 weight)
{
	if (!leave_lane(v->p, v->n, v->ns, v->bsdf.transmission > 0.0f, path->dir, weight,
			&path->throughput, &path->origin))
		return false;
	return path_roulette(ctx, path, bounce, cs);
}

/* What path_gather and then leave_lane do at block b's sixteen
 * Lambertian (so opaque) vertices, whose bounces lambert16 drew: the loop
 * the compiler vectorises. */
LANES_LOOP uint32_t lambert_leave_loop(const struct vertex_block *restrict b,
				       const struct render_lambert16 *restrict drawn, bool gather,
				       struct path_lanes *restrict lanes)
{
	int leaves[16];
	for (int k = 0; k < 16; k++) {
		vec3 throughput = v3(lanes->tx[k], lanes->ty[k], lanes->tz[k]), origin;
		vec3 radiance = v3(lanes->rx[k], lanes->ry[k], lanes->rz[k]);
		vec3 more = v3_add(radiance, v3_mul(throughput, b->direct[k]));
		radiance = gather ? more : radiance;
		vec3 n = v3(b->nx[k], b->ny[k], b->nz[k]);
		leaves[k] = leave_lane(v3(b->px[k], b->py[k], b->pz[k]), n,
				       v3(b->sx[k], b->sy[k], b->sz[k]), 0,
				       v3(drawn->wix[k], drawn->wiy[k], drawn->wiz[k]),
				       v3(b->bx[k], b->by[k], b->bz[k]), &throughput, &origin);
		lanes->rx[k] = radiance.x, lanes->ry[k] = radiance.y, lanes->rz[k] = radiance.z;
		lanes->tx[k] = throughput.x, lanes->ty[k] = throughput.y, lanes->tz[k] = throughput.z;
		lanes->ox[k] = origin.x, lanes->oy[k] = origin.y, lanes->oz[k] = origin.z;
	}
	uint32_t mask = 0;
	for (int k = 0; k < 16; k++)
		mask |= (uint32_t)(leaves[k] != 0) << k;
	return mask;
}

/* lambert_leave_loop with `gather` constant in each copy (lanes.h). */
LANES_LOOP uint32_t lambert_leave(const struct vertex_block *b, const struct render_lambert16 *drawn,
				  bool gather, struct path_lanes *lanes)
{
	return gather ? lambert_leave_loop(b, drawn, true, lanes) : lambert_leave_loop(b, drawn, false, lanes);
}

LANES_WIDE("avx2") static uint32_t lambert_leave_avx2(const struct vertex_block *b,
						      const struct render_lambert16 *drawn,
						      bool gather, struct path_lanes *lanes)
{
	return lambert_leave(b, drawn, gather, lanes);
}

uint32_t path_lambert_leave16(const struct vertex_block *b, const struct render_lambert16 *drawn,
			      bool gather, struct path_lanes *lanes)
{
	return LANES_PICK("avx2", lambert_leave_avx2, lambert_leave)(b, drawn, gather, lanes);
}

/* Draw a path's next direction from its BSDF, with (u1, u2) its numbers
 * for the direction, and play Russian roulette. False: the path ends
 * here. */
bool path_choose_bounce(const struct render_ctx *ctx, struct path *path, const struct vertex *v,
			int bounce, const struct counters *cs, float u1, float u2)
{
	vec3 weight;
	/* The lobe choice only matters where there are two lobes. */
	float lobe = v->bsdf.glossy ? path_random(ctx, path, cs, 0) : 0.5f;
	if (!render_bsdf_sample(&v->bsdf, v->ns, v->wo, lobe, u1, u2, &path->dir, &weight,
				&path->pdf_b))
		return false;
	return path_go_on(ctx, path, v, bounce, cs, weight);
}
