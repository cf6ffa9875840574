/* wave.c: a tile's paths, a thousand at a time.
 *
 * The paths of a tile go on together, one vertex at a time, so that the
 * rays they trace can be handed to Embree sorted by direction, in full
 * packets, and the vertices they reach can be shaded sixteen at a time
 * in loops over lanes. What happens to each path is path.c's: the
 * functions here gather the wave's paths into packets and lanes and call
 * the steps of path.c for them -- sixteen lanes at once where path.c has
 * the step as a lane loop, one path at a time elsewhere -- in the order
 * reference.c calls them for one path. */
#include "paths.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"

/* Paths go on in waves (WAVE_* in paths.h): the paths of a tile's
 * sixteen blocks for WAVE_SUBFRAMES subframes, up to 1024 of them,
 * advance one vertex at a time together. At each depth every path that
 * reached a surface shades its vertex; then the wave's shadow rays
 * towards each light, and then its bounce rays, are sorted by the octant
 * of their direction and handed to Embree 16 at a time. Rays that go the
 * same way traverse the BVH alike, and the packets stay full while paths
 * die, so Embree traces the same rays in a fifth less time than in the
 * blocks' own packets (sdgc-bench's shadow-ray and bounce-ray lines
 * measure it again; WAVE_SUBFRAMES 1, a wave a quarter the size, buys
 * about half as much: docs/design.md, decision 9). The vertices are kept
 * in the order they were reached, in blocks of sixteen whose fields are
 * arrays over the lanes (struct vertex_block). A path's own arithmetic
 * is the same as if it were traced alone, in the same order; only which
 * rays share a packet, and which vertices share a lane loop, change,
 * never the numbers drawn. */

/* A path of a wave is named by packet * 16 + lane (path_id), which also
 * indexes the wave's paths. */
static uint16_t path_id(int packet, uint32_t lane)
{
	return (uint16_t)(16 * packet + (int)lane);
}

/* The rays of a wave waiting for Embree, put straight into packets by
 * the octant of their direction (its signs' bits): each octant's rays
 * fill its packets in the order they come, sixteen to a packet, and the
 * octants' packets are traced in octant order. Rays that go the same way
 * traverse the BVH alike; and as the rays are made, not sorted after,
 * no ray is stored twice or copied again into a packet. The packets are
 * those a stable sort of the rays by octant would cut, lane for lane. A
 * wave makes at most WAVE_PATHS rays a batch, in at most eight packets
 * that are not full, one per octant. */
enum { WAVE_RAY_PACKETS = WAVE_PATHS / 16 + 8 };

struct wave_rays {
	int packets;                                 /* taken from `packet`        */
	int first[8], last[8];                       /* each octant's, -1: none    */
	struct embree_packet packet[WAVE_RAY_PACKETS];
	int next[WAVE_RAY_PACKETS];                  /* its octant's next, -1: end */
	int lanes[WAVE_RAY_PACKETS];                 /* filled, in order           */
	uint16_t owner[WAVE_RAY_PACKETS][16];        /* each lane's: see add_ray   */
	vec3 contribution[WAVE_RAY_PACKETS][16];     /* a shadow ray's, unblocked  */
};

/* A render thread's wave, allocated once per run (render_scene_create):
 * sizeof is 390 152 bytes (381 KiB) on x86-64 -- the 1 024 paths, 80
 * bytes each, and vertices, 106, and the pixels' Sobol seeds are most of it --
 * so it stays in a core's L2 cache (1 to 2 MiB on current server cores);
 * --check counts it per thread (render_threads_bytes). */
struct render_wave {
	struct path paths[WAVE_PATHS];         /* by path_id                      */
	struct vertex_arrays vertices;         /* of the paths that go on         */
	struct wave_rays rays;
	/* Per pixel of the tile, by block and lane: */
	uint64_t pixel_keys[WAVE_BLOCKS][16];
	struct render_sobol_seeds seeds[WAVE_BLOCKS][16][SOBOL_GROUPS];
	struct render_tally tallies[WAVE_BLOCKS][16];
	uint32_t going[WAVE_BLOCKS]; /* lanes of pixels that take more subframes */
};

/* Zeroed, so that the lanes a lane loop computes past a depth's last
 * vertex, and leaves out, read numbers that were once written. */
