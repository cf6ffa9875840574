/* paths.h: what the path tracer's files share -- a path, the vertex it
 * has reached, its random numbers, and the 4x4 blocks of a tile.
 *
 * The path tracer is four files, in the order a pixel meets them:
 *   trace.c      the frame: tiles over the threads, resolve, timing;
 *   wave.c       a tile's paths, a thousand at a time, in sorted packets;
 *   path.c       the steps of one path (arrive, light sample, bounce);
 *   surface.c    what a path finds at a surface (BSDF, texture, normal);
 * and reference.c, the same steps one path at a time, which the tests
 * hold the waves to. */
#ifndef SDGC_RENDER_PATHS_H
#define SDGC_RENDER_PATHS_H

#include <stdbool.h>
#include <stdint.h>

#include "bsdf.h"
#include "render_internal.h"
#include "sobol.h"

enum { TILE = 16 };

/* Counters within one sample's stream: two for the pixel jitter, then a
 * block per path vertex: lobe choice, two for the bounce direction, one
 * for Russian roulette, two per lamp. The glowing surfaces' two numbers
 * at a vertex (RNG_EMITTERS, asked for as if they were the block's
 * entries RNG_PER_BOUNCE and the one after) are the first lamp's counters
 * under a key of their own: independent of every other number, and
 * frames with nothing glowing keep every number they had. A lens's two
 * numbers for a camera ray (RNG_LENS) are the jitter's counters under a
 * key of their own in the same way, so a pinhole camera's numbers stay,
 * and so is a path's time in the shutter (RNG_TIME), so a scene without
 * motion keeps its numbers too. */
enum {
	RNG_MAX_LIGHTS = PLAN_MAX_SPHERE_LIGHTS + PLAN_MAX_RECT_LIGHTS + PLAN_MAX_DISTANT_LIGHTS + 1,
	RNG_PER_BOUNCE = 4 + 2 * RNG_MAX_LIGHTS,
	RNG_EMITTERS = RNG_PER_BOUNCE,
	RNG_LENS = RNG_PER_BOUNCE + 2,
	RNG_TIME = RNG_LENS + 2,
	ROULETTE_AFTER = 3,
	/* Sobol points for the pixel jitter and the first vertex's numbers
	 * (its light samples and the first bounce), independent ones after:
	 * beyond the first bounce the integral has too many dimensions for
	 * 25 points to beat chance, so Sobol points there would cost more and
	 * gain nothing. test_render_sobol prints what they gain: 27% lower
	 * RMSE on its frames (docs/design.md, decision 11). */
	SOBOL_COUNTERS = 2 + RNG_PER_BOUNCE,
};

/* The group of Sobol dimensions (sobol.c) a path's random number
 * `counter` (< SOBOL_COUNTERS) belongs to, and its dimension there: the
 * pixel jitter is group 0, the first bounce group 1 -- its two direction
 * numbers first, the best stratified pair, then the lobe choice and
 * Russian roulette -- and each light's sample at the first vertex the
 * groups after. */
enum {
	SOBOL_GROUPS = 2 + RNG_MAX_LIGHTS + 3, /* then glowing surfaces, the lens, the shutter */
	SOBOL_LENS_GROUP = SOBOL_GROUPS - 2,
	SOBOL_TIME_GROUP = SOBOL_GROUPS - 1,
};

/* Where light l's two numbers at a vertex are, as the index of the first
 * of them for path_random and path_random2. */
static inline int path_light_numbers(const struct render_ctx *ctx, int l)
{
	return l == ctx->emitter_light ? RNG_EMITTERS : 4 + 2 * l;
}

/* One path of a packet. */
struct path {
	uint64_t key;          /* its own stream: its pixel's, subframe's */
	const struct render_sobol_seeds *sobol; /* its pixel's, per group */
	vec3 throughput;       /* what the camera gets of light here      */
	vec3 radiance;         /* what it has gathered so far             */
	vec3 origin, dir;      /* the segment last traced                 */
	float pdf_b;           /* the pdf the BSDF chose `dir` with       */
	uint32_t subframe;     /* which of its pixel's samples it is      */
	float time;            /* in the shutter: 0 open, 1 closed, 0.5 the
	                          centre (every path of a still frame)    */
};

/* A path vertex: the surface a path has reached, ready to shade. */
struct vertex {
	vec3 p, n, ns, wo;     /* point, geometric and shading normals, to the eye */
	struct render_bsdf bsdf;
};

