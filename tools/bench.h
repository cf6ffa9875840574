/* bench.h: what the benchmark's two files share: bench.c (one
 * measurement, its report, the command line) and bench_scaling.c (the
 * scaling report, whose points are runs of bench.c's measurement in child
 * processes). */
#ifndef SDGC_BENCH_H
#define SDGC_BENCH_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define MAX_SETS 64

struct bench_options {
	const char *scene;
	int64_t frames;
	bool frames_given;
	int threads, writers;
	uint64_t seed;
	const char *sets[MAX_SETS];
	int set_count;
	const char *json_path;
	bool trace_only, scaling;
	int repeat; /* --scaling, --quality: runs of each point, the fastest kept */
	bool quality;
	int quality_size;        /* --quality: the frames' width and height  */
	int reference_subframes; /* --quality: the converged reference's     */
	const char *points[MAX_SETS]; /* --quality-point: a --set per point  */
	int point_count;
};

/* A scratch folder for the runs' datasets and the points' reports, and
 * its removal, whole. */
bool bench_make_scratch(char *out, size_t size);
void bench_remove_scratch(const char *path);
/* The machine the report was measured on, with the load average before. */
json_t *bench_machine_json(const double *load_before);
/* Write `json` to `path` ('-': standard output). */
bool bench_write_json(const char *path, json_t *json);

/* --scaling: every point, each against its target (bench_scaling.c). */
int bench_scaling(const struct bench_options *o);
/* --quality: RMSE against a converged reference, and time to quality
 * (bench_quality.c). */
int bench_quality(const struct bench_options *o);

#endif
