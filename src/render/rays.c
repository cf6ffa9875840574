/* rays.c: the one door through which the renderer's rays reach Embree.
 *
 * The path tracer and truth.c never call Embree's queries themselves: they fill
 * a packet of up to 16 rays (embree.h) and hand it to render_trace or
 * render_occlude. Keeping that door single buys four things:
 *   - the fast and the plain path differ in one place: a packet goes to
 *     Embree whole (rtcIntersect16/rtcOccluded16), or ray by ray, which
 *     tests compare;
 *   - every ray is counted by kind, for the benchmark's rays/s;
 *   - the kind picks the tree (embree.h): exact for the ground truth,
 *     fast for the colour (docs/design.md, decision 8);
 *   - with render_scene_measure_trace_only, every packet is also written
 *     to its thread's log for the trace-only replay (trace_only.c).
 * Each thread owns one struct render_thread (found by omp_get_thread_num),
 * so nothing here is shared or locked; the counts are summed per frame. */
#include "render_internal.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <time.h>


struct render_thread *render_this_thread(const struct render_ctx *ctx)
{
	return &ctx->threads[omp_get_thread_num()];
}

static int lanes(uint32_t active)
{
	return __builtin_popcount(active);
}

/* Labels need the exact tree; light is better served by the fast one. */
static enum embree_tree tree_for(enum render_ray_kind kind)
{
	return kind == RENDER_RAYS_TRUTH || kind == RENDER_RAYS_VISIBLE ? EMBREE_EXACT : EMBREE_FAST;
}

void render_rays_intersect(const struct render_ctx *ctx, enum embree_tree tree,
			   const struct embree_packet *packet, struct embree_hit hits[16])
{
	if (ctx->packets) {
		embree_intersect_packet(ctx->embree, tree, packet, hits);
		return;
	}
	for (int i = 0; i < 16; i++)
		if (packet->active >> i & 1u)
			hits[i] = embree_intersect(ctx->embree, tree, embree_packet_origin(packet, i),
						   embree_packet_dir(packet, i), packet->t_max[i],
						   embree_packet_time(packet, i));
}

uint32_t render_rays_occluded(const struct render_ctx *ctx, enum embree_tree tree,
			      const struct embree_packet *packet)
{
	if (ctx->packets)
		return embree_occluded_packet(ctx->embree, tree, packet);
	uint32_t blocked = 0;
	for (int i = 0; i < 16; i++)
		if ((packet->active >> i & 1u) &&
		    embree_occluded(ctx->embree, tree, embree_packet_origin(packet, i),
				    embree_packet_dir(packet, i), packet->t_max[i],
				    embree_packet_time(packet, i)))
			blocked |= 1u << i;
	return blocked;
}

void render_trace(const struct render_ctx *ctx, enum render_ray_kind kind,
		  const struct embree_packet *packet, struct embree_hit hits[16])
{
	struct render_thread *thread = render_this_thread(ctx);
	thread->rays[kind] += (uint64_t)lanes(packet->active);
	if (ctx->record)
		render_record(thread, false, tree_for(kind), packet);
	render_rays_intersect(ctx, tree_for(kind), packet, hits);
}

uint32_t render_occlude(const struct render_ctx *ctx, enum render_ray_kind kind,
			const struct embree_packet *packet)
{
	struct render_thread *thread = render_this_thread(ctx);
	thread->rays[kind] += (uint64_t)lanes(packet->active);
	if (ctx->record)
		render_record(thread, true, tree_for(kind), packet);
	return render_rays_occluded(ctx, tree_for(kind), packet);
}

void render_threads_free(struct render_thread *threads, int count)
{
	for (int i = 0; threads && i < count; i++) {
		free(threads[i].log);
		free(threads[i].wave);
	}
	free(threads);
}
