/* test_dsl_bad.c: the corpus of bad scenes, as data.
 *
 * Each tests/dsl/bad/NAME.yaml is a scene with one mistake and
 * NAME.expect the first line of the diagnostic it must give, exactly as
 * `file:line:col: error: message`. One cmocka test per file, so a failure
 * names the scene. Adding a case is adding two files. A third, NAME.args,
 * holds options sdgc gets with the scene (test_bad_inputs.sh passes them
 * all); here only `--limit NAME=N` has a meaning, and is applied for that
 * scene alone. Runs from the project
 * root (meson's workdir), where the paths in the .expect files start. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "capture.h"
#include "dsl.h"
#include "plan_limits.h"

#define BAD_DIR "tests/dsl/bad"

/* So that a forgotten corpus (wrong workdir) fails instead of passing. */
enum { MIN_CASES = 15 };

static char *read_line(const char *path)
{
	static char line[1024];
	FILE *file = fopen(path, "r");
	if (!file)
		return NULL;
	char *got = fgets(line, sizeof line, file);
	fclose(file);
	if (got)
		line[strcspn(line, "\n")] = '\0';
	return got;
}

/* The limits as sdgc starts with them; each scene starts from these. */
static struct plan_limits default_limits;

/* The scene's NAME.args, if it has one: each `--limit NAME=N` applied. */
static void apply_args(const char *scene)
{
	char path[512], err[256];
	snprintf(path, sizeof path, "%.*s.args", (int)(strlen(scene) - 5), scene);
	char *line = read_line(path);
	for (char *word = line ? strtok(line, " ") : NULL; word; word = strtok(NULL, " ")) {
		char *value = strtok(NULL, " ");
		if (strcmp(word, "--limit") != 0 || !value)
			fail_msg("%s: only '--limit NAME=N' is understood, not '%s'", path, word);
		if (!plan_limits_set(value, err, sizeof err))
			fail_msg("%s: %s", path, err);
	}
}

static void scene_fails_with_its_expected_first_line(void **state)
{
	const char *scene = *state;
	char expect_path[512], first[1024];
	/* The returns after fail_msg are for GCC's -Wformat-truncation, which
	 * (in the sanitizer builds) does not know that fail_msg never returns. */
	if (!scene) {
		fail_msg("no scene");
		return;
	}
	snprintf(expect_path, sizeof expect_path, "%.*s.expect", (int)(strlen(scene) - 5), scene);
	const char *expected = read_line(expect_path);
	if (!expected) {
		fail_msg("%s has no readable %s", scene, expect_path);
		return;
	}
	char expected_copy[1024];
	snprintf(expected_copy, sizeof expected_copy, "%s", expected);
	expected = expected_copy; /* read_line's buffer is read_line's again below */

	plan_limits = default_limits;
	apply_args(scene);
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	struct plan *plan = dsl_compile_file(scene, &diag);
	plan_limits = default_limits;
	if (plan)
		fail_msg("%s compiled, but it should not", scene);
	assert_true(diag.error_count > 0);
	assert_string_equal(capture_first_line(&capture, first, sizeof first), expected);
	/* The diag must not keep pointing at the freed text. */
	assert_null(diag.source);
}

static int by_name(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every NAME.yaml under BAD_DIR, sorted, as "tests/dsl/bad/NAME.yaml". */
static int list_scenes(char ***out)
{
	DIR *dir = opendir(BAD_DIR);
	int n = 0, cap = 64;
	char **names = malloc((size_t)cap * sizeof(*names));
	struct dirent *entry;
	while (dir && names && (entry = readdir(dir))) {
		size_t len = strlen(entry->d_name);
		if (len < 6 || strcmp(entry->d_name + len - 5, ".yaml") != 0)
			continue;
		if (n == cap)
			names = realloc(names, (size_t)(cap *= 2) * sizeof(*names));
		char *path = malloc(sizeof BAD_DIR + 1 + len);
		sprintf(path, "%s/%s", BAD_DIR, entry->d_name);
		names[n++] = path;
	}
	if (dir)
		closedir(dir);
	qsort(names, (size_t)n, sizeof(*names), by_name);
	*out = names;
	return n;
}

int main(void)
{
	char **scenes;
	default_limits = plan_limits;
	int n = list_scenes(&scenes);
	if (n < MIN_CASES) {
		fprintf(stderr, "found %d bad scenes under %s (run from the project root)\n", n, BAD_DIR);
		return 1;
	}
	struct CMUnitTest *tests = calloc((size_t)n, sizeof(*tests));
	for (int i = 0; i < n; i++) {
		tests[i].name = scenes[i] + sizeof BAD_DIR;
		tests[i].test_func = scene_fails_with_its_expected_first_line;
		tests[i].initial_state = scenes[i];
	}
	int failed = _cmocka_run_group_tests("dsl_bad_scenes", tests, (size_t)n, NULL, NULL);
	for (int i = 0; i < n; i++)
		free(scenes[i]);
	free(scenes);
	free(tests);
	return failed;
}
