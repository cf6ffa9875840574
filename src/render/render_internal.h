/* render_internal.h: what the renderer's files share -- the scene built
 * once per run, the context of one frame, and the light interface.
 *
 * The path tracer (trace.c, wave.c, path.c, surface.c, reference.c, which
 * share paths.h besides), lights.c (each light kind, sampled and hit),
 * dome.c (the environment image's sampling tables), truth.c (the
 * ground-truth passes), emitters.c (glowing surfaces as a light), rays.c,
 * trace_only.c and sensor.c (the camera's sensor) see each other only
 * through this header. */
#ifndef SDGC_RENDER_INTERNAL_H
#define SDGC_RENDER_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "bsdf.h"
#include "camera.h"
#include "clock.h"
#include "embree.h"
#include "frame.h"
#include "plan.h"
#include "render.h"
#include "slot.h"
#include "vecmath.h"

/* Surface offset along the normal for rays leaving a surface, in metres:
 * far above float rounding at room scale, far below any scene detail. */
#define RENDER_RAY_EPSILON 1e-4f

/* The renderer's streams of a frame (rng.h): numbers below 2^16, which no
 * scene stream (a 64-bit hash of a name) is in practice. */
enum render_stream {
	RENDER_STREAM_PIXELS = 1, /* the paths' numbers, by pixel and subframe */
	RENDER_STREAM_SENSOR = 2, /* the sensor's noise, by view and pixel      */
};

/* Piecewise-constant sampling tables over an equirectangular image, with
 * texel weights luminance * sin(theta) so directions are drawn in
 * proportion to the light they bring (pbrt-v3, 14.2.4). */
struct render_dome_map {
	int width, height;
	float *marginal;    /* height + 1 entries: CDF over rows           */
	float *conditional; /* height * (width + 1): CDF within each row   */
	float *row_weight;  /* height: the unnormalised weight of each row  */
	float total;        /* sum of all weights                           */
};

/* One packet as rays.c logged it, for the trace-only replay. */
struct render_logged_packet {
	bool occlude; /* an occlusion query, else a closest hit */
	enum embree_tree tree;
	struct embree_packet packet;
};

/* What one render thread keeps for itself (rays.c): counts, stage times
 * and the replay log. Padded to its own cache lines, so threads never
 * write to a line another thread writes. */
struct render_thread {
	_Alignas(64) uint64_t rays[RENDER_RAY_KINDS];
	double truth_s, paths_s, resolve_s, trace_only_s;
	double path_stage_s[RENDER_PATH_STAGES]; /* with time_stages only */
	struct render_logged_packet *log;
	size_t log_length, log_capacity;
	uint32_t replay_sink;
	struct render_wave *wave; /* the paths in flight (wave.c)        */
};

/* A thread's paths in flight, made once per run; free() releases it. */
struct render_wave *render_wave_create(void);

/* How an instance's surfaces look this frame (surface.c), made once a
 * frame so that a path vertex need not look it up part by part. */
struct render_look {
	struct render_bsdf bsdf; /* the instance's material, untextured       */
	bool plain;              /* no texture, no smooth normals: bsdf is all */
};

/* The frame's glowing surfaces as one light (emitters.c): its pieces,
 * chosen by power, and each instance's area density. */
struct render_emitter_piece {
	vec3 p0, e1, e2, normal; /* a triangle p0 + a e1 + b e2, unit normal  */
	float radius;            /* or a sphere about p0 of this radius       */
	float cdf;               /* running sum of power up to this piece     */
	int instance;
	bool sphere;
};

struct render_emitters {
	int count, capacity;
	struct render_emitter_piece *pieces;
	float *pdf_area; /* per instance of the frame: 0 where it does not glow */
	float total;     /* the sum of luminance times area over the pieces     */
};

struct render_scene {
	const struct plan *plan;
	struct embree_scene *embree;
	int threads;
	bool packets; /* rays in 16-wide packets (the default)          */
	bool sobol;   /* scrambled Sobol samples (the default)           */
	bool reference; /* colour one path at a time (reference.c)      */
	bool measure_trace_only;
	bool time_stages; /* split path tracing's time by stage          */
	struct render_timing timing; /* of the last frame */
	struct render_thread *thread_state; /* one per render thread */
	/* One per image of the dome's set, built once for the run; one of
	 * width 0 when the dome is constant or there is none. */
	struct render_dome_map *domes;
	int dome_count;
	struct render_look *looks;   /* per instance of the frame */
	bool sample_emitters;        /* glowing surfaces are a light (the default) */
	struct render_emitters emitters; /* of the frame */
};

