/* test_randomize.c: domain randomization through the real `sdgc`.
 *
 * Scenes written here into a folder of their own are rendered small
 * (32x32, one subframe) and what the run wrote is read back: two scenes
 * that share one class file write the same classes.json and the ids of
 * that file into their masks, and a third that names the classes.json a
 * run wrote writes it again, byte for byte; each instance's pose and
 * material draws in the manifest agree with its projected box and its
 * material's laws; and with every randomization on, -j 1 and -j 2,
 * --first and a shard write the same frames. The program is found through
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
#include <sys/stat.h>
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
	return test_make_dir(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	return test_remove_dir(dir) ? 0 : -1;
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

/* Frame `index`'s manifest line in DIR/out (the whole file is read). */
static json_t *manifest_line(const char *out, int index)
{
	char *text = read_output(out, "frames.jsonl");
	const char *line = text;
	for (int i = 0; i < index && line; i++)
		line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL;
	assert_non_null(line);
	json_error_t error;
	json_t *root = json_loadb(line, strcspn(line, "\n"), 0, &error);
	if (!root)
		fail_msg("frame %d of %s: %s", index, out, error.text);
	free(text);
	return root;
}

static double number(const json_t *array, size_t i)
{
	return json_number_value(json_array_get(array, i));
}

/* M [p, 1] for a 4 x 4 matrix of rows. */
static void apply(const json_t *m, const double p[3], double out[3])
{
	for (size_t r = 0; r < 3; r++) {
		const json_t *row = json_array_get(m, r);
		out[r] = number(row, 0) * p[0] + number(row, 1) * p[1] + number(row, 2) * p[2] + number(row, 3);
	}
}

/* The corner c of a box of full size `size` centred on the origin,
 * projected by the line's camera as box3d is: [u, v, depth]. */
static void project_corner(const json_t *camera, const json_t *to_world, const double size[3], int c,
			   double uvd[3])
{
	const double local[3] = {(c & 1 ? 0.5 : -0.5) * size[0], (c & 2 ? 0.5 : -0.5) * size[1],
				 (c & 4 ? 0.5 : -0.5) * size[2]};
	double world[3], d[3], cam[3];
	apply(to_world, local, world);
	const json_t *m = json_object_get(camera, "cam_to_world");
	for (size_t r = 0; r < 3; r++)
		d[r] = world[r] - number(json_array_get(m, r), 3);
	for (size_t axis = 0; axis < 3; axis++) /* the transpose of the rotation */
		cam[axis] = number(json_array_get(m, 0), axis) * d[0] + number(json_array_get(m, 1), axis) * d[1] +
			    number(json_array_get(m, 2), axis) * d[2];
	double fx = json_number_value(json_object_get(camera, "fx"));
	double fy = json_number_value(json_object_get(camera, "fy"));
	double cx = json_number_value(json_object_get(camera, "cx"));
	double cy = json_number_value(json_object_get(camera, "cy"));
	uvd[2] = -cam[2];
	uvd[0] = cx + fx * cam[0] / uvd[2];
	uvd[1] = cy - fy * cam[1] / uvd[2];
}

/* Each instance's to_world, with the camera's intrinsics and pose, puts
 * its box's corners where box3d says (so it is written in the camera's
 * convention), and its material holds the values it drew: a constant
 * exactly, a range within its bounds, the texture by its file's name. */