struct render_wave *render_wave_create(void)
{
	size_t size = (sizeof(struct render_wave) + 63) / 64 * 64;
	struct render_wave *w = aligned_alloc(64, size);
	if (w)
		memset(w, 0, size);
	return w;
}

size_t render_threads_bytes(int threads)
{
	return (size_t)(threads > 0 ? threads : omp_get_num_procs()) * sizeof(struct render_wave);
}

/* The benchmark's split of path tracing, one line at the end of each
 * stage of a wave: the time since *mark goes to the stage, on the
 * thread's own account, and the mark moves on. One clock read a stage,
 * about 280 000 a frame of office, which at some 46 ns a read is under
 * 0.5% of the frame (as sdgc-bench(1) says); none at all unless the run
 * is timing its stages (render_scene_time_stages). */
static void stage_done(const struct render_ctx *ctx, enum render_path_stage stage, double *mark)
{
	if (!ctx->time_stages)
		return;
	double now = clock_seconds();
	render_this_thread(ctx)->path_stage_s[stage] += now - *mark;
	*mark = now;
}

static struct path *path_of(struct render_wave *w, uint16_t path)
{
	return &w->paths[path];
}

static void rays_clear(struct wave_rays *rays)
{
	rays->packets = 0;
	for (int o = 0; o < 8; o++)
		rays->first[o] = rays->last[o] = -1;
}

/* A ray for `owner` -- a vertex of the wave for a shadow ray, a path for
 * a bounce ray -- at `time` in the shutter, into the last packet of its
 * direction's octant, or a new one when that is full. Returns its packet
 * and, in *lane, its lane. */
static inline __attribute__((always_inline)) int add_ray(const struct render_ctx *ctx, struct render_wave *w, uint16_t owner, float time,
		   vec3 origin, vec3 dir, float t_max, int *lane)
{
	struct wave_rays *rays = &w->rays;
	int o = (dir.x < 0.0f) | (dir.y < 0.0f) << 1 | (dir.z < 0.0f) << 2;
	int q = rays->last[o];
	if (q < 0 || rays->lanes[q] == 16) {
		int fresh = rays->packets++;
		rays->lanes[fresh] = 0, rays->next[fresh] = -1;
		if (q < 0)
			rays->first[o] = fresh;
		else
			rays->next[q] = fresh;
		rays->last[o] = q = fresh;
	}
	int j = rays->lanes[q]++;
	embree_packet_set(&rays->packet[q], j, origin, dir, t_max);
	if (ctx->motion)
		embree_packet_set_time(&rays->packet[q], j, time);
	rays->owner[q][j] = owner;
	*lane = j;
	return q;
}

/* Hand the wave's rays to Embree, octant by octant, a packet at a time:
 * `on_packet` gets each packet, q, whose lanes are its first
 * rays->lanes[q]. */
typedef void on_packet_fn(const struct render_ctx *ctx, struct render_wave *w,
			  const struct embree_packet *packet, int q);

static void trace_sorted(const struct render_ctx *ctx, struct render_wave *w, on_packet_fn *on_packet)
{
	struct wave_rays *rays = &w->rays;
	for (int o = 0; o < 8; o++)
		for (int q = rays->first[o]; q >= 0; q = rays->next[q]) {
			struct embree_packet *packet = &rays->packet[q];
			packet->active = first_lanes(rays->lanes[q]);
			packet->coherent = false;
			packet->timed = ctx->motion;
			on_packet(ctx, w, packet, q);
		}
}

/* ---- The vertices, as arrays ------------------------------------------- */

/* Vertex i's block; its lane is i % 16. */
static struct vertex_block *block_of(struct vertex_arrays *vs, int i)
{
	return &vs->blocks[i / 16];
}

/* Path `path` has reached v: v becomes the wave's next vertex. */
static void add_vertex(struct vertex_arrays *vs, uint16_t path, const struct vertex *v)
{
	int i = vs->count++, k = i % 16;
	struct vertex_block *b = block_of(vs, i);
	b->path[k] = path;
	b->px[k] = v->p.x, b->py[k] = v->p.y, b->pz[k] = v->p.z;
	b->nx[k] = v->n.x, b->ny[k] = v->n.y, b->nz[k] = v->n.z;
	b->sx[k] = v->ns.x, b->sy[k] = v->ns.y, b->sz[k] = v->ns.z;
	b->wox[k] = v->wo.x, b->woy[k] = v->wo.y, b->woz[k] = v->wo.z;
	b->bx[k] = v->bsdf.base.x, b->by[k] = v->bsdf.base.y, b->bz[k] = v->bsdf.base.z;
	b->bsdf[k] = v->bsdf;
}

