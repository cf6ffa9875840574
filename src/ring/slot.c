/* slot.c: allocation of a slot's buffers and the per-instance statistics
 * that the manifest reports. The statistics are counted from the finished
 * instance mask in one serial pass, so the manifest agrees with the mask
 * exactly, by construction. */
#include "slot.h"

#include <stdlib.h>
#include <string.h>

bool slot_init(struct slot *slot, const struct plan *plan)
{
	memset(slot, 0, sizeof(*slot));
	slot->width = plan->render.width;
	slot->height = plan->render.height;
	size_t pixels = (size_t)slot->width * (size_t)slot->height;
	if (!frame_init(&slot->frame, plan))
		return false;
	slot->rgb = malloc(pixels * 3);
	slot->semantic = malloc(pixels * sizeof(uint16_t));
	slot->rgb_linear = calloc(pixels * 3, sizeof(float));
	slot->instance = malloc(pixels * sizeof(uint16_t));
	slot->depth = malloc(pixels * sizeof(float));
	slot->normal = malloc(pixels * 3 * sizeof(float));
	bool counts = plan->output.enabled[PLAN_OUT_SUBFRAMES];
	slot->subframes = counts ? malloc(pixels * sizeof(uint16_t)) : NULL;
	int n = slot->frame.instance_capacity > 0 ? slot->frame.instance_capacity : 1;
	slot->stats = calloc((size_t)n, sizeof(*slot->stats));
	if (!slot->rgb || !slot->rgb_linear || !slot->semantic || !slot->instance || !slot->depth ||
	    !slot->normal || !slot->stats || (counts && !slot->subframes)) {
		slot_finish(slot);
		return false;
	}
	return true;
}

void slot_finish(struct slot *slot)
{
	frame_finish(&slot->frame);
	free(slot->rgb);
	free(slot->semantic);
	free(slot->rgb_linear);
	free(slot->instance);
	free(slot->depth);
	free(slot->normal);
	free(slot->subframes);
	free(slot->stats);
	memset(slot, 0, sizeof(*slot));
}

void slot_count_instances(struct slot *slot)
{
	int n = slot->frame.instance_count;
	for (int i = 0; i < n; i++)
	{
		struct slot_instance_stats *s = &slot->stats[i];
		s->pixels = 0;
		s->x_min = slot->width, s->y_min = slot->height, s->x_max = s->y_max = -1;
	}
	for (int y = 0; y < slot->height; y++) {
		const uint16_t *row = slot->instance + (size_t)y * (size_t)slot->width;
		for (int x = 0; x < slot->width; x++) {
			if (row[x] == 0 || row[x] > n)
				continue;
			struct slot_instance_stats *s = &slot->stats[row[x] - 1];
			s->pixels++;
			if (x < s->x_min) s->x_min = x;
			if (x > s->x_max) s->x_max = x;
			if (y < s->y_min) s->y_min = y;
			if (y > s->y_max) s->y_max = y;
		}
	}
}
