/* bench_scaling.c: sdgc-bench --scaling, how a frame's time grows.
 *
 * Each point is this same program run as a child, with its own start-up
 * and peak memory, and its report read back from JSON: pixels, subframes,
 * threads, start-up, memory and the encoding-bound case, each checked
 * against its target (sdgc-bench(1) lists them). */
#include "bench.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

/* ---- --scaling ---------------------------------------------------------- */

/* One point of the scaling report: this same program, run as a child with
 * its own start-up and peak memory, its report read back from JSON. */
struct point {
	const char *name;
	int size, subframes, threads; /* threads -1: the user's -j */
	int frames_times;             /* -n times this */
	bool png;                     /* the encoding-bound case: PNG colour */
	json_t *report;
	int status;                   /* the child's exit status when it failed */
};

/* The command line of a point's child: this program, with the user's
 * options and the point's own --set after them (the last one wins). */
struct point_command {
	char n[32], j[32], w[32], res[64], sub[64];
	const char *argv[2 * MAX_SETS + 24];
};

static void point_command(const struct bench_options *o, const struct point *p, const char *self,
			  const char *json_path, struct point_command *c)
{
	snprintf(c->n, sizeof c->n, "%" PRId64, o->frames * p->frames_times);
	snprintf(c->j, sizeof c->j, "%d", p->threads >= 0 ? p->threads : o->threads);
	snprintf(c->w, sizeof c->w, "%d", o->writers);
	snprintf(c->res, sizeof c->res, "render.resolution=[%d,%d]", p->size, p->size);
	snprintf(c->sub, sizeof c->sub, "render.subframes=%d", p->subframes);
	int argc = 0;
	const char **argv = c->argv;
	argv[argc++] = self;
	argv[argc++] = "-n", argv[argc++] = c->n;
	argv[argc++] = "-j", argv[argc++] = c->j;
	if (o->writers > 0)
		argv[argc++] = "--writers", argv[argc++] = c->w;
	argv[argc++] = "--json", argv[argc++] = json_path;
	for (int i = 0; i < o->set_count; i++)
		argv[argc++] = "--set", argv[argc++] = o->sets[i];
	argv[argc++] = "--set", argv[argc++] = c->res;
	argv[argc++] = "--set", argv[argc++] = c->sub;
	if (p->png)
		argv[argc++] = "--set", argv[argc++] = "output.rgb=png";
	argv[argc++] = o->scene;
	argv[argc] = NULL;
}

/* Run the point once as a child, its standard error in a log beside its
 * report, and read the report back. */