/* Lane k of block b whole, for the one-path steps of path.c. */
static inline __attribute__((always_inline)) struct vertex vertex_at(const struct vertex_block *b, int k)
{
	return (struct vertex){
		.p = v3(b->px[k], b->py[k], b->pz[k]),
		.n = v3(b->nx[k], b->ny[k], b->nz[k]),
		.ns = v3(b->sx[k], b->sy[k], b->sz[k]),
		.wo = v3(b->wox[k], b->woy[k], b->woz[k]),
		.bsdf = b->bsdf[k],
	};
}

/* path_random2 for the paths of block b's lanes 0 .. n-1, n <= 16. */
static void block_random2(const struct render_ctx *ctx, struct render_wave *w,
			  const struct vertex_block *b, int n, const struct counters *cs, int number,
			  float u0[16], float u1[16])
{
	const struct path *paths[16];
	for (int j = 0; j < n; j++)
		paths[j] = path_of(w, b->path[j]);
	path_random2(ctx, paths, n, cs, number, u0, u1);
}

/* ---- A depth of the wave -------------------------------------------------- */

/* One sample of light l at block b's vertices 0 .. n-1, n <= 16, drawn
 * for all of them in one call (render_light_sample16): the lanes are full
 * but for the last block of a depth. Lanes past n are left out. Returns
 * the lanes with a sample. */
static uint32_t sample_light(const struct render_ctx *ctx, struct render_wave *w, int l,
			     const struct vertex_block *b, int n, const struct counters *cs,
			     struct render_light_samples16 *samples)
{
	float u0[16], u1[16];
	block_random2(ctx, w, b, n, cs, path_light_numbers(ctx, l), u0, u1);
	const float *const p[3] = {b->px, b->py, b->pz};
	const float *const ns[3] = {b->sx, b->sy, b->sz};
	return render_light_sample16(ctx, l, first_lanes(n), p, ns, u0, u1, samples);
}

/* Whether block b's vertices 0 .. n-1 are all Lambertian (not glossy):
 * the lane loops' case. */
static bool all_lambertian(const struct vertex_block *b, int n)
{
	bool glossy = false;
	for (int j = 0; j < n; j++)
		glossy |= b->bsdf[j].glossy;
	return !glossy;
}

/* What light samples s bring to block b's vertices 0 .. n-1 and their
 * shadow rays, for the lanes `sampled`: sixteen at once where the
 * vertices are all Lambertian (path_light_lanes), else lane by lane. */
static uint32_t light_contributions(const struct vertex_block *b, int n, uint32_t sampled,
				    const struct render_light_samples16 *s, bool whole,
				    struct shadow_lanes *out)
{
	if (all_lambertian(b, n))
		return path_light_lanes(b, sampled, s, whole, out);
	uint32_t lit = 0;
	FOR_LANES(j, sampled) {
		struct vertex v = vertex_at(b, (int)j);
		struct render_light_sample one = render_light_sample_lane(s, (int)j);
		vec3 contribution, origin, dir;
		if (path_light_contribution(&v, &one, whole, &contribution, &origin, &dir, &out->t_max[j])) {
			shadow_lane_set(out, (int)j, contribution, origin, dir);
			lit |= lane_bit(j);
		}
	}
	return lit;
}

/* The paths of a packet's `lanes`, path ids[k] in lane k, arrive at their
 * hits: what the sphere lamps give them first, sixteen lanes at once
 * (path_spheres_seen16), then the rest of path_arrive lane by lane;
 * those that reached a surface are the next depth's vertices. */
