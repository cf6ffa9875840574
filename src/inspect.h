/* inspect.h: a compiled scene and its sampled frames, printed for people
 * and for jq (sdgc --check, sdgc --plan). See inspect.c. */
#ifndef SDGC_INSPECT_H
#define SDGC_INSPECT_H

#include <stdbool.h>
#include <stdio.h>

#include "frame.h"
#include "plan.h"

/* Classes, assets with triangle counts, estimated memory for a run with
 * `slots` frame slots, and outputs. */
void plan_print_summary(FILE *out, const struct plan *plan, int slots);

/* What a run with `slots` frame slots needs, in bytes: the meshes with
 * their acceleration structures, and the slots' buffers. --max-memory is
 * checked against it before anything is built. */
double plan_estimate_bytes(const struct plan *plan, int slots, double *meshes, double *frames);

/* One JSON line: the frame's camera, lights and objects. */
bool sample_print_frame(FILE *out, const struct plan *plan, const struct frame *frame);

#endif
