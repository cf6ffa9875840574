/* test_randomize.c: domain randomization through the real `sdgc`.
 *
 * Scenes written here into a folder of their own are rendered small
 * (32x32, one subframe) and what the run wrote is read back: two scenes
 * that share one class file write the same classes.json and the ids of
 * that file into their masks, and a third that names the classes.json a
 * run wrote writes it again, byte for byte. The program is found through
 * $SDGC (set by tests/meson.build). */
#include <fcntl.h>
#include <jansson.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmocka.h>

#include "image_io.h"
#include "test_files.h"

enum { SIZE = 32 };

static char dir[64];

static int make_dir(void **state)
{
	(void)state;
	strcpy(dir, "/tmp/sdgc-dr-XXXXXX");
	return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	char command[128];
	snprintf(command, sizeof command, "rm -rf '%s'", dir);
	return system(command) == 0 ? 0 : -1;
}

/* DIR/name, in `out`. */
static const char *in_dir(char *out, size_t size, const char *name)
{
	snprintf(out, size, "%s/%s", dir, name);
	return out;
}

static void put_file(const char *name, const char *text)
{
	char path[256];
	assert_true(test_write_file(in_dir(path, sizeof path, name), text));
}

/* Run $SDGC with `args` (NULL-terminated), its output thrown away; fails
 * the test, with what it said, unless it exits 0. */
static void run_sdgc(const char *const *args)
{
	char *argv[32], said[256];
	assert_true(test_sdgc_argv(args, argv, 32));
	in_dir(said, sizeof said, "stderr.txt");
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		int null_out = open("/dev/null", O_WRONLY);
		int err = open(said, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		dup2(null_out, STDOUT_FILENO);
		dup2(err, STDERR_FILENO);
		execv(argv[0], argv);
		_exit(127);
	}
	int status;
	assert_int_equal(waitpid(pid, &status, 0), pid);
	if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
		char *text = test_read_file(said, NULL);
		fail_msg("%s %s failed:\n%s", argv[0], argv[1], text ? text : "");
	}
}

/* Render DIR/scene (frames 0..n-1) into DIR/out. */
static void render(const char *scene, const char *out, const char *frames)
{
	char scene_path[256], out_path[256];
	const char *args[] = {in_dir(scene_path, sizeof scene_path, scene), "-n", frames, "-o",
			      in_dir(out_path, sizeof out_path, out), NULL};
	run_sdgc(args);
}

static char *read_output(const char *out, const char *file)
{
	char path[512];
	snprintf(path, sizeof path, "%s/%s/%s", dir, out, file);
	char *text = test_read_file(path, NULL);
	if (!text)
		fail_msg("cannot read %s", path);
	return text;
}

/* Does the 8-bit semantic mask of frame 0 in DIR/out hold `id`? */
static bool mask_holds(const char *out, int id)
{
	char path[512], err[256];
	int w, h, c;
	void *pixels = NULL;
	snprintf(path, sizeof path, "%s/%s/semantic/00000000.png", dir, out);
	if (!image_read(path, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof err))
		fail_msg("%s: %s", path, err);
	bool found = false;
	for (int i = 0; i < w * h * c; i++)
		found = found || ((uint8_t *)pixels)[i] == id;
	free(pixels);
	return found;
}

#define SMALL "render: {resolution: [32, 32], subframes: 1}\n" \
	      "camera: {position: [0, 1, 3], look_at: [0, 0.2, 0]}\n" \
	      "lights: [{dome: {radiance: 1}}]\n"

/* Two different scenes with one class file: the same classes.json, and
 * each mask holds the file's ids; classes.json itself as the table gives
 * back the same bytes. */
static void scenes_sharing_a_class_file_agree_on_ids(void **state)
{
	(void)state;
	put_file("table.yaml", "{background: 0, box: {id: 3, color: [0.2, 0.4, 0.6]}, ball: 7, unlabeled: 255}\n");
	put_file("boxes.yaml", "classes: table.yaml\n" SMALL
			       "assets: {crate: {box: [0.6, 0.6, 0.6]}}\n"
			       "objects: [{name: crate, asset: crate, class: box}]\n");
	put_file("balls.yaml", "classes: table.yaml\n" SMALL
			       "assets: {ball: {sphere: {radius: 0.4}}, crate: {box: [0.2, 0.2, 0.2]}}\n"
			       "objects: [{name: ball, asset: ball, class: ball},\n"
			       "          {name: crate, asset: crate, position: [0.6, 0, 0], class: box}]\n");
	render("boxes.yaml", "boxes", "1");
	render("balls.yaml", "balls", "1");
	char *a = read_output("boxes", "classes.json"), *b = read_output("balls", "classes.json");
	assert_string_equal(a, b);
	assert_non_null(strstr(a, "\"name\": \"ball\",\n      \"id\": 7"));
	assert_true(mask_holds("boxes", 3));
	assert_true(mask_holds("balls", 7));
	assert_true(mask_holds("balls", 3));
	put_file("again.yaml", "classes: boxes/classes.json\n" SMALL
			       "assets: {crate: {box: [0.6, 0.6, 0.6]}}\n"
			       "objects: [{name: crate, asset: crate, class: box}]\n");
	render("again.yaml", "again", "1");
	char *c = read_output("again", "classes.json");
	assert_string_equal(a, c);
	free(a);
	free(b);
	free(c);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(scenes_sharing_a_class_file_agree_on_ids),
	};
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