static void arrive_lanes(const struct render_ctx *ctx, struct render_wave *w,
			 const struct embree_packet *packet, uint32_t lanes, const uint16_t ids[16],
			 const struct embree_hit hits[16])
{
	float t_max[16], pdf_b[16], seen[3][16];
	for (int k = 0; k < 16; k++) {
		bool in = lanes & lane_bit((uint32_t)k);
		t_max[k] = !in ? 0.0f /* meets nothing */ : hits[k].hit ? hits[k].t : INFINITY;
		pdf_b[k] = in ? path_of(w, ids[k])->pdf_b : 1.0f;
	}
	int first = path_spheres_seen16(ctx, packet, t_max, pdf_b, seen);
	FOR_LANES(k, lanes) {
		struct vertex v;
		if (path_arrive_seeing(ctx, path_of(w, ids[k]), &hits[k], &v, first,
				       v3(seen[0][k], seen[1][k], seen[2][k])))
			add_vertex(&w->vertices, ids[k], &v);
	}
}

/* A packet of shadow rays: the unblocked ones bring their contribution
 * to their vertex. */
static void on_shadow_packet(const struct render_ctx *ctx, struct render_wave *w,
			     const struct embree_packet *packet, int q)
{
	uint32_t unblocked = packet->active & ~render_occlude(ctx, RENDER_RAYS_SHADOW, packet);
	FOR_LANES(j, unblocked) {
		int at = w->rays.owner[q][j];
		vec3 *direct = &block_of(&w->vertices, at)->direct[at % 16];
		*direct = v3_add(*direct, w->rays.contribution[q][j]);
	}
}

/* A packet of bounce rays: each path arrives at its next hit, and those
 * that reached a surface are the next depth's vertices. */
static void on_bounce_packet(const struct render_ctx *ctx, struct render_wave *w,
			     const struct embree_packet *packet, int q)
{
	struct embree_hit hits[16];
	render_trace(ctx, RENDER_RAYS_BOUNCE, packet, hits);
	arrive_lanes(ctx, w, packet, packet->active, w->rays.owner[q], hits);
}

/* Next-event estimation at every vertex of the wave: one sample of each
 * light, the wave's shadow rays towards it traced sorted, summed in the
 * vertices' `direct`. At the last vertex it goes to the paths' radiance
 * here; before that, bounce() adds it as it passes each path anyway,
 * before the bounce changes the throughput. (*mark: see stage_done.) */
static void direct_light(const struct render_ctx *ctx, struct render_wave *w,
			 const struct counters *cs, bool last, double *mark)
{
	struct vertex_arrays *vs = &w->vertices;
	for (int i = 0; i < vs->count; i++)
		block_of(vs, i)->direct[i % 16] = v3(0, 0, 0);
	for (int l = 0; l < ctx->light_count; l++) {
		if (!last && l == ctx->constant_dome)
			continue; /* found by the bounce alone: see lights_along */
		rays_clear(&w->rays);
		bool whole = path_light_whole(ctx, l, last);
		for (int i = 0; i < vs->count; i += 16) {
			const struct vertex_block *b = block_of(vs, i);
			struct render_light_samples16 samples;
			struct shadow_lanes rays;
			int n = vs->count - i < 16 ? vs->count - i : 16;
			uint32_t sampled = sample_light(ctx, w, l, b, n, cs, &samples);
			uint32_t lit = light_contributions(b, n, sampled, &samples, whole, &rays);
			FOR_LANES(j, lit) {
				int lane;
				int q = add_ray(ctx, w, (uint16_t)(i + (int)j), path_of(w, b->path[j])->time,
						v3(rays.ox[j], rays.oy[j], rays.oz[j]),
						v3(rays.dx[j], rays.dy[j], rays.dz[j]), rays.t_max[j], &lane);
				w->rays.contribution[q][lane] = v3(rays.cx[j], rays.cy[j], rays.cz[j]);
			}
		}
		stage_done(ctx, RENDER_PATHS_LIGHTS, mark);
		trace_sorted(ctx, w, on_shadow_packet);
		stage_done(ctx, RENDER_PATHS_SHADOW, mark);
	}
	for (int i = 0; last && i < vs->count; i++) {
		const struct vertex_block *b = block_of(vs, i);
		path_gather(path_of(w, b->path[i % 16]), b->direct[i % 16]);
	}
	stage_done(ctx, RENDER_PATHS_LIGHTS, mark);
}

