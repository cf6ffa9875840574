/* trace_only.c: the benchmark's trace-only measure, kept apart from the
 * renderer it measures.
 *
 * With render_scene_measure_trace_only, rays.c hands every packet it
 * traces to render_record, which copies it into its thread's log; after
 * each tile trace.c calls render_replay, which traces the logged packets
 * again, the same rays in the same packets and trees, with no shading,
 * sampling or output around them. The replay's time over the frame's is
 * the efficiency sdgc-bench --trace-only reports: how close the renderer
 * comes to what Embree alone can trace. The images are the same either
 * way; only the frame takes longer. */
#include "render_internal.h"

#include <stdlib.h>

/* Keep a copy of the packet for the replay; a log that cannot grow just
 * stops recording, which the replay's count of rays would show. */
void render_record(struct render_thread *thread, bool occlude, enum embree_tree tree,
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
			sink ^= render_rays_occluded(ctx, logged->tree, &logged->packet);
		} else {
			render_rays_intersect(ctx, logged->tree, &logged->packet, hits);
			sink ^= (uint32_t)hits[0].hit;
		}
	}
	thread->replay_sink ^= sink;
	thread->log_length = 0;
	thread->trace_only_s += clock_seconds() - start;
}
