/* run.c: the pipeline, top to bottom (see run.h, and docs/design.md,
 * "The pipeline").
 *
 *   compile the scene          dsl_compile_file   scene.yaml -> plan
 *   build the assets           render_scene_create  one Embree scene each
 *   start the writers          write_start        threads waiting on the ring
 *   for each frame index:
 *     sample the frame         visibility_sample  a pure function of the index,
 *                                                 drawn again until it shows
 *                                                 what the scene requires
 *     for each camera (view):
 *       take a free slot       ring_acquire       waits if writers lag
 *       see it from the camera frame_copy, sample_view
 *       render it              render_slot       ground truth + colour
 *       hand it to the writers ring_submit
 *   drain and report           write_finish, then one summary line
 *
 * The render loop is the only producer; OpenMP parallelises inside a frame,
 * so frames reach the writers in index order and memory stays fixed.
 *
 * Along the way run() times each step into a struct run_stats (run.h),
 * which the benchmark (tools/bench.c) reads; its trace-only pass takes a
 * side road after the assets are built: every frame rendered into one
 * slot with the trace-only measurement on, and nothing written. */
#include "run.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "clock.h"
#include "diag.h"
#include "dsl.h"
#include "identity.h"
#include "inspect.h"
#include "progress.h"
#include "render.h"
#include "render_knobs.h"
#include "ring.h"
#include "sample.h"
#include "visibility.h"
#include "write.h"


/* Writers: on the office example at 512x512, a frame's four files take a
 * writer about 0.15 s of one core (PNG colour at zlib level 1 is 92 ms of
 * it), while rendering it at one subframe takes about 0.8 core-seconds and
 * at the usual 16 to 25 subframes ten times more. So even the most
 * encoding-bound scene needs about one writer per five render cores: one
 * per four, at least one and at most eight, keeps the renderer from ever
 * waiting, and the summary says when it does. (sdgc-bench measures both
 * sides: its encoding and writing lines against its time per frame.) */
static int default_writers(void)
{
	long cores = sysconf(_SC_NPROCESSORS_ONLN);
	int writers = cores > 0 ? (int)(cores / 4) : 1;
	return writers < 1 ? 1 : writers > 8 ? 8 : writers;
}

/* Add one view's render times to the run's: each of the renderer's
 * stages and ray counts. */
static void add_render_timing(struct run_stats *stats, const struct render_timing *t)
{
	struct render_timing *sum = &stats->render;
	sum->commit_s += t->commit_s;
	sum->truth_s += t->truth_s;
	sum->paths_s += t->paths_s;
	for (int i = 0; i < RENDER_PATH_STAGES; i++)
		sum->path_stage_s[i] += t->path_stage_s[i];
	sum->resolve_s += t->resolve_s;
	sum->instances_s += t->instances_s;
	sum->trace_only_s += t->trace_only_s;
	for (int k = 0; k < RENDER_RAY_KINDS; k++)
		sum->rays[k] += t->rays[k];
}

/* Sample frame `index` once for all its views, drawn again until it
 * meets the scene's visibility rules (visibility.h), timed. */
static bool sample_timed(const struct run_options *opt, const struct plan *plan,
			 struct render_scene *scene, struct visibility_check *check, int64_t index,
			 struct frame *sampled, struct run_stats *stats)
{
	char err[512];
	double t0 = clock_seconds(), checked = check->seconds;
	bool ok = visibility_sample(check, plan, scene, opt->seed, index, sampled, err, sizeof err);
	stats->visibility_s += check->seconds - checked;
	stats->sample_s += clock_seconds() - t0 - (check->seconds - checked);
	if (!ok) {
		fprintf(stderr, "sdgc: frame %" PRId64 ": %s\n", index, err);
		progress_frame_command(opt, index);
	}
	return ok;
}

/* A frame is done once all its views are: count it, and note when the
 * first one was. */
static void frame_done(struct run_stats *stats, double start)
{
	if (++stats->frames == 1)
		stats->first_frame_s = clock_seconds() - start;
}

/* Give the slot the frame seen from camera `view` and render it, timed.
 * A frame that fails prints the command that renders just that frame. */
