/* identity.h: is this folder's dataset the one this run makes?
 *
 * A dataset's identity is what dataset.json records of what made it: the
 * sdgc version, the seed, the scene text's hash, every override (as the
 * path=value it resolved to, and what the scene had there), the hash of
 * every file the scene reads, and the views. Its scene path and command
 * are not part of it: the same scene run from another folder makes the
 * same bytes. sdgc compares a run's identity with the folder's before it
 * writes anything (write.c), and sdgc-merge each piece's with the
 * folder's (tools/merge.c), so this file uses jansson and nothing else of
 * the generator. */
#ifndef SDGC_WRITE_IDENTITY_H
#define SDGC_WRITE_IDENTITY_H

#include <stdbool.h>
#include <stddef.h>

/* True when the dataset.json texts `a` and `b` hold one identity. Else
 * false, with the first part that differs in `why`, each side named by
 * its `where`: "override render.exposure: 0.5 here, 1 in the folder". */
bool identity_same(const char *a, const char *a_where, const char *b, const char *b_where,
		   char *why, size_t why_size);

/* `text` as one shell word, malloc'd: as it is when it is plain, else in
 * single quotes (with ' written as '\''). */
char *identity_shell_word(const char *text);

#endif
