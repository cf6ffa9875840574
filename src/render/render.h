/* render.h: frame in, pixels out.
 *
 * render_frame() takes one sampled frame, moves the instances of the
 * top-level scene, and fills a slot's buffers:
 *   - ground truth (semantic id, instance id, depth, camera-space normal)
 *     from one unjittered ray through each pixel centre (DESIGN.md,
 *     decision 4), so labels are crisp; then per instance its pixel count,
 *     box, projected 3D box and visible fraction (truth.c);
 *   - colour from `subframes` jittered paths per pixel, averaged, scaled by
 *     the exposure, kept linear and encoded as 8-bit sRGB (trace.c).
 * Pixels are shaded in parallel tiles with OpenMP, the rays of 4x4
 * pixels 16 at a time in Embree packets (camera, ground truth, bounce and
 * shadow rays alike). Each pixel's random numbers are keyed by (seed,
 * frame, pixel, subframe), never by thread, so the image is bit-identical
 * for any -j. */
#ifndef SDGC_RENDER_H
#define SDGC_RENDER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "frame.h"
#include "plan.h"
#include "slot.h"

struct render_scene;

/* Build every asset once; `threads` is -j (0 = all cores). */
struct render_scene *render_scene_create(const struct plan *plan, int threads, char *err,
					 size_t err_size);
void render_scene_destroy(struct render_scene *scene);

/* Trace rays in 16-wide packets (true, the default) or one by one; the
 * images agree, and tests compare the two. */
void render_scene_use_packets(struct render_scene *scene, bool packets);

/* Draw the paths' random numbers from scrambled Sobol points (true, the
 * default: less noise for the same subframes) or independently. */
void render_scene_use_sobol(struct render_scene *scene, bool sobol);

/* The memory `threads` render threads hold for their paths (-j;
 * 0 or less: one per core), for the estimate of --check. */
size_t render_threads_bytes(int threads);

/* Where the last frame's render time went, for the benchmark (tools/bench)
 * and the run's summary: wall-clock seconds per stage, and the rays traced
 * per kind. The stages run inside each tile, in parallel, so a stage's
 * time is its threads' time divided by the thread count. */
enum render_ray_kind {
	RENDER_RAYS_TRUTH,   /* pixel-centre rays of the ground truth       */
	RENDER_RAYS_CAMERA,  /* jittered camera rays, one per subframe      */
	RENDER_RAYS_BOUNCE,  /* path continuations                          */
	RENDER_RAYS_SHADOW,  /* light samples (next-event estimation)       */
	RENDER_RAYS_VISIBLE, /* the visible-fraction pass, per instance     */
	RENDER_RAY_KINDS
};
/* The parts of path tracing, the stages of a wave of paths (trace.c,
 * "Waves"), in the order each depth runs them. The start (its camera
 * rays), the shadow and the bounce stages hold Embree's time, and what
 * is done with each hit as it comes back; the others are shading and
 * sampling. */
enum render_path_stage {
	RENDER_PATHS_START,   /* pixel keys, jitter, camera rays, first vertices */
	RENDER_PATHS_LIGHTS,  /* light samples and what each would bring         */
	RENDER_PATHS_SHADOW,  /* shadow rays sorted, packed and traced           */
	RENDER_PATHS_SCATTER, /* bounce directions, Russian roulette             */
	RENDER_PATHS_BOUNCE,  /* bounce rays sorted, packed, traced, arrived at  */
	RENDER_PATH_STAGES
};

struct render_timing {
	double commit_s;     /* the top-level scene's update                */
	double truth_s;      /* centre rays: masks, depth, normals          */
	double paths_s;      /* colour: tracing and shading the paths       */
	double path_stage_s[RENDER_PATH_STAGES]; /* within paths_s          */
	double resolve_s;    /* mean of the subframes, exposure, sRGB       */
	double instances_s;  /* per-instance boxes and visible fractions    */
	/* With render_scene_measure_trace_only: the very same rays traced
	 * again, in the same packets, with no shading (0 otherwise). */
	double trace_only_s;
	uint64_t rays[RENDER_RAY_KINDS];
};
const struct render_timing *render_last_timing(const struct render_scene *scene);

/* Also time the frame's rays traced alone (render_timing.trace_only_s):
 * what the frame would cost if shading, sampling and output were free.
 * The images are the same either way; the frame takes longer. */
void render_scene_measure_trace_only(struct render_scene *scene, bool on);

/* Render `frame` into `slot` (whose frame must be a copy of it). */
bool render_frame(struct render_scene *scene, const struct plan *plan, struct slot *slot,
		  char *err, size_t err_size);

/* Linear sRGB colour of a blackbody at `kelvin`, scaled to luminance 1. */
vec3 render_blackbody_rgb(float kelvin);

#endif
