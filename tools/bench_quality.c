/* bench_quality.c: sdgc-bench --quality, the time a sampler takes to reach
 * a picture quality.
 *
 * A faster frame is no gain if it is noisier, so the quality report judges
 * a sampler by its error against a converged picture. A few office frames
 * at reduced resolution are rendered at each point of a curve (1 to 64
 * fixed subframes, and any other settings given with --quality-point), and
 * each point's colour is compared with a converged reference of the same
 * frames: the RMSE of the linear colour, clipped to [0, 1] as the PNG
 * shows it, over every channel of every pixel of every frame. Its cost is
 * given as path-tracing time per frame (the fastest of --repeat runs: on a
 * shared machine other jobs only ever add time) and as camera rays per
 * pixel, a count no load moves. Each point's time is then set against the
 * fixed-subframe curve's at the same RMSE (power law between the two
 * neighbouring points), which says how much faster it reaches the same
 * quality; the fixed curve's own time to the RMSE of 25 subframes is the
 * baseline.
 *
 * The reference (2048 subframes by default) takes minutes, so it is
 * rendered once and kept in a cache folder outside the repository,
 * $XDG_CACHE_HOME/sdgc-bench (or ~/.cache/sdgc-bench), under a key of
 * everything that could change it: this program's own bytes (the renderer
 * is linked in, so a rebuild is a new key and a stale reference is never
 * used), the scene's hash and those of the inputs it reads (from the run's
 * dataset.json), the settings, the seed, the frames and the reference's
 * subframes. Its first subframes are the points' own samples, which
 * correlates them with it by their share of it (25 of 2048 is 1.2%). */
#include <errno.h>
#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bench.h"
#include "cli.h"
#include "content_hash.h"
#include "image_io.h"
#include "run.h"

/* The fixed-subframe curve, and the point whose RMSE is the target. */
static const int fixed_subframes[] = {1, 2, 4, 8, 16, 25, 32, 64};
#define FIXED_COUNT (int)(sizeof fixed_subframes / sizeof fixed_subframes[0])
#define TARGET_SUBFRAMES 25

/* What every run of the report sets before the user's own --set: the
 * reduced resolution, and linear colour only. */
static const char *const quality_sets[] = {"output.write=[rgb]", "output.rgb=exr"};
#define QUALITY_SET_COUNT (int)(sizeof quality_sets / sizeof quality_sets[0])

struct point {
	char label[256];
	char set[256]; /* the point's own --set */
	double paths_ms;      /* path tracing per frame, the fastest run */
	double rays_per_pixel; /* camera rays per pixel: the mean subframes */
	double rmse;
	double fixed_ms;   /* the fixed curve's time at this RMSE            */
	double fixed_rays; /* and its camera rays per pixel: its subframes   */
};

/* One run of the report's frames with the point's setting (NULL: none)
 * and `extra` --set strings, into scratch/out; the colour is read back
 * into *rgb (frames x pixels x 3 floats, malloc'd). */
static int render_frames(const struct bench_options *o, const char *scratch, const char *point_set,
			 struct run_stats *stats, float **rgb, int *pixels)
{
	const char *sets[MAX_SETS + QUALITY_SET_COUNT + 2];
	int n = 0;
	char resolution[64];
	snprintf(resolution, sizeof resolution, "render.resolution=[%d,%d]", o->quality_size,
		 o->quality_size);
	sets[n++] = resolution;
	for (int i = 0; i < QUALITY_SET_COUNT; i++)
		sets[n++] = quality_sets[i];
	for (int i = 0; i < o->set_count; i++)
		sets[n++] = o->sets[i];
	if (point_set)
		sets[n++] = point_set;
	char output[1100];
	snprintf(output, sizeof output, "%s/out", scratch);
	*stats = (struct run_stats){0};
	struct run_options ro = {
		.scene_path = o->scene, .output = output, .frames = o->frames, .shard = {0, 1},
		.seed = o->seed, .threads = o->threads, .writers = o->writers, .force = true,
		.sets = sets, .set_count = n, .stats = stats,
	};
	int status = run(&ro, NULL);
	if (status != RUN_OK) {
		fprintf(stderr, "sdgc-bench: the run with %s failed with status %d\n",
			point_set ? point_set : "the scene's settings", status);
		return status;
	}
	*pixels = o->quality_size * o->quality_size;
	*rgb = malloc(sizeof(float) * 3 * (size_t)*pixels * (size_t)o->frames);
	if (!*rgb)
		return CLI_FAILED;
	for (int64_t f = 0; f < o->frames; f++) {
		char path[1200], err[256];
		snprintf(path, sizeof path, "%s/rgb/%08" PRId64 ".exr", output, f);
		int w, h, c;
		void *px;
		if (!image_read(path, &w, &h, &c, IMAGE_F32, &px, err, sizeof err) || w * h != *pixels ||
		    c != 3) {
			fprintf(stderr, "sdgc-bench: %s: %s\n", path, *err ? err : "not the colour expected");
			free(*rgb);
			return CLI_FAILED;
		}
		memcpy(*rgb + 3 * (size_t)*pixels * (size_t)f, px, sizeof(float) * 3 * (size_t)*pixels);
		free(px);
	}
	return RUN_OK;
}

