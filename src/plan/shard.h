/* shard.h: which frames this process renders when a dataset is split over
 * many processes or machines.
 *
 * Because a frame is a pure function of (scene, seed, index), a dataset of
 * N frames splits into shards that need no coordination at all: shard i of
 * n renders the contiguous range [N*i/n, N*(i+1)/n) of frame indices (all
 * ranges differ in length by at most one), and the union of all shards is
 * byte for byte the single-machine run.
 *
 * The shard comes from the command line ("--shard 3/8") or from the
 * engine that started the process ("--shard auto"):
 *   Slurm job arrays  SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_MIN, _MAX
 *                     and _STEP (--array=5-12, --array=0-10:5), checked
 *                     against _COUNT; or with _COUNT alone (ids 0..COUNT-1).
 *                     An array that is no single range with one step
 *                     (--array=1,4,9) is refused: its shard cannot be known.
 *   Kubernetes        JOB_COMPLETION_INDEX of an indexed Job, with the
 *                     shard count given as --shards N (= .spec.completions) */
#ifndef SDGC_SHARD_H
#define SDGC_SHARD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct shard {
	int64_t index, count; /* 0 <= index < count */
};

/* Parse "I/N" or "auto". `shards` is --shards (0 when not given). Reads
 * the environment through `getenv_fn` (getenv in the program; a table in
 * tests). On failure writes a message to `err` and returns false. */
bool shard_resolve(const char *spec, int64_t shards, char *(*getenv_fn)(const char *),
		   struct shard *out, char *err, size_t err_size);

/* The frames of `shard` out of `total` frames starting at `first`. */
void shard_range(struct shard shard, int64_t first, int64_t total, int64_t *begin, int64_t *count);

#endif