static bool render_into(const struct run_options *opt, const struct plan *plan,
			struct render_scene *scene, struct slot *slot, const struct frame *sampled,
			int view, struct run_stats *stats)
{
	char err[512];
	double t0 = clock_seconds();
	frame_copy(&slot->frame, sampled);
	sample_view(plan, view, &slot->frame);
	stats->sample_s += clock_seconds() - t0;
	if (frame_skipped(plan, &slot->frame)) { /* its line goes to the writers, unrendered */
		slot->render_seconds = 0;
		return true;
	}
	if (!render_slot(scene, plan, slot, err, sizeof err)) {
		fprintf(stderr, "sdgc: frame %" PRId64 ": %s\n", sampled->index, err);
		progress_frame_command(opt, sampled->index);
		return false;
	}
	slot->render_seconds = clock_seconds() - t0;
	add_render_timing(stats, render_last_timing(scene));
	return true;
}

/* One view of a sampled frame: take a slot, render the frame seen from
 * camera `view` into it, hand it to the writers. */
static int render_view(const struct run_options *opt, const struct plan *plan,
		       struct render_scene *scene, struct ring *ring, struct writer *writer,
		       const struct frame *sampled, int view, struct run_stats *stats)
{
	struct slot *slot = ring_acquire(ring);
	if (write_failed(writer)) {
		ring_release(ring, slot);
		return RUN_IO_ERROR;
	}
	if (!render_into(opt, plan, scene, slot, sampled, view, stats)) {
		ring_release(ring, slot);
		return RUN_FAILED;
	}
	ring_submit(ring, slot);
	return RUN_OK;
}

/* The loop over frames: each is sampled once, then rendered from every
 * camera, so all views of a frame show the very same scene. Returns the
 * status of the loop itself; the writers' errors are reported by
 * write_finish. */
static int render_frames(const struct run_options *opt, int64_t first, int64_t frames,
			 const struct plan *plan, struct render_scene *scene, struct ring *ring,
			 struct writer *writer, volatile sig_atomic_t *stop, double start,
			 struct progress *progress, struct run_stats *stats)
{
	struct frame sampled;
	struct visibility_check check;
	if (!frame_init(&sampled, plan))
		return RUN_FAILED;
	if (!visibility_init(&check, plan)) {
		frame_finish(&sampled);
		return RUN_FAILED;
	}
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
		if (!sample_timed(opt, plan, scene, &check, first + i, &sampled, stats))
			status = RUN_FAILED;
		for (int view = 0; view < plan->camera_count && status == RUN_OK; view++)
			status = render_view(opt, plan, scene, ring, writer, &sampled, view, stats);
		if (status == RUN_OK)
			frame_done(stats, start);
		if (status == RUN_OK)
			progress_update(progress, i + 1, clock_seconds());
	}
	stats->visibility_draws += check.draws;
	visibility_finish(&check);
	frame_finish(&sampled);
	return status;
}

/* The trace-only pass: each frame sampled, and each of its views rendered
 * into one slot of its own with render_scene_measure_trace_only on, so
 * render_timing.trace_only_s says what its rays cost alone; nothing is
 * written. */
static int trace_frames(const struct run_options *opt, int64_t first, int64_t frames,
			const struct plan *plan, struct render_scene *scene,
			volatile sig_atomic_t *stop, double start, struct run_stats *stats)
{
	struct frame sampled;
	struct slot slot;
	struct visibility_check check;
	if (!frame_init(&sampled, plan))
		return RUN_FAILED;
	if (!slot_init(&slot, plan) || !visibility_init(&check, plan)) {
		fprintf(stderr, "sdgc: out of memory for the frame slot\n");
		slot_finish(&slot);
		frame_finish(&sampled);
		return RUN_FAILED;
	}
	render_scene_measure_trace_only(scene, true);
	int status = RUN_OK;
	for (int64_t i = 0; i < frames && status == RUN_OK; i++) {
		if (stop && *stop) {
			status = 128 + *stop;
			break;
		}
		if (!sample_timed(opt, plan, scene, &check, first + i, &sampled, stats))
			status = RUN_FAILED;
		for (int view = 0; view < plan->camera_count && status == RUN_OK; view++)
			if (!render_into(opt, plan, scene, &slot, &sampled, view, stats))
				status = RUN_FAILED;
		if (status == RUN_OK)
			frame_done(stats, start);
	}
	render_scene_measure_trace_only(scene, false);
	stats->visibility_draws += check.draws;
	visibility_finish(&check);
	slot_finish(&slot);
	frame_finish(&sampled);
	return status;
}