/* The bounce directions at block b's vertices 0 .. n-1, n <= 16, drawn
 * sixteen at a time (render_lambert_sample16) when every one of them is
 * Lambertian, as most are: true, with the lanes drawn in *drawn. False:
 * some vertex is glossy or transmits, and each path draws its own
 * (path_choose_bounce). lanes->u1 and u2 hold the paths' numbers; lanes
 * past n repeat lane 0. */
static bool lambert_bounces(const struct vertex_block *b, int n, struct render_lambert16 *lanes,
			    uint32_t *drawn)
{
	if (!all_lambertian(b, n))
		return false;
	for (int j = 0; j < 16; j++) {
		int k = j < n ? j : 0;
		lanes->nx[j] = b->sx[k], lanes->ny[j] = b->sy[k], lanes->nz[j] = b->sz[k];
		lanes->wox[j] = b->wox[k], lanes->woy[j] = b->woy[k], lanes->woz[j] = b->woz[k];
		lanes->u1[j] = lanes->u1[k], lanes->u2[j] = lanes->u2[k];
	}
	*drawn = render_lambert_sample16(lanes) & first_lanes(n);
	return true;
}

/* The bounces at block b's vertices 0 .. n-1, all Lambertian, whose
 * directions lambert_bounces drew in the lanes `drawn`: each path's light
 * samples gathered (but at the last vertex) and its leaving the surface
 * sixteen lanes at once (path_lambert_leave16), then Russian roulette and
 * the next rays lane by lane. */
static void lambert_bounce_lanes(const struct render_ctx *ctx, struct render_wave *w,
				 const struct vertex_block *b, int n, int depth, const struct counters *cs,
				 bool last, const struct render_lambert16 *lanes, uint32_t drawn)
{
	struct path_lanes state;
	for (int j = 0; j < 16; j++) {
		const struct path *path = path_of(w, b->path[j < n ? j : 0]);
		state.tx[j] = path->throughput.x, state.ty[j] = path->throughput.y, state.tz[j] = path->throughput.z;
		state.rx[j] = path->radiance.x, state.ry[j] = path->radiance.y, state.rz[j] = path->radiance.z;
	}
	uint32_t leaving = path_lambert_leave16(b, lanes, !last, &state) & drawn;
	for (int j = 0; j < n; j++) {
		struct path *path = path_of(w, b->path[j]);
		path->radiance = v3(state.rx[j], state.ry[j], state.rz[j]);
		if (!(leaving & lane_bit((uint32_t)j)))
			continue;
		path->dir = v3(lanes->wix[j], lanes->wiy[j], lanes->wiz[j]);
		path->pdf_b = lanes->pdf[j];
		path->throughput = v3(state.tx[j], state.ty[j], state.tz[j]);
		path->origin = v3(state.ox[j], state.oy[j], state.oz[j]);
		int lane;
		if (path_roulette(ctx, path, depth, cs))
			add_ray(ctx, w, b->path[j], path->time, path->origin, path->dir, INFINITY, &lane);
	}
}

/* The bounces at block b's vertices 0 .. n-1 lane by lane: each path's
 * light samples gathered (but at the last vertex), its BSDF's direction
 * drawn with numbers u1, u2 (path_choose_bounce), and the next ray. */
static void bounce_lanes(const struct render_ctx *ctx, struct render_wave *w,
			 const struct vertex_block *b, int n, int depth, const struct counters *cs,
			 bool last, const float u1[16], const float u2[16])
{
	for (int j = 0; j < n; j++) {
		struct path *path = path_of(w, b->path[j]);
		struct vertex v = vertex_at(b, j);
		if (!last)
			path_gather(path, b->direct[j]);
		int lane;
		if (path_choose_bounce(ctx, path, &v, depth, cs, u1[j], u2[j]))
			add_ray(ctx, w, b->path[j], path->time, path->origin, path->dir, INFINITY, &lane);
	}
}

/* A packet of the bounce rays that leave the last vertex: only what
 * glows where they end counts (path_arrive_last). */
static void on_last_packet(const struct render_ctx *ctx, struct render_wave *w,
			   const struct embree_packet *packet, int q)
{
	struct embree_hit hits[16];
	render_trace(ctx, RENDER_RAYS_BOUNCE, packet, hits);
	for (int j = 0; j < w->rays.lanes[q]; j++)
		path_arrive_last(ctx, path_of(w, w->rays.owner[q][j]), &hits[j]);
}