/* What every pixel of one frame needs to know. */
struct render_ctx {
	const struct embree_scene *embree;
	const struct frame *frame;
	const struct plan *plan;
	const struct render_dome_map *dome;
	const struct render_scene *scene;
	const struct render_look *looks; /* per instance (surface.c)        */
	struct slot *slot;
	uint64_t pixel_key;
	uint64_t sensor_key; /* render_sensor_key of the frame */
	float exposure_scale;
	int light_count;
	int constant_dome; /* the dome's light number if it is constant, else -1 */
	bool packets;      /* rays to Embree in packets, else one by one      */
	bool sobol;        /* Sobol samples, else independent ones (sobol.c)  */
	bool reference;    /* colour by reference.c, else by waves (wave.c)   */
	bool emitters;     /* some instance of the frame glows               */
	bool lens;         /* the camera has an aperture: a thin lens         */
	bool motion;       /* the shutter is open while something moves       */
	/* The glowing surfaces' light number, or -1: none glow, or they are
	 * left to the bounces (render_scene_sample_emitters). */
	int emitter_light;
	const struct render_emitters *emitter_table;
	bool record;       /* log every packet for the trace-only replay      */
	bool time_stages;  /* time each stage of a wave (the benchmark)       */
	struct render_thread *threads; /* indexed by omp_get_thread_num()     */
};

/* ---- The sensor (sensor.c) ---------------------------------------------- */

/* The key of the sensor's numbers for the frame's view. */
uint64_t render_sensor_key(const struct frame *frame);
/* Pass the linear colour of pixels [x0, x1) x [y0, y1) of an image as wide
 * as the frame's camera through the frame's sensor, in place. */
void render_sensor_block(const struct frame *frame, uint64_t key, float *rgb_linear, int x0, int y0,
			 int x1, int y1);

/* ---- Rays (rays.c) ------------------------------------------------------ */

/* Closest hits of a packet's active lanes, counted as `kind`. */
void render_trace(const struct render_ctx *ctx, enum render_ray_kind kind,
		  const struct embree_packet *packet, struct embree_hit hits[16]);
/* The active lanes something blocks, as a mask, counted as `kind`. */
uint32_t render_occlude(const struct render_ctx *ctx, enum render_ray_kind kind,
			const struct embree_packet *packet);
/* The same queries, uncounted and unlogged: for the replay. */
void render_rays_intersect(const struct render_ctx *ctx, enum embree_tree tree,
			   const struct embree_packet *packet, struct embree_hit hits[16]);
uint32_t render_rays_occluded(const struct render_ctx *ctx, enum embree_tree tree,
			      const struct embree_packet *packet);

/* ---- The trace-only measure (trace_only.c) ------------------------------ */

/* Log a packet for the replay (a log that cannot grow drops it). */
void render_record(struct render_thread *thread, bool occlude, enum embree_tree tree,
		   const struct embree_packet *packet);
/* Trace the thread's logged packets again, timed, and empty the log. */
void render_replay(const struct render_ctx *ctx, struct render_thread *thread);
struct render_thread *render_this_thread(const struct render_ctx *ctx);
void render_threads_free(struct render_thread *threads, int count);

/* ---- Lights (lights.c) -------------------------------------------------- */

/* Lamps are numbered spheres, rects, distants, then the dome; the
 * glowing surfaces, when sampled, are one light more (ctx->emitter_light). */
int render_light_count(const struct frame *frame);

/* One sample of a light seen from p (normal n): direction, distance to travel for a
 * shadow ray (INFINITY for distant and dome), radiance arriving, and the
 * solid-angle pdf; for a point on geometry, the point too. False when the
 * light cannot reach p. */
struct render_light_sample {
	vec3 dir;
	float dist;
	vec3 radiance;
	float pdf;
	bool on_surface; /* the point is on traced geometry (a glowing surface) */
	vec3 point;      /* then: the point itself */
};
bool render_light_sample(const struct render_ctx *ctx, int light, vec3 p, vec3 n, float u1,
			 float u2, struct render_light_sample *out);

/* Sixteen light samples as arrays over the lanes, lane k's fields of
 * render_light_sample at index k, for loops over the lanes to read as
 * vectors. A lamp's `point` is 0. */
