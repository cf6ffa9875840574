/* bench.c: sdgc-bench, where a run's time goes, as a table and as JSON.
 *
 * It runs the real pipeline -- run() from libsdgc, the very function sdgc
 * calls -- on the office example (or a scene given), into a temporary
 * folder it removes, and reads back the struct run_stats that run() fills
 * (run.h): frames/s, the time per frame split by stage, the rays traced
 * per kind, start-up and peak memory. Three more modes build on that one
 * measurement:
 *   --trace-only  a second pass over the same frames that traces the very
 *                 same rays with no shading and writes nothing, so the
 *                 report can give the efficiency: trace-only time over
 *                 full time per frame;
 *   --scaling     how the time grows with pixels, subframes, threads and
 *                 frames, each point a child process of this program (so
 *                 each has its own start-up and peak memory), each against
 *                 its target (bench_scaling.c);
 *   --quality     the RMSE of the colour against a converged reference, and
 *                 the time to reach a quality (bench_quality.c);
 *   --compare     two JSON reports side by side, with the ratio per line.
 * Timing is measured here and only here: no test asserts a time. */
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <getopt.h>
#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "bench.h"
#include "cli.h"
#include "run.h"

static const char usage_text[] =
	"usage: sdgc-bench [options] [SCENE]\n"
	"       sdgc-bench --compare A.json B.json\n"
	"\n"
	"Render N frames of SCENE (default: the office example) into a temporary\n"
	"folder and print where the time went: frames/s, time per frame by stage,\n"
	"rays/s by kind, start-up and peak memory.\n"
	"\n"
	"  -n, --frames N     frames to render (default 5; per point with --scaling: 4)\n"
	"  -j, --threads N    render threads (default: one per core)\n"
	"      --writers N    writer threads (default: as sdgc chooses)\n"
	"      --seed S       seed of the run (default 0)\n"
	"      --set PATH=VALUE  override a value of the scene, as sdgc does\n"
	"      --json FILE    also write the report as JSON to FILE ('-': stdout)\n"
	"      --trace-only   also trace the same frames with no shading and no\n"
	"                     output, and report trace-only time / full time\n"
	"      --scaling      the scaling report: pixels, subframes, threads,\n"
	"                     start-up, memory, encoding-bound, each with its target\n"
	"      --repeat R     --scaling, --quality: run each point R times, keep the\n"
	"                     fastest (3)\n"
	"      --quality      RMSE against a converged reference of N frames (default\n"
	"                     2) at reduced size, for 1 to 64 subframes and each\n"
	"                     --quality-point, with the time to the same RMSE\n"
	"      --quality-point PATH=VALUE  one more point of --quality; repeatable\n"
	"      --quality-size N       --quality: width and height (default 128)\n"
	"      --reference-subframes N  --quality: the reference's (default 2048)\n"
	"      --compare A B  print two JSON reports side by side with B/A\n"
	"      --version      print the version and exit\n"
	"  -h, --help         print this help and exit\n"
	"\n"
	"See sdgc-bench(1).\n";


/* The stages of a frame, in the order they happen, with the run_stats
 * field each reads; the renderer's first, then the writers' (which run
 * beside it, on their own threads). */
struct stage {
	const char *key, *label;
	double (*seconds)(const struct run_stats *s);
	bool writers; /* a writer threads' stage */
};
static double sample_s(const struct run_stats *s) { return s->sample_s; }
static double visibility_s(const struct run_stats *s) { return s->visibility_s; }
static double commit_s(const struct run_stats *s) { return s->render.commit_s; }
static double truth_s(const struct run_stats *s) { return s->render.truth_s; }
static double paths_s(const struct run_stats *s) { return s->render.paths_s; }
static double resolve_s(const struct run_stats *s) { return s->render.resolve_s; }
static double instances_s(const struct run_stats *s) { return s->render.instances_s; }
static double slot_wait_s(const struct run_stats *s) { return s->slot_wait_s; }
static double encode_s(const struct run_stats *s) { return s->encode_s; }
static double write_s(const struct run_stats *s) { return s->write_s; }
static double writer_wait_s(const struct run_stats *s) { return s->writer_wait_s; }