/* The paths' next segments, traced sorted; each path arrives at its hit
 * as its packet comes back (on_bounce_packet), which makes the next
 * depth's vertices. Each path's light samples (the vertices' `direct`)
 * are added on the way, but at the last vertex, where direct_light has
 * added them and the segment is traced only for the emission it ends on
 * (on_last_packet). */
static void bounce(const struct render_ctx *ctx, struct render_wave *w, int depth,
		   const struct counters *cs, bool last, double *mark)
{
	struct vertex_arrays *vs = &w->vertices;
	rays_clear(&w->rays);
	for (int i = 0; i < vs->count; i += 16) {
		const struct vertex_block *b = block_of(vs, i);
		int n = vs->count - i < 16 ? vs->count - i : 16;
		struct render_lambert16 lanes;
		block_random2(ctx, w, b, n, cs, 1, lanes.u1, lanes.u2);
		uint32_t drawn;
		if (lambert_bounces(b, n, &lanes, &drawn))
			lambert_bounce_lanes(ctx, w, b, n, depth, cs, last, &lanes, drawn);
		else
			bounce_lanes(ctx, w, b, n, depth, cs, last, lanes.u1, lanes.u2);
	}
	vs->count = 0; /* the arrivals make the next depth's */
	stage_done(ctx, RENDER_PATHS_SCATTER, mark);
	trace_sorted(ctx, w, last ? on_last_packet : on_bounce_packet);
	stage_done(ctx, RENDER_PATHS_BOUNCE, mark);
}

/* Follow the wave's paths whose camera rays hit something to the end. */
static void trace_wave(const struct render_ctx *ctx, struct render_wave *w, double *mark)
{
	for (int depth = 0; w->vertices.count; depth++) {
		struct counters cs;
		path_make_counters(ctx, 2u + (uint32_t)depth * RNG_PER_BOUNCE, &cs);
		bool last = depth >= ctx->plan->render.max_bounces;
		direct_light(ctx, w, &cs, last, mark);
		if (!last || path_bounces_after_last(ctx))
			bounce(ctx, w, depth, &cs, last, mark);
		if (last)
			return;
	}
}

/* ---- Starting and ending a tile's paths --------------------------------- */

static uint32_t block_lanes(const struct block *b)
{
	return first_lanes((b->x1 - b->x0) * (b->y1 - b->y0));
}

/* Start packet p of the wave: block b's paths of subframe s, for its
 * pixels that go on (w->going[b]), their jittered camera rays traced as
 * one coherent packet, what the camera sees of the lights directly
 * (counted whole: no BSDF chose the ray), and the first vertices. */
static void start_paths(const struct render_ctx *ctx, struct render_wave *w, int p, int b,
			const struct block *block, int s, const struct counters *jitter)
{
	struct path *paths = &w->paths[path_id(p, 0)];
	uint32_t lanes = block_lanes(block) & w->going[b];
	if (!lanes)
		return;
	struct embree_packet rays;
	embree_packet_start(&rays, lanes, true);
	const struct path *started[16];
	int count = 0;
	FOR_LANES(k, lanes) {
		struct path *path = &paths[k];
		uint64_t pixel_key = w->pixel_keys[b][k];
		/* Field by field: a compound literal would zero the whole
		 * struct first, its direction too, which is written below. */
		path->subframe = (uint32_t)s;
		path->sobol = w->seeds[b][k];
		path->key = rng_subkey(pixel_key, (uint64_t)s);
		path->throughput = v3(1, 1, 1), path->radiance = v3(0, 0, 0);
		path->pdf_b = -1.0f; /* a camera ray: no BSDF chose it */
		started[count++] = path;
	}
	float jx[16], jy[16], lens_u[16] = {0}, lens_v[16] = {0};
	path_random2(ctx, started, count, jitter, 0, jx, jy);
	if (ctx->lens)
		path_random2(ctx, started, count, jitter, RNG_LENS, lens_u, lens_v);
	for (int y = block->y0, k = 0, i = 0; y < block->y1; y++)
		for (int x = block->x0; x < block->x1; x++, k++) {
			if (!(lanes & lane_bit((uint32_t)k)))
				continue;
			struct path *path = &paths[k];
			path->time = ctx->motion ? path_shutter_time(ctx, path, jitter) : 0.5f;
			path_camera_ray(ctx, path, (float)x + jx[i], (float)y + jy[i], lens_u[i], lens_v[i]);
			embree_packet_set(&rays, (int)k, path->origin, path->dir, INFINITY);
			i++;
		}
	if (ctx->motion)
		FOR_LANES(k, lanes)
			embree_packet_set_time(&rays, (int)k, paths[k].time);
	struct embree_hit hits[16];
	render_trace(ctx, RENDER_RAYS_CAMERA, &rays, hits);
	uint16_t ids[16];
	for (uint32_t k = 0; k < 16; k++)
		ids[k] = path_id(p, k);
	arrive_lanes(ctx, w, &rays, lanes, ids, hits);
}

