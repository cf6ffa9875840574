/* rays.c: the one door through which the renderer's rays reach Embree.
 *
 * trace.c and truth.c never call Embree's queries themselves: they fill
 * a packet of up to 16 rays (embree.h) and hand it to render_trace or
 * render_occlude. Keeping that door single buys four things:
 *   - the fast and the plain path differ in one place: a packet goes to
 *     Embree whole (rtcIntersect16/rtcOccluded16), or ray by ray, which
 *     tests compare;
 *   - every ray is counted by kind, for the benchmark's rays/s;
 *   - the kind picks the tree (embree.h): exact for the ground truth,
 *     fast for the colour (docs/design.md, decision 8);
 *   - with render_scene_measure_trace_only, every packet is also written
 *     to its thread's log, and after each tile trace.c replays the log:
 *     the same rays in the same packets, with no shading, sampling or
 *     output around them. The replay's time over the frame's is the
 *     efficiency sdgc-bench --trace-only reports: how close the renderer
 *     comes to what Embree alone can trace.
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

/* Keep a copy of the packet for the replay; a log that cannot grow just
 * stops recording, which the replay's count of rays would show. */
static void record(struct render_thread *thread, bool occlude, enum embree_tree tree,
		   const struct embree_packet *packet)
{
	if (thread->log_length == thread->log_capacity) {
		size_t capacity = thread->log_capacity ? 2 * thread->log_capacity : 1024;
		struct render_logged_packet *log = realloc(thread->log, capacity * sizeof(*log));
		if (!log)
			return;
		thread->log = log, thread->log_capacity = capacity;
	}
	thread->log[thread->log_length++] = (struct render_logged_packet){occlude, tree, *packet};
}

/* Labels need the exact tree; light is better served by the fast one. */
static enum embree_tree tree_for(enum render_ray_kind kind)
{
	return kind == RENDER_RAYS_TRUTH || kind == RENDER_RAYS_VISIBLE ? EMBREE_EXACT : EMBREE_FAST;
}

static void intersect(const struct render_ctx *ctx, enum embree_tree tree,
		      const struct embree_packet *packet, struct embree_hit hits[16])
{
	if (ctx->packets) {
		embree_intersect_packet(ctx->embree, tree, packet, hits);
		return;
	}
	for (int i = 0; i < 16; i++)
		if (packet->active >> i & 1u)
			hits[i] = embree_intersect(ctx->embree, tree, embree_packet_origin(packet, i),
						   embree_packet_dir(packet, i), packet->t_max[i]);
}

static uint32_t occlude(const struct render_ctx *ctx, enum embree_tree tree,
			const struct embree_packet *packet)
{
	if (ctx->packets)
		return embree_occluded_packet(ctx->embree, tree, packet);
	uint32_t blocked = 0;
	for (int i = 0; i < 16; i++)
		if ((packet->active >> i & 1u) &&
		    embree_occluded(ctx->embree, tree, embree_packet_origin(packet, i),
				    embree_packet_dir(packet, i), packet->t_max[i]))
			blocked |= 1u << i;
	return blocked;
}

void render_trace(const struct render_ctx *ctx, enum render_ray_kind kind,
		  const struct embree_packet *packet, struct embree_hit hits[16])
{
	struct render_thread *thread = render_this_thread(ctx);
	thread->rays[kind] += (uint64_t)lanes(packet->active);
	if (ctx->record)
		record(thread, false, tree_for(kind), packet);
	intersect(ctx, tree_for(kind), packet, hits);
}

uint32_t render_occlude(const struct render_ctx *ctx, enum render_ray_kind kind,
			const struct embree_packet *packet)
{
	struct render_thread *thread = render_this_thread(ctx);
	thread->rays[kind] += (uint64_t)lanes(packet->active);
	if (ctx->record)
		record(thread, true, tree_for(kind), packet);
	return occlude(ctx, tree_for(kind), packet);
}

/* The results go nowhere but into `sink`, so the compiler cannot drop
 * the queries. */
void render_replay(const struct render_ctx *ctx, struct render_thread *thread)
{
	double start = clock_seconds();
	struct embree_hit hits[16];
	uint32_t sink = 0;
	for (size_t i = 0; i < thread->log_length; i++) {
		const struct render_logged_packet *logged = &thread->log[i];
		if (logged->occlude) {
			sink ^= occlude(ctx, logged->tree, &logged->packet);
		} else {
			intersect(ctx, logged->tree, &logged->packet, hits);
			sink ^= (uint32_t)hits[0].hit;
		}
	}
	thread->replay_sink ^= sink;
	thread->log_length = 0;
	thread->trace_only_s += clock_seconds() - start;
}

void render_threads_free(struct render_thread *threads, int count)
{
	for (int i = 0; threads && i < count; i++) {
		free(threads[i].log);
		free(threads[i].wave);
	}
	free(threads);
}
