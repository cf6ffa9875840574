/* test_e2e.c: the whole pipeline, through the real `sdgc` program.
 *
 * The office example, made small (64x64, 4 subframes) by editing a copy of
 * examples/office/scene.yaml, is rendered for real -- real YAML, real Embree,
 * real PNG and EXR files -- and the output is read back and checked:
 *   - every frame has its four files and its manifest line, in order;
 *   - semantic masks hold only the declared ids {0, 1, 2, 255}, and the
 *     table and the props are visible in at least 90 of 100 frames;
 *   - each instance's pixel count and tight box in the manifest agree with
 *     the instance mask exactly, and its class with the semantic mask;
 *   - -j 1 and -j 2, and a 3-frame and a 100-frame run, give identical bytes;
 *   - so do -j 1 and -j 2, two shards and --first with the props resting
 *     on faces (rotation: resting), and for the examples that randomize
 *     textures, skies, materials, lenses and sensors (office-dr, real-lens),
 *     and with adaptive subframes, whose counts are an output too;
 *   - peak memory does not grow with the number of frames;
 *   - JPEG, linear EXR, millimetre PNG depth and a 16-bit semantic mask
 *     hold the same frame as the default formats;
 *   - a malformed scene and a bad command line get their exit codes.
 * The program is found through $SDGC, the source tree through
 * $SDGC_SOURCE_ROOT (both set by tests/meson.build). */
#include <errno.h>
#include <fcntl.h>
#include <glob.h>
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmocka.h>

#include "image_io.h"
#include "test_files.h"

enum { SIZE = 64, FRAMES = 100 };

static char tmp[256];
static char scene[300];

/* ---- Helpers ------------------------------------------------------------ */


static void write_text(const char *path, const char *text)
{
	assert_true(test_write_file(path, text));
}

/* Run $SDGC with args; stderr goes to `stderr_path` if given. Returns the
 * exit status; *max_rss_kb gets the child's peak resident memory. */
