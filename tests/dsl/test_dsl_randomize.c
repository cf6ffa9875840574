/* test_dsl_randomize.c: the scene keys of domain randomization, through
 * the compiler's public header.
 *
 * Each test writes the files a scene names (class tables, images) into a
 * folder of its own under /tmp, compiles scenes that name them, and checks
 * the plan against what the same scene written inline gives, or the exact
 * error, naming the file, line and column where the mistake is; what is
 * drawn from a set is counted over many sampled frames against its
 * weights; the memory --check estimates for a sky's sampling tables is
 * checked against their exact size. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <math.h>
#include <sys/stat.h>

#include "capture.h"
#include "dsl.h"
#include "image_io.h"
#include "inspect.h"
#include "rng.h"
#include "sample.h"
#include "test_files.h"

static char dir[64];

static int make_dir(void **state)
{
	(void)state;
	strcpy(dir, "/tmp/sdgc-dsl-dr-XXXXXX");
	return test_make_dir(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	return test_remove_dir(dir) ? 0 : -1;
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

/* The same, for a first line that starts with `expected`. */
static void assert_first_error_has(const char *text, const char *expected)
{
	struct capture capture;
	char line[512];
	assert_null(compile_in_dir(text, &capture));
	capture_first_line(&capture, line, sizeof line);
	const char *shown = strncmp(line, dir, strlen(dir)) == 0 ? line + strlen(dir) + 1 : line;
	if (strncmp(shown, expected, strlen(expected)) != 0)
		fail_msg("expected a line starting\n  %s\ngot\n  %s", expected, capture.text);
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

/* DIR/name, a w x h image of one grey level, PNG or JPEG by `format`. */
static void put_image(const char *name, enum image_format format, int w, int h, uint8_t level)
{
	char path[256], err[256];
	uint8_t pixels[3 * 8 * 8];
	assert_true(w * h <= 64);
	memset(pixels, level, sizeof pixels);
	snprintf(path, sizeof path, "%s/%s", dir, name);
	if (!image_write(path, format, w, h, 3, IMAGE_U8, pixels, err, sizeof err))
		fail_msg("%s: %s", path, err);
}

static void put_folder(const char *name)
{
	char path[256];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	assert_true(mkdir(path, 0755) == 0);
}

/* The name of image i of material 0's texture set, after DIR/. */
static const char *member(const struct plan *plan, int i)
{
	return plan->materials[0].texture.items[i]->path + strlen(dir) + 1;
}

/* A folder is every image in it, sorted by name, with equal weights;
 * other files and hidden ones are not; images of other sizes may be
 * mixed; each is loaded once, however many sets name it. */
static void texture_folder_is_its_images_sorted_with_equal_weights(void **state)
{
	(void)state;
	put_folder("wood");
	put_image("wood/b.png", IMAGE_PNG, 2, 2, 200);
	put_image("wood/a.png", IMAGE_PNG, 4, 2, 100);
	put_image("wood/c.jpg", IMAGE_JPEG, 8, 8, 50);
	put_image("wood/.hidden.png", IMAGE_PNG, 1, 1, 0);
	put_file("wood/notes.txt", "not an image\n");
	struct plan *plan = must_compile_in_dir(
		"classes: {background: 0, unlabeled: 255}\n" CAMERA
		"materials:\n  oak: {diffuse: [1, 1, 1], texture: wood}\n"
		"  ash: {diffuse: [1, 1, 1], texture: {choice: [wood/a.png, wood/b.png], weights: [1, 3]}}\n");
	const struct plan_texture_set *set = &plan->materials[0].texture;
	assert_int_equal(set->count, 3);
	assert_string_equal(member(plan, 0), "wood/a.png");
	assert_string_equal(member(plan, 1), "wood/b.png");
	assert_string_equal(member(plan, 2), "wood/c.jpg");
	assert_string_equal(set->items[0]->name, "wood/a.png");
	assert_float_equal(set->cumulative[0], 1.0 / 3, 1e-6);
	assert_float_equal(set->cumulative[1], 2.0 / 3, 1e-6);
	assert_float_equal(set->cumulative[2], 1, 0);
	const struct plan_texture_set *ash = &plan->materials[1].texture;
	assert_ptr_equal(ash->items[0], set->items[0]); /* loaded once */
	assert_float_equal(ash->cumulative[0], 0.25, 1e-6);
	assert_int_equal(plan->texture_count, 3);
	plan_destroy(plan);
}

/* Each instance draws its own image in each frame: over 2000 frames of
 * 4 props, each image's share lies within 4.5 standard deviations of its
 * weight (a binomial bound a correct sampler fails once in 10^5 runs),
 * the props of one frame do not all agree, and a frame drawn again gives
 * the same images. */
static void texture_choice_draws_each_instance_by_its_weights(void **state)
{
	(void)state;
	enum { FRAMES = 2000, PROPS = 4 };
	put_image("red.png", IMAGE_PNG, 1, 1, 10);
	put_image("blue.png", IMAGE_PNG, 1, 1, 20);
	struct plan *plan = must_compile_in_dir(
		"classes: {background: 0, unlabeled: 255}\n" CAMERA
		"materials: {paint: {diffuse: [1, 1, 1], texture: {choice: [red.png, blue.png], weights: [1, 3]}}}\n"
		"assets: {crate: {box: [0.1, 0.1, 0.1]}}\n"
		"scatter: [{name: props, assets: [crate], count: 4, material: paint,\n"
		"           onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}]\n");
	struct frame frame, again;
	assert_true(frame_init(&frame, plan) && frame_init(&again, plan));
	const struct plan_texture *blue = plan->materials[0].texture.items[1];
	long blues = 0, mixed_frames = 0;
	for (int f = 0; f < FRAMES; f++) {
		sample_frame(plan, 7, f, &frame);
		assert_int_equal(frame.instance_count, PROPS);
		int here = 0;
		for (int i = 0; i < PROPS; i++)
			here += frame.instances[i].texture == blue;
		blues += here;
		mixed_frames += here > 0 && here < PROPS;
		sample_frame(plan, 7, f, &again);
		for (int i = 0; i < PROPS; i++)
			assert_ptr_equal(again.instances[i].texture, frame.instances[i].texture);
	}
	double n = FRAMES * PROPS, share = (double)blues / n;
	assert_true(fabs(share - 0.75) < 4.5 * sqrt(0.75 * 0.25 / n));
	assert_true(mixed_frames > FRAMES / 2);
	frame_finish(&frame);
	frame_finish(&again);
	plan_destroy(plan);
}

static void texture_set_errors_say_what_is_wrong(void **state)
{
	(void)state;
	put_folder("bare");
	put_file("bare/readme.txt", "no images here\n");
	char expected[256];
	snprintf(expected, sizeof expected, "scene.yaml:3:46: error: the folder '%s/bare' for "
		 "materials.m.texture holds no image (.png, .jpg, .jpeg, .exr, .hdr, .tif, .tiff)", dir);
	assert_first_error("classes: {background: 0, unlabeled: 255}\n" CAMERA
			   "materials: {m: {diffuse: [1, 1, 1], texture: bare}}\n", expected);
	put_folder("broken");
	put_file("broken/bad.png", "not a PNG\n");
	assert_first_error_has("classes: {background: 0, unlabeled: 255}\n" CAMERA
			       "materials: {m: {diffuse: [1, 1, 1], texture: broken}}\n",
			       "scene.yaml:3:46: error: cannot read an image of materials.m.texture: ");
	assert_first_error("classes: {background: 0, unlabeled: 255}\n" CAMERA
			   "materials: {m: {diffuse: [1, 1, 1], texture: {choice: []}}}\n",
			   "scene.yaml:3:55: error: materials.m.texture.choice is empty");
}

/* --check's estimate holds the dome's sampling tables, one for each image
 * of its set: (h + 1) + h (w + 1) + h floats for a w x h image, so the
 * estimate grows with the sky by exactly its table's size, and a sky of
 * one colour adds nothing. */
static double sky_bytes(const char *dome)
{
	char text[512];
	snprintf(text, sizeof text, "classes: {background: 0, unlabeled: 255}\n" CAMERA "lights: [{dome: %s}]\n",
		 dome);
	struct plan *plan = must_compile_in_dir(text);
	struct memory_estimate m = inspect_estimate_memory(plan, 4, 2);
	assert_float_equal(m.total, m.program + m.meshes + m.instances + m.frames + m.threads + m.sky, 0.5);
	plan_destroy(plan);
	return m.sky;
}

static void memory_estimate_counts_every_sky_table(void **state)
{
	(void)state;
	put_folder("tables");
	put_image("tables/small.png", IMAGE_PNG, 4, 2, 100);
	put_image("tables/large.png", IMAGE_PNG, 8, 8, 100);
	const double small = 4 * (3 + 2 * 5 + 2), large = 4 * (9 + 8 * 9 + 8);
	assert_float_equal(sky_bytes("{radiance: 1}"), 0, 0);
	assert_float_equal(sky_bytes("{radiance: 1, image: tables/small.png}"), small, 0);
	assert_float_equal(sky_bytes("{radiance: 1, image: tables/large.png}"), large, 0);
	assert_float_equal(sky_bytes("{radiance: 1, image: tables}"), small + large, 0);
	/* a choice builds a table for each of its entries, as the renderer does */
	assert_float_equal(sky_bytes("{radiance: 1, image: {choice: [tables/large.png, tables/large.png]}}"),
			   2 * large, 0);
}

/* A dome's image may be a folder, sorted, with equal weights, each image
 * loaded once with the materials' (a texture naming one of them shares
 * it); with a choice, each frame draws its sky from the dome's own stream
 * ("lights[0].image"): over 4000 frames each share lies within 4.5
 * standard deviations of its weight, and a frame drawn again draws the
 * same sky. */
static void dome_image_set_is_drawn_per_frame_by_its_weights(void **state)
{
	(void)state;
	enum { FRAMES = 4000 };
	put_folder("skies");
	put_image("skies/noon.png", IMAGE_PNG, 4, 2, 200);
	put_image("skies/dusk.jpg", IMAGE_JPEG, 8, 4, 60);
	put_image("skies/grey.png", IMAGE_PNG, 2, 1, 120);
	struct plan *plan = must_compile_in_dir(
		"classes: {background: 0, unlabeled: 255}\n" CAMERA
		"materials: {m: {diffuse: [1, 1, 1], texture: skies/grey.png}}\n"
		"lights: [{dome: {radiance: 1, image: skies}}]\n");
	const struct plan_texture_set *set = &plan->dome.image;
	assert_int_equal(set->count, 3);
	assert_string_equal(set->items[0]->name, "skies/dusk.jpg");
	assert_string_equal(set->items[1]->name, "skies/grey.png");
	assert_string_equal(set->items[2]->name, "skies/noon.png");
	assert_float_equal(set->cumulative[0], 1.0 / 3, 1e-6);
	assert_float_equal(set->cumulative[1], 2.0 / 3, 1e-6);
	assert_ptr_equal(plan->materials[0].texture.items[0], set->items[1]);
	assert_int_equal(plan->texture_count, 3);
	plan_destroy(plan);

	plan = must_compile_in_dir("classes: {background: 0, unlabeled: 255}\n" CAMERA
				   "lights: [{dome: {radiance: 1, image: {choice: [skies/noon.png, "
				   "skies/dusk.jpg], weights: [1, 3]}}}]\n");
	assert_true(plan->dome.image.stream == rng_stream_of("lights[0].image"));
	struct frame frame, again;
	assert_true(frame_init(&frame, plan) && frame_init(&again, plan));
	long dusks = 0;
	for (int f = 0; f < FRAMES; f++) {
		sample_frame(plan, 11, f, &frame);
		sample_frame(plan, 11, f, &again);
		assert_ptr_equal(frame.dome_image, again.dome_image);
		dusks += frame.dome_image == plan->dome.image.items[1];
	}
	double share = (double)dusks / FRAMES;
	assert_true(fabs(share - 0.75) < 4.5 * sqrt(0.75 * 0.25 / FRAMES));
	frame_finish(&frame);
	frame_finish(&again);
	plan_destroy(plan);
}

/* A material library is every material file of its folder, sorted, as
 * materials LIBRARY/FILE; naming it draws one member per instance with
 * equal weights (each share within 4.5 standard deviations of 1/2 over
 * 2000 frames of 4 props), and each member draws its own values. */
static void material_library_draws_a_member_per_instance(void **state)
{
	(void)state;
	enum { FRAMES = 2000, PROPS = 4 };
	put_folder("lib");
	put_file("lib/b.yaml", "{diffuse: [0, 0, 1], roughness: {uniform: [0.1, 0.2]}}\n");
	put_file("lib/a.yml", "diffuse: [1, 0, 0]\n");
	put_file("lib/readme.txt", "not a material\n");
	struct plan *plan = must_compile_in_dir(
		"classes: {background: 0, unlabeled: 255}\n" CAMERA
		"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}, lib: {library: lib}, last: {diffuse: [1, 1, 1]}}\n"
		"assets: {crate: {box: [0.1, 0.1, 0.1]}}\n"
		"scatter: [{name: props, assets: [crate], count: 4, material: lib,\n"
		"           onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}}}]\n");
	assert_int_equal(plan->material_count, 4);
	assert_string_equal(plan->materials[1].name, "lib/a");
	assert_string_equal(plan->materials[2].name, "lib/b");
	assert_string_equal(plan->materials[3].name, "last");
	assert_true(plan->materials[2].glossy);
	assert_int_equal(plan->scatters[0].material_choice.count, 2);
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	long reds = 0;
	for (int f = 0; f < FRAMES; f++) {
		sample_frame(plan, 3, f, &frame);
		for (int i = 0; i < PROPS; i++) {
			const struct frame_instance *fi = &frame.instances[i];
			bool red = fi->material == 1;
			assert_true(red || fi->material == 2);
			assert_float_equal(fi->albedo.x, red ? 1 : 0, 0);
			assert_true(red ? fi->roughness == 1 : fi->roughness >= 0.1f && fi->roughness < 0.2f);
			reds += red;
		}
	}
	double n = FRAMES * PROPS;
	assert_true(fabs((double)reds / n - 0.5) < 4.5 * sqrt(0.25 / n));
	frame_finish(&frame);
	plan_destroy(plan);
}

static void material_library_errors_name_the_file(void **state)
{
	(void)state;
	put_folder("badlib");
	put_file("badlib/m.yaml", "diffuse: [1, 0, 2]\n");
	assert_first_error("classes: {background: 0, unlabeled: 255}\n" CAMERA
			   "materials: {lib: {library: badlib}}\n",
			   "badlib/m.yaml:1:17: error: materials.lib/m.diffuse must be between 0 and 1, got 2");
	put_folder("nolib");
	char expected[256];
	snprintf(expected, sizeof expected, "scene.yaml:3:18: error: the folder '%s/nolib' for materials.lib.library "
		 "holds no material file (.yaml, .yml)", dir);
	assert_first_error("classes: {background: 0, unlabeled: 255}\n" CAMERA
			   "materials: {lib: {library: nolib}}\n", expected);
	put_folder("onelib");
	put_file("onelib/x.yaml", "diffuse: [1, 0, 0]\n");
	put_file("onelib/y.yaml", "diffuse: [0, 1, 0]\n");
	assert_first_error("classes: {background: 0, unlabeled: 255}\n" CAMERA
			   "materials: {lib: {library: onelib}, m: {diffuse: [1, 1, 1]}}\n"
			   "assets: {a: {box: [1, 1, 1]}}\n"
			   "objects: [{name: o, asset: a, material: {choice: [m, lib]}}]\n",
			   "scene.yaml:5:54: error: 'lib' is a material library: name it alone, not in a choice");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(class_file_gives_the_inline_table),
		cmocka_unit_test(class_file_errors_name_the_file_line_and_column),
		cmocka_unit_test(texture_folder_is_its_images_sorted_with_equal_weights),
		cmocka_unit_test(texture_choice_draws_each_instance_by_its_weights),
		cmocka_unit_test(texture_set_errors_say_what_is_wrong),
		cmocka_unit_test(dome_image_set_is_drawn_per_frame_by_its_weights),
		cmocka_unit_test(memory_estimate_counts_every_sky_table),
		cmocka_unit_test(material_library_draws_a_member_per_instance),
		cmocka_unit_test(material_library_errors_name_the_file),
	};
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
