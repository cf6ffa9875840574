/* arena.h: a bump allocator whose memory is freed all at once.
 *
 * The compiled plan lives in one arena: the compiler allocates freely while
 * it lowers the scene and nothing is freed piecemeal, so there are no
 * ownership questions inside a plan. Allocation returns zeroed memory,
 * aligned for any type; it returns NULL only when malloc does. */
#ifndef SDGC_ARENA_H
#define SDGC_ARENA_H

#include <stddef.h>

struct arena_block;

struct arena {
	struct arena_block *head;
};

void arena_init(struct arena *arena);
void arena_finish(struct arena *arena);
void *arena_alloc(struct arena *arena, size_t size);
char *arena_strdup(struct arena *arena, const char *s);

#endif