/* Say where a resumed run picks up, so a user sees what --resume kept. */
static void print_resume(const char *folder, int64_t first, int64_t frames, int64_t next)
{
	if (next == first)
		return;
	char held[64];
	if (next - 1 == first)
		snprintf(held, sizeof held, "frame %" PRId64, first);
	else
		snprintf(held, sizeof held, "frames %" PRId64 "..%" PRId64, first, next - 1);
	if (next == first + frames)
		fprintf(stderr, "sdgc: %s holds %s%s already\n", folder, next - 1 == first ? "" : "all ", held);
	else
		fprintf(stderr, "sdgc: %s holds %s; resuming at frame %" PRId64 "\n", folder, held, next);
}

/* --plan: sample every frame and print it; nothing is rendered. A scene
 * with visibility rules builds its assets, so the frames printed are the
 * draws a run keeps. */
static int print_frames(const struct run_options *opt, const struct plan *plan)
{
	char err[512];
	struct frame frame;
	struct visibility_check check;
	struct render_scene *scene = NULL;
	if (plan->visibility.rule_count > 0 &&
	    !(scene = render_scene_create(plan, opt->threads, err, sizeof err))) {
		fprintf(stderr, "sdgc: %s\n", err);
		return RUN_FAILED;
	}
	if (!frame_init(&frame, plan)) {
		render_scene_destroy(scene);
		return RUN_FAILED;
	}
	int status = visibility_init(&check, plan) ? RUN_OK : RUN_FAILED;
	struct run_stats ignored = {0};
	for (int64_t i = 0; i < opt->frames && status == RUN_OK; i++) {
		if (!sample_timed(opt, plan, scene, &check, opt->first_frame + i, &frame, &ignored))
			status = RUN_FAILED;
		else if (!inspect_print_frame(stdout, plan, &frame))
			status = RUN_IO_ERROR;
	}
	if (fflush(stdout) != 0)
		status = RUN_IO_ERROR;
	visibility_finish(&check);
	frame_finish(&frame);
	render_scene_destroy(scene);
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
	struct memory_estimate need = inspect_estimate_memory(plan, slots, opt->threads);
	if (limit <= 0 || need.total <= limit)
		return true;
	fprintf(stderr, "sdgc: %s: the run needs about %.0f MiB (program %.0f MiB, meshes %.0f MiB, "
		"instances %.0f MiB, %d frame slots %.0f MiB, render threads %.0f MiB, sky tables %.0f MiB; "
		"see --check), more than the %.0f MiB of --max-memory: lower render.resolution or the "
		"number of objects, or raise --max-memory\n", opt->scene_path, need.total / 1048576.0,
		need.program / 1048576.0, need.meshes / 1048576.0, need.instances / 1048576.0, slots,
		need.frames / 1048576.0, need.threads / 1048576.0, need.sky / 1048576.0, limit / 1048576.0);
	return false;
}

/* Tar files of 100 frames: about 120 MB of the office example at 512 x
 * 512 (1.2 MB a frame), a size WebDataset's readers stream and shuffle
 * between well, and at most a few minutes of rendering lost when a run
 * stops in one. */
enum { DEFAULT_FRAMES_PER_TAR = 100 };

/* With tar files of `per_tar` frames, every piece of a dataset (a
 * --shard, a --first range) must begin, and but for the dataset's last
 * end, at a multiple of per_tar: no two pieces then write one tar file. */
