/* frame.c: the frame's storage. Sized once per run from the plan's upper
 * bound on instances, so sampling a frame never allocates. */
#include "frame.h"

#include <stdlib.h>
#include <string.h>

bool frame_init(struct frame *frame, const struct plan *plan)
{
	memset(frame, 0, sizeof(*frame));
	frame->instance_capacity = plan_max_instances(plan);
	int n = frame->instance_capacity > 0 ? frame->instance_capacity : 1;
	frame->instances = calloc((size_t)n, sizeof(*frame->instances));
	return frame->instances != NULL;
}

void frame_finish(struct frame *frame)
{
	free(frame->instances);
	frame->instances = NULL;
	frame->instance_capacity = 0;
}

void frame_copy(struct frame *dst, const struct frame *src)
{
	struct frame_instance *instances = dst->instances;
	int capacity = dst->instance_capacity;
	*dst = *src;
	dst->instances = instances;
	dst->instance_capacity = capacity;
	memcpy(instances, src->instances, (size_t)src->instance_count * sizeof(*instances));
}
