/* test_views.c: several cameras, through the real `sdgc` program.
 *
 * A small scene (32x32, 2 subframes) with a table, scattered props and a
 * lamp, seen by `cameras:` -- a randomly placed "left" camera, a "right"
 * one mounted beside it (follow + offset) and an orbiting "top" one -- is
 * rendered for real and read back:
 *   - every frame has one manifest line per view, in the cameras' order,
 *     each naming its own files (rgb/00000003.left.png), all of them there;
 *   - the views of a frame show the same scene: the same lights, instances
 *     (ids, names, classes, assets) and key; the pixels of an instance id
 *     carry that instance's class in every view's semantic mask; only the
 *     camera differs, and "right" stands exactly at its offset from "left";
 *   - adding a camera, or listing it first, leaves the other views' files
 *     and lines byte for byte the same;
 *   - a scene with one `camera:` writes no view anywhere, and its images
 *     equal those of the same fixed camera given as a one-entry `cameras:`;
 *   - -j 1 and -j 2 give the same bytes, and -o - streams the same files;
 *   - --resume after a manifest cut between two views of a frame, and
 *     after SIGKILLs, ends in the uninterrupted folder, byte for byte;
 *   - shards joined by sdgc-merge give the single run's frames.jsonl;
 *   - --plan prints every view's camera, --check lists the cameras;
 *   - classes.json carries the colours the scene declares, 8-bit, and no
 *     colour for a class that declares none; sdgc-preview paints with it.
 * $SDGC, $SDGC_MERGE and $SDGC_TOOLS name the programs (tests/meson.build). */
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <cmocka.h>

#include "image_io.h"
#include "tools/tool_run.h"

enum { SIZE = 32, FRAMES = 6 };

static char root[256];

/* The scene, with `%s` where the cameras go. The crate's class declares a
 * preview colour, the props' does not. */
static const char scene_text[] =
	"render: {resolution: [32, 32], subframes: 2, max_bounces: 2}\n"
	"classes:\n"
	"  background: 0\n"
	"  crate: {id: 1, color: [1, 0.5, 0]}\n"
	"  props: 7\n"
	"  unlabeled: 255\n"
	"materials:\n"
	"  grey: {diffuse: [0.6, 0.6, 0.6]}\n"
	"  paint: {diffuse: {uniform: [[0.1, 0.1, 0.1], [0.9, 0.9, 0.9]]}}\n"
	"assets:\n"
	"  slab: {box: [4, 0.1, 4]}\n"
	"  crate: {box: [0.6, 0.5, 0.6]}\n"
	"  ball: {sphere: {radius: 0.08}}\n"
	"  mug: {cylinder: {radius: 0.06, height: 0.12}}\n"
	"objects:\n"
	"  - {name: floor, asset: slab, position: [0, -0.05, 0], material: grey}\n"
	"  - {name: crate, asset: crate, position: {uniform: [[-0.2, 0.25, -0.2], [0.2, 0.25, 0.2]]},\n"
	"     rotation: {uniform: [[0, 0, 0], [0, 90, 0]]}, material: paint, class: crate}\n"
	"scatter:\n"
	"  - name: props\n"
	"    assets: [ball, mug]\n"
	"    count: {uniform_int: [2, 6]}\n"
	"    onto: {rectangle: {x: [-1.2, 1.2], z: [-1.2, 1.2], height: 0}}\n"
	"    no_overlap: true\n"
	"    material: paint\n"
	"    class: props\n"
	"lights:\n"
	"  - sphere: {position: [1, 3, 1], radius: 0.1, power: {uniform: [60, 160]}, temperature: 4000}\n"
	"  - dome: {radiance: 0.05}\n"
	"%s";

static const char left_camera[] =
	"  - {name: left, fov_y: 55, position: {uniform: [[-1.5, 1.2, 2.0], [1.5, 2.0, 3.0]]},\n"
	"     look_at: [0, 0.2, 0], roll: {uniform: [-5, 5]}}\n";
