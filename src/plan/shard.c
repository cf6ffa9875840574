/* shard.c: see shard.h. */
#include "shard.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* At most a million shards keeps every range computation in 64 bits. */
enum { SHARD_MAX = 1000000 };

/* A whole decimal integer >= 0, or -1. */
static int64_t parse_count(const char *text)
{
	if (!text || !*text)
		return -1;
	char *end;
	errno = 0;
	long long v = strtoll(text, &end, 10);
	return errno || *end || v < 0 ? -1 : (int64_t)v;
}

static bool parse_fraction(const char *spec, struct shard *out, char *err, size_t err_size)
{
	long long i, n;
	char tail;
	if (sscanf(spec, "%lld/%lld%c", &i, &n, &tail) != 2 || n < 1 || n > SHARD_MAX || i < 0 || i >= n) {
		snprintf(err, err_size, "--shard expects I/N with 0 <= I < N, or 'auto', not '%s'", spec);
		return false;
	}
	*out = (struct shard){i, n};
	return true;
}

/* The shard of a task of the array MIN..MAX:STEP (`--array=0-10:5` numbers
 * its tasks 0, 5, 10: shards 0, 1, 2 of 3). Where Slurm also says how many
 * tasks there are, that must be the count the range gives: an array of a
 * list (`--array=1,4,9`) gives no range that holds only its tasks, and a
 * shard guessed from it would leave frames unrendered. */
static bool slurm_range(int64_t id, int64_t min, int64_t max, int64_t step, int64_t count,
			struct shard *out, char *err, size_t err_size)
{
	int64_t span = (max - min) / step + 1;
	if (count > 0 && count != span) {
		snprintf(err, err_size, "the Slurm array %lld-%lld:%lld has %lld tasks, but "
			 "SLURM_ARRAY_TASK_COUNT says %lld: an array that is not one range with one step "
			 "cannot be mapped to shards; use --array=A-B[:STEP], or --shard I/N",
			 (long long)min, (long long)max, (long long)step, (long long)span, (long long)count);
		return false;
	}
	if (id < min || id > max || (id - min) % step != 0) {
		snprintf(err, err_size, "SLURM_ARRAY_TASK_ID %lld is not a task of the array %lld-%lld:%lld",
			 (long long)id, (long long)min, (long long)max, (long long)step);
		return false;
	}
	*out = (struct shard){(id - min) / step, span};
	return true;
}

/* Slurm: the task id, and the array's shape from MIN, MAX and STEP (or,
 * from an older Slurm without MIN and MAX, from COUNT alone). */
static bool from_slurm(char *(*env)(const char *), struct shard *out, char *err, size_t err_size)
{
	int64_t id = parse_count(env("SLURM_ARRAY_TASK_ID"));
	int64_t count = parse_count(env("SLURM_ARRAY_TASK_COUNT"));
	int64_t min = parse_count(env("SLURM_ARRAY_TASK_MIN"));
	int64_t max = parse_count(env("SLURM_ARRAY_TASK_MAX"));
	const char *step_text = env("SLURM_ARRAY_TASK_STEP");
	int64_t step = step_text ? parse_count(step_text) : 1;
	if (id < 0) {
		snprintf(err, err_size, "SLURM_ARRAY_TASK_ID is not a number");
		return false;
	}
	if (step < 1) {
		snprintf(err, err_size, "SLURM_ARRAY_TASK_STEP is not a positive number");
		return false;
	}
	if (min >= 0 && max >= min) {
		if (!slurm_range(id, min, max, step, count, out, err, err_size))
			return false;
	} else if (count > 0 && count <= SHARD_MAX && step == 1) {
		*out = (struct shard){id, count};
	} else {
		snprintf(err, err_size, "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_MIN/MAX are not "
					"(nor, for an array of step 1, SLURM_ARRAY_TASK_COUNT): is this a job array?");
		return false;
	}
	if (out->count > SHARD_MAX) {
		snprintf(err, err_size, "the Slurm array has more than %d tasks", SHARD_MAX);
		return false;
	}
	if (out->index < 0 || out->index >= out->count) {
		snprintf(err, err_size, "SLURM_ARRAY_TASK_ID %lld is outside the array", (long long)id);
		return false;
	}
	return true;
}

static bool from_kubernetes(char *(*env)(const char *), int64_t shards, struct shard *out,
			    char *err, size_t err_size)
{
	int64_t index = parse_count(env("JOB_COMPLETION_INDEX"));
	if (index < 0) {
		snprintf(err, err_size, "JOB_COMPLETION_INDEX is not a number");
		return false;
	}
	if (shards < 1) {
		snprintf(err, err_size, "JOB_COMPLETION_INDEX is set: give the number of shards as "
					"--shards N (the Job's completions)");
		return false;
	}
	if (shards > SHARD_MAX) {
		snprintf(err, err_size, "--shards %lld is more than %d", (long long)shards, SHARD_MAX);
		return false;
	}
	if (index >= shards) {
		snprintf(err, err_size, "JOB_COMPLETION_INDEX %lld is not below --shards %lld",
			 (long long)index, (long long)shards);
		return false;
	}
	*out = (struct shard){index, shards};
	return true;
}

bool shard_resolve(const char *spec, int64_t shards, char *(*env)(const char *), struct shard *out,
		   char *err, size_t err_size)
{
	if (!spec) {
		*out = (struct shard){0, 1};
		return true;
	}
	if (strcmp(spec, "auto") != 0)
		return parse_fraction(spec, out, err, err_size);
	if (env("SLURM_ARRAY_TASK_ID"))
		return from_slurm(env, out, err, err_size);
	if (env("JOB_COMPLETION_INDEX"))
		return from_kubernetes(env, shards, out, err, err_size);
	snprintf(err, err_size, "--shard auto: no job array found (neither SLURM_ARRAY_TASK_ID "
				"nor JOB_COMPLETION_INDEX is set)");
	return false;
}

/* total * index / count without overflow: split total = q * count + r. */
static int64_t scaled(int64_t total, int64_t index, int64_t count)
{
	int64_t q = total / count, r = total % count;
	return q * index + r * index / count; /* r * index < count^2 <= 10^12 */
}

void shard_range(struct shard shard, int64_t first, int64_t total, int64_t *begin, int64_t *count)
{
	int64_t lo = scaled(total, shard.index, shard.count);
	int64_t hi = scaled(total, shard.index + 1, shard.count);
	*begin = first + lo;
	*count = hi - lo;
}