static float clip01(float v)
{
	return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* NaN to 0 */
}

static double rmse(const float *a, const float *b, size_t n)
{
	double sum = 0;
	for (size_t i = 0; i < n; i++) {
		double d = (double)clip01(a[i]) - (double)clip01(b[i]);
		sum += d * d;
	}
	return sqrt(sum / (double)n);
}

/* ---- The reference's cache ---------------------------------------------- */

static void cache_folder(char *out, size_t size)
{
	const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
	if (xdg && *xdg)
		snprintf(out, size, "%s/sdgc-bench", xdg);
	else
		snprintf(out, size, "%s/.cache/sdgc-bench", home && *home ? home : "/tmp");
}

/* The key of the reference: see the top of this file. `dataset` is a
 * point's dataset.json, for the hashes of the scene and its inputs. */
static bool reference_key(const struct bench_options *o, const char *dataset, char out[17])
{
	uint64_t exe;
	json_t *d = json_load_file(dataset, 0, NULL);
	if (!d || !content_hash_file("/proc/self/exe", &exe)) {
		json_decref(d);
		fprintf(stderr, "sdgc-bench: cannot key the reference (%s)\n", dataset);
		return false;
	}
	json_t *sets = json_array();
	for (int i = 0; i < o->set_count; i++)
		json_array_append_new(sets, json_string(o->sets[i]));
	json_t *what = json_pack("{s:I, s:O, s:O, s:o, s:I, s:I, s:i, s:i}", "exe", (json_int_t)exe,
				 "scene_hash", json_object_get(d, "scene_hash"), "inputs",
				 json_object_get(d, "inputs"), "sets", sets, "seed", (json_int_t)o->seed,
				 "frames", (json_int_t)o->frames, "size", o->quality_size, "subframes",
				 o->reference_subframes);
	char *text = what ? json_dumps(what, JSON_SORT_KEYS | JSON_COMPACT) : NULL;
	if (text)
		snprintf(out, 17, "%016" PRIx64, content_hash(text, strlen(text)));
	free(text);
	json_decref(what);
	json_decref(d);
	return text != NULL;
}

static bool make_folders(const char *path)
{
	char part[1100];
	snprintf(part, sizeof part, "%s", path);
	for (char *p = part + 1; *p; p++)
		if (*p == '/') {
			*p = '\0';
			if (mkdir(part, 0755) != 0 && errno != EEXIST)
				return false;
			*p = '/';
		}
	return mkdir(part, 0755) == 0 || errno == EEXIST;
}

/* The cached reference, or NULL when there is none of that key. */
static float *load_reference(const char *file, size_t floats)
{
	FILE *f = fopen(file, "rb");
	float *rgb = f ? malloc(sizeof(float) * floats) : NULL;
	bool ok = rgb && fread(rgb, sizeof(float), floats, f) == floats && fgetc(f) == EOF;
	if (f)
		fclose(f);
	if (ok)
		return rgb;
	free(rgb);
	return NULL;
}

/* Keep the reference under its key: written aside and renamed, so a
 * run that stops half-way leaves no half a reference. */
static void store_reference(const char *folder, const char *file, const float *rgb, size_t floats)
{
	char tmp[1200];
	snprintf(tmp, sizeof tmp, "%s.%ld.tmp", file, (long)getpid());
	FILE *f = make_folders(folder) ? fopen(tmp, "wb") : NULL;
	bool ok = f && fwrite(rgb, sizeof(float), floats, f) == floats;
	ok = f && fclose(f) == 0 && ok && rename(tmp, file) == 0;
	if (!ok) {
		remove(tmp);
		fprintf(stderr, "sdgc-bench: %s: cannot keep the reference (%s)\n", folder, strerror(errno));
	}
}