static const char right_camera[] = "  - {name: right, follow: left, offset: [0.12, 0, 0], focal_length: 30}\n";
static const char top_camera[] =
	"  - {name: top, orbit: {target: [0, 0, 0], azimuth: {uniform: [0, 360]}, elevation: 60, distance: 3.5}}\n";

/* ---- Helpers ------------------------------------------------------------ */

static void write_scene(const char *name, const char *cameras, char *path, size_t size)
{
	char *text = malloc(sizeof scene_text + strlen(cameras));
	if (!text) {
		fail_msg("out of memory");
		return; /* for GCC's -Wformat-overflow: fail_msg never returns */
	}
	sprintf(text, scene_text, cameras);
	snprintf(path, size, "%s/%s.yaml", root, name);
	spit(path, text, strlen(text));
	free(text);
}

/* `cameras:` followed by the given entries (NULL-terminated). */
static void write_cameras_scene(const char *name, char *path, size_t size, ...)
{
	char cameras[2048] = "cameras:\n";
	va_list list;
	va_start(list, size);
	for (const char *c; (c = va_arg(list, const char *));)
		strcat(cameras, c);
	va_end(list);
	write_scene(name, cameras, path, size);
}

/* Render `scene` into root/<out>, -n frames; extra arguments after. */
static void render(const char *scene, const char *out, const char *frames, const char *extra)
{
	char folder[400];
	snprintf(folder, sizeof folder, "%s/%s", root, out);
	struct run_result r = extra ? run_program(root, "sdgc", scene, "-n", frames, "-o", folder, extra, NULL)
				    : run_program(root, "sdgc", scene, "-n", frames, "-o", folder, NULL);
	if (r.status != 0)
		fail_msg("sdgc %s -> %s: exit %d: %s", scene, out, r.status, r.err);
	run_result_finish(&r);
}

static char *read_in(const char *out, const char *file, size_t *length)
{
	char path[600];
	snprintf(path, sizeof path, "%s/%s/%s", root, out, file);
	char *text = test_read_file(path, length);
	if (!text)
		fail_msg("cannot read %s", path);
	return text;
}

static json_t *manifest(const char *out)
{
	char *text = read_in(out, "frames.jsonl", NULL);
	json_t *list = json_array();
	for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
		json_t *frame = json_loads(line, 0, NULL);
		assert_non_null(frame);
		json_array_append_new(list, frame);
	}
	free(text);
	return list;
}

/* The manifest's lines as text, one string each (malloc'd array). */
static char **manifest_lines(const char *out, int *count)
{
	char *text = read_in(out, "frames.jsonl", NULL);
	char **lines = calloc(1024, sizeof *lines);
	*count = 0;
	for (char *line = strtok(text, "\n"); line && *count < 1024; line = strtok(NULL, "\n"))
		lines[(*count)++] = strdup(line);
	free(text);
	return lines;
}

static void free_lines(char **lines, int count)
{
	for (int i = 0; i < count; i++)
		free(lines[i]);
	free(lines);
}

static void assert_same_file(const char *out_a, const char *out_b, const char *file)
{
	size_t na, nb;
	char *a = read_in(out_a, file, &na), *b = read_in(out_b, file, &nb);
	if (na != nb || memcmp(a, b, na) != 0)
		fail_msg("%s differs between %s and %s", file, out_a, out_b);
	free(a);
	free(b);
}