/* The pixels' keys and Sobol seeds, and their tallies started. */
static void start_tile(const struct render_ctx *ctx, struct render_wave *w,
		       const struct block blocks[], int n)
{
	int width = ctx->frame->camera.width;
	for (int b = 0; b < n; b++) {
		w->going[b] = block_lanes(&blocks[b]);
		for (int y = blocks[b].y0, k = 0; y < blocks[b].y1; y++)
			for (int x = blocks[b].x0; x < blocks[b].x1; x++, k++) {
				uint64_t key = rng_subkey(ctx->pixel_key, (size_t)y * (size_t)width + (size_t)x);
				w->pixel_keys[b][k] = key;
				if (ctx->sobol)
					path_sobol_seeds(ctx, key, w->seeds[b][k]);
				render_tally_start(&w->tallies[b][k]);
			}
	}
}

/* The wave's `group` subframes into the tallies of the pixels that took
 * them, in order; a pixel that has enough leaves w->going. Whether any
 * pixel goes on. */
static bool end_wave(const struct render_ctx *ctx, struct render_wave *w, int group, int n)
{
	uint32_t any = 0;
	for (int b = 0; b < n; b++) {
		uint32_t going = w->going[b];
		FOR_LANES(k, going) {
			struct render_tally *t = &w->tallies[b][k];
			for (int i = 0; i < group; i++)
				render_tally_add(ctx, t, path_of(w, path_id(i * n + b, k))->radiance);
			if (render_tally_done(ctx, t))
				w->going[b] &= ~lane_bit(k);
		}
		any |= w->going[b];
	}
	return any != 0;
}

/* The pixels' colours, and their subframe counts if the frame keeps them. */
static void resolve_tile(const struct render_ctx *ctx, struct render_wave *w,
			 const struct block blocks[], int n)
{
	int width = ctx->frame->camera.width;
	for (int b = 0; b < n; b++)
		for (int y = blocks[b].y0, k = 0; y < blocks[b].y1; y++)
			for (int x = blocks[b].x0; x < blocks[b].x1; x++, k++)
				render_tally_write(ctx, &w->tallies[b][k], (size_t)y * (size_t)width + (size_t)x);
}

/* The linear colour of a tile's n blocks, WAVE_SUBFRAMES subframes per
 * wave, for the pixels that still take subframes (all of them, with
 * fixed subframes). Per pixel the subframes are summed in order; the
 * mean times 2^exposure goes to slot->rgb_linear. */
void render_colour_tile(const struct render_ctx *ctx, struct render_wave *w,
			const struct block blocks[], int n)
{
	int subframes = ctx->plan->render.subframes;
	start_tile(ctx, w, blocks, n);
	struct counters jitter;
	path_make_counters(ctx, 0, &jitter);
	bool going = true;
	for (int s0 = 0; going && s0 < subframes; s0 += WAVE_SUBFRAMES) {
		int group = subframes - s0 < WAVE_SUBFRAMES ? subframes - s0 : WAVE_SUBFRAMES;
		double mark = ctx->time_stages ? clock_seconds() : 0.0;
		w->vertices.count = 0;
		for (int i = 0; i < group; i++)
			for (int b = 0; b < n; b++)
				start_paths(ctx, w, i * n + b, b, &blocks[b], s0 + i, &jitter);
		stage_done(ctx, RENDER_PATHS_START, &mark);
		trace_wave(ctx, w, &mark);
		going = end_wave(ctx, w, group, n);
	}
	resolve_tile(ctx, w, blocks, n);
}