static const struct stage stages[] = {
	{"sample", "sample the frame", sample_s, false},
	{"visibility", "visibility rules", visibility_s, false},
	{"commit", "top-level commit", commit_s, false},
	{"truth", "ground truth", truth_s, false},
	{"paths", "path tracing", paths_s, false},
	{"resolve", "resolve, tone map", resolve_s, false},
	{"instances", "boxes, visible fractions", instances_s, false},
	{"slot_wait", "wait for a free slot", slot_wait_s, false},
	{"encode", "encode", encode_s, true},
	{"write", "write the files", write_s, true},
	{"writer_wait", "wait for work", writer_wait_s, true},
};
#define STAGE_COUNT (sizeof stages / sizeof stages[0])

/* The parts of path tracing, in enum render_path_stage's order (see it
 * for which hold Embree's time). */
static const struct {
	const char *key, *label;
} path_stages[RENDER_PATH_STAGES] = {
	{"start", "start paths, camera rays"}, {"lights", "light samples"},
	{"shadow", "shadow rays, traced"},     {"scatter", "bounce directions"},
	{"bounce", "bounce rays, traced"},
};

/* Keys of the ray kinds, in enum render_ray_kind's order. */
static const char *const ray_keys[RENDER_RAY_KINDS] = {"truth", "camera", "bounce", "shadow",
						       "visible"};

/* ---- One measurement ---------------------------------------------------- */

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
	(void)st, (void)flag, (void)ftw;
	return remove(path);
}

/* A folder of our own under $TMPDIR, for the run's output and the
 * scaling points' reports; removed whole at the end. */
bool bench_make_scratch(char *out, size_t size)
{
	const char *tmp = getenv("TMPDIR");
	snprintf(out, size, "%s/sdgc-bench-XXXXXX", tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(out)) {
		fprintf(stderr, "sdgc-bench: %s: %s\n", out, strerror(errno));
		return false; /* CLI_IOERR, to the caller */
	}
	return true;
}

