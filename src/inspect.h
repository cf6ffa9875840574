/* inspect.h: a compiled scene and its sampled frames, printed for people
 * and for jq (sdgc --check, sdgc --plan). See inspect.c. */
#ifndef SDGC_INSPECT_H
#define SDGC_INSPECT_H

#include <stdbool.h>
#include <stdio.h>

#include "frame.h"
#include "plan.h"

/* Classes, assets with triangle counts, estimated memory for a run with
 * `slots` frame slots and `threads` render threads (-j), and outputs. */
void inspect_print_summary(FILE *out, const struct plan *plan, int slots, int threads);

/* What a run with `slots` frame slots and `threads` render threads (-j;
 * 0: one per core) needs, in bytes: the process as it stands (the
 * libraries and the compiled plan), Embree's copies of the meshes with
 * their acceleration structures, the instance pool sized for the largest
 * frame (Embree's instances, the slots' per-instance records, the
 * manifest lines being built), the slots' image buffers, and the
 * threads' paths in flight. --max-memory is checked against it after the
 * scene is compiled and before anything else is built. */
struct memory_estimate {
	double program, meshes, instances, frames, threads, sky, total;
};
struct memory_estimate inspect_estimate_memory(const struct plan *plan, int slots, int threads);

/* One JSON line: the frame's camera, lights and objects. */
bool inspect_print_frame(FILE *out, const struct plan *plan, const struct frame *frame);

#endif