static int shell(const char *fmt, ...)
{
	char command[2048];
	va_list list;
	va_start(list, fmt);
	vsnprintf(command, sizeof command, fmt, list);
	va_end(list);
	int status = system(command);
	return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void assert_same_tree(const char *out_a, const char *out_b)
{
	if (shell("diff -r -q '%s/%s' '%s/%s' >&2", root, out_a, root, out_b) != 0)
		fail_msg("%s and %s differ", out_a, out_b);
}

/* An id mask; this scene's ids all fit in a byte, so its masks are 8-bit
 * PNGs, read as they are (image_read would scale them to 16 bits). */
static uint8_t *read_mask(const char *out, const char *file)
{
	char path[600], err[256];
	snprintf(path, sizeof path, "%s/%s/%s", root, out, file);
	int w, h, c;
	void *pixels;
	if (!image_read(path, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof err))
		fail_msg("%s: %s", path, err);
	assert_int_equal(w, SIZE);
	assert_int_equal(h, SIZE);
	assert_int_equal(c, 1);
	return pixels;
}

static const char *file_of(const json_t *line, const char *kind)
{
	return json_string_value(json_object_get(json_object_get(line, "files"), kind));
}

static int count_lines(const char *path)
{
	char *text = test_read_file(path, NULL);
	int lines = 0;
	for (const char *c = text; c && *c; c++)
		lines += *c == '\n';
	free(text);
	return lines;
}

/* ---- Set-up: the reference dataset ------------------------------------- */

static char stereo[400];

static int setup(void **state)
{
	(void)state;
	make_scratch(root, sizeof root, "views");
	write_cameras_scene("stereo", stereo, sizeof stereo, left_camera, right_camera, top_camera, NULL);
	char folder[400];
	snprintf(folder, sizeof folder, "%s/ref", root);
	struct run_result r = run_program(root, "sdgc", stereo, "-n", "6", "-o", folder, "-j", "2", NULL);
	if (r.status != 0) {
		fprintf(stderr, "sdgc failed: %s\n", r.err);
		return -1;
	}
	run_result_finish(&r);
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	remove_tree(root);
	return 0;
}

/* ---- Tests -------------------------------------------------------------- */

static const char *const views[] = {"left", "right", "top"};

static void every_frame_has_every_view(void **state)
{
	(void)state;
	json_t *lines = manifest("ref");
	assert_int_equal(json_array_size(lines), FRAMES * 3);
	for (int i = 0; i < FRAMES; i++) {
		for (int v = 0; v < 3; v++) {
			const json_t *line = json_array_get(lines, (size_t)(3 * i + v));
			assert_int_equal(json_integer_value(json_object_get(line, "index")), i);
			assert_string_equal(json_string_value(json_object_get(line, "view")), views[v]);
			const char *kinds[] = {"rgb", "semantic", "instance", "depth"};
			const char *ext[] = {"png", "png", "png", "exr"};
			for (int k = 0; k < 4; k++) {
				char want[64], path[600];
				snprintf(want, sizeof want, "%s/%08d.%s.%s", kinds[k], i, views[v], ext[k]);
				assert_string_equal(file_of(line, kinds[k]), want);
				snprintf(path, sizeof path, "%s/ref/%s", root, want);
				if (access(path, R_OK) != 0)
					fail_msg("frame %d, view %s: %s is missing", i, views[v], path);
			}
		}
	}
	/* dataset.json lists the views in line order; the folders hold
	 * exactly the listed files and nothing else. */
	char *dataset = read_in("ref", "dataset.json", NULL);
	assert_non_null(strstr(dataset, "\"views\": [\n    \"left\",\n    \"right\",\n    \"top\"\n  ]"));
	free(dataset);
	assert_int_equal(shell("test $(ls '%s/ref/rgb' | wc -l) -eq %d", root, FRAMES * 3), 0);
	json_decref(lines);
}

/* The same sampled scene in every view: everything but the camera, the
 * files and the per-view pixel truth is equal, and each instance id's
 * pixels carry its class in the semantic mask of every view. */
static void views_of_a_frame_show_the_same_scene(void **state)
{
	(void)state;
	json_t *lines = manifest("ref");
	int visible_in_two = 0;
	for (int i = 0; i < FRAMES; i++) {
		const json_t *first = json_array_get(lines, (size_t)(3 * i));
		for (int v = 0; v < 3; v++) {
			const json_t *line = json_array_get(lines, (size_t)(3 * i + v));
			assert_true(json_equal(json_object_get(line, "key"), json_object_get(first, "key")));
			assert_true(json_equal(json_object_get(line, "lights"), json_object_get(first, "lights")));
			const json_t *a = json_object_get(first, "instances"), *b = json_object_get(line, "instances");
			assert_int_equal(json_array_size(a), json_array_size(b));
			int seen_here = 0;
			for (size_t k = 0; k < json_array_size(a); k++) {
				const char *same[] = {"id", "name", "class", "class_id", "asset"};
				for (size_t f = 0; f < sizeof same / sizeof same[0]; f++)
					assert_true(json_equal(json_object_get(json_array_get(a, k), same[f]),
							       json_object_get(json_array_get(b, k), same[f])));
				seen_here += json_integer_value(json_object_get(json_array_get(b, k), "pixels")) > 0;
			}
			if (v > 0 && seen_here >= 2)
				visible_in_two++;
			/* Instance ids and classes agree pixel for pixel. */
			uint8_t *ids = read_mask("ref", file_of(line, "instance"));
			uint8_t *classes = read_mask("ref", file_of(line, "semantic"));
			for (int p = 0; p < SIZE * SIZE; p++) {
				if (ids[p] == 0)
					continue;
				const json_t *in = json_array_get(a, (size_t)ids[p] - 1);
				assert_int_equal(json_integer_value(json_object_get(in, "id")), ids[p]);
				assert_int_equal(json_integer_value(json_object_get(in, "class_id")), classes[p]);
			}
			free(ids);
			free(classes);
		}
		/* Only the camera differs; right stands 0.12 m along left's
		 * right axis (the matrix's first column), looking the same way. */
		const json_t *left = json_object_get(json_array_get(lines, (size_t)(3 * i)), "camera");
		const json_t *right = json_object_get(json_array_get(lines, (size_t)(3 * i + 1)), "camera");
		const json_t *top = json_object_get(json_array_get(lines, (size_t)(3 * i + 2)), "camera");
		assert_false(json_equal(left, top));
		const json_t *ml = json_object_get(left, "cam_to_world"), *mr = json_object_get(right, "cam_to_world");
		assert_non_null(ml);
		for (int r = 0; r < 3; r++) {
			const json_t *rl = json_array_get(ml, (size_t)r), *rr = json_array_get(mr, (size_t)r);
			for (int c = 0; c < 3; c++)
				assert_float_equal(json_real_value(json_array_get(rr, (size_t)c)),
						   json_real_value(json_array_get(rl, (size_t)c)), 1e-6);
			double want = json_real_value(json_array_get(rl, 3)) + 0.12 * json_real_value(json_array_get(rl, 0));
			assert_float_equal(json_real_value(json_array_get(rr, 3)), want, 1e-5);
		}
		assert_false(json_equal(json_object_get(left, "fy"), json_object_get(right, "fy"))); /* own lens */
	}
	assert_true(visible_in_two >= FRAMES); /* the views do see several of the same objects */
	json_decref(lines);
}

/* Each view draws from streams keyed by its name: adding "top", or
 * listing it first, changes nothing of left's and right's. */
static void adding_a_camera_changes_no_other_view(void **state)
{
	(void)state;
	char pair[400], reordered[400];
	write_cameras_scene("pair", pair, sizeof pair, left_camera, right_camera, NULL);
	write_cameras_scene("reordered", reordered, sizeof reordered, top_camera, left_camera, right_camera, NULL);
	render(pair, "pair", "6", NULL);
	render(reordered, "reordered", "6", NULL);
	int n_ref, n_pair, n_re;
	char **ref = manifest_lines("ref", &n_ref), **two = manifest_lines("pair", &n_pair),
	     **re = manifest_lines("reordered", &n_re);
	assert_int_equal(n_pair, FRAMES * 2);
	assert_int_equal(n_re, FRAMES * 3);
	for (int i = 0; i < FRAMES; i++) {
		for (int v = 0; v < 2; v++) {
			assert_string_equal(two[2 * i + v], ref[3 * i + v]);
			assert_string_equal(re[3 * i + 1 + v], ref[3 * i + v]);
			const char *kinds[] = {"rgb", "semantic", "instance", "depth"};
			const char *ext[] = {"png", "png", "png", "exr"};
			for (int k = 0; k < 4; k++) {
				char file[64];
				snprintf(file, sizeof file, "%s/%08d.%s.%s", kinds[k], i, views[v], ext[k]);
				assert_same_file("ref", "pair", file);
				assert_same_file("ref", "reordered", file);
			}
		}
		assert_string_equal(re[3 * i], ref[3 * i + 2]); /* and top is top wherever it is listed */
	}
	free_lines(ref, n_ref);
	free_lines(two, n_pair);
	free_lines(re, n_re);
}

/* `camera:` writes what it always wrote: no view in names, lines or
 * dataset.json. A fixed camera draws nothing, so the same camera as the
 * one entry of `cameras:` gives the very same pixels. */
static void one_camera_writes_no_view(void **state)
{
	(void)state;
	static const char fixed[] = "position: [0.5, 1.6, 2.4], look_at: [0, 0.2, 0], fov_y: 50}\n";
	char one[400], listed[400], text[256];
	snprintf(text, sizeof text, "camera: {%s", fixed);
	write_scene("one", text, one, sizeof one);
	snprintf(text, sizeof text, "cameras:\n  - {name: only, %s", fixed);
	write_scene("listed", text, listed, sizeof listed);
	render(one, "one", "3", NULL);
	render(listed, "listed", "3", NULL);
	json_t *lines = manifest("one");
	assert_int_equal(json_array_size(lines), 3);
	for (int i = 0; i < 3; i++) {
		const json_t *line = json_array_get(lines, (size_t)i);
		char want[64];
		snprintf(want, sizeof want, "rgb/%08d.png", i);
		assert_string_equal(file_of(line, "rgb"), want);
		assert_null(json_object_get(line, "view"));
		const char *kinds[] = {"rgb", "semantic", "instance", "depth"};
		for (int k = 0; k < 4; k++) {
			char a[64], b[64];
			snprintf(a, sizeof a, "%s", file_of(line, kinds[k]));
			const char *dot = strrchr(a, '.');
			snprintf(b, sizeof b, "%.*s.only%s", (int)(dot - a), a, dot);
			size_t na, nb;
			char *ta = read_in("one", a, &na), *tb = read_in("listed", b, &nb);
			assert_int_equal(na, nb);
			assert_memory_equal(ta, tb, na);
			free(ta);
			free(tb);
		}
	}
	char *dataset = read_in("one", "dataset.json", NULL);
	assert_null(strstr(dataset, "\"views\""));
	free(dataset);
	json_decref(lines);
}

static void thread_count_changes_no_byte(void **state)
{
	(void)state;
	render(stereo, "j1", "6", "-j1");
	assert_same_tree("ref", "j1");
}

/* The names in the stream of two frames that match `pattern` (grep's),
 * in order, each followed by a space. */
static void assert_streamed_names(const char *pattern, const char *expected)
{
	assert_int_equal(shell("'%s' '%s' -n 2 -o - 2>/dev/null | tar -t | grep '%s' | tr '\\n' ' ' > '%s/list'",
			       getenv("SDGC"), stereo, pattern, root), 0);
	char *list = read_in(".", "list", NULL);
	assert_string_equal(list, expected);
	free(list);
}

/* -o - streams the views' files, in (frame, view) order, to the same tree
 * (beside the samples' names of the same files, and __meta__/), each view
 * a sample of its own. */
static void tar_stream_holds_every_view(void **state)
{
	(void)state;
	assert_int_equal(shell("mkdir '%s/tar' && '%s' '%s' -n 6 -o - 2>/dev/null | tar -x -C '%s/tar' && "
			       "cd '%s/tar' && rm -r __meta__ [0-9]*", root, getenv("SDGC"), stereo, root, root), 0);
	assert_same_tree("ref", "tar");
	assert_streamed_names("^0.*json$", "00000000_left.json 00000000_right.json 00000000_top.json "
					   "00000001_left.json 00000001_right.json 00000001_top.json ");
	assert_streamed_names("^rgb/.", "rgb/00000000.left.png rgb/00000000.right.png rgb/00000000.top.png "
					"rgb/00000001.left.png rgb/00000001.right.png rgb/00000001.top.png ");
}

/* A run killed after view "left" of frame 3 was claimed but before
 * "right": resume renders frame 3 again, whole. */
static void resume_after_a_frame_cut_between_views(void **state)
{
	(void)state;
	assert_int_equal(shell("cp -r '%s/ref' '%s/cut' && head -n 10 '%s/ref/frames.jsonl' > '%s/cut/frames.jsonl'",
			       root, root, root, root), 0);
	assert_int_equal(shell("rm '%s/cut/rgb/00000003.right.png' '%s/cut/rgb/00000004.left.png'", root, root), 0);
	char folder[400];
	snprintf(folder, sizeof folder, "%s/cut", root);
	struct run_result r = run_program(root, "sdgc", stereo, "-n", "6", "-o", folder, "--resume", NULL);
	assert_int_equal(r.status, 0);
	/* Lines 0..8 are frames 0..2, whole; line 9 (frame 3, left) is cut. */
	assert_non_null(strstr(r.err, "holds frames 0..2; resuming at frame 3"));
	run_result_finish(&r);
	assert_same_tree("ref", "cut");
}

/* SIGKILL anywhere (inside a frame's views too), then --resume, again and
 * again: the folder ends byte for byte the uninterrupted one. */
static void sigkill_then_resume_with_views(void **state)
{
	(void)state;
	char out[400], count[500];
	render(stereo, "long", "40", NULL);
	snprintf(out, sizeof out, "%s/killed", root);
	snprintf(count, sizeof count, "%s/frames.jsonl", out);
	const char *args[] = {stereo, "-n", "40", "-o", out, "--resume", "-j", "1", NULL};
	unsigned seed = (unsigned)time(NULL);
	print_message("kill times from seed %u\n", seed);
	srand(seed);
	int mid_run = 0, last = -1;
	for (int k = 0; k < 8; k++) {
		struct started s = start_program(root, "kill", "sdgc", args);
		/* Wait for a random number of lines, up to the whole run's 120. */
		int target = 15 * k + rand() % 15, lines = 0;
		for (int waited = 0; (lines = count_lines(count)) < target && waited < 4000; waited++)
			nanosleep(&(struct timespec){0, 500000}, NULL);
		nanosleep(&(struct timespec){0, (long)(rand() % 3000) * 1000L}, NULL);
		kill(s.pid, SIGKILL);
		struct run_result r = finish_program(&s);
		lines = count_lines(count);
		mid_run += r.status == 128 + SIGKILL && lines > 0 && lines < 120 && lines != last;
		last = lines;
		run_result_finish(&r);
	}
	print_message("%d kills inside the run\n", mid_run);
	assert_true(mid_run >= 3);
	struct run_result r = run_program(root, "sdgc", stereo, "-n", "40", "-o", out, "--resume", NULL);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
	assert_same_tree("long", "killed");
}

/* Three shards and sdgc-merge: the single run's manifest, byte for byte;
 * a view's file removed makes its frame missing. */
static void shards_merge_with_views(void **state)
{
	(void)state;
	const char *merge = getenv("SDGC_MERGE");
	assert_non_null(merge);
	char folder[400];
	snprintf(folder, sizeof folder, "%s/shards", root);
	const char *shard[] = {"0/3", "1/3", "2/3"};
	for (int i = 0; i < 3; i++) {
		struct run_result r = run_program(root, "sdgc", stereo, "-n", "6", "-o", folder, "--shard", shard[i], NULL);
		assert_int_equal(r.status, 0);
		run_result_finish(&r);
	}
	assert_int_equal(shell("'%s' -n 6 '%s' 2>/dev/null", merge, folder), 0);
	assert_same_file("ref", "shards", "frames.jsonl");
	assert_int_equal(shell("rm '%s/rgb/00000004.top.png' && '%s' -n 6 '%s' 2> '%s/merge.err'", folder, merge,
			       folder, root), 75); /* incomplete: render what is missing, merge again */
	assert_int_equal(shell("grep -q -- '--first 4 -n 1 ' '%s/merge.err'", root), 0);
}

static void plan_and_check_show_the_cameras(void **state)
{
	(void)state;
	struct run_result r = run_program(root, "sdgc", stereo, "-n", "2", "--plan", NULL);
	assert_int_equal(r.status, 0);
	char *second = strchr(r.out, '\n');
	assert_non_null(second);
	*second = '\0';
	json_t *frame = json_loads(r.out, 0, NULL);
	assert_non_null(frame);
	assert_null(json_object_get(frame, "camera"));
	const json_t *cameras = json_object_get(frame, "cameras");
	assert_int_equal(json_object_size(cameras), 3);
	/* The same camera the manifest's line of frame 0, view right, has. */
	json_t *lines = manifest("ref");
	const json_t *right = json_object_get(json_array_get(lines, 1), "camera");
	assert_float_equal(json_real_value(json_object_get(json_object_get(cameras, "right"), "fy")),
			   json_real_value(json_object_get(right, "fy")), 1e-4);
	json_decref(lines);
	json_decref(frame);
	run_result_finish(&r);
	r = run_program(root, "sdgc", stereo, "--check", NULL);
	assert_int_equal(r.status, 0);
	assert_non_null(strstr(r.out, "cameras: 3 views of every frame\n"));
	assert_non_null(strstr(r.out, "  left                 fov_y 55 deg, position\n"));
	assert_non_null(strstr(r.out, "  right                focal_length 30 mm on a 24 mm sensor, follows left at "
				  "[0.12, 0, 0]\n"));
	assert_non_null(strstr(r.out, "  top                  fov_y 60 deg, orbit\n"));
	run_result_finish(&r);
}

/* classes.json: "color" in 8-bit sRGB for the class that declares one,
 * none for the others; sdgc-preview paints the crate in it. */
static void class_colours_in_classes_json(void **state)
{
	(void)state;
	char *text = read_in("ref", "classes.json", NULL);
	json_t *classes = json_loads(text, 0, NULL);
	free(text);
	assert_non_null(classes);
	const json_t *list = json_object_get(classes, "classes");
	assert_int_equal(json_array_size(list), 4);
	for (size_t i = 0; i < json_array_size(list); i++) {
		const json_t *c = json_array_get(list, i);
		const json_t *color = json_object_get(c, "color");
		if (strcmp(json_string_value(json_object_get(c, "name")), "crate") == 0) {
			assert_int_equal(json_array_size(color), 3);
			assert_int_equal(json_integer_value(json_array_get(color, 0)), 255);
			assert_int_equal(json_integer_value(json_array_get(color, 1)), 128);
			assert_int_equal(json_integer_value(json_array_get(color, 2)), 0);
		} else {
			assert_null(color);
		}
	}
	json_decref(classes);

	/* The sheet holds the crate's colour wherever the mask has the crate;
	 * with no colour of its own it would be the hue tool_class_colour
	 * gives id 1, which is not (255, 128, 0). */
	char sheet[400], folder[400], err[256];
	snprintf(sheet, sizeof sheet, "%s/sheet.png", root);
	snprintf(folder, sizeof folder, "%s/ref", root);
	struct run_result r = run_program(root, "sdgc-preview", "-o", sheet, "-n", "3", "--tile", "32", folder, NULL);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
	int w, h, c;
	void *pixels;
	assert_true(image_read(sheet, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof err));
	long orange = 0;
	for (long p = 0; p < (long)w * h; p++) {
		const uint8_t *px = (const uint8_t *)pixels + 3 * p;
		orange += px[0] == 255 && px[1] == 128 && px[2] == 0;
	}
	free(pixels);
	assert_true(orange > 50); /* the legend's swatch and the crates of three rows */
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(every_frame_has_every_view),
		cmocka_unit_test(views_of_a_frame_show_the_same_scene),
		cmocka_unit_test(adding_a_camera_changes_no_other_view),
		cmocka_unit_test(one_camera_writes_no_view),
		cmocka_unit_test(thread_count_changes_no_byte),
		cmocka_unit_test(tar_stream_holds_every_view),
		cmocka_unit_test(resume_after_a_frame_cut_between_views),
		cmocka_unit_test(sigkill_then_resume_with_views),
		cmocka_unit_test(shards_merge_with_views),
		cmocka_unit_test(plan_and_check_show_the_cameras),
		cmocka_unit_test(class_colours_in_classes_json),
	};
	return cmocka_run_group_tests_name("several cameras through the real sdgc", tests, setup, teardown);
}
