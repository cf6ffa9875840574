/* trace.c: a frame of the renderer (see render.h): move the instances,
 * shade the tiles over the threads, count the instances.
 *
 * Per 16x16 tile, in 4x4 blocks (one 16-ray packet each), in order:
 *   1. Ground truth: one ray through each pixel centre (truth.c), on the
 *      exact tree (docs/design.md, decisions 4 and 8).
 *   2. Colour: `subframes` paths per pixel, jittered over it. What a path
 *      does is written once, one path at a time, in reference.c, from the
 *      steps of path.c; the tile's paths go through those same steps a
 *      thousand at a time in wave.c, their rays sorted by direction into
 *      full packets (docs/design.md, decision 9).
 *   3. Resolve: the mean of the subframes, times 2^exposure, kept linear in
 *      slot->rgb_linear, through the scene's sensor if it has one
 *      (sensor.c), then clipped to [0, 1] and sRGB-encoded.
 * Every ray goes through rays.c, which counts it and, for the benchmark's
 * trace-only measure, logs it and replays it. Which thread takes a tile
 * changes nothing in its pixels: their random numbers are keyed by
 * (seed, frame, pixel, subframe) and a counter (RNG_* in paths.h). */
#include "render.h"
#include "render_knobs.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "paths.h"
#include "rng.h"

/* The sampling tables of every image the dome may draw, so a frame
 * finds its image's ready (dome_map_of); a constant dome has one empty
 * map. */
static bool init_domes(struct render_scene *scene)
{
	const struct plan_texture_set *set = &scene->plan->dome.image;
	int count = scene->plan->has_dome && set->count > 0 ? set->count : 1;
	scene->domes = calloc((size_t)count, sizeof(*scene->domes));
	if (!scene->domes)
		return false;
	scene->dome_count = count;
	for (int d = 0; d < count; d++)
		if (!render_dome_map_init(&scene->domes[d], count == set->count ? set->items[d] : NULL))
			return false;
	return true;
}

/* The tables of the image this frame's dome drew. */
static const struct render_dome_map *dome_map_of(const struct render_scene *scene, const struct frame *frame)
{
	const struct plan_texture_set *set = &scene->plan->dome.image;
	for (int d = 0; frame->dome_image && d < set->count; d++)
		if (set->items[d] == frame->dome_image)
			return &scene->domes[d];
	return &scene->domes[0];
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
	scene->plan = plan;
	if (!init_domes(scene)) {
		snprintf(err, err_size, "out of memory for the dome's sampling tables");
		render_scene_destroy(scene);
		return NULL;
	}
	scene->looks = calloc((size_t)plan_max_instances(plan) + 1, sizeof(*scene->looks));
	scene->sample_emitters = true;
	if (!render_emitters_init(&scene->emitters, plan_max_instances(plan)) || !scene->looks) {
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
	for (int d = 0; d < scene->dome_count; d++)
		render_dome_map_finish(&scene->domes[d]);
	free(scene->domes);
	render_threads_free(scene->thread_state, scene->threads);
	free(scene->looks);
	render_emitters_finish(&scene->emitters);
	free(scene);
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

/* Record through the sensor, clip to [0, 1] and encode as 8-bit sRGB. */
static void resolve_block(const struct render_ctx *ctx, const struct block *b)
{
	int width = ctx->frame->camera.width;
	if (ctx->frame->sensor.enabled)
		render_sensor_block(ctx->frame, ctx->sensor_key, ctx->slot->rgb_linear, b->x0, b->y0, b->x1,
				    b->y1);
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
	if (colour && ctx->reference)
		render_reference_tile(ctx, blocks, n);
	else if (colour)
		render_colour_tile(ctx, thread->wave, blocks, n);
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

void render_scene_use_reference(struct render_scene *scene, bool reference)
{
	scene->reference = reference;
}

void render_scene_sample_emitters(struct render_scene *scene, bool on)
{
	scene->sample_emitters = on;
}

void render_scene_time_stages(struct render_scene *scene, bool on)
{
	scene->time_stages = on;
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
			timing->path_stage_s[i] += thread->path_stage_s[i] * per_thread;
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
			thread->path_stage_s[i] = 0.0;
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
	bool emitters = false;
	for (int i = 0; i < frame->instance_count; i++) {
		scene->looks[i] = surface_instance_look(plan, &frame->instances[i]);
		vec3 e = frame->instances[i].emission;
		emitters = emitters || e.x > 0.0f || e.y > 0.0f || e.z > 0.0f;
	}
	int lamps = render_light_count(frame);
	bool sample_emitters = emitters && scene->sample_emitters;
	if (sample_emitters && !render_emitters_build(&scene->emitters, scene->embree, plan, frame)) {
		snprintf(err, err_size, "out of memory for the table of glowing surfaces");
		return false;
	}
	struct render_ctx ctx = {
		.embree = scene->embree,
		.frame = frame,
		.plan = plan,
		.dome = dome_map_of(scene, frame),
		.scene = scene,
		.looks = scene->looks,
		.slot = slot,
		.pixel_key = rng_key(frame->seed, (uint64_t)frame->index, RENDER_STREAM_PIXELS),
		.sensor_key = render_sensor_key(frame),
		.exposure_scale = exp2f(plan->render.exposure),
		.light_count = lamps + (sample_emitters ? 1 : 0),
		.constant_dome = frame->has_dome && !frame->dome_image ? lamps - 1 : -1,
		.packets = scene->packets,
		.sobol = scene->sobol,
		.reference = scene->reference,
		.emitters = emitters,
		.lens = frame->camera.aperture_radius > 0.0f,
		.motion = frame_moves(frame),
		.emitter_light = sample_emitters ? lamps : -1,
		.emitter_table = &scene->emitters,
		.record = scene->measure_trace_only,
		.time_stages = scene->time_stages,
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