static bool run_point_once(const struct bench_options *o, const char *scratch, struct point *p)
{
	char self[1024], json_path[1100], log_path[1100];
	ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
	if (len < 0)
		return false;
	self[len] = '\0';
	snprintf(json_path, sizeof json_path, "%s/%s.json", scratch, p->name);
	snprintf(log_path, sizeof log_path, "%s/%s.log", scratch, p->name);
	struct point_command c;
	point_command(o, p, self, json_path, &c);

	fflush(NULL);
	pid_t pid = fork();
	if (pid == 0) {
		int log = open(log_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		int null = open("/dev/null", O_WRONLY);
		dup2(null, STDOUT_FILENO);
		dup2(log, STDERR_FILENO);
		execv(self, (char *const *)c.argv);
		_exit(127);
	}
	int wstatus;
	if (pid < 0 || waitpid(pid, &wstatus, 0) != pid || !WIFEXITED(wstatus) ||
	    WEXITSTATUS(wstatus) != 0) {
		p->status = pid > 0 && WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : CLI_FAILED;
		fprintf(stderr, "sdgc-bench: scaling point %s failed with status %d; its log is %s\n", p->name,
			p->status, log_path);
		return false;
	}
	json_error_t error;
	p->report = json_load_file(json_path, 0, &error);
	if (!p->report)
		p->status = CLI_DATAERR;
	return p->report != NULL;
}

static double number(const json_t *report, const char *key, const char *sub)
{
	const json_t *v = json_object_get(report, key);
	return json_number_value(sub ? json_object_get(v, sub) : v);
}

/* A time per frame of a point, in ms. */
static double frame_ms(const struct point *p)
{
	return number(p->report, "ms_per_frame", "total");
}

/* One line of the report, and one entry of its JSON. */
static void check(json_t *checks, const char *what, double value, const char *unit,
		  const char *target, bool pass)
{
	printf("  %-44s %10.3f %-4s %-22s %s\n", what, value, unit, target, pass ? "PASS" : "FAIL");
	json_array_append_new(checks, json_pack("{s:s, s:f, s:s, s:s, s:b}", "check", what, "value",
						value, "unit", unit, "target", target, "pass", pass));
}

static void print_point(const struct point *p)
{
	double frames = number(p->report, "frames", NULL);
	printf("  %-10s %4dx%-4d %3d subframes  -j %-2.0f  %5.0f %-6s  %9.1f ms/frame  %7.1f MiB\n",
	       p->name, p->size, p->size, p->subframes, number(p->report, "threads", NULL), frames,
	       cli_plural((int64_t)frames, "frame", "frames"), frame_ms(p),
	       number(p->report, "peak_rss_mib", NULL));
}

/* Run a point once more and keep the faster of this run and the best so
 * far: on a shared machine the other jobs only ever add time. */
static bool run_point_again(const struct bench_options *o, const char *scratch, struct point *p)
{
	json_t *best = p->report;
	p->report = NULL;
	if (!run_point_once(o, scratch, p)) {
		json_decref(best);
		return false;
	}
	if (best && number(best, "ms_per_frame", "total") <= frame_ms(p)) {
		json_decref(p->report);
		p->report = best;
	} else {
		json_decref(best);
	}
	return true;
}

/* The points of the scaling report, in the order they run. */
enum {
	PIXELS1, PIXELS2, PIXELS3,     /* 128, 256, 512 pixels square, 5 subframes */
	SUBFRAMES2, SUBFRAMES3, SUBFRAMES4, /* 256 square, 10, 25, 50 subframes */
	THREADS1, THREADS2,            /* 256 square, 10 subframes, -j 1 and -j 2 */
	MEMORY1, MEMORY10,             /* 128 square, -n A and -n 10A */
	ENCODING,
	POINT_COUNT
};

/* Subframes: the ground truth and the encoding are once a frame, so time
 * is a fixed cost plus one per subframe, t = a + b s. The least-squares
 * line through the points at 5, 10, 25 and 50 subframes, and how far the
 * worst point is from it, as a share of its time. (A line through all
 * four is what "linear" asks; the slopes between neighbouring points are
 * differences of noisy times, which on a shared machine moved by more
 * than the 10% they were held to, either way, from run to run.) */
static double subframes_fit(const struct point *pt, double *a, double *b)
{
	const struct point *at[] = {&pt[PIXELS2], &pt[SUBFRAMES2], &pt[SUBFRAMES3], &pt[SUBFRAMES4]};
	enum { N = sizeof at / sizeof at[0] };
	double ms = 0, mt = 0;
	for (int i = 0; i < N; i++)
		ms += at[i]->subframes / (double)N, mt += frame_ms(at[i]) / N;
	double cov = 0, var = 0;
	for (int i = 0; i < N; i++) {
		cov += (at[i]->subframes - ms) * (frame_ms(at[i]) - mt);
		var += (at[i]->subframes - ms) * (at[i]->subframes - ms);
	}
	*b = cov / var, *a = mt - *b * ms;
	double worst = 0;
	for (int i = 0; i < N; i++) {
		double t = frame_ms(at[i]);
		worst = fmax(worst, fabs(t - (*a + *b * at[i]->subframes)) / t);
	}
	return worst;
}

/* The targets, each against its measurement. */
static void scaling_checks(struct point *pt, json_t *checks)
{
	/* Pixels: every other cost is per pixel too, so time is proportional. */
	double x1 = frame_ms(&pt[PIXELS2]) / frame_ms(&pt[PIXELS1]);
	double x2 = frame_ms(&pt[PIXELS3]) / frame_ms(&pt[PIXELS2]);
	check(checks, "pixels x4 (128->256): time x", x1, "", "4 within 10%", fabs(x1 / 4 - 1) <= 0.10);
	check(checks, "pixels x4 (256->512): time x", x2, "", "4 within 10%", fabs(x2 / 4 - 1) <= 0.10);
	double a, b, worst = subframes_fit(pt, &a, &b);
	check(checks, "subframes 5-50: worst point off a line", 100 * worst, "%", "< 10%", worst < 0.10);
	printf("  %-44s %10.1f ms   (fixed %.1f ms a frame)\n", "  (cost of one subframe at 256x256)",
	       b, a);
	double speedup = frame_ms(&pt[THREADS1]) / frame_ms(&pt[THREADS2]);
	check(checks, "threads: -j 1 time / -j 2 time", speedup, "x", ">= 1.85", speedup >= 1.85);
	double startup = 1e3 * number(pt[PIXELS3].report, "startup_s", NULL);
	check(checks, "start-up, scene file to frame 0 (512x512)", startup, "ms", "< 100", startup < 100);
	printf("  %-44s compile %.1f ms, assets %.1f ms; before main, loading the program: %.0f ms\n",
	       "  (of which)", 1e3 * number(pt[PIXELS3].report, "compile_s", NULL),
	       1e3 * number(pt[PIXELS3].report, "assets_s", NULL),
	       1e3 * number(pt[PIXELS3].report, "process_start_s", NULL));
	double memory = number(pt[MEMORY10].report, "peak_rss_mib", NULL) /
			number(pt[MEMORY1].report, "peak_rss_mib", NULL);
	check(checks, "peak memory, -n 10A / -n A", memory, "", "1 within 5%", fabs(memory - 1) <= 0.05);
	const json_t *e = pt[ENCODING].report;
	double wait = number(e, "wall_s", NULL) > 0
			      ? 100 * number(e, "ms_per_frame", "slot_wait") * number(e, "frames", NULL) /
					1e3 / number(e, "wall_s", NULL)
			      : 0;
	check(checks, "encoding-bound (1 subframe, PNG): slot wait", wait, "%", "< 10% of wall", wait < 10);
}

int bench_scaling(const struct bench_options *o)
{
	struct point pt[POINT_COUNT] = {
		/* The three sizes render the same number of pixels, so the
		 * small one's time is as long, and as steady, as the others'. */
		[PIXELS1] = {"pixels1", 128, 5, -1, 16, false, NULL, 0},
		[PIXELS2] = {"pixels2", 256, 5, -1, 4, false, NULL, 0}, /* also subframes 5 */
		[PIXELS3] = {"pixels3", 512, 5, -1, 1, false, NULL, 0},
		[SUBFRAMES2] = {"subframes2", 256, 10, -1, 1, false, NULL, 0},
		[SUBFRAMES3] = {"subframes3", 256, 25, -1, 1, false, NULL, 0},
		[SUBFRAMES4] = {"subframes4", 256, 50, -1, 1, false, NULL, 0},
		[THREADS1] = {"threads1", 256, 10, 1, 1, false, NULL, 0},
		[THREADS2] = {"threads2", 256, 10, 2, 1, false, NULL, 0},
		[MEMORY1] = {"memory1", 128, 5, -1, 1, false, NULL, 0},
		[MEMORY10] = {"memory10", 128, 5, -1, 10, false, NULL, 0},
		[ENCODING] = {"encoding", 512, 1, -1, 10, true, NULL, 0},
	};
	size_t count = POINT_COUNT;
	char scratch[1024];
	if (!bench_make_scratch(scratch, sizeof scratch))
		return CLI_IOERR;
	double load[3] = {0, 0, 0};
	getloadavg(load, 3);
	printf("scaling report: %s, -n %" PRId64 " a point (x16 pixels1, x4 pixels2, x10 memory10\n"
	       "and encoding), the fastest of %d %s over the points; load average %.2f on %ld\n"
	       "cores at the start\n", o->scene, o->frames,
	       o->repeat, cli_plural(o->repeat, "round", "rounds"), load[0], sysconf(_SC_NPROCESSORS_ONLN));
	/* --repeat rounds over all the points, rather than all of one point's
	 * runs in a row: a point and the one it is compared with (-j 1 and -j
	 * 2, 5 and 10 subframes) then meet the same spells of load. */
	bool ok = true;
	int status = CLI_OK;
	for (int round = 0; round < o->repeat && ok; round++)
		for (size_t i = 0; i < count && ok; i++)
			if (!(ok = run_point_again(o, scratch, &pt[i])))
				status = pt[i].status;
	for (size_t i = 0; i < count && ok; i++)
		print_point(&pt[i]);
	json_t *checks = json_array(), *points = json_object();
	if (ok) {
		printf("\n");
		scaling_checks(pt, checks);
	}
	for (size_t i = 0; i < count; i++)
		if (pt[i].report)
			json_object_set_new(points, pt[i].name, pt[i].report);
	json_t *report = json_pack("{s:i, s:s, s:o, s:o, s:o}", "sdgc_bench_scaling", 1, "version",
				   SDGC_VERSION, "machine", bench_machine_json(load), "points", points, "checks", checks);
	if (ok && o->json_path && !bench_write_json(o->json_path, report))
		status = CLI_IOERR;
	json_decref(report);
	if (status == CLI_OK)
		bench_remove_scratch(scratch);
	return status;
}