/* How often a pixel's error is looked at, in subframes: the subframes of
 * a wave of wave.c, so that both path tracers stop a pixel alike. */
enum { RENDER_STOP_EVERY = 4 };

/* A tile's paths go on in waves (wave.c): the paths of its sixteen
 * blocks for WAVE_SUBFRAMES subframes, up to WAVE_PATHS of them. */
enum {
	WAVE_SUBFRAMES = RENDER_STOP_EVERY,
	WAVE_BLOCKS = (TILE / 4) * (TILE / 4),
	WAVE_PACKETS = WAVE_BLOCKS * WAVE_SUBFRAMES,
	WAVE_PATHS = 16 * WAVE_PACKETS,
};

/* Sixteen vertices a wave's paths have reached, the lanes of one call
 * of a lane loop, each field an array over the lanes (a structure of
 * arrays), so that a loop loads each coordinate of theirs as one vector
 * where sixteen struct vertex would be sixteen loads put together lane by
 * lane. A block's arrays lie together, 1.7 KiB, and so do the lines its
 * sixteen vertices are written to; one array per field over the whole
 * wave would put them 4 KiB apart, in one set of the L1 cache, which
 * fifteen of them overfill (callgrind's cache simulation counted four
 * times the write misses of the whole structs). Lane k is path path[k]'s. */
struct vertex_block {
	uint16_t path[16];
	float px[16], py[16], pz[16];    /* the point         */
	float nx[16], ny[16], nz[16];    /* geometric normal  */
	float sx[16], sy[16], sz[16];    /* shading normal    */
	float wox[16], woy[16], woz[16]; /* towards the eye   */
	float bx[16], by[16], bz[16];    /* bsdf.base         */
	vec3 direct[16];                 /* its light samples' */
	struct render_bsdf bsdf[16];
};

/* The vertices a wave's paths have reached at one depth, one per path,
 * numbered in the order they were reached: vertex i is lane i % 16 of
 * block i / 16. */
struct vertex_arrays {
	int count;
	struct vertex_block blocks[WAVE_PATHS / 16];
};

/* Sixteen shadow rays and what each brings if unblocked, as arrays over
 * the lanes (path_light_lanes). */
struct shadow_lanes {
	float cx[16], cy[16], cz[16];  /* the contribution */
	float ox[16], oy[16], oz[16];  /* the ray          */
	float dx[16], dy[16], dz[16];
	float t_max[16];
};

/* Lane k of out: what a light sample brings, and its shadow ray's origin
 * and direction (t_max is written where it is computed). */
static inline void shadow_lane_set(struct shadow_lanes *out, int k, vec3 contribution, vec3 origin,
				   vec3 dir)
{
	out->cx[k] = contribution.x, out->cy[k] = contribution.y, out->cz[k] = contribution.z;
	out->ox[k] = origin.x, out->oy[k] = origin.y, out->oz[k] = origin.z;
	out->dx[k] = dir.x, out->dy[k] = dir.y, out->dz[k] = dir.z;
}

/* Sixteen paths' throughputs, radiances and next origins, as arrays
 * over the lanes (path_lambert_leave16). */
struct path_lanes {
	float tx[16], ty[16], tz[16];
	float rx[16], ry[16], rz[16];
	float ox[16], oy[16], oz[16];
};

/* The counters of one block of a path's numbers (a path vertex's, or
 * the jitter's; RNG_* above), each hashed once for a whole wave of paths
 * rather than once per number (rng_float_mixed): random numbers are
 * about a tenth of office's time (swap rng_mix64 for a trivial hash and
 * compare sdgc-bench's path tracing to see it), and hashing each counter
 * once per wave saves about 4% of it. Only the counters in use are
 * hashed: the bounce's four and two per light. */
struct counters {
	uint32_t first;
	uint64_t mixed[RNG_PER_BOUNCE]; /* rng_mix64(first + i) */
};

/* A block of a tile: the pixels [x0, x1) x [y0, y1), at most 4x4, whose
 * paths of one subframe make one 16-ray packet, lanes in row order. */
struct block {
	int x0, y0, x1, y1;
};

/* Iterate over the set bits of a 16-lane mask. */
#define FOR_LANES(k, mask) \
	for (uint32_t rest_ = (mask), k; rest_ && (k = (uint32_t)__builtin_ctz(rest_), 1); \
	     rest_ &= rest_ - 1)

