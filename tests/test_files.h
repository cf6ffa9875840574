/* test_files.h: reading and writing whole files, for the tests that check
 * what the programs wrote. */
#ifndef SDGC_TESTS_TEST_FILES_H
#define SDGC_TESTS_TEST_FILES_H

#include <stdio.h>
#include <stdlib.h>

/* The whole file, NUL-terminated, malloc'd; NULL if it cannot be read.
 * *length (if not NULL) gets its size in bytes. */
static inline char *test_read_file(const char *path, size_t *length)
{
	if (length)
		*length = 0;
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fseek(f, 0, SEEK_SET);
	char *text = n >= 0 ? malloc((size_t)n + 1) : NULL;
	if (text && fread(text, 1, (size_t)n, f) != (size_t)n) {
		free(text);
		text = NULL;
	}
	if (text)
		text[n] = '\0';
	fclose(f);
	if (length && text)
		*length = (size_t)n;
	return text;
}

#endif