static bool tar_files_align(const struct run_options *opt, const char *pattern, int64_t first,
			    int64_t frames, int64_t per_tar)
{
	int64_t end = first + frames;
	if (first % per_tar == 0 && (end % per_tar == 0 || end == opt->first_frame + opt->frames))
		return true;
	int64_t number = (first % per_tar ? first : end) / per_tar;
	const char *slash = strrchr(pattern, '/');
	char name[256];
	write_tar_name(slash ? slash + 1 : pattern, number, name, sizeof name);
	fprintf(stderr, "sdgc: tar file %s would hold frames %" PRId64 "..%" PRId64 " of this run (frames %"
		PRId64 "..%" PRId64 ") and of another: with tar files of %" PRId64 " frames "
		"(--frames-per-tar), each --shard or --first piece must begin and end at a multiple of %"
		PRId64 "\n", name, number * per_tar, number * per_tar + per_tar - 1, first, end - 1,
		per_tar, per_tar);
	return false;
}

/* Where the run writes: a folder, the stream, or tar files, whose size
 * and alignment are checked here, before anything is built. */
static bool check_output(const struct run_options *opt, const char *output, int64_t first,
			 int64_t frames, int64_t *per_tar)
{
	enum write_target target;
	char err[512];
	*per_tar = opt->frames_per_tar > 0 ? opt->frames_per_tar : DEFAULT_FRAMES_PER_TAR;
	if (!write_target_of(output, &target, err, sizeof err)) {
		fprintf(stderr, "sdgc: %s\n", err);
		return false;
	}
	if (opt->frames_per_tar > 0 && target != WRITE_TO_TAR_FILES) {
		fprintf(stderr, "sdgc: --frames-per-tar needs -o with a pattern of tar files, such as "
			"'shards/%%06d.tar', not '%s'\n", output);
		return false;
	}
	return target != WRITE_TO_TAR_FILES || tar_files_align(opt, output, first, frames, *per_tar);
}

/* --check and --plan stop after compiling. */
static int inspect(const struct run_options *opt, const struct plan *plan)
{
	if (opt->print_plan)
		return print_frames(opt, plan);
	int writers = opt->writers > 0 ? opt->writers : default_writers();
	inspect_print_summary(stdout, plan, writers + 2, opt->threads);
	return fflush(stdout) == 0 ? RUN_OK : RUN_IO_ERROR;
}

/* The process's peak resident memory so far, in bytes (Linux reports
 * ru_maxrss in KiB). */
static int64_t peak_rss_bytes(void)
{
	struct rusage usage;
	return getrusage(RUSAGE_SELF, &usage) == 0 ? (int64_t)usage.ru_maxrss * 1024 : 0;
}

/* The whole run's figures, once it is over (or has failed: then they
 * cover what it did). */
static void finish_stats(struct run_stats *out, const struct run_stats *stats,
			 const struct plan *plan, double start, double loop_start)
{
	double end = clock_seconds();
	*out = *stats;
	out->width = plan->render.width;
	out->height = plan->render.height;
	out->subframes = plan->render.subframes;
	out->wall_s = end - start;
	if (loop_start > 0) {
		out->startup_s = loop_start - start;
		out->loop_s = end - loop_start;
	}
	out->peak_rss_bytes = peak_rss_bytes();
}

