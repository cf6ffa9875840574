/* arena.c: see arena.h. Blocks of at least 64 KiB are chained; a large
 * request gets a block of its own. */
#include "arena.h"

#include <stdlib.h>
#include <string.h>

struct arena_block {
	struct arena_block *next;
	size_t used, size;
	max_align_t data[];
};

enum { ARENA_BLOCK_BYTES = 64 * 1024 };

void arena_init(struct arena *arena)
{
	arena->head = NULL;
}

void arena_finish(struct arena *arena)
{
	struct arena_block *block = arena->head;
	while (block) {
		struct arena_block *next = block->next;
		free(block);
		block = next;
	}
	arena->head = NULL;
}

void *arena_alloc(struct arena *arena, size_t size)
{
	const size_t align = sizeof(max_align_t);
	size = (size + align - 1) / align * align;
	struct arena_block *block = arena->head;
	if (!block || block->size - block->used < size) {
		size_t capacity = size > ARENA_BLOCK_BYTES ? size : ARENA_BLOCK_BYTES;
		block = malloc(sizeof(*block) + capacity);
		if (!block)
			return NULL;
		block->size = capacity;
		block->used = 0;
		block->next = arena->head;
		arena->head = block;
	}
	void *p = (char *)block->data + block->used;
	block->used += size;
	memset(p, 0, size);
	return p;
}

char *arena_strdup(struct arena *arena, const char *s)
{
	size_t n = strlen(s) + 1;
	char *copy = arena_alloc(arena, n);
	if (copy)
		memcpy(copy, s, n);
	return copy;
}
