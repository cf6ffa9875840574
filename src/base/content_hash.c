/* content_hash.c: see content_hash.h. */
#include "content_hash.h"

#include <errno.h>
#include <stdio.h>
#include <xxhash.h>

uint64_t content_hash(const void *bytes, size_t length)
{
	return XXH3_64bits(bytes, length);
}

bool content_hash_file(const char *path, uint64_t *out)
{
	FILE *file = fopen(path, "rb");
	XXH3_state_t *state = file ? XXH3_createState() : NULL;
	bool ok = state && XXH3_64bits_reset(state) == XXH_OK;
	char buf[1 << 16];
	size_t n;
	while (ok && (n = fread(buf, 1, sizeof buf, file)) > 0)
		ok = XXH3_64bits_update(state, buf, n) == XXH_OK;
	int error = file && ferror(file) ? (errno ? errno : EIO) : 0;
	if (ok && !error)
		*out = XXH3_64bits_digest(state);
	XXH3_freeState(state);
	if (file)
		fclose(file);
	if (error)
		errno = error;
	return ok && !error;
}