/* The reference of the report's frames, from the cache or rendered now. */
static int reference(const struct bench_options *o, const char *scratch, float **rgb, json_t *report)
{
	char dataset[1100], key[17], folder[1024], file[1100];
	snprintf(dataset, sizeof dataset, "%s/out/dataset.json", scratch);
	if (!reference_key(o, dataset, key))
		return CLI_FAILED;
	cache_folder(folder, sizeof folder);
	snprintf(file, sizeof file, "%s/%s.f32", folder, key);
	size_t floats = 3 * (size_t)o->quality_size * (size_t)o->quality_size * (size_t)o->frames;
	json_object_set_new(report, "reference",
			    json_pack("{s:i, s:s}", "subframes", o->reference_subframes, "file", file));
	if ((*rgb = load_reference(file, floats))) {
		fprintf(stderr, "sdgc-bench: the reference, from %s\n", file);
		return RUN_OK;
	}
	fprintf(stderr, "sdgc-bench: rendering the reference (%d subframes), kept in %s\n",
		o->reference_subframes, file);
	char set[64];
	snprintf(set, sizeof set, "render.subframes=%d", o->reference_subframes);
	struct run_stats stats;
	int pixels;
	int status = render_frames(o, scratch, set, &stats, rgb, &pixels);
	if (status != RUN_OK)
		return status;
	json_object_set_new(json_object_get(report, "reference"), "render_s", json_real(stats.loop_s));
	store_reference(folder, file, *rgb, floats);
	return RUN_OK;
}

/* ---- The curve ---------------------------------------------------------- */

/* Render the point --repeat times, the fastest kept, its colour compared
 * later; the first run's colour is kept in *rgb. */
static int measure_point(const struct bench_options *o, const char *scratch, struct point *p, float **rgb)
{
	p->paths_ms = INFINITY;
	for (int r = 0; r < o->repeat; r++) {
		struct run_stats stats;
		float *colour;
		int pixels;
		int status = render_frames(o, scratch, p->set, &stats, &colour, &pixels);
		if (status != RUN_OK)
			return status;
		double ms = 1e3 * stats.render.paths_s / (double)stats.frames;
		p->paths_ms = ms < p->paths_ms ? ms : p->paths_ms;
		p->rays_per_pixel = (double)stats.render.rays[RENDER_RAYS_CAMERA] /
				    ((double)pixels * (double)stats.frames);
		if (r == 0)
			*rgb = colour;
		else
			free(colour);
	}
	return RUN_OK;
}

/* The fixed curve's cost at RMSE e (its paths_ms, or with `rays` its
 * rays per pixel), by the power law through its two points around e (the
 * curve's RMSE falls as the subframes grow); past either end, the end's
 * own two points. NaN for an RMSE of 0, which no count of subframes
 * short of the reference's reaches. */
static double fixed_cost_at(const struct point *fixed, int n, double e, bool rays)
{
	if (!(e > 0))
		return NAN;
	int i = 0;
	while (i < n - 2 && fixed[i + 1].rmse > e)
		i++;
	const struct point *a = &fixed[i], *b = &fixed[i + 1];
	double ca = rays ? a->rays_per_pixel : a->paths_ms, cb = rays ? b->rays_per_pixel : b->paths_ms;
	double slope = log(cb / ca) / log(b->rmse / a->rmse);
	return ca * exp(slope * log(e / a->rmse));
}

/* A number for the report, or null where there is none (NaN). */
static json_t *number(double v)
{
	return isfinite(v) ? json_real(v) : json_null();
}

static json_t *point_json(const struct point *p)
{
	return json_pack("{s:s, s:f, s:f, s:f, s:o, s:o, s:o, s:o}", "point", p->label,
			 "paths_ms_per_frame", p->paths_ms, "camera_rays_per_pixel", p->rays_per_pixel,
			 "rmse", p->rmse, "fixed_ms_at_rmse", number(p->fixed_ms), "time_over_fixed",
			 number(p->paths_ms / p->fixed_ms), "fixed_rays_at_rmse", number(p->fixed_rays),
			 "rays_over_fixed", number(p->rays_per_pixel / p->fixed_rays));
}

/* The table: each point's cost and RMSE, and its cost over the fixed
 * curve's at the same RMSE, in time and in rays. */
