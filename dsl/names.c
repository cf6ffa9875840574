/* names.c: the compiler's name tables and its "did you mean" suggestions.
 *
 * Assets, materials, classes and instances are referred to by name; each
 * kind has a small hash table so a reference resolves in O(1) and a
 * duplicate is caught as it is added. A name that does not resolve is
 * compared with the known ones by edit distance (Damerau's optimal string
 * alignment: a swap of two neighbours counts as one edit), and the closest
 * within two edits is offered, as pbrt and rustc do. */
#include "lower.h"

#include <string.h>

#include "rng.h"

bool dsl_names_init(struct names *names, struct arena *arena, size_t count)
{
	size_t cap = 16;
	while (cap < 2 * count)
		cap *= 2;
	names->slots = arena_alloc(arena, cap * sizeof(*names->slots));
	names->cap = names->slots ? cap : 0;
	return names->slots != NULL;
}

static struct name_slot *probe(const struct names *names, const char *name)
{
	if (!names->cap)
		return NULL;
	size_t i = (size_t)rng_stream_of(name) & (names->cap - 1);
	while (names->slots[i].name && strcmp(names->slots[i].name, name) != 0)
		i = (i + 1) & (names->cap - 1);
	return &names->slots[i];
}

const struct name_slot *dsl_names_find(const struct names *names, const char *name)
{
	const struct name_slot *slot = probe(names, name);
	return slot && slot->name ? slot : NULL;
}

const struct name_slot *dsl_names_add(struct names *names, const char *name, int index,
				      const struct node *where)
{
	struct name_slot *slot = probe(names, name);
	if (!slot || slot->name)
		return slot;
	*slot = (struct name_slot){name, index, where};
	return NULL;
}

/* Edit distance, or 3 when it is more than 2 (nothing further is needed). */
static int distance(const char *a, const char *b)
{
	enum { MAX = DSL_MAX_NAME + 1 };
	size_t n = strlen(a), m = strlen(b);
	if (n >= MAX || m >= MAX || (n > m ? n - m : m - n) > 2)
		return 3;
	int d[MAX + 1][MAX + 1];
	for (size_t i = 0; i <= n; i++)
		d[i][0] = (int)i;
	for (size_t j = 0; j <= m; j++)
		d[0][j] = (int)j;
	for (size_t i = 1; i <= n; i++) {
		for (size_t j = 1; j <= m; j++) {
			int cost = a[i - 1] != b[j - 1];
			int best = d[i - 1][j - 1] + cost;
			if (d[i - 1][j] + 1 < best)
				best = d[i - 1][j] + 1;
			if (d[i][j - 1] + 1 < best)
				best = d[i][j - 1] + 1;
			if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
			    d[i - 2][j - 2] + 1 < best)
				best = d[i - 2][j - 2] + 1;
			d[i][j] = best;
		}
	}
	return d[n][m] > 2 ? 3 : d[n][m];
}

/* Keep the better of two candidates: nearer, then alphabetically first, so
 * the suggestion does not depend on hash order. */
static void consider(const char **best, int *best_d, const char *candidate, size_t len,
		     const char *name)
{
	char plain[DSL_MAX_NAME + 1];
	if (len > DSL_MAX_NAME)
		return;
	memcpy(plain, candidate, len);
	plain[len] = '\0';
	int d = distance(name, plain);
	if (d > 2 || d > *best_d || (d == *best_d && strncmp(candidate, *best, len) >= 0))
		return;
	*best = candidate;
	*best_d = d;
}

const char *dsl_names_suggest(const struct names *names, const char *name)
{
	const char *best = NULL;
	int best_d = 3;
	for (size_t i = 0; i < names->cap; i++)
		if (names->slots[i].name)
			consider(&best, &best_d, names->slots[i].name,
				 strlen(names->slots[i].name), name);
	return best;
}

const char *dsl_suggest(const char *const *candidates, const char *name)
{
	const char *best = NULL;
	int best_d = 3;
	for (; *candidates; candidates++)
		consider(&best, &best_d, *candidates, strcspn(*candidates, "?"), name);
	return best;
}
