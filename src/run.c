/* run.c: the pipeline, top to bottom (see run.h and DESIGN.md).
 *
 *   compile the scene          dsl_compile_file   scene.yaml -> plan
 *   build the assets           render_scene_create  one Embree scene each
 *   start the writers          write_start        threads waiting on the ring
 *   for each frame index:
 *     sample the frame         sample_frame       a pure function of the index
 *     for each camera (view):
 *       take a free slot       ring_acquire       waits if writers lag
 *       see it from the camera frame_copy, sample_view
 *       render it              render_frame       ground truth + colour
 *       hand it to the writers ring_submit
 *   drain and report           write_finish, then one summary line
 *
 * The render loop is the only producer; OpenMP parallelises inside a frame,
 * so frames reach the writers in index order and memory stays fixed. */
#include "run.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "diag.h"
#include "dsl.h"
#include "inspect.h"
#include "render/render.h"
#include "ring.h"
#include "sample.h"
#include "write/write.h"

static double now_seconds(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Writers: on the office example at 512x512, a frame's four files take a
 * writer about 0.15 s of one core (PNG colour at zlib level 1 is 92 ms of
 * it), while rendering it at one subframe takes about 0.8 core-seconds and
 * at the usual 16 to 25 subframes ten times more. So even the most
 * encoding-bound scene needs about one writer per five render cores: one
 * per four, at least one and at most eight, keeps the renderer from ever
 * waiting, and the summary says when it does. */
static int default_writers(void)
{
	long cores = sysconf(_SC_NPROCESSORS_ONLN);
	int writers = cores > 0 ? (int)(cores / 4) : 1;
	return writers < 1 ? 1 : writers > 8 ? 8 : writers;
}

static void print_progress(int64_t done, int64_t total, double seconds)
{
	fprintf(stderr, "\rsdgc: frame %" PRId64 "/%" PRId64 "  %.2f frames/s ", done, total,
		seconds > 0 ? (double)done / seconds : 0.0);
	fflush(stderr);
}

/* One view of a sampled frame: take a slot, give it the frame seen from
 * camera `view`, render it, hand it to the writers. */
static int render_view(const struct run_options *opt, const struct plan *plan,
		       struct render_scene *scene, struct ring *ring, struct writer *writer,
		       const struct frame *sampled, int view)
{
	char err[512];
	struct slot *slot = ring_acquire(ring);
	if (write_failed(writer)) {
		ring_release(ring, slot);
		return RUN_IO_ERROR;
	}
	double t0 = now_seconds();
	frame_copy(&slot->frame, sampled);
	sample_view(plan, view, &slot->frame);
	if (!render_frame(scene, plan, slot, err, sizeof err)) {
		fprintf(stderr, "sdgc: frame %" PRId64 ": %s\n"
			"sdgc: to render just this frame: sdgc %s --seed %" PRIu64 " --first %" PRId64 " -n 1\n",
			sampled->index, err, opt->scene_path, opt->seed, sampled->index);
		ring_release(ring, slot);
		return RUN_FAILED;
	}
	slot->render_seconds = now_seconds() - t0;
	ring_submit(ring, slot);
	return RUN_OK;
}

/* The loop over frames: each is sampled once, then rendered from every
 * camera, so all views of a frame show the very same scene. Returns the
 * status of the loop itself; the writers' errors are reported by
 * write_finish. */
static int render_frames(const struct run_options *opt, int64_t first, int64_t frames,
			 const struct plan *plan, struct render_scene *scene, struct ring *ring,
			 struct writer *writer, volatile sig_atomic_t *stop, double start)
{
	struct frame sampled;
	if (!frame_init(&sampled, plan))
		return RUN_FAILED;
	int status = RUN_OK;
	for (int64_t i = write_resume_index(writer) - first; i < frames && status == RUN_OK; i++) {
		/* A signal stops the run between frames, never between the
		 * views of one, so an interrupted run claims whole frames. */
		if (stop && *stop) {
			status = 128 + *stop;
			break;
		}
		if (write_stdout_closed(writer)) {
			status = RUN_BROKEN_PIPE;
			break;
		}
		sample_frame(plan, opt->seed, first + i, &sampled);
		for (int view = 0; view < plan->camera_count && status == RUN_OK; view++)
			status = render_view(opt, plan, scene, ring, writer, &sampled, view);
		if (status == RUN_OK && opt->progress)
			print_progress(i + 1, frames, now_seconds() - start);
	}
	frame_finish(&sampled);
	return status;
}

/* The one summary line. The renderer's wait for free slots is the time
 * the writers (encoding, disk) held the run back; the writers' wait is
 * the time they had nothing to do. Either tells which side to give more
 * cores: --writers or -j. */
static void print_summary(const struct write_summary *ws, const struct ring_stats *rs, double seconds)
{
	double share = seconds > 0 ? 100.0 * rs->producer_wait_s / seconds : 0.0;
	fprintf(stderr, "sdgc: %" PRId64 " frames in %.2f s, %.2f frames/s "
		"(renderer waited %.2f s for the writers, %.0f%% of the run; "
		"writers encoded %.2f s, waited %.2f s)\n",
		ws->frames_written, seconds, seconds > 0 ? (double)ws->frames_written / seconds : 0.0,
		rs->producer_wait_s, share, ws->encode_s + ws->write_s, rs->consumer_wait_s);
}

/* Say where a resumed run picks up, so a user sees what --resume kept. */
static void print_resume(const char *folder, int64_t first, int64_t frames, int64_t next)
{
	if (next == first)
		return;
	if (next == first + frames)
		fprintf(stderr, "sdgc: %s holds all frames %" PRId64 "..%" PRId64 " already\n", folder,
			first, next - 1);
	else
		fprintf(stderr, "sdgc: %s holds frames %" PRId64 "..%" PRId64 "; resuming at frame %" PRId64
			"\n", folder, first, next - 1, next);
}

/* --plan: sample every frame and print it; nothing is rendered. */
static int print_frames(const struct run_options *opt, const struct plan *plan)
{
	struct frame frame;
	if (!frame_init(&frame, plan))
		return RUN_FAILED;
	int status = RUN_OK;
	for (int64_t i = 0; i < opt->frames && status == RUN_OK; i++) {
		sample_frame(plan, opt->seed, opt->first_frame + i, &frame);
		if (!sample_print_frame(stdout, plan, &frame))
			status = RUN_IO_ERROR;
	}
	if (fflush(stdout) != 0)
		status = RUN_IO_ERROR;
	frame_finish(&frame);
	return status;
}

/* --max-memory (default: three quarters of the machine's memory) against
 * the estimate that --check prints. */
static bool fits_in_memory(const struct run_options *opt, const struct plan *plan, int slots)
{
	double limit = (double)opt->max_memory;
	if (limit <= 0) {
		long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
		limit = pages > 0 && page > 0 ? 0.75 * (double)pages * (double)page : 0;
	}
	double meshes, frames, need = plan_estimate_bytes(plan, slots, &meshes, &frames);
	if (limit <= 0 || need <= limit)
		return true;
	fprintf(stderr, "sdgc: %s: the run needs about %.0f MiB (meshes %.0f MiB, %d frame slots %.0f MiB; "
		"see --check), more than the %.0f MiB of --max-memory: lower render.resolution, or raise "
		"--max-memory\n", opt->scene_path, need / 1048576.0, meshes / 1048576.0, slots,
		frames / 1048576.0, limit / 1048576.0);
	return false;
}

/* --check and --plan stop after compiling. */
static int inspect(const struct run_options *opt, const struct plan *plan)
{
	if (opt->print_plan)
		return print_frames(opt, plan);
	int writers = opt->writers > 0 ? opt->writers : default_writers();
	plan_print_summary(stdout, plan, writers + 2);
	return fflush(stdout) == 0 ? RUN_OK : RUN_IO_ERROR;
}

int run(const struct run_options *opt, volatile sig_atomic_t *stop)
{
	double start = now_seconds();
	int status = RUN_FAILED;
	char err[512];
	struct render_scene *scene = NULL;
	struct ring *ring = NULL;
	struct writer *writer = NULL;

	/* Compile the scene. */
	struct diag diag;
	diag_init_stderr(&diag);
	struct plan *plan = dsl_compile_file_set(opt->scene_path, opt->sets, opt->set_count, &diag);
	if (!plan)
		return RUN_BAD_SCENE;
	if (opt->check || opt->print_plan) {
		status = inspect(opt, plan);
		plan_destroy(plan);
		return status;
	}

	/* Refuse a run that would not fit, before building anything. */
	int writers = opt->writers > 0 ? opt->writers : default_writers();
	if (!fits_in_memory(opt, plan, writers + 2)) {
		status = RUN_BAD_SCENE;
		goto done;
	}

	/* Build the assets, once. */
	scene = render_scene_create(plan, opt->threads, err, sizeof err);
	if (!scene) {
		fprintf(stderr, "sdgc: %s\n", err);
		goto done;
	}

	/* Start the writers. */
	ring = ring_create(writers + 2, plan);
	if (!ring) {
		fprintf(stderr, "sdgc: out of memory for the frame slots\n");
		goto done;
	}
	/* This process's share of the frames, and its own manifest when it
	 * renders a piece of a dataset (a shard, or a range from --first), so
	 * the pieces can share one folder; sdgc-merge joins their manifests. */
	int64_t first, frames;
	shard_range(opt->shard, opt->first_frame, opt->frames, &first, &frames);
	char manifest[64] = "frames.jsonl";
	if (opt->shard.count > 1)
		snprintf(manifest, sizeof manifest, "frames.shard-%05" PRId64 "-of-%05" PRId64 ".jsonl",
			 opt->shard.index, opt->shard.count);
	else if (opt->first_given)
		snprintf(manifest, sizeof manifest, "frames.first-%08" PRId64 ".jsonl", first);
	struct write_options wo = {
		.folder = opt->output ? opt->output : plan->output.folder,
		.manifest_name = manifest,
		.first_index = first,
		.frame_count = frames,
		.writer_count = writers,
		.mode = opt->resume ? WRITE_RESUME : opt->force ? WRITE_FORCE : WRITE_NEW,
		.seed = opt->seed,
		.echo_lines = opt->echo_lines,
	};
	if (strcmp(wo.folder, "-") == 0 && isatty(STDOUT_FILENO)) {
		/* The scene's own output.folder may say "-" too. */
		fprintf(stderr, "sdgc: the output is a tar stream: redirect or pipe standard output\n");
		status = RUN_USAGE;
		goto done;
	}
	writer = write_start(plan, &wo, ring, err, sizeof err);
	if (!writer) {
		status = errno == EEXIST ? RUN_EXISTS : RUN_IO_ERROR;
		fprintf(stderr, "sdgc: %s\n", err);
		goto done;
	}
	print_resume(wo.folder, first, frames, write_resume_index(writer));

	/* Render every frame. */
	status = render_frames(opt, first, frames, plan, scene, ring, writer, stop, start);

	/* Drain the writers and report. */
	ring_close(ring);
	struct write_summary ws = {0};
	bool written = write_finish(writer, &ws);
	writer = NULL;
	if (opt->progress)
		fputc('\n', stderr);
	if (!written) {
		fprintf(stderr, "sdgc: %s\n", ws.error[0] ? ws.error : "writing failed");
		if (status == RUN_OK || status == RUN_IO_ERROR)
			status = RUN_IO_ERROR;
	} else if (status == RUN_OK && ws.stdout_closed) {
		status = RUN_BROKEN_PIPE; /* the last lines had no reader */
	}
	struct ring_stats rs;
	ring_get_stats(ring, &rs);
	print_summary(&ws, &rs, now_seconds() - start);
done:
	if (writer) {
		ring_close(ring);
		struct write_summary ignored;
		write_finish(writer, &ignored);
	}
	ring_destroy(ring);
	render_scene_destroy(scene);
	plan_destroy(plan);
	return status;
}
