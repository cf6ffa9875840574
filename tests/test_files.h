/* test_files.h: reading and writing whole files, for the tests that check
 * what the programs wrote, and the small office scene that the tests
 * which run sdgc end to end render. */
#ifndef SDGC_TESTS_TEST_FILES_H
#define SDGC_TESTS_TEST_FILES_H

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* Write `text` to `path`, created or truncated; false if it cannot. */
static inline bool test_write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");
	if (!f)
		return false;
	bool ok = fputs(text, f) >= 0;
	return fclose(f) == 0 && ok;
}

/* `text` (malloc'd, consumed) with its one occurrence of `from` replaced
 * by `to`. A scene the test edits that no longer holds `from` has changed
 * under the test: that stops the test at once, saying so. */
static inline char *test_replace_once(char *text, const char *from, const char *to)
{
	char *at = strstr(text, from);
	if (!at) {
		fprintf(stderr, "'%s' is not in the scene any more: update this test\n", from);
		abort();
	}
	size_t head = (size_t)(at - text), from_len = strlen(from), to_len = strlen(to);
	char *out = malloc(strlen(text) - from_len + to_len + 1);
	if (!out)
		abort();
	memcpy(out, text, head);
	memcpy(out + head, to, to_len);
	strcpy(out + head + to_len, at + from_len);
	free(text);
	return out;
}

/* examples/office (under $SDGC_SOURCE_ROOT) made small enough to render in
 * a moment -- `resolution` ("[32, 32]") and `subframes` ("1") replace the
 * example's -- written as DIR/office.yaml, whose path goes to `scene`. */
static inline bool test_small_office(const char *dir, const char *resolution, const char *subframes,
				     char *scene, size_t scene_size)
{
	char example[512], to[64];
	const char *root = getenv("SDGC_SOURCE_ROOT");
	snprintf(example, sizeof example, "%s/examples/office/scene.yaml", root ? root : ".");
	char *text = test_read_file(example, NULL);
	if (!text)
		return false;
	snprintf(to, sizeof to, "resolution: %s", resolution);
	text = test_replace_once(text, "resolution: [512, 512]", to);
	snprintf(to, sizeof to, "subframes: %s", subframes);
	text = test_replace_once(text, "subframes: 25", to);
	snprintf(scene, scene_size, "%s/office.yaml", dir);
	bool ok = test_write_file(scene, text);
	free(text);
	return ok;
}

/* Make a fresh folder from `path` (a mkdtemp template ending in XXXXXX,
 * filled in), for a test's own files; false if it cannot. */
static inline bool test_make_dir(char *path)
{
	return mkdtemp(path) != NULL;
}

/* Remove the folder `path` and all it holds; false if that fails. */
static inline bool test_remove_dir(const char *path)
{
	char command[512];
	snprintf(command, sizeof command, "rm -rf '%s'", path);
	return system(command) == 0;
}

/* argv for running $SDGC (from meson's environment) with the
 * NULL-terminated `args`: false if SDGC is unset or they do not fit. */
static inline bool test_sdgc_argv(const char *const *args, char **argv, int capacity)
{
	const char *sdgc = getenv("SDGC");
	if (!sdgc)
		return false;
	argv[0] = (char *)sdgc;
	int argc = 1;
	for (; args[argc - 1]; argc++) {
		if (argc + 1 >= capacity)
			return false;
		argv[argc] = (char *)args[argc - 1];
	}
	argv[argc] = NULL;
	return true;
}

#endif