static void manifest_holds_each_pose_and_drawn_material(void **state)
{
	(void)state;
	static const unsigned char grey_png[] = {
		0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
		0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 0x3a, 0x7e, 0x9b,
		0x55, 0x00, 0x00, 0x00, 0x0a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x68, 0x00, 0x00, 0x00,
		0x82, 0x00, 0x81, 0x77, 0xcd, 0x72, 0xb6, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae,
		0x42, 0x60, 0x82};
	char png[256];
	FILE *f = fopen(in_dir(png, sizeof png, "grey.png"), "wb");
	assert_non_null(f);
	assert_int_equal(fwrite(grey_png, 1, sizeof grey_png, f), sizeof grey_png);
	assert_int_equal(fclose(f), 0);
	put_file("poses.yaml",
		 "classes: {background: 0, box: 1, unlabeled: 255}\n" SMALL
		 "materials:\n"
		 "  paint: {diffuse: {uniform: [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]}, roughness: {uniform: [0.2, 0.3]},\n"
		 "          metallic: 0.75, emission: [0, 0.5, 0], texture: grey.png}\n"
		 "assets: {crate: {box: [0.3, 0.2, 0.4]}}\n"
		 "objects:\n"
		 "  - {name: crate, asset: crate, material: paint, class: box,\n"
		 "     position: {uniform: [[-0.3, 0, -0.3], [0.3, 0.3, 0.3]]}, rotation: {uniform: [[-40, 0, -40], [40, 360, 40]]}}\n");
	render("poses.yaml", "poses", "4");
	const double size[3] = {0.3, 0.2, 0.4};
	for (int i = 0; i < 4; i++) {
		json_t *line = manifest_line("poses", i);
		const json_t *inst = json_array_get(json_object_get(line, "instances"), 0);
		const json_t *to_world = json_object_get(inst, "to_world"), *box = json_object_get(inst, "box3d");
		assert_int_equal(json_array_size(to_world), 4);
		for (int c = 0; c < 8; c++) {
			double uvd[3];
			project_corner(json_object_get(line, "camera"), to_world, size, c, uvd);
			for (size_t k = 0; k < 3; k++)
				assert_float_equal(uvd[k], number(json_array_get(box, (size_t)c), k), 1e-3);
		}
		const json_t *m = json_object_get(inst, "material");
		assert_string_equal(json_string_value(json_object_get(m, "name")), "paint");
		assert_string_equal(json_string_value(json_object_get(m, "texture")), "grey.png");
		assert_float_equal(json_number_value(json_object_get(m, "metallic")), 0.75, 1e-9);
		double roughness = json_number_value(json_object_get(m, "roughness"));
		assert_true(roughness >= 0.2 && roughness < 0.3);
		for (size_t k = 0; k < 3; k++) {
			double albedo = number(json_object_get(m, "albedo"), k);
			assert_true(albedo >= 0.1 + 0.1 * (double)k && albedo < 0.4 + 0.1 * (double)k);
			assert_float_equal(number(json_object_get(m, "emission"), k), k == 1 ? 0.5 : 0, 1e-9);
		}
		json_decref(line);
	}
}

/* The bytes of DIR/a/rel and DIR/b/rel agree. */
static void assert_same_output(const char *a, const char *b, const char *rel)
{
	char pa[512], pb[512];
	size_t na, nb;
	snprintf(pa, sizeof pa, "%s/%s/%s", dir, a, rel);
	snprintf(pb, sizeof pb, "%s/%s/%s", dir, b, rel);
	char *ta = test_read_file(pa, &na), *tb = test_read_file(pb, &nb);
	if (!ta || !tb || na != nb || memcmp(ta, tb, na) != 0)
		fail_msg("%s and %s differ", pa, pb);
	free(ta);
	free(tb);
}

/* Line `index` of a manifest text, with its newline. */
static char *nth_line(const char *text, int index)
{
	for (int i = 0; i < index && text; i++)
		text = strchr(text, '\n') ? strchr(text, '\n') + 1 : NULL;
	assert_non_null(text);
	return strndup(text, strcspn(text, "\n") + 1);
}

/* How many of tiles/a.png, b.png and c.png the manifest's dome shows. */
static int skies_drawn(const char *lines)
{
	int drawn = 0;
	for (char c = 'a'; c <= 'c'; c++) {
		char image[64];
		snprintf(image, sizeof image, "\"image\":\"tiles/%c.png\"", c);
		drawn += strstr(lines, image) != NULL;
	}
	return drawn;
}

/* With every randomization on (a shared class file, textures from a
 * folder and a weighted choice, drawn per prop, a sky drawn per frame
 * from a folder), -j 1 and -j 2, --first and a shard give the same
 * images and manifest lines, frame for frame. */