static int run_sdgc(const char *stderr_path, long *max_rss_kb, const char *const *args)
{
	char *argv[32];
	assert_true(test_sdgc_argv(args, argv, 32));
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		int null_out = open("/dev/null", O_WRONLY);
		dup2(null_out, STDOUT_FILENO);
		if (stderr_path) {
			int fd = open(stderr_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
			dup2(fd, STDERR_FILENO);
		}
		execv(argv[0], argv);
		_exit(127);
	}
	int status;
	struct rusage usage;
	assert_int_equal(wait4(pid, &status, 0, &usage), pid);
	if (max_rss_kb)
		*max_rss_kb = usage.ru_maxrss;
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static void path_of(char *out, size_t size, const char *dir, const char *kind, int index, const char *ext)
{
	snprintf(out, size, "%s/%s/%08d.%s", dir, kind, index, ext);
}

static void assert_same_file(const char *a, const char *b)
{
	size_t na, nb;
	char *ta = test_read_file(a, &na), *tb = test_read_file(b, &nb);
	assert_non_null(ta);
	assert_non_null(tb);
	assert_int_equal(na, nb);
	assert_memory_equal(ta, tb, na);
	free(ta);
	free(tb);
}

/* The first `lines` lines of frames.jsonl in two folders are identical. */
static void assert_same_manifest_prefix(const char *dir_a, const char *dir_b, int lines)
{
	char pa[512], pb[512];
	snprintf(pa, sizeof pa, "%s/frames.jsonl", dir_a);
	snprintf(pb, sizeof pb, "%s/frames.jsonl", dir_b);
	char *ta = test_read_file(pa, NULL), *tb = test_read_file(pb, NULL);
	assert_non_null(ta);
	assert_non_null(tb);
	const char *ea = ta, *eb = tb;
	for (int i = 0; i < lines; i++) {
		ea = strchr(ea, '\n');
		eb = strchr(eb, '\n');
		assert_non_null(ea);
		assert_non_null(eb);
		ea++, eb++;
	}
	assert_int_equal(ea - ta, eb - tb);
	assert_memory_equal(ta, tb, (size_t)(ea - ta));
	free(ta);
	free(tb);
}

static void assert_same_frames(const char *dir_a, const char *dir_b, int frames)
{
	static const char *const kinds[4][2] = {
		{"rgb", "png"}, {"semantic", "png"}, {"instance", "png"}, {"depth", "exr"}};
	char pa[512], pb[512];
	for (int i = 0; i < frames; i++) {
		for (int k = 0; k < 4; k++) {
			path_of(pa, sizeof pa, dir_a, kinds[k][0], i, kinds[k][1]);
			path_of(pb, sizeof pb, dir_b, kinds[k][0], i, kinds[k][1]);
			assert_same_file(pa, pb);
		}
	}
	assert_same_manifest_prefix(dir_a, dir_b, frames);
}

/* ---- Set-up: a small copy of the office example --------------------------- */

static int make_small_office(void **state)
{
	(void)state;
	strcpy(tmp, "/tmp/sdgc-e2e-XXXXXX");
	if (!mkdtemp(tmp))
		return -1;
	return test_small_office(tmp, "[64, 64]", "4", scene, sizeof scene) ? 0 : -1;
}

static int remove_tmp(void **state)
{
	(void)state;
	char command[300];
	snprintf(command, sizeof command, "rm -rf '%s'", tmp);
	return system(command) == 0 ? 0 : -1;
}

/* ---- Checks of one rendered frame ---------------------------------------- */

static void *read_image(const char *path, enum image_type type, int channels)
{
	int w, h, c;
	void *pixels = NULL;
	char err[256];
	if (!image_read(path, &w, &h, &c, type, &pixels, err, sizeof err))
		fail_msg("%s: %s", path, err);
	assert_int_equal(w, SIZE);
	assert_int_equal(h, SIZE);
	assert_int_equal(c, channels);
	return pixels;
}

static int png_bit_depth(const char *path);

/* An id mask, 8- or 16-bit (by the scene's id range), as 16-bit ids. */
static uint16_t *read_ids(const char *path)
{
	if (png_bit_depth(path) == 16)
		return read_image(path, IMAGE_U16, 1);
	uint8_t *narrow = read_image(path, IMAGE_U8, 1);
	uint16_t *ids = malloc(sizeof(uint16_t) * SIZE * SIZE);
	for (int i = 0; i < SIZE * SIZE; i++)
		ids[i] = narrow[i];
	free(narrow);
	return ids;
}

/* The manifest's instances agree with the masks; returns which classes
 * are visible as bits (1 << id for ids < 32). */
static unsigned check_frame(const char *dir, json_t *line, int index)
{
	char path[512];
	assert_int_equal(json_integer_value(json_object_get(line, "index")), index);
	path_of(path, sizeof path, dir, "semantic", index, "png");
	uint8_t *semantic = read_image(path, IMAGE_U8, 1);
	path_of(path, sizeof path, dir, "instance", index, "png");
	uint16_t *instance = read_ids(path);
	path_of(path, sizeof path, dir, "rgb", index, "png");
	free(read_image(path, IMAGE_U8, 3));
	path_of(path, sizeof path, dir, "depth", index, "exr");
	free(read_image(path, IMAGE_F32, 1));

	unsigned visible = 0;
	for (int i = 0; i < SIZE * SIZE; i++) {
		uint8_t id = semantic[i];
		assert_true(id == 0 || id == 1 || id == 2 || id == 255);
		if (id < 32)
			visible |= 1u << id;
		assert_true((id == 255) == (instance[i] == 0));
	}

	json_t *instances = json_object_get(line, "instances");
	assert_true(json_is_array(instances));
	size_t n = json_array_size(instances);
	for (size_t k = 0; k < n; k++) {
		json_t *inst = json_array_get(instances, k);
		int id = (int)json_integer_value(json_object_get(inst, "id"));
		int class_id = (int)json_integer_value(json_object_get(inst, "class_id"));
		assert_int_equal(id, (int)k + 1);
		long pixels = 0;
		int x0 = SIZE, y0 = SIZE, x1 = -1, y1 = -1;
		for (int y = 0; y < SIZE; y++) {
			for (int x = 0; x < SIZE; x++) {
				if (instance[y * SIZE + x] != id)
					continue;
				assert_int_equal(semantic[y * SIZE + x], class_id);
				pixels++;
				x0 = x < x0 ? x : x0, x1 = x > x1 ? x : x1;
				y0 = y < y0 ? y : y0, y1 = y > y1 ? y : y1;
			}
		}
		assert_int_equal(json_integer_value(json_object_get(inst, "pixels")), pixels);
		json_t *bbox = json_object_get(inst, "bbox");
		if (pixels == 0) {
			assert_true(json_is_null(bbox));
			continue;
		}
		assert_int_equal(json_integer_value(json_array_get(bbox, 0)), x0);
		assert_int_equal(json_integer_value(json_array_get(bbox, 1)), y0);
		assert_int_equal(json_integer_value(json_array_get(bbox, 2)), x1);
		assert_int_equal(json_integer_value(json_array_get(bbox, 3)), y1);
	}
	free(semantic);
	free(instance);
	return visible;
}

/* ---- Tests --------------------------------------------------------------- */

static void office_frames_have_exact_annotations(void **state)
{
	(void)state;
	char out[300], manifest[400];
	snprintf(out, sizeof out, "%s/a", tmp);
	const char *args[] = {scene, "-n", "100", "-j", "2", "-o", out, NULL};
	assert_int_equal(run_sdgc(NULL, NULL, args), 0);

	snprintf(manifest, sizeof manifest, "%s/frames.jsonl", out);
	FILE *f = fopen(manifest, "r");
	assert_non_null(f);
	char line[65536];
	int frames = 0, with_table = 0, with_props = 0;
	while (fgets(line, sizeof line, f)) {
		json_error_t error;
		json_t *json = json_loads(line, 0, &error);
		if (!json)
			fail_msg("frames.jsonl:%d: %s", frames + 1, error.text);
		unsigned visible = check_frame(out, json, frames);
		with_table += (visible >> 1) & 1;
		with_props += (visible >> 2) & 1;
		json_decref(json);
		frames++;
	}
	fclose(f);
	assert_int_equal(frames, FRAMES);
	assert_true(with_table >= 90);
	assert_true(with_props >= 90);
}

static void thread_count_and_run_length_change_no_byte(void **state)
{
	(void)state;
	char a[300], j1[300], short_run[300];
	snprintf(a, sizeof a, "%s/a", tmp);
	snprintf(j1, sizeof j1, "%s/j1", tmp);
	snprintf(short_run, sizeof short_run, "%s/three", tmp);
	const char *one_thread[] = {scene, "-n", "10", "-j", "1", "-o", j1, NULL};
	assert_int_equal(run_sdgc(NULL, NULL, one_thread), 0);
	assert_same_frames(a, j1, 10); /* -j 2, 100 frames vs -j 1, 10 frames */
	const char *three[] = {scene, "-n", "3", "-j", "2", "--writers", "3", "-o", short_run, NULL};
	assert_int_equal(run_sdgc(NULL, NULL, three), 0);
	assert_same_frames(a, short_run, 3);
}

/* A folder's manifest: its one frames*.jsonl (frames.jsonl, or a shard's
 * or a --first run's own name), read whole. */
static char *manifest_of(const char *dir)
{
	char pattern[512];
	glob_t found;
	snprintf(pattern, sizeof pattern, "%s/frames*.jsonl", dir);
	assert_int_equal(glob(pattern, 0, NULL, &found), 0);
	assert_int_equal(found.gl_pathc, 1);
	char *text = test_read_file(found.gl_pathv[0], NULL);
	assert_non_null(text);
	globfree(&found);
	return text;
}

/* Frames [0, n) of `part` that it has are those of `whole`, every file
 * the manifest lists (the colour in whatever format the scene writes it)
 * and the manifest line; how many. */
static int same_frames_present(const char *whole, const char *part, int n)
{
	char pa[512], pb[512];
	char *ta = manifest_of(whole), *tb = manifest_of(part);
	int present = 0;
	for (char *line = strtok(tb, "\n"); line; line = strtok(NULL, "\n")) {
		json_t *frame = json_loads(line, 0, NULL);
		assert_non_null(frame);
		int index = (int)json_integer_value(json_object_get(frame, "index"));
		assert_true(index >= 0 && index < n);
		assert_non_null(strstr(ta, line)); /* the same manifest line, byte for byte */
		const char *kind, *file;
		json_t *name;
		json_object_foreach(json_object_get(frame, "files"), kind, name) {
			file = json_string_value(name);
			snprintf(pa, sizeof pa, "%s/%s", whole, file);
			snprintf(pb, sizeof pb, "%s/%s", part, file);
			assert_same_file(pa, pb);
		}
		json_decref(frame);
		present++;
	}
	free(ta);
	free(tb);
	return present;
}

/* A scene renders the same bytes with -j 1 and -j 2, as two shards and
 * from --first, six frames; `extra` (NULL-terminated, at most 8) is added
 * to every command line, to make an example small. */
static void runs_change_no_byte(const char *scene_path, const char *tag, const char *const *extra)
{
	static const char *const modes[5][5] = {{"-n", "6", "-j", "1", NULL},
						{"-n", "6", "-j", "2", NULL},
						{"-n", "6", "--shard", "0/2", NULL},
						{"-n", "6", "--shard", "1/2", NULL},
						{"-n", "3", "--first", "3", NULL}};
	char runs[5][300];
	for (int r = 0; r < 5; r++) {
		snprintf(runs[r], sizeof runs[r], "%s/%s_%d", tmp, tag, r);
		const char *args[20] = {scene_path, "-o", runs[r]};
		int n = 3;
		for (int i = 0; modes[r][i]; i++)
			args[n++] = modes[r][i];
		for (int i = 0; extra && extra[i] && n < 19; i++)
			args[n++] = extra[i];
		args[n] = NULL;
		assert_int_equal(run_sdgc(NULL, NULL, args), 0);
	}
	assert_int_equal(same_frames_present(runs[0], runs[1], 6), 6);
	assert_int_equal(same_frames_present(runs[0], runs[2], 6) + same_frames_present(runs[0], runs[3], 6), 6);
	assert_int_equal(same_frames_present(runs[0], runs[4], 6), 3);
}

static void resting_props_change_no_byte_with_threads_shards_or_first(void **state)
{
	(void)state;
	char *text = test_read_file(scene, NULL);
	text = test_replace_once(text, "    rotation_y: {uniform: [0, 360]}\n    no_overlap: true\n    material: prop",
				 "    rotation: resting\n    rotation_y: {uniform: [0, 360]}\n    no_overlap: true\n"
				 "    material: prop");
	char resting[400];
	snprintf(resting, sizeof resting, "%s/resting.yaml", tmp);
	write_text(resting, text);
	free(text);
	runs_change_no_byte(resting, "rest", NULL);
}

/* Every randomizer the examples opt into keeps determinism: office-dr's
 * texture, map and sky folders, material library, resting props and
 * visibility redraws, and real-lens's thin lens, distortion, sensor noise
 * and JPEG quality drawn per frame. */
static void randomized_examples_change_no_byte_with_threads_shards_or_first(void **state)
{
	(void)state;
	static const char *const small[] = {"--set", "render.resolution=[64, 48]", "--set", "render.subframes=2", NULL};
	const char *root = getenv("SDGC_SOURCE_ROOT");
	assert_non_null(root);
	const char *const examples[] = {"office-dr", "real-lens"};
	for (size_t i = 0; i < sizeof examples / sizeof *examples; i++) {
		char path[600];
		snprintf(path, sizeof path, "%s/examples/%s/scene.yaml", root, examples[i]);
		runs_change_no_byte(path, examples[i], small);
	}
}

/* Adaptive subframes stop each pixel on its own samples only, so the
 * colour and the subframe counts too are the same whatever the threads,
 * shards or --first. */
static void adaptive_subframes_change_no_byte_with_threads_shards_or_first(void **state)
{
	(void)state;
	static const char *const adaptive[] = {"--set", "render.resolution=[64, 48]", "--set",
					       "render.subframes={min: 4, max: 16, error: 0.05}", "--set",
					       "output.write=[rgb, subframes]", NULL};
	runs_change_no_byte(scene, "adaptive", adaptive);
}

static void memory_does_not_grow_with_frames(void **state)
{
	(void)state;
#if defined(__SANITIZE_ADDRESS__)
	/* AddressSanitizer's quarantine holds freed memory back on purpose. */
	print_message("skipped under AddressSanitizer: its quarantine grows the heap\n");
	skip();
#endif
	char out[300];
	snprintf(out, sizeof out, "%s/mem", tmp);
	long rss_20, rss_200;
	const char *twenty[] = {scene, "-n", "20", "-o", out, NULL};
	const char *two_hundred[] = {scene, "-n", "200", "-o", out, "--force", NULL};
	assert_int_equal(run_sdgc(NULL, &rss_20, twenty), 0);
	assert_int_equal(run_sdgc(NULL, &rss_200, two_hundred), 0);
	print_message("peak RSS: %ld KiB for 20 frames, %ld KiB for 200\n", rss_20, rss_200);
	assert_true(rss_200 < rss_20 * 11 / 10);
}

/* The bit depth of a PNG file: the byte after the IHDR's width and height. */
static int png_bit_depth(const char *path)
{
	size_t n;
	unsigned char *bytes = (unsigned char *)test_read_file(path, &n);
	assert_non_null(bytes);
	assert_true(n > 24 && memcmp(bytes + 1, "PNG", 3) == 0);
	int depth = bytes[24];
	free(bytes);
	return depth;
}

static float srgb(float linear)
{
	if (!(linear > 0.0f))
		return 0.0f;
	if (linear >= 1.0f)
		return 255.0f;
	return 255.0f * (linear <= 0.0031308f ? 12.92f * linear : 1.055f * powf(linear, 1 / 2.4f) - 0.055f);
}

/* Run the small office with `output_line` in place of its output section;
 * frames 0..2 into tmp/`name`. */
static void render_with_output(const char *name, const char *output_line)
{
	char *text = test_read_file(scene, NULL);
	text = test_replace_once(text, "output:   {folder: out/office, write: [rgb, semantic, instance, depth]}",
			    output_line);
	char variant[400], out[300];
	snprintf(variant, sizeof variant, "%s/%s.yaml", tmp, name);
	snprintf(out, sizeof out, "%s/%s", tmp, name);
	write_text(variant, text);
	free(text);
	const char *args[] = {variant, "-n", "3", "-o", out, NULL};
	assert_int_equal(run_sdgc(NULL, NULL, args), 0);
}

/* The other formats hold the same frame as the defaults (folder "a" of the
 * first test): depth as 16-bit millimetres is the EXR's metres rounded, a
 * JPEG is the PNG give or take compression, a linear EXR encodes to the
 * PNG's sRGB bytes, 8-bit normals are the float ones as (n + 1) / 2, and
 * class ids above 255 make a 16-bit semantic mask. */
static void output_formats_hold_the_same_frame(void **state)
{
	(void)state;
	char path[512], a[300], out[300];
	snprintf(a, sizeof a, "%s/a", tmp);
	render_with_output("formats", "output: {rgb: {format: jpeg, quality: 90}, depth: png}");
	snprintf(out, sizeof out, "%s/formats", tmp);
	path_of(path, sizeof path, a, "depth", 1, "exr");
	float *metres = read_image(path, IMAGE_F32, 1);
	path_of(path, sizeof path, out, "depth", 1, "png");
	assert_int_equal(png_bit_depth(path), 16);
	uint16_t *mm = read_image(path, IMAGE_U16, 1);
	path_of(path, sizeof path, a, "rgb", 1, "png");
	uint8_t *png = read_image(path, IMAGE_U8, 3);
	path_of(path, sizeof path, out, "rgb", 1, "jpg");
	uint8_t *jpeg = read_image(path, IMAGE_U8, 3);
	double error = 0;
	for (int i = 0; i < SIZE * SIZE; i++) {
		uint16_t want = isinf(metres[i]) ? 0 : (uint16_t)(metres[i] * 1000.0f + 0.5f);
		assert_int_equal(mm[i], want);
		for (int c = 0; c < 3; c++)
			error += fabs((double)png[3 * i + c] - jpeg[3 * i + c]);
	}
	print_message("JPEG q90: mean absolute error %.2f levels\n", error / (SIZE * SIZE * 3));
	assert_true(error / (SIZE * SIZE * 3) < 12.0); /* noisy 4-subframe pixels */
	char *manifest = test_read_file(strcat(strcpy(path, out), "/frames.jsonl"), NULL);
	assert_non_null(strstr(manifest, "\"rgb\":\"rgb/00000001.jpg\""));
	assert_non_null(strstr(manifest, "\"depth\":\"depth/00000001.png\""));
	free(manifest);

	render_with_output("linear", "output: {rgb: {format: exr, precision: float}, write: [rgb]}");
	snprintf(out, sizeof out, "%s/linear", tmp);
	path_of(path, sizeof path, out, "rgb", 1, "exr");
	float *linear = read_image(path, IMAGE_F32, 3);
	for (int i = 0; i < SIZE * SIZE * 3; i++)
		assert_int_equal((int)(srgb(linear[i]) + 0.5f), png[i]);

	/* A scene that can hold more than 255 instances writes 16-bit instance
	 * masks, with the same ids. */
	{
		char *many = test_read_file(scene, NULL);
		many = test_replace_once(many, "count: {uniform_int: [3, 12]}", "count: {uniform_int: [3, 300]}");
		char many_scene[400], many_out[300];
		snprintf(many_scene, sizeof many_scene, "%s/many.yaml", tmp);
		snprintf(many_out, sizeof many_out, "%s/many", tmp);
		write_text(many_scene, many);
		free(many);
		const char *many_args[] = {many_scene, "-n", "2", "-o", many_out, NULL};
		assert_int_equal(run_sdgc(NULL, NULL, many_args), 0);
		path_of(path, sizeof path, many_out, "instance", 1, "png");
		assert_int_equal(png_bit_depth(path), 16);
		uint16_t *wide_ids = read_ids(path);
		int most = 0;
		for (int i = 0; i < SIZE * SIZE; i++)
			most = wide_ids[i] > most ? wide_ids[i] : most;
		assert_true(most > 12); /* props beyond the walls and furniture */
		free(wide_ids);
	}

	/* Normals as 8-bit PNG are the EXR's floats as (n + 1) / 2, and 0 0 0
	 * where the ray escaped. */
	render_with_output("normal_exr", "output: {write: [normal]}");
	render_with_output("normal_png", "output: {write: [normal], normal: png}");
	snprintf(out, sizeof out, "%s/normal_exr", tmp);
	path_of(path, sizeof path, out, "normal", 1, "exr");
	float *normal = read_image(path, IMAGE_F32, 3);
	snprintf(out, sizeof out, "%s/normal_png", tmp);
	path_of(path, sizeof path, out, "normal", 1, "png");
	assert_int_equal(png_bit_depth(path), 8);
	uint8_t *normal8 = read_image(path, IMAGE_U8, 3);
	for (int i = 0; i < SIZE * SIZE; i++) {
		const float *n = &normal[3 * i];
		bool escaped = n[0] == 0 && n[1] == 0 && n[2] == 0;
		for (int c = 0; c < 3; c++)
			assert_int_equal(normal8[3 * i + c], escaped ? 0 : (int)((n[c] + 1.0f) * 127.5f + 0.5f));
	}
	free(normal);
	free(normal8);

	char *text = test_read_file(scene, NULL);
	text = test_replace_once(text, "props: 2,", "props: 300,");
	char wide[400];
	snprintf(wide, sizeof wide, "%s/wide.yaml", tmp);
	write_text(wide, text);
	free(text);
	snprintf(out, sizeof out, "%s/wide", tmp);
	const char *args[] = {wide, "-n", "2", "-o", out, NULL};
	assert_int_equal(run_sdgc(NULL, NULL, args), 0);
	path_of(path, sizeof path, out, "semantic", 1, "png");
	assert_int_equal(png_bit_depth(path), 16);
	/* ... and the instance mask stays 8-bit (25 instances at most) until the
	 * scene can hold more than 255. */
	path_of(path, sizeof path, out, "instance", 1, "png");
	assert_int_equal(png_bit_depth(path), 8);
	path_of(path, sizeof path, out, "semantic", 1, "png");
	uint16_t *ids = read_image(path, IMAGE_U16, 1);
	path_of(path, sizeof path, a, "semantic", 1, "png");
	assert_int_equal(png_bit_depth(path), 8);
	uint8_t *narrow = read_image(path, IMAGE_U8, 1);
	for (int i = 0; i < SIZE * SIZE; i++)
		assert_int_equal(ids[i], narrow[i] == 2 ? 300 : narrow[i]);
	free(ids);
	free(narrow);
	free(linear);
	free(metres);
	free(mm);
	free(png);
	free(jpeg);
}

static void malformed_scene_names_file_line_column(void **state)
{
	(void)state;
	char bad[300], err_path[300];
	snprintf(bad, sizeof bad, "%s/bad.yaml", tmp);
	snprintf(err_path, sizeof err_path, "%s/bad.err", tmp);
	write_text(bad, "classes: {background: 0, unlabeled: 255}\n"
			"camera:\n"
			"  fov_y: 60\n"
			"  postion: [0, 1, 2]\n");
	const char *args[] = {bad, "-n", "1", "-o", tmp, NULL};
	assert_int_equal(run_sdgc(err_path, NULL, args), 65);
	char *text = test_read_file(err_path, NULL);
	assert_non_null(text);
	char expected[400];
	snprintf(expected, sizeof expected, "%s:4:3: error: unknown key 'postion'", bad);
	if (strncmp(text, expected, strlen(expected)) != 0)
		fail_msg("expected '%s...', got '%s'", expected, text);
	free(text);
}

static void usage_errors_exit_2(void **state)
{
	(void)state;
	const char *none[] = {NULL};
	assert_int_equal(run_sdgc("/dev/null", NULL, none), 2);
	const char *bad_n[] = {scene, "-n", "ten", NULL};
	assert_int_equal(run_sdgc("/dev/null", NULL, bad_n), 2);
	const char *help[] = {"--help", NULL};
	assert_int_equal(run_sdgc("/dev/null", NULL, help), 0);
	const char *missing[] = {"/nonexistent/scene.yaml", NULL};
	assert_int_equal(run_sdgc("/dev/null", NULL, missing), 65);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(office_frames_have_exact_annotations),
		cmocka_unit_test(thread_count_and_run_length_change_no_byte),
		cmocka_unit_test(resting_props_change_no_byte_with_threads_shards_or_first),
		cmocka_unit_test(randomized_examples_change_no_byte_with_threads_shards_or_first),
		cmocka_unit_test(adaptive_subframes_change_no_byte_with_threads_shards_or_first),
		cmocka_unit_test(memory_does_not_grow_with_frames),
		cmocka_unit_test(output_formats_hold_the_same_frame),
		cmocka_unit_test(malformed_scene_names_file_line_column),
		cmocka_unit_test(usage_errors_exit_2),
	};
	return cmocka_run_group_tests_name("e2e", tests, make_small_office, remove_tmp);
}