void bench_remove_scratch(const char *path)
{
	nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* One run() of the scene into `scratch`/out, with its figures in `stats`:
 * the full pipeline, or with `trace_only` the trace-only pass. Returns
 * run()'s status, which is also the program's when the run fails. */
static int measure(const struct bench_options *o, const char *scratch, bool trace_only,
		   struct run_stats *stats)
{
	char output[1100];
	snprintf(output, sizeof output, "%s/out", scratch);
	struct run_options ro = {
		.scene_path = o->scene,
		.output = output,
		.frames = o->frames,
		.shard = {0, 1},
		.seed = o->seed,
		.threads = o->threads,
		.writers = o->writers,
		.force = true,
		.sets = o->sets,
		.set_count = o->set_count,
		.trace_only = trace_only,
		.stats = stats,
	};
	int status = run(&ro, NULL);
	if (status != RUN_OK)
		fprintf(stderr, "sdgc-bench: the %s run failed with status %d\n",
			trace_only ? "trace-only" : "full", status);
	return status;
}

/* ---- The machine -------------------------------------------------------- */

/* The CPU's model name, as lscpu prints it (from /proc/cpuinfo). */
static void cpu_model(char *out, size_t size)
{
	snprintf(out, size, "unknown");
	FILE *f = fopen("/proc/cpuinfo", "r");
	if (!f)
		return;
	char line[512];
	while (fgets(line, sizeof line, f)) {
		char *colon = strchr(line, ':');
		if (strncmp(line, "model name", 10) == 0 && colon) {
			snprintf(out, size, "%s", colon + 2);
			out[strcspn(out, "\n")] = '\0';
			break;
		}
	}
	fclose(f);
}

/* Seconds from this process's creation to now: when called first thing
 * in main, what loading the program and its libraries cost (their static
 * constructors included). /proc/self/stat counts in clock ticks, so this
 * is good to about 10 ms. */
static double process_age_s(void)
{
	FILE *f = fopen("/proc/self/stat", "r");
	char text[1024];
	size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
	if (f)
		fclose(f);
	text[n] = '\0';
	char *p = strrchr(text, ')'); /* after the command name, which may hold spaces */
	unsigned long long start_ticks = 0;
	for (int field = 2; p && field < 22; field++)
		p = strchr(p + 1, ' ');
	if (!p || sscanf(p, " %llu", &start_ticks) != 1)
		return 0;
	struct timespec now;
	clock_gettime(CLOCK_BOOTTIME, &now);
	double age = (double)now.tv_sec + 1e-9 * (double)now.tv_nsec -
		     (double)start_ticks / (double)sysconf(_SC_CLK_TCK);
	return age > 0 ? age : 0;
}

/* The machine, with its load average: `load` as it was before the runs
 * (NULL: now). A run's own threads raise the load it ends with. */
json_t *bench_machine_json(const double *load_before)
{
	char model[256], date[32];
	cpu_model(model, sizeof model);
	double load[3] = {0, 0, 0};
	if (load_before)
		memcpy(load, load_before, sizeof load);
	else
		getloadavg(load, 3);
	time_t t = time(NULL);
	strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", gmtime(&t));
	return json_pack("{s:s, s:I, s:[f,f,f], s:s}", "cpu", model, "cores",
			 (json_int_t)sysconf(_SC_NPROCESSORS_ONLN), "load_average", load[0], load[1],
			 load[2], "date", date);
}

/* ---- The report as JSON ------------------------------------------------- */

static double per(double total, int64_t n)
{
	return n > 0 ? total / (double)n : 0;
}

/* Each stage's ms per frame; "total" is the frame loop's wall time (the
 * writers' drain at the end included) and "other" what of it no stage of
 * the renderer's accounts for. */
static json_t *stages_json(const struct run_stats *s)
{
	json_t *ms = json_object();
	double renderer = 0;
	for (size_t i = 0; i < STAGE_COUNT; i++) {
		double seconds = stages[i].seconds(s);
		json_object_set_new(ms, stages[i].key, json_real(1e3 * per(seconds, s->frames)));
		renderer += stages[i].writers ? 0 : seconds;
	}
	json_t *split = json_object();
	for (int i = 0; i < RENDER_PATH_STAGES; i++)
		json_object_set_new(split, path_stages[i].key,
				    json_real(1e3 * per(s->render.path_stage_s[i], s->frames)));
	json_object_set_new(ms, "paths_split", split);
	double other = s->loop_s - renderer;
	json_object_set_new(ms, "other", json_real(1e3 * per(other > 0 ? other : 0, s->frames)));
	json_object_set_new(ms, "total", json_real(1e3 * per(s->loop_s, s->frames)));
	return ms;
}

static json_t *rays_json(const struct run_stats *s, bool per_second)
{
	json_t *rays = json_object();
	double total = 0;
	for (int k = 0; k < RENDER_RAY_KINDS; k++) {
		double n = (double)s->render.rays[k];
		total += n;
		json_object_set_new(rays, ray_keys[k],
				    json_real(per_second ? (s->loop_s > 0 ? n / s->loop_s : 0)
							 : per(n, s->frames)));
	}
	json_object_set_new(rays, "total", json_real(per_second ? (s->loop_s > 0 ? total / s->loop_s : 0)
								: per(total, s->frames)));
	return rays;
}

/* Trace-only time per frame over the full run's time per frame. */
static double efficiency(const struct run_stats *full, const struct run_stats *trace)
{
	double full_frame = per(full->loop_s, full->frames);
	return full_frame > 0 ? per(trace->render.trace_only_s, trace->frames) / full_frame : 0;
}

static json_t *report_json(const struct bench_options *o, const struct run_stats *s,
			   const struct run_stats *trace, double process_start_s, const double *load)
{
	json_t *sets = json_array();
	for (int i = 0; i < o->set_count; i++)
		json_array_append_new(sets, json_string(o->sets[i]));
	json_t *rays_s = rays_json(s, true);
	double mrays = json_real_value(json_object_get(rays_s, "total")) / 1e6;
	json_t *r = json_pack(
		"{s:i, s:s, s:o, s:s, s:o, s:i, s:i, s:[i,i], s:i, s:I, s:f, s:f, s:f, s:f, s:f, s:f, "
		"s:f, s:f, s:o, s:o, s:o, s:f, s:f}",
		"sdgc_bench", 1, "version", SDGC_VERSION, "machine", bench_machine_json(load), "scene", o->scene,
		"sets", sets, "threads", o->threads > 0 ? o->threads : (int)sysconf(_SC_NPROCESSORS_ONLN),
		"writers", s->writers, "resolution", s->width,
		s->height, "subframes", s->subframes, "frames", (json_int_t)s->frames, "wall_s",
		s->wall_s, "loop_s", s->loop_s, "startup_s", s->startup_s, "first_frame_s",
		s->first_frame_s, "compile_s", s->compile_s, "assets_s", s->assets_s,
		"process_start_s", process_start_s, "frames_per_s",
		s->loop_s > 0 ? (double)s->frames / s->loop_s : 0.0, "ms_per_frame", stages_json(s),
		"rays_per_frame", rays_json(s, false), "rays_per_s", rays_s, "mrays_per_s", mrays,
		"peak_rss_mib", (double)s->peak_rss_bytes / 1048576.0);
	if (trace)
		json_object_set_new(r, "trace_only",
				    json_pack("{s:I, s:f, s:f, s:f}", "frames", (json_int_t)trace->frames,
					      "ms_per_frame", 1e3 * per(trace->render.trace_only_s, trace->frames),
					      "pass_ms_per_frame", 1e3 * per(trace->loop_s, trace->frames),
					      "efficiency", efficiency(s, trace)));
	return r;
}

bool bench_write_json(const char *path, json_t *json)
{
	int flags = JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(6);
	if (strcmp(path, "-") == 0) {
		bool ok = json_dumpf(json, stdout, flags) == 0 && fputc('\n', stdout) != EOF;
		return fflush(stdout) == 0 && ok;
	}
	if (json_dump_file(json, path, flags) != 0) {
		fprintf(stderr, "sdgc-bench: %s: cannot write the report\n", path);
		return false;
	}
	return true;
}

/* ---- The report as a table ---------------------------------------------- */

static void print_table(FILE *out, const struct bench_options *o, const json_t *r)
{
	const json_t *m = json_object_get(r, "machine"), *ms = json_object_get(r, "ms_per_frame");
	const json_t *rays = json_object_get(r, "rays_per_s"), *load = json_object_get(m, "load_average");
	json_int_t subframes = json_integer_value(json_object_get(r, "subframes"));
	json_int_t frames = json_integer_value(json_object_get(r, "frames"));
	json_int_t cores = json_integer_value(json_object_get(m, "cores"));
	fprintf(out, "%s: %" JSON_INTEGER_FORMAT "x%" JSON_INTEGER_FORMAT ", %" JSON_INTEGER_FORMAT
		" %s, %" JSON_INTEGER_FORMAT " %s, -j %d\n",
		o->scene, json_integer_value(json_array_get(json_object_get(r, "resolution"), 0)),
		json_integer_value(json_array_get(json_object_get(r, "resolution"), 1)),
		subframes, cli_plural(subframes, "subframe", "subframes"), frames,
		cli_plural(frames, "frame", "frames"), (int)json_integer_value(json_object_get(r, "threads")));
	fprintf(out, "%s, %" JSON_INTEGER_FORMAT " %s, load average %.2f before the run\n\n",
		json_string_value(json_object_get(m, "cpu")), cores, cli_plural(cores, "core", "cores"),
		json_real_value(json_array_get(load, 0)));
	fprintf(out, "%-28s %10.3f\n", "frames/s", json_real_value(json_object_get(r, "frames_per_s")));
	fprintf(out, "%-28s %10.1f ms  (compile %.1f, assets %.1f)\n", "start-up, scene to frame 0",
		1e3 * json_real_value(json_object_get(r, "startup_s")),
		1e3 * json_real_value(json_object_get(r, "compile_s")),
		1e3 * json_real_value(json_object_get(r, "assets_s")));
	fprintf(out, "%-28s %10.1f ms\n", "time per frame", json_real_value(json_object_get(ms, "total")));
	for (size_t i = 0; i < STAGE_COUNT; i++) {
		if (stages[i].writers && !stages[i - 1].writers)
			fprintf(out, "  %-26s %10.1f ms\n  beside it, the writer threads (%" JSON_INTEGER_FORMAT
				", summed):\n", "other (drain, scheduling)",
				json_real_value(json_object_get(ms, "other")),
				json_integer_value(json_object_get(r, "writers")));
		fprintf(out, "  %-26s %10.1f ms\n", stages[i].label,
			json_real_value(json_object_get(ms, stages[i].key)));
		const json_t *split = json_object_get(ms, "paths_split");
		for (int k = 0; strcmp(stages[i].key, "paths") == 0 && split && k < RENDER_PATH_STAGES; k++)
			fprintf(out, "    %-24s %10.1f ms\n", path_stages[k].label,
				json_real_value(json_object_get(split, path_stages[k].key)));
	}
	fprintf(out, "rays/s\n");
	for (int k = 0; k < RENDER_RAY_KINDS; k++)
		fprintf(out, "  %-26s %10.3g\n", ray_keys[k], json_real_value(json_object_get(rays, ray_keys[k])));
	fprintf(out, "%-28s %10.2f\n", "Mrays/s, all kinds", json_real_value(json_object_get(r, "mrays_per_s")));
	fprintf(out, "%-28s %10.1f MiB\n", "peak memory (RSS)", json_real_value(json_object_get(r, "peak_rss_mib")));
	const json_t *t = json_object_get(r, "trace_only");
	if (t) {
		double ms_t = json_real_value(json_object_get(t, "ms_per_frame"));
		fprintf(out, "%-28s %10.1f ms per frame%s\n", "trace-only", ms_t,
			ms_t > 0 ? "" : "  (not measured by this renderer yet)");
		fprintf(out, "%-28s %10.3f  (trace-only time / full time)\n", "efficiency",
			json_real_value(json_object_get(t, "efficiency")));
	}
}

/* ---- --compare ---------------------------------------------------------- */

/* Every number of `a`, by its dotted path, beside the same one of `b`. */
static void compare_values(const char *prefix, const json_t *a, const json_t *b)
{
	const char *key;
	const json_t *va;
	json_object_foreach((json_t *)a, key, va) {
		char path[256];
		snprintf(path, sizeof path, "%s%s%s", prefix, *prefix ? "." : "", key);
		const json_t *vb = json_object_get(b, key);
		if (json_is_object(va) && strcmp(key, "machine") != 0) {
			compare_values(path, va, vb);
		} else if (json_is_number(va) && json_is_number(vb)) {
			double x = json_number_value(va), y = json_number_value(vb);
			if (x != 0)
				printf("%-34s %12.4g %12.4g %8.3f\n", path, x, y, y / x);
			else
				printf("%-34s %12.4g %12.4g %8s\n", path, x, y, "-");
		}
	}
}

/* A report for --compare; NULL with the error printed and *status set:
 * CLI_NOINPUT when the file cannot be read, CLI_DATAERR when it is no JSON. */
static json_t *load_report(const char *path, int *status)
{
	json_error_t error;
	json_t *report = json_load_file(path, 0, &error);
	if (report)
		return report;
	if (access(path, R_OK) != 0) {
		fprintf(stderr, "sdgc-bench: %s: %s\n", path, strerror(errno));
		*status = CLI_NOINPUT;
	} else {
		fprintf(stderr, "sdgc-bench: %s:%d: %s\n", path, error.line, error.text);
		*status = CLI_DATAERR;
	}
	return NULL;
}

static int compare(const char *a_path, const char *b_path)
{
	int status = CLI_OK;
	json_t *a = load_report(a_path, &status), *b = a ? load_report(b_path, &status) : NULL;
	if (!a || !b) {
		json_decref(a);
		return status;
	}
	printf("%-34s %12s %12s %8s\n", "", "A", "B", "B/A");
	compare_values("", a, b);
	json_decref(a);
	json_decref(b);
	return fflush(stdout) == 0 ? CLI_OK : CLI_IOERR;
}

/* ---- The command line --------------------------------------------------- */

static bool parse_count(const char *text, long long min, long long max, long long *out)
{
	char *end;
	errno = 0;
	long long v = strtoll(text, &end, 10);
	if (errno || end == text || *end || v < min || v > max)
		return false;
	*out = v;
	return true;
}

/* The office example, which the benchmark renders when given no scene.
 * An installed sdgc-bench reads the installed copy, under the datadir of
 * its prefix (SDGC_DATADIR); one that runs from the build tree reads the
 * source tree's (SDGC_SOURCE_ROOT). Which it is, the program's own
 * path tells: an installed one sits in SDGC_BINDIR, or in a staged copy
 * of it (meson install --destdir STAGE puts it in STAGE/SDGC_BINDIR, its
 * data in STAGE/SDGC_DATADIR), and the part of its path before SDGC_BINDIR
 * is the stage. NULL, with the path named, when the file is missing. */
static const char *office_example(char *out, size_t size)
{
	static const char tail[] = "/examples/office/scene.yaml";
	char self[4096];
	ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
	self[n > 0 ? n : 0] = '\0';
	char *slash = strrchr(self, '/');
	size_t stage = 0, bindir = strlen(SDGC_BINDIR);
	bool installed = false;
	if (slash) {
		*slash = '\0'; /* the program's folder */
		size_t dir = strlen(self);
		installed = dir >= bindir && strcmp(self + dir - bindir, SDGC_BINDIR) == 0;
		stage = installed ? dir - bindir : 0;
	}
	if (installed)
		snprintf(out, size, "%.*s%s%s", (int)stage, self, SDGC_DATADIR, tail);
	else if (access("examples/office/scene.yaml", R_OK) == 0)
		snprintf(out, size, "examples/office/scene.yaml"); /* in the source tree: said short */
	else
		snprintf(out, size, "%s%s", SDGC_SOURCE_ROOT, tail);
	if (access(out, R_OK) == 0)
		return out;
	fprintf(stderr, "sdgc-bench: %s: %s (give a scene, or install sdgc's examples)\n", out,
		strerror(errno));
	return NULL;
}

/* The plain benchmark: one full run, and a trace-only one if asked. */
static int bench(const struct bench_options *o, double process_start_s)
{
	char scratch[1024];
	struct run_stats full = {0}, trace = {0};
	double load[3] = {0, 0, 0};
	getloadavg(load, 3);
	if (!bench_make_scratch(scratch, sizeof scratch))
		return CLI_IOERR;
	int status = measure(o, scratch, false, &full);
	if (status == RUN_OK && o->trace_only)
		status = measure(o, scratch, true, &trace);
	bench_remove_scratch(scratch);
	if (status != RUN_OK)
		return status;
	json_t *report = report_json(o, &full, o->trace_only ? &trace : NULL, process_start_s, load);
	bool json_to_stdout = o->json_path && strcmp(o->json_path, "-") == 0;
	print_table(json_to_stdout ? stderr : stdout, o, report);
	bool ok = !o->json_path || bench_write_json(o->json_path, report);
	json_decref(report);
	return ok && fflush(stdout) == 0 ? CLI_OK : CLI_IOERR;
}

int main(int argc, char **argv)
{
	double process_start_s = process_age_s();
	enum { OPT_WRITERS = 256, OPT_SEED, OPT_SET, OPT_JSON, OPT_TRACE_ONLY, OPT_SCALING, OPT_REPEAT,
	       OPT_COMPARE, OPT_QUALITY, OPT_QUALITY_POINT, OPT_QUALITY_SIZE, OPT_REFERENCE_SUBFRAMES };
	static const struct option long_options[] = {
		{"frames", required_argument, NULL, 'n'},
		{"threads", required_argument, NULL, 'j'},
		{"writers", required_argument, NULL, OPT_WRITERS},
		{"seed", required_argument, NULL, OPT_SEED},
		{"set", required_argument, NULL, OPT_SET},
		{"json", required_argument, NULL, OPT_JSON},
		{"trace-only", no_argument, NULL, OPT_TRACE_ONLY},
		{"scaling", no_argument, NULL, OPT_SCALING},
		{"repeat", required_argument, NULL, OPT_REPEAT},
		{"compare", no_argument, NULL, OPT_COMPARE},
		{"quality", no_argument, NULL, OPT_QUALITY},
		{"quality-point", required_argument, NULL, OPT_QUALITY_POINT},
		{"quality-size", required_argument, NULL, OPT_QUALITY_SIZE},
		{"reference-subframes", required_argument, NULL, OPT_REFERENCE_SUBFRAMES},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{0},
	};
	struct bench_options o = {.frames = 5, .repeat = 3, .quality_size = 128,
				  .reference_subframes = 2048};
	bool comparing = false;
	long long v;
	int c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":n:j:h", long_options, NULL)) != -1) {
		switch (c) {
		case 'n':
			if (!parse_count(optarg, 1, 1000000, &v))
				return cli_usage_error("sdgc-bench", "-n expects a positive number of frames, not '%s'", optarg);
			o.frames = v;
			o.frames_given = true;
			break;
		case 'j':
			if (!parse_count(optarg, 0, 4096, &v))
				return cli_usage_error("sdgc-bench", "-j expects a number of threads, not '%s'", optarg);
			o.threads = (int)v;
			break;
		case OPT_WRITERS:
			if (!parse_count(optarg, 1, 64, &v))
				return cli_usage_error("sdgc-bench", "--writers expects 1 to 64, not '%s'", optarg);
			o.writers = (int)v;
			break;
		case OPT_SEED:
			if (!parse_count(optarg, 0, INT64_MAX, &v))
				return cli_usage_error("sdgc-bench", "--seed expects a number >= 0, not '%s'", optarg);
			o.seed = (uint64_t)v;
			break;
		case OPT_SET:
			if (o.set_count == MAX_SETS)
				return cli_usage_error("sdgc-bench", "at most 64 --set, not more ('%s')", optarg);
			o.sets[o.set_count++] = optarg;
			break;
		case OPT_JSON: o.json_path = optarg; break;
		case OPT_TRACE_ONLY: o.trace_only = true; break;
		case OPT_SCALING: o.scaling = true; break;
		case OPT_REPEAT:
			if (!parse_count(optarg, 1, 100, &v))
				return cli_usage_error("sdgc-bench", "--repeat expects 1 to 100, not '%s'", optarg);
			o.repeat = (int)v;
			break;
		case OPT_COMPARE: comparing = true; break;
		case OPT_QUALITY: o.quality = true; break;
		case OPT_QUALITY_POINT:
			if (o.point_count == MAX_SETS)
				return cli_usage_error("sdgc-bench", "at most 64 --quality-point, not more ('%s')", optarg);
			o.points[o.point_count++] = optarg;
			break;
		case OPT_QUALITY_SIZE:
			if (!parse_count(optarg, 16, 4096, &v))
				return cli_usage_error("sdgc-bench", "--quality-size expects 16 to 4096, not '%s'", optarg);
			o.quality_size = (int)v;
			break;
		case OPT_REFERENCE_SUBFRAMES:
			if (!parse_count(optarg, 64, 65536, &v))
				return cli_usage_error("sdgc-bench", "--reference-subframes expects 64 to 65536, not '%s'", optarg);
			o.reference_subframes = (int)v;
			break;
		case CLI_OPT_VERSION: return cli_print_version("sdgc-bench");
		case 'h': return cli_print_help(usage_text);
		case ':': return cli_usage_error("sdgc-bench", "option '%s' needs a value", argv[optind - 1]);
		default: return cli_usage_error("sdgc-bench", "unknown option '%s'", argv[optind - 1]);
		}
	}
	if (comparing) {
		if (argc - optind != 2)
			return cli_usage_error("sdgc-bench", "%s", "--compare needs two JSON reports");
		return compare(argv[optind], argv[optind + 1]);
	}
	if (argc - optind > 1)
		return cli_usage_error("sdgc-bench", "one scene at most, not also '%s'", argv[optind + 1]);
	char example[4096];
	if (argc - optind == 1)
		o.scene = argv[optind];
	else if (!(o.scene = office_example(example, sizeof example)))
		return CLI_NOINPUT;
	if (o.scaling) {
		if (!o.frames_given)
			o.frames = 4;
		return bench_scaling(&o);
	}
	if (o.quality) {
		if (!o.frames_given)
			o.frames = 2;
		return bench_quality(&o);
	}
	return bench(&o, process_start_s);
}