struct render_light_samples16 {
	float dx[16], dy[16], dz[16], dist[16];
	float rx[16], ry[16], rz[16], pdf[16];
	float qx[16], qy[16], qz[16];
	int32_t on_surface[16]; /* 1: the point is on geometry; int, as wide as a float */
};

/* Lane k of `s` as one sample. */
static inline __attribute__((always_inline)) struct render_light_sample
render_light_sample_lane(const struct render_light_samples16 *s, int k)
{
	return (struct render_light_sample){
		.dir = v3(s->dx[k], s->dy[k], s->dz[k]),
		.dist = s->dist[k],
		.radiance = v3(s->rx[k], s->ry[k], s->rz[k]),
		.pdf = s->pdf[k],
		.on_surface = s->on_surface[k],
		.point = v3(s->qx[k], s->qy[k], s->qz[k]),
	};
}

/* render_light_sample for the lanes of a 16-ray packet: lane k samples
 * from the point (p[0][k], p[1][k], p[2][k]) with normal n (alike) and
 * numbers u1[k], u2[k]. Returns the lanes with a sample; the others'
 * values are any. Each lane has the bits the single form gives it
 * (test_render_light compares them lane by lane); wave.c calls this
 * form, reference.c the single one, and both compute the lane formula
 * sphere_lane. */
uint32_t render_light_sample16(const struct render_ctx *ctx, int light, uint32_t lanes,
			       const float *const p[3], const float *const n[3], const float u1[16],
			       const float u2[16], struct render_light_samples16 *out);

/* render_light_hit for sphere lamp `light` (< the frame's
 * sphere_light_count) and sixteen rays, origins o and directions d each
 * an array per coordinate: the lanes that meet it, each with its pdf in
 * pdf[k] (the lamp's radiance is the same for all). Each lane has the
 * bits of the single form. */
uint32_t render_sphere_hit16(const struct render_ctx *ctx, int light, const float *const o[3],
			     const float *const d[3], const float t_max[16], float pdf[16]);

/* What a ray from p along unit dir sees of `light` before distance t_max
 * (INFINITY when the ray escapes the geometry): the radiance, and the pdf
 * render_light_sample would have drawn dir with. False: it misses. */
bool render_light_hit(const struct render_ctx *ctx, int light, vec3 p, vec3 dir, float t_max,
		      vec3 *radiance, float *pdf);

/* ---- Glowing surfaces (emitters.c) ------------------------------------- */

/* An empty table for frames of up to instance_capacity instances. */
bool render_emitters_init(struct render_emitters *e, int instance_capacity);
void render_emitters_finish(struct render_emitters *e);
/* The table of the frame's glowing instances. False: out of memory. */
bool render_emitters_build(struct render_emitters *e, const struct embree_scene *embree,
			   const struct plan *plan, const struct frame *frame);
/* One sample of the glowing surfaces seen from p, as render_light_sample. */
bool render_emitters_sample(const struct render_emitters *e, const struct frame *frame, vec3 p,
			    float u1, float u2, struct render_light_sample *out);
/* The solid-angle pdf render_emitters_sample gives a direction that hits
 * glowing instance `instance` at distance t, where its surface's normal
 * makes cosine cos_l with the direction. */
float render_emitters_pdf(const struct render_emitters *e, int instance, float t, float cos_l);

/* ---- Dome image (dome.c) ------------------------------------------------ */

bool render_dome_map_init(struct render_dome_map *map, const struct plan_texture *image);
void render_dome_map_finish(struct render_dome_map *map);
/* Direction (world, before the dome's rotation) and pdf from two numbers. */
vec3 render_dome_map_sample(const struct render_dome_map *map, const struct plan_texture *image,
			    float u1, float u2, float *pdf, vec3 *texel);
/* The texel and pdf of a direction (in the image's frame). */
vec3 render_dome_map_lookup(const struct render_dome_map *map, const struct plan_texture *image,
			    vec3 dir, float *pdf);

/* ---- Ground truth (truth.c) --------------------------------------------- */

/* Centre rays of the pixels [x0, x1) x [y0, y1), at most 16 of them:
 * instance, class, depth, normal. */
void render_truth_block(const struct render_ctx *ctx, int x0, int y0, int x1, int y1);
/* After the whole mask is done: per-instance stats, visible fractions and
 * projected 3D boxes. Parallel over instances, deterministic. */
void render_truth_instances(const struct render_ctx *ctx, int threads);

#endif