static inline uint32_t lane_bit(uint32_t k)
{
	return 1u << k;
}

/* The mask of lanes 0 .. n-1, n <= 16. */
static inline uint32_t first_lanes(int n)
{
	return n >= 16 ? 0xffffu : lane_bit((uint32_t)n) - 1u;
}

/* Whether a path's last vertex bounces once more, for the emission alone
 * (path_arrive_last): where the frame has glowing surfaces, so that
 * their light, like a lamp's, is reflected up to max_bounces + 1 times
 * (docs/design.md, decision 13). */
static inline bool path_bounces_after_last(const struct render_ctx *ctx)
{
	return ctx->emitters;
}

/* Whether light l's sample at a vertex counts whole, not weighed by MIS:
 * at the last vertex, where no bounce can find the light as well -- but
 * for the glowing surfaces, which the last vertex's extra bounce does
 * find. There the two share their light by MIS as at every vertex,
 * which keeps a glowing wall's samples close to the point they light
 * (a singular 1/d^2) from turning into fireflies. */
static inline bool path_light_whole(const struct render_ctx *ctx, int l, bool last)
{
	return last && l != ctx->emitter_light;
}

/* ---- Surfaces (surface.c) ----------------------------------------------- */

/* At a hit p: the BSDF (the instance's material, textured and mapped)
 * and the normal light is shaded with, on the geometric normal ng's side. */
void surface_shade(const struct render_ctx *ctx, const struct embree_hit *hit, vec3 p, vec3 ng,
		   struct render_bsdf *bsdf, vec3 *ns);
/* Whether a hit lies in a hole its texture's alpha cuts (alpha_cutoff);
 * q is the hit in its part's frame, less the part's centre. Embree's
 * filter (embree.c) asks, for every query. */
bool surface_cut_away(const struct plan *plan, const struct frame_instance *fi,
		      const struct embree_hit *hit, vec3 q);
/* Instance fi's look this frame (struct render_look). */
struct render_look surface_instance_look(const struct plan *plan, const struct frame_instance *fi);

/* ---- One path's steps (path.c) ------------------------------------------ */

/* A pixel's Sobol seeds, one per group its lights use. */
void path_sobol_seeds(const struct render_ctx *ctx, uint64_t pixel_key,
		      struct render_sobol_seeds seeds[SOBOL_GROUPS]);
/* The hashed counters first .. first + RNG_PER_BOUNCE - 1. */
void path_make_counters(const struct render_ctx *ctx, uint32_t first, struct counters *out);
/* Random number `cs->first + i` of a path. */
float path_random(const struct render_ctx *ctx, const struct path *path, const struct counters *cs,
		  int i);
/* Numbers `cs->first + i` and the one after for n <= 16 paths at once;
 * lanes past n repeat path 0's. */
void path_random2(const struct render_ctx *ctx, const struct path *const paths[16], int n,
		  const struct counters *cs, int i, float u0[16], float u1[16]);
/* The path's time in the shutter, from the jitter's block `jitter`:
 * stratified over a pixel's subframes where the frame moves, else the
 * centre, 0.5, drawing nothing. */
float path_shutter_time(const struct render_ctx *ctx, const struct path *path,
			const struct counters *jitter);
/* The path's camera ray through image point (px, py), from the lens
 * point numbers (u1, u2) pick where the camera has an aperture, from
 * where the camera is at the path's time. */
void path_camera_ray(const struct render_ctx *ctx, struct path *path, float px, float py, float u1,
		     float u2);
/* Light reaching the path's end goes to the camera, times its throughput. */
void path_gather(struct path *path, vec3 light);
/* The path's last segment has been traced to `hit`: the lights it ran
 * into count, and a surface it met becomes vertex v. False: it escaped. */
bool path_arrive(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit,
		 struct vertex *v);
/* path_arrive where the lamps before number `first` have been looked for
 * already, `seen` what they gave, summed in their order. */
bool path_arrive_seeing(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit,
			struct vertex *v, int first, vec3 seen);
/* What the sixteen rays of a packet, traced to t_max[k] (INFINITY where
 * they escaped) by paths whose BSDFs chose them with pdf_b[k], see of the
 * frame's sphere lamps, summed per lane as path_arrive sums them, into
 * seen[0..2][k]; lanes past the packet's are any. Returns how many
 * lamps that is, the `first` for path_arrive_seeing. */