static void randomized_frames_are_the_same_however_they_are_run(void **state)
{
	(void)state;
	char scene[256], out[4][256];
	put_file("shared.yaml", "{background: 0, props: 2, unlabeled: 255}\n");
	assert_true(mkdir(in_dir(scene, sizeof scene, "tiles"), 0755) == 0);
	static const char *const tiles[] = {"tiles/a.png", "tiles/b.png", "tiles/c.png"};
	for (int t = 0; t < 3; t++) {
		uint8_t pixels[4 * 4 * 3];
		char err[256];
		for (int i = 0; i < 48; i++)
			pixels[i] = (uint8_t)(60 * t + 5 * i);
		if (!image_write(in_dir(scene, sizeof scene, tiles[t]), IMAGE_PNG, 4, 4, 3, IMAGE_U8, pixels, err,
				 sizeof err))
			fail_msg("%s", err);
	}
	put_file("dr.yaml", "classes: shared.yaml\n"
			    "render: {resolution: [32, 32], subframes: 1}\n"
			    "camera: {position: [0, 1, 3], look_at: [0, 0.2, 0]}\n"
			    "lights: [{dome: {radiance: 1, image: tiles, rotation_y: {uniform: [0, 360]}}}]\n"
			    "materials:\n"
			    "  tiled: {diffuse: {uniform: [[0.5, 0.5, 0.5], [1, 1, 1]]}, texture: tiles}\n"
			    "  picked: {diffuse: [1, 1, 1], roughness: {uniform: [0.1, 0.9]},\n"
			    "           texture: {choice: [tiles/a.png, tiles/c.png], weights: [1, 2]}}\n"
			    "assets: {crate: {box: [0.2, 0.2, 0.2]}, slab: {box: [2, 0.1, 2]}}\n"
			    "objects: [{name: floor, asset: slab, position: [0, -0.05, 0], material: tiled}]\n"
			    "scatter:\n"
			    "  - {name: props, assets: [crate], count: 6, class: props,\n"
			    "     material: {choice: [tiled, picked]}, no_overlap: true,\n"
			    "     onto: {rectangle: {x: [-0.8, 0.8], z: [-0.8, 0.8], height: 0}}}\n");
	in_dir(scene, sizeof scene, "dr.yaml");
	static const char *const names[4] = {"one", "two", "first", "shard"};
	for (int r = 0; r < 4; r++)
		in_dir(out[r], sizeof out[r], names[r]);
	const char *one[] = {scene, "-n", "4", "-j", "1", "-o", out[0], NULL};
	const char *two[] = {scene, "-n", "4", "-j", "2", "-o", out[1], NULL};
	const char *first[] = {scene, "--first", "2", "-n", "2", "-o", out[2], NULL};
	const char *shard[] = {scene, "-n", "4", "--shard", "1/2", "-o", out[3], NULL};
	run_sdgc(one);
	run_sdgc(two);
	run_sdgc(first);
	run_sdgc(shard);
	static const char *const files[] = {"rgb/%08d.png", "semantic/%08d.png", "instance/%08d.png",
					    "depth/%08d.exr"};
	char *lines[4] = {read_output("one", "frames.jsonl"), read_output("two", "frames.jsonl"),
			  read_output("first", "frames.first-00000002.jsonl"),
			  read_output("shard", "frames.shard-00001-of-00002.jsonl")};
	assert_string_equal(lines[0], lines[1]);
	for (int f = 0; f < 4; f++) {
		char rel[64];
		for (int k = 0; k < 4; k++) {
			snprintf(rel, sizeof rel, files[k], f);
			assert_same_output("one", "two", rel);
			if (f >= 2) {
				assert_same_output("one", "first", rel);
				assert_same_output("one", "shard", rel);
			}
		}
		if (f >= 2) {
			char *want = nth_line(lines[0], f), *a = nth_line(lines[2], f - 2), *b = nth_line(lines[3], f - 2);
			assert_string_equal(want, a);
			assert_string_equal(want, b);
			free(want), free(a), free(b);
		}
	}
	assert_non_null(strstr(lines[0], "\"texture\":\"tiles/"));
	assert_true(skies_drawn(lines[0]) > 1);
	for (int r = 0; r < 4; r++)
		free(lines[r]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(scenes_sharing_a_class_file_agree_on_ids),
		cmocka_unit_test(manifest_holds_each_pose_and_drawn_material),
		cmocka_unit_test(randomized_frames_are_the_same_however_they_are_run),
	};
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