int run(const struct run_options *opt, volatile sig_atomic_t *stop)
{
	double start = clock_seconds(), loop_start = 0;
	struct run_stats stats = {0};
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
	stats.compile_s = clock_seconds() - start;
	if (opt->check || opt->print_plan) {
		status = inspect(opt, plan);
		plan_destroy(plan);
		return status;
	}

	/* This process's share of the frames. */
	int64_t first = 0, frames = 0, per_tar = 0;
	shard_range(opt->shard, opt->first_frame, opt->frames, &first, &frames);

	/* Refuse a run that would not fit, or cannot be written as asked,
	 * before building anything. */
	int writers = opt->writers > 0 ? opt->writers : default_writers();
	const char *output = opt->output ? opt->output : plan->output.folder;
	if (!opt->trace_only && !check_output(opt, output, first, frames, &per_tar)) {
		status = RUN_USAGE;
		goto done;
	}
	if (!fits_in_memory(opt, plan, opt->trace_only ? 1 : writers + 2)) {
		status = RUN_BAD_SCENE;
		goto done;
	}

	/* Build the assets, once. */
	double assets_start = clock_seconds();
	scene = render_scene_create(plan, opt->threads, err, sizeof err);
	if (!scene) {
		fprintf(stderr, "sdgc: %s\n", err);
		goto done;
	}
	stats.assets_s = clock_seconds() - assets_start;
	render_scene_use_reference(scene, opt->reference);
	/* The split of path tracing by stage is the benchmark's alone. */
	render_scene_time_stages(scene, opt->stats != NULL);

	/* The benchmark's trace-only pass: render every frame, write nothing. */
	if (opt->trace_only) {
		loop_start = clock_seconds();
		status = trace_frames(opt, first, frames, plan, scene, stop, start, &stats);
		goto done;
	}

	/* Start the writers. */
	ring = ring_create(writers + 2, plan);
	if (!ring) {
		fprintf(stderr, "sdgc: out of memory for the frame slots\n");
		goto done;
	}
	/* Its own manifest when this process renders a piece of a dataset (a
	 * shard, or a range from --first), so the pieces can share one folder;
	 * sdgc-merge joins their manifests. */
	char manifest[64] = "frames.jsonl";
	if (opt->shard.count > 1)
		snprintf(manifest, sizeof manifest, "frames.shard-%05" PRId64 "-of-%05" PRId64 ".jsonl",
			 opt->shard.index, opt->shard.count);
	else if (opt->first_given)
		snprintf(manifest, sizeof manifest, "frames.first-%08" PRId64 ".jsonl", first);
	struct write_options wo = {
		.folder = output,
		.manifest_name = manifest,
		.first_index = first,
		.frame_count = frames,
		.writer_count = writers,
		.mode = opt->resume ? WRITE_RESUME : opt->force ? WRITE_FORCE : WRITE_NEW,
		.seed = opt->seed,
		.echo_lines = opt->echo_lines,
		.frames_per_tar = per_tar,
	};
	if (strcmp(wo.folder, "-") == 0 && (isatty(STDOUT_FILENO) || opt->echo_lines)) {
		/* The scene's own output.folder may say "-" too. */
		fprintf(stderr, "sdgc: the output is a tar stream: %s\n",
			opt->echo_lines ? "it holds the manifest already, without --manifest-stdout"
					: "redirect or pipe standard output");
		status = RUN_USAGE;
		goto done;
	}
	writer = write_start(plan, &wo, ring, err, sizeof err);
	stats.writers = writer ? writers : 0;
	if (!writer) {
		status = errno == EEXIST ? RUN_EXISTS : RUN_IO_ERROR;
		fprintf(stderr, "sdgc: %s\n", err);
		goto done;
	}
	int64_t resumed_at = write_resume_index(writer);
	print_resume(wo.folder, first, frames, resumed_at);

	/* Render every frame. */
	loop_start = clock_seconds();
	struct progress progress;
	progress_init(&progress, opt, frames, resumed_at - first, loop_start);
	status = render_frames(opt, first, frames, plan, scene, ring, writer, stop, start, &progress,
			       &stats);

	/* Drain the writers and report. */
	ring_close(ring);
	struct write_summary ws = {0};
	bool written = write_finish(writer, &ws);
	writer = NULL;
	progress_finish(&progress);
	if (!written) {
		fprintf(stderr, "sdgc: %s\n", ws.error[0] ? ws.error : "writing failed");
		if (status == RUN_OK || status == RUN_IO_ERROR)
			status = RUN_IO_ERROR;
	} else if (status == RUN_OK && ws.stdout_closed) {
		status = RUN_BROKEN_PIPE; /* the last lines had no reader */
	}
	struct ring_stats rs;
	ring_get_stats(ring, &rs);
	struct run_ending ending = {
		.status = status,
		.folder = wo.folder,
		.first = first,
		.total = frames,
		.done = resumed_at - first + ws.frames_written,
		.seconds = clock_seconds() - start,
	};
	progress_summary(opt, &ending, &ws, &rs);
	stats.slot_wait_s = rs.producer_wait_s;
	stats.writer_wait_s = rs.consumer_wait_s;
	stats.encode_s = ws.encode_s;
	stats.write_s = ws.write_s;
done:
	if (writer) {
		ring_close(ring);
		struct write_summary ignored;
		write_finish(writer, &ignored);
	}
	if (opt->stats)
		finish_stats(opt->stats, &stats, plan, start, loop_start);
	ring_destroy(ring);
	render_scene_destroy(scene);
	plan_destroy(plan);
	return status;
}