static void print_points(FILE *out, const struct point *points, int n)
{
	fprintf(out, "%-40s %8s %10s %9s %8s %8s\n", "point", "rays/px", "paths ms", "RMSE",
		"time/fix", "rays/fix");
	for (int i = 0; i < n; i++)
		fprintf(out, "%-40s %8.2f %10.2f %9.5f %8.3f %8.3f\n", points[i].label,
			points[i].rays_per_pixel, points[i].paths_ms, points[i].rmse,
			points[i].paths_ms / points[i].fixed_ms,
			points[i].rays_per_pixel / points[i].fixed_rays);
}

static int measure_curve(const struct bench_options *o, const char *scratch, struct point *points,
			 int n, json_t *report)
{
	float **colours = calloc((size_t)n, sizeof(*colours)), *ref = NULL;
	int status = colours ? RUN_OK : CLI_FAILED;
	for (int i = 0; status == RUN_OK && i < n; i++)
		status = measure_point(o, scratch, &points[i], &colours[i]);
	if (status == RUN_OK)
		status = reference(o, scratch, &ref, report);
	size_t floats = 3 * (size_t)o->quality_size * (size_t)o->quality_size * (size_t)o->frames;
	for (int i = 0; status == RUN_OK && i < n; i++)
		points[i].rmse = rmse(colours[i], ref, floats);
	for (int i = 0; colours && i < n; i++)
		free(colours[i]);
	free(colours);
	free(ref);
	return status;
}

int bench_quality(const struct bench_options *o)
{
	int n = FIXED_COUNT + o->point_count;
	struct point *points = calloc((size_t)n, sizeof(*points));
	char scratch[1024];
	if (!points || !bench_make_scratch(scratch, sizeof scratch)) {
		free(points);
		return CLI_IOERR;
	}
	for (int i = 0; i < FIXED_COUNT; i++) {
		snprintf(points[i].set, sizeof points[i].set, "render.subframes=%d", fixed_subframes[i]);
		snprintf(points[i].label, sizeof points[i].label, "%d subframes", fixed_subframes[i]);
	}
	for (int i = 0; i < o->point_count; i++) {
		snprintf(points[FIXED_COUNT + i].set, sizeof points[0].set, "%s", o->points[i]);
		snprintf(points[FIXED_COUNT + i].label, sizeof points[0].label, "%s", o->points[i]);
	}
	double load[3] = {0, 0, 0};
	getloadavg(load, 3);
	json_t *report = json_pack("{s:i, s:s, s:o, s:s, s:i, s:I, s:i}", "sdgc_bench_quality", 1,
				   "version", SDGC_VERSION, "machine", bench_machine_json(load),
				   "scene", o->scene, "size", o->quality_size, "frames",
				   (json_int_t)o->frames, "repeat", o->repeat);
	int status = measure_curve(o, scratch, points, n, report);
	bench_remove_scratch(scratch);
	if (status == RUN_OK) {
		int target = 0;
		for (int i = 0; i < FIXED_COUNT; i++)
			target = fixed_subframes[i] == TARGET_SUBFRAMES ? i : target;
		json_t *list = json_array();
		for (int i = 0; i < n; i++) {
			points[i].fixed_ms = fixed_cost_at(points, FIXED_COUNT, points[i].rmse, false);
			points[i].fixed_rays = fixed_cost_at(points, FIXED_COUNT, points[i].rmse, true);
			json_array_append_new(list, point_json(&points[i]));
		}
		json_object_set_new(report, "points", list);
		json_object_set_new(report, "target_rmse", json_real(points[target].rmse));
		json_object_set_new(report, "fixed_ms_to_target", number(points[target].fixed_ms));
		FILE *out = o->json_path && strcmp(o->json_path, "-") == 0 ? stderr : stdout;
		fprintf(out, "%s: %dx%d, %" PRId64 " %s, against %d subframes; target: the RMSE of %d, %.5f\n",
		       o->scene, o->quality_size, o->quality_size, o->frames,
		       cli_plural(o->frames, "frame", "frames"), o->reference_subframes, TARGET_SUBFRAMES,
		       points[target].rmse);
		print_points(out, points, n);
		if (o->json_path && !bench_write_json(o->json_path, report))
			status = CLI_IOERR;
	}
	json_decref(report);
	free(points);
	return status == RUN_OK && fflush(stdout) == 0 ? CLI_OK : status;
}
