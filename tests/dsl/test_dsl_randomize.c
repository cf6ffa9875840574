/* test_dsl_randomize.c: the scene keys of domain randomization, through
 * the compiler's public header.
 *
 * Each test writes the files a scene names (class tables, images) into a
 * folder of its own under /tmp, compiles scenes that name them, and checks
 * the plan against what the same scene written inline gives, or the exact
 * error, naming the file, line and column where the mistake is. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "capture.h"
#include "dsl.h"
#include "test_files.h"

static char dir[64];

static int make_dir(void **state)
{
	(void)state;
	strcpy(dir, "/tmp/sdgc-dsl-dr-XXXXXX");
	return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	char command[128];
	snprintf(command, sizeof command, "rm -rf '%s'", dir);
	return system(command) == 0 ? 0 : -1;
}

/* DIR/name holding `text`. */
static void put_file(const char *name, const char *text)
{
	char path[256];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	assert_true(test_write_file(path, text));
}

/* The scene `text` as if it were the file DIR/scene.yaml, so the names in
 * it are relative to DIR; NULL with the diagnostics in `capture`. */
static struct plan *compile_in_dir(const char *text, struct capture *capture)
{
	char name[256];
	struct diag diag;
	snprintf(name, sizeof name, "%s/scene.yaml", dir);
	capture_init(capture, &diag);
	return dsl_compile_string(name, text, strlen(text), &diag);
}

static struct plan *must_compile_in_dir(const char *text)
{
	struct capture capture;
	struct plan *plan = compile_in_dir(text, &capture);
	if (!plan)
		fail_msg("did not compile:\n%s", capture.text);
	return plan;
}

/* The first line of what compiling `text` said, with DIR/ taken out. */
static void assert_first_error(const char *text, const char *expected)
{
	struct capture capture;
	char line[512];
	struct plan *plan = compile_in_dir(text, &capture);
	assert_null(plan);
	capture_first_line(&capture, line, sizeof line);
	const char *shown = strncmp(line, dir, strlen(dir)) == 0 ? line + strlen(dir) + 1 : line;
	if (strcmp(shown, expected) != 0)
		fail_msg("expected\n  %s\ngot\n  %s", expected, capture.text);
}

#define CAMERA "camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
#define TABLE "{background: 0, box: {id: 3, color: [0.2, 0.4, 0.6]}, ball: 7, unlabeled: 255}"

static void assert_same_classes(const struct plan *a, const struct plan *b)
{
	assert_int_equal(a->class_count, b->class_count);
	for (int c = 0; c < a->class_count; c++) {
		assert_string_equal(a->classes[c].name, b->classes[c].name);
		assert_int_equal(a->classes[c].id, b->classes[c].id);
		assert_int_equal(a->classes[c].has_color, b->classes[c].has_color);
		assert_float_equal(a->classes[c].color.x, b->classes[c].color.x, 1e-6);
	}
	assert_int_equal(a->background_id, b->background_id);
	assert_int_equal(a->unlabeled_id, b->unlabeled_id);
}

/* classes: FILE gives the table written inline, from a YAML mapping and
 * from the classes.json a run writes, and the file is one of the inputs. */
static void class_file_gives_the_inline_table(void **state)
{
	(void)state;
	put_file("table.yaml", TABLE "\n");
	put_file("classes.json",
		 "{\"classes\": [{\"name\": \"background\", \"id\": 0},\n"
		 " {\"name\": \"box\", \"id\": 3, \"color\": [51, 102, 153]},\n"
		 " {\"name\": \"ball\", \"id\": 7}, {\"name\": \"unlabeled\", \"id\": 255}],\n"
		 " \"background\": 0, \"unlabeled\": 255}\n");
	struct plan *inline_table = must_compile_in_dir("classes: " TABLE "\n" CAMERA);
	struct plan *yaml = must_compile_in_dir("classes: table.yaml\n" CAMERA);
	struct plan *json = must_compile_in_dir("classes: classes.json\n" CAMERA);
	assert_same_classes(inline_table, yaml);
	assert_same_classes(inline_table, json);
	assert_int_equal(yaml->input_count, 1);
	assert_string_equal(yaml->inputs[0].path, "table.yaml");
	plan_destroy(inline_table);
	plan_destroy(yaml);
	plan_destroy(json);
}

/* A mistake inside the class file is reported at its line in that file;
 * a file that is not there is reported once, at the scene's line. */
static void class_file_errors_name_the_file_line_and_column(void **state)
{
	(void)state;
	put_file("bad.yaml", "background: 0\nbox: {id: x}\nunlabeled: 255\n");
	assert_first_error("classes: bad.yaml\n" CAMERA,
			   "bad.yaml:2:11: error: expected a number for classes.box.id, got 'x'");
	put_file("taken.json", "{\"classes\": [{\"name\": \"background\", \"id\": 0},\n"
			       "  {\"name\": \"unlabeled\", \"id\": 0}]}\n");
	assert_first_error("classes: taken.json\n" CAMERA,
			   "taken.json:2:3: error: class id 0 is already used by 'background'");
	put_file("wrong.json", "{\"classes\": [{\"name\": \"background\", \"id\": 0},\n"
			       "  {\"name\": \"unlabeled\", \"id\": 255}], \"unlabeled\": 254}\n");
	assert_first_error("classes: wrong.json\n" CAMERA,
			   "wrong.json:2:51: error: unlabeled is 254 here, but the class 'unlabeled' has id 255");
	struct capture capture;
	assert_null(compile_in_dir("classes: nowhere.yaml\n" CAMERA
				   "assets: {a: {box: [1, 1, 1]}}\nobjects: [{name: o, asset: a, class: box}]\n",
				   &capture));
	assert_int_equal(capture.count, 1);
	assert_non_null(strstr(capture.text, "scene.yaml:1:10: error: cannot read the class table"));
	put_file("empty.yaml", "");
	assert_first_error("classes: empty.yaml\n" CAMERA,
			   "empty.yaml: error: the class table is empty: expected a mapping of classes");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(class_file_gives_the_inline_table),
		cmocka_unit_test(class_file_errors_name_the_file_line_and_column),
	};
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
