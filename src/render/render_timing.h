/* render_timing.h: where a frame's render time went, as numbers.
 *
 * The run's summary and the benchmark (tools/bench.c) read these; they are
 * kept apart from render.h so that a reader of the numbers (run.h, and
 * through it main.c) sees no function of the renderer. */
#ifndef SDGC_RENDER_TIMING_H
#define SDGC_RENDER_TIMING_H

#include <stdint.h>

/* Where the last frame's render time went, for the benchmark (sdgc-bench)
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
/* The parts of path tracing, the stages of a wave of paths (wave.c),
 * in the order each depth runs them. The start (its camera rays), the
 * shadow and the bounce stages hold Embree's time, and what is done
 * with each hit as it comes back; the others are shading and sampling. */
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
	double path_stage_s[RENDER_PATH_STAGES]; /* within paths_s, when
	                                            render_scene_time_stages */
	double resolve_s;    /* mean of the subframes, exposure, sRGB       */
	double instances_s;  /* per-instance boxes and visible fractions    */
	/* With render_scene_measure_trace_only: the very same rays traced
	 * again, in the same packets, with no shading (0 otherwise). */
	double trace_only_s;
	uint64_t rays[RENDER_RAY_KINDS];
};

#endif