int path_spheres_seen16(const struct render_ctx *ctx, const struct embree_packet *rays,
			const float t_max[16], const float pdf_b[16], float seen[3][16]);
/* The segment after the last vertex has been traced to `hit`: only the
 * emission it ends on counts. */
void path_arrive_last(const struct render_ctx *ctx, struct path *path, const struct embree_hit *hit);
/* What light sample s brings to v if unblocked, and its shadow ray;
 * `whole`: no bounce can find the light too (path_light_whole), so the
 * sample counts whole. */
bool path_light_contribution(const struct vertex *v, const struct render_light_sample *s, bool whole,
			     vec3 *contribution, vec3 *origin, vec3 *dir, float *t_max);
/* path_light_contribution at the vertices of block b, all Lambertian
 * (not glossy), each from its lane of s, for the lanes in `lanes` (the
 * others' values are any): the lanes it brings something to, each with
 * the bits path_light_contribution gives it. */
uint32_t path_light_lanes(const struct vertex_block *b, uint32_t lanes,
			  const struct render_light_samples16 *s, bool whole, struct shadow_lanes *out);
/* After the BSDF drew path->dir with weight f cos / pdf: below the
 * surface or ended by Russian roulette gives false. */
bool path_go_on(const struct render_ctx *ctx, struct path *path, const struct vertex *v, int bounce,
		const struct counters *cs, vec3 weight);
/* path_go_on's Russian roulette alone, for a path that has left its
 * vertex (path_lambert_leave16). False: the path ends. */
bool path_roulette(const struct render_ctx *ctx, struct path *path, int bounce,
		   const struct counters *cs);
/* For the sixteen Lambertian vertices of block b, whose paths' lanes
 * hold their throughput and radiance, and whose bounce directions are
 * drawn (render_lambert_sample16): the vertex's light samples gathered
 * (path_gather) where `gather`, then what path_go_on does before Russian
 * roulette -- the new throughput and next origin in the lanes, and as
 * the result the lanes that leave on a side they may. Each lane has the
 * bits of the one-path steps. */
uint32_t path_lambert_leave16(const struct vertex_block *b, const struct render_lambert16 *drawn,
			      bool gather, struct path_lanes *lanes);
/* Draw the next direction from v's BSDF with numbers (u1, u2), then
 * path_go_on. */
bool path_choose_bounce(const struct render_ctx *ctx, struct path *path, const struct vertex *v,
			int bounce, const struct counters *cs, float u1, float u2);

/* ---- A pixel's subframes (tally.c) --------------------------------------- */

/* A pixel's subframes so far: their radiance summed in order, and for
 * adaptive subframes the sums of their exposed, clipped values and of
 * those values squared. */
struct render_tally {
	vec3 sum, clipped, squares;
	int count;
};

void render_tally_start(struct render_tally *t);
/* One more subframe of the pixel. */
void render_tally_add(const struct render_ctx *ctx, struct render_tally *t, vec3 radiance);
/* The standard error of the pixel's clipped mean, over its channels;
 * infinite under 2 subframes. */
float render_tally_error(const struct render_tally *t);
/* Whether the pixel has all its subframes: render.subframes of them, or
 * with adaptive subframes, at a multiple of RENDER_STOP_EVERY from `min`
 * on, an error estimate within `error` (or `max` of them). */
bool render_tally_done(const struct render_ctx *ctx, const struct render_tally *t);
/* The pixel's colour: the mean of its subframes times 2^exposure. */
vec3 render_tally_mean(const struct render_ctx *ctx, const struct render_tally *t);
/* Pixel `pixel` (y * width + x) of the slot from its tally: its colour,
 * and its subframes where the frame keeps them (65535 stands for more). */
void render_tally_write(const struct render_ctx *ctx, const struct render_tally *t, size_t pixel);

/* ---- The reference (reference.c) ---------------------------------------- */

/* The linear colour of a tile's n blocks, one path at a time. */
void render_reference_tile(const struct render_ctx *ctx, const struct block blocks[], int n);

/* ---- Waves (wave.c) ------------------------------------------------------ */

/* The linear colour of a tile's n blocks into slot->rgb_linear. */
void render_colour_tile(const struct render_ctx *ctx, struct render_wave *w,
			const struct block blocks[], int n);

#endif
