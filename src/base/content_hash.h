/* content_hash.h: the 64-bit hash of bytes that a dataset's identity uses.
 *
 * dataset.json names every input of a run by the hash of its contents
 * (the scene text, mesh files, images), so a dataset refuses to grow from
 * an input that changed. The hash is XXH3-64 (libxxhash): on a 500 000-
 * triangle OBJ of 18 MB it takes 2 ms where byte-wise FNV-1a takes 24 ms
 * (docs/performance.md, "Hashing the inputs"). It tells files apart; it
 * is no defence against a file made to collide. */
#ifndef SDGC_CONTENT_HASH_H
#define SDGC_CONTENT_HASH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

uint64_t content_hash(const void *bytes, size_t length);

/* The hash of a whole file's contents, read in pieces. False with errno
 * set when it cannot be opened or read. */
bool content_hash_file(const char *path, uint64_t *out);

#endif
