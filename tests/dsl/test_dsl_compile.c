/* test_dsl_compile.c: the scene compiler, through its public header only.
 *
 * The office scene must compile to the reference numbers (the plan is the
 * contract with the sampler and renderer), the examples and the manual's
 * examples must compile (so the documentation cannot drift), streams must
 * be keyed by path and name, and errors must be many, exact and capped.
 * Runs from the project root (meson's workdir). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "capture.h"
#include "dsl.h"
#include "rng.h"
#include "xxhash.h"

#define OFFICE "examples/office/scene.yaml"
#define MINIMAL "examples/minimal/scene.yaml"
#define MANUAL "man/sdgc-scene.5"

/* Enough of a scene to compile: the two required sections. */
#define BASE "classes: {background: 0, unlabeled: 255}\n" \
	     "camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"

static struct plan *compile_text(const char *text, struct capture *capture)
{
	struct diag diag;
	capture_init(capture, &diag);
	return dsl_compile_string("test.yaml", text, strlen(text), &diag);
}

/* A scene that must compile; prints what it said if it does not. */
static struct plan *must_compile_file(const char *path)
{
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	struct plan *plan = dsl_compile_file(path, &diag);
	if (!plan)
		fail_msg("%s did not compile:\n%s", path, capture.text);
	assert_int_equal(diag.error_count, 0);
	return plan;
}

static const struct plan_object *find_object(const struct plan *plan, const char *name)
{
	for (int i = 0; i < plan->object_count; i++)
		if (strcmp(plan->objects[i].name, name) == 0)
			return &plan->objects[i];
	fail_msg("no object '%s'", name);
	return NULL;
}

static const struct plan_asset *find_asset(const struct plan *plan, const char *name)
{
	for (int i = 0; i < plan->asset_count; i++)
		if (strcmp(plan->assets[i].name, name) == 0)
			return &plan->assets[i];
	fail_msg("no asset '%s'", name);
	return NULL;
}

static void assert_vec3(vec3 v, float x, float y, float z)
{
	assert_float_equal(v.x, x, 1e-6);
	assert_float_equal(v.y, y, 1e-6);
	assert_float_equal(v.z, z, 1e-6);
}

static char *read_file(const char *path, size_t *length)
{
	FILE *file = fopen(path, "rb");
	assert_non_null(file);
	fseek(file, 0, SEEK_END);
	long size = ftell(file);
	fseek(file, 0, SEEK_SET);
	char *text = malloc((size_t)size + 1);
	assert_non_null(text);
	assert_int_equal(fread(text, 1, (size_t)size, file), (size_t)size);
	text[size] = '\0';
	fclose(file);
	*length = (size_t)size;
	return text;
}

/* ---- The office: the reference numbers ---------------------------------- */

static void office_has_its_render_output_and_class_settings(void **state)
{
	(void)state;
	struct plan *plan = must_compile_file(OFFICE);
	assert_string_equal(plan->scene_path, OFFICE);
	assert_int_equal(plan->render.width, 512);
	assert_int_equal(plan->render.height, 512);
	assert_int_equal(plan->render.subframes, 25);
	assert_int_equal(plan->render.max_bounces, 4);
	assert_string_equal(plan->output.folder, "out/office");
	/* The four outputs of the office; normals and subframe counts only
	 * when asked for. */
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		assert_true(plan->output.enabled[k] == (k != PLAN_OUT_NORMAL && k != PLAN_OUT_SUBFRAMES));

	assert_int_equal(plan->class_count, 4);
	assert_int_equal(plan->background_id, 0);
	assert_int_equal(plan->unlabeled_id, 255);
	assert_string_equal(plan_class_name(plan, 1), "table");
	assert_string_equal(plan_class_name(plan, 2), "props");
	assert_int_equal(plan->material_count, 5);
	plan_destroy(plan);
}

static void office_objects_have_their_shapes_and_places(void **state)
{
	(void)state;
	struct plan *plan = must_compile_file(OFFICE);
	const struct plan_object *top = find_object(plan, "table_top");
	const struct plan_asset *top_asset = &plan->assets[top->asset];
	assert_int_equal(top_asset->part_count, 1);
	assert_int_equal(top_asset->parts[0].shape, PLAN_SHAPE_BOX);
	assert_vec3(top_asset->parts[0].size, 1.6f, 0.04f, 0.8f);
	assert_int_equal(top->position.kind, PLAN_DIST_CONST);
	assert_vec3(top->position.lo, 0, 0.73f, -0.4f);
	assert_int_equal(top->class_id, 1);
	assert_float_equal(top->probability, 1.0, 0);

	const struct plan_object *leg = find_object(plan, "leg_back_right");
	assert_vec3(leg->position.lo, 0.75f, 0.355f, -0.75f);
	assert_int_equal(plan->assets[leg->asset].parts[0].shape, PLAN_SHAPE_CYLINDER);
	assert_vec3(plan->assets[leg->asset].bounds_max, 0.03f, 0.355f, 0.03f);
	assert_int_equal(find_object(plan, "back_wall")->class_id, 0);
	assert_int_equal(plan->object_count, 12);

	/* The monitor stands on the origin: its stand and screen stack up. */
	const struct plan_asset *monitor = find_asset(plan, "monitor");
	assert_int_equal(monitor->part_count, 2);
	assert_vec3(monitor->bounds_min, -0.275f, 0, -0.075f);
	assert_vec3(monitor->bounds_max, 0.275f, 0.35f, 0.075f);
	assert_vec3(find_asset(plan, "ball")->bounds_min, -0.05f, -0.05f, -0.05f);
	plan_destroy(plan);
}

static void office_scatters_have_their_assets_and_laws(void **state)
{
	(void)state;
	static const char *const props[] = {"book", "mug", "ball", "monitor", "keyboard"};
	struct plan *plan = must_compile_file(OFFICE);
	assert_int_equal(plan->scatter_count, 2);
	const struct plan_scatter *g = &plan->scatters[0];
	assert_string_equal(g->name, "props");
	assert_int_equal(g->asset_count, 5);
	for (int i = 0; i < 5; i++)
		assert_string_equal(plan->assets[g->assets[i]].name, props[i]);
	assert_int_equal(g->count.kind, PLAN_DIST_UNIFORM_INT);
	assert_float_equal(g->count.lo.x, 3, 0);
	assert_float_equal(g->count.hi.x, 12, 0);
	assert_float_equal(g->x0, -0.75, 1e-6);
	assert_float_equal(g->x1, 0.75, 1e-6);
	assert_float_equal(g->z0, -0.75, 1e-6);
	assert_float_equal(g->z1, -0.05, 1e-6);
	assert_float_equal(g->y, 0.75, 1e-6);
	assert_int_equal(g->rotation_y.kind, PLAN_DIST_UNIFORM);
	assert_float_equal(g->rotation_y.hi.x, 360, 0);
	assert_true(g->no_overlap);
	assert_int_equal(g->max_tries, 100);
	assert_int_equal(g->class_id, 2);
	assert_int_equal(plan->materials[g->material].diffuse.kind, PLAN_DIST_UNIFORM);
	assert_vec3(plan->materials[g->material].diffuse.hi, 0.95f, 0.95f, 0.95f);

	const struct plan_scatter *router = &plan->scatters[1];
	assert_string_equal(router->name, "router");
	assert_int_equal(router->asset_count, 1);
	assert_int_equal(router->count.kind, PLAN_DIST_CONST);
	assert_float_equal(router->count.lo.x, 1, 0);
	assert_float_equal(router->probability, 0.5, 0);
	assert_int_equal(plan_max_instances(plan), 12 + 12 + 1);
	plan_destroy(plan);
}

static void office_camera_and_lights_have_their_ranges(void **state)
{
	(void)state;
	struct plan *plan = must_compile_file(OFFICE);
	const struct plan_camera *cam = &plan->cameras[0];
	assert_float_equal(cam->fov_y_deg, 60, 0);
	assert_int_equal(cam->position.kind, PLAN_DIST_UNIFORM);
	assert_int_equal(cam->position.dim, 3);
	assert_vec3(cam->position.lo, -1.2f, 1.0f, 1.0f);
	assert_vec3(cam->position.hi, 1.2f, 1.8f, 2.2f);
	assert_vec3(cam->look_at.lo, -0.1f, 0.65f, -0.5f);
	assert_vec3(cam->look_at.hi, 0.1f, 0.85f, -0.3f);
	assert_vec3(cam->up, 0, 1, 0);

	assert_int_equal(plan->sphere_light_count, 1);
	const struct plan_sphere_light *lamp = &plan->sphere_lights[0];
	assert_vec3(lamp->position.lo, -0.3f, 2.6f, -0.3f);
	assert_vec3(lamp->position.hi, 0.3f, 2.6f, 0.3f);
	assert_float_equal(lamp->radius, 0.1, 1e-6);
	assert_int_equal(lamp->power.dim, 1);
	assert_float_equal(lamp->power.lo.x, 40, 0);
	assert_float_equal(lamp->power.hi.x, 160, 0);
	assert_float_equal(lamp->temperature.lo.x, 2700, 0);
	assert_float_equal(lamp->temperature.hi.x, 6500, 0);
	assert_true(plan->has_dome);
	assert_float_equal(plan->dome.radiance.lo.x, 0.02, 1e-6);
	assert_float_equal(plan->dome.radiance.hi.x, 0.2, 1e-6);
	assert_vec3(plan->dome.color, 1, 1, 1);
	plan_destroy(plan);
}

/* The scene hash is XXH3-64 of the file's bytes, whichever way it is read. */
static void scene_hash_is_xxh3_of_the_file_bytes(void **state)
{
	(void)state;
	size_t length;
	char *text = read_file(OFFICE, &length);
	uint64_t h = XXH3_64bits(text, length);
	struct plan *from_file = must_compile_file(OFFICE);
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	struct plan *from_text = dsl_compile_string(OFFICE, text, length, &diag);
	assert_non_null(from_text);
	assert_true(from_file->scene_hash == h);
	assert_true(from_text->scene_hash == h);
	plan_destroy(from_file);
	plan_destroy(from_text);
	free(text);
}

/* ---- Examples and the manual -------------------------------------------- */

static void minimal_example_compiles(void **state)
{
	(void)state;
	struct plan *plan = must_compile_file(MINIMAL);
	assert_int_equal(plan->object_count, 2);
	assert_int_equal(plan->sphere_light_count, 1);
	assert_int_equal(find_object(plan, "floor")->class_id, plan->background_id);
	plan_destroy(plan);
}

/* Undo the few roff escapes an example may use. */
static void unescape_roff(char *line)
{
	static const struct { const char *from, *to; } escapes[] = {
		{"\\e", "\\"}, {"\\-", "-"}, {"\\(aq", "'"}, {"\\&", ""}, {"\\~", " "},
	};
	for (size_t e = 0; e < sizeof escapes / sizeof escapes[0]; e++) {
		char *at;
		size_t from = strlen(escapes[e].from), to = strlen(escapes[e].to);
		while ((at = strstr(line, escapes[e].from))) {
			memcpy(at, escapes[e].to, to);
			memmove(at + to, at + from, strlen(at + from) + 1);
		}
	}
}

/* Sections whose .EX blocks are not scenes: a synopsis, messages, shell. */
static bool scene_section(const char *line)
{
	return strncmp(line, ".SH SYNOPSIS", 12) != 0 && strncmp(line, ".SH DIAGNOSTICS", 15) != 0 &&
	       strncmp(line, ".SH OVERRIDES", 13) != 0;
}

/* Every .EX block of sdgc-scene(5), but for those sections, is a scene
 * that compiles, read as if it were a file in examples/ (so its mesh paths
 * name the example meshes). */
static void every_manual_example_compiles(void **state)
{
	(void)state;
	FILE *file = fopen(MANUAL, "r");
	assert_non_null(file);
	char line[1024], scene[16384];
	size_t used = 0;
	bool in_scenes = false, in_block = false;
	int examples = 0;
	while (fgets(line, sizeof line, file)) {
		if (strncmp(line, ".SH", 3) == 0)
			in_scenes = scene_section(line);
		else if (in_scenes && strncmp(line, ".EX", 3) == 0)
			in_block = true, used = 0;
		else if (in_block && strncmp(line, ".EE", 3) == 0) {
			struct capture capture;
			struct diag diag;
			capture_init(&capture, &diag);
			struct plan *plan = dsl_compile_string("examples/manual.yaml", scene, used, &diag);
			if (!plan)
				fail_msg("example %d of %s:\n%s\n%s", examples + 1, MANUAL, scene, capture.text);
			plan_destroy(plan);
			in_block = false, examples++;
		} else if (in_block) {
			unescape_roff(line);
			assert_true(used + strlen(line) < sizeof scene);
			used += (size_t)sprintf(scene + used, "%s", line);
		}
	}
	fclose(file);
	assert_true(examples >= 10);
}

/* ---- Streams ------------------------------------------------------------ */

static void streams_are_keyed_by_path(void **state)
{
	(void)state;
	struct plan *plan = must_compile_file(OFFICE);
	assert_true(plan->cameras[0].position.stream == rng_stream_of("camera.position"));
	assert_true(plan->cameras[0].look_at.stream == rng_stream_of("camera.look_at"));
	assert_true(plan->cameras[0].position.stream != plan->cameras[0].look_at.stream);
	assert_true(plan->sphere_lights[0].power.stream == rng_stream_of("lights[0].power"));
	assert_true(plan->dome.radiance.stream == rng_stream_of("lights[1].radiance"));
	assert_true(plan->scatters[0].stream == rng_stream_of("scatter.props"));
	assert_true(plan->scatters[0].count.stream == rng_stream_of("scatter.props.count"));
	const struct plan_object *top = find_object(plan, "table_top");
	assert_true(top->position.stream == rng_stream_of("objects.table_top.position"));
	assert_true(top->presence_stream == rng_stream_of("objects.table_top.probability"));
	const struct plan_material *prop = &plan->materials[plan->scatters[0].material];
	assert_true(prop->diffuse.stream == rng_stream_of("materials.prop.diffuse"));
	plan_destroy(plan);
}

/* Inserting an object before another leaves the other's streams alone. */
static void inserting_an_object_keeps_the_others_streams(void **state)
{
	(void)state;
	static const char *const before = BASE
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {cube: {box: [1, 1, 1]}}\n"
		"objects:\n"
		"  - {name: b, asset: cube, material: m, position: {uniform: [[0, 0, 0], [1, 1, 1]]}}\n";
	static const char *const after = BASE
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {cube: {box: [1, 1, 1]}}\n"
		"objects:\n"
		"  - {name: a, asset: cube, material: m, position: {uniform: [[0, 0, 0], [1, 1, 1]]}}\n"
		"  - {name: b, asset: cube, material: m, position: {uniform: [[0, 0, 0], [1, 1, 1]]}}\n";
	struct capture capture;
	struct plan *one = compile_text(before, &capture);
	struct plan *two = compile_text(after, &capture);
	assert_non_null(one);
	assert_non_null(two);
	const struct plan_object *b1 = find_object(one, "b"), *b2 = find_object(two, "b");
	const struct plan_object *a2 = find_object(two, "a");
	assert_true(b1->position.stream == b2->position.stream);
	assert_true(b1->rotation.stream == b2->rotation.stream);
	assert_true(b1->presence_stream == b2->presence_stream);
	assert_true(a2->position.stream != b2->position.stream);
	plan_destroy(one);
	plan_destroy(two);
}

/* ---- Defaults ----------------------------------------------------------- */

static void omitted_settings_take_their_defaults(void **state)
{
	(void)state;
	static const char *const text =
		"classes: {background: 7, unlabeled: 200}\n"
		"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {cube: {box: [1, 1, 1]}}\n"
		"objects: [{name: crate, asset: cube, material: m}]\n"
		"lights: [{sphere: {position: [0, 3, 0], radius: 0.1, power: 60}}]\n";
	struct capture capture;
	struct plan *plan = compile_text(text, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->render.width, 512);
	assert_int_equal(plan->render.subframes, 16);
	assert_int_equal(plan->render.max_bounces, 4);
	assert_string_equal(plan->output.folder, "out");
	/* The four outputs of the office; normals and subframe counts only
	 * when asked for. */
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		assert_true(plan->output.enabled[k] == (k != PLAN_OUT_NORMAL && k != PLAN_OUT_SUBFRAMES));
	assert_int_equal(plan->background_id, 7);
	assert_int_equal(plan->unlabeled_id, 200);
	const struct plan_object *crate = &plan->objects[0];
	assert_int_equal(crate->class_id, 7);
	assert_float_equal(crate->probability, 1, 0);
	assert_int_equal(crate->position.kind, PLAN_DIST_CONST);
	assert_vec3(crate->position.lo, 0, 0, 0);
	assert_vec3(crate->rotation.lo, 0, 0, 0);
	assert_float_equal(plan->cameras[0].fov_y_deg, 60, 0);
	assert_vec3(plan->cameras[0].up, 0, 1, 0);
	assert_float_equal(plan->sphere_lights[0].temperature.lo.x, 6500, 0);
	assert_false(plan->has_dome);
	assert_int_equal(plan->scatter_count, 0);
	plan_destroy(plan);
}

static void write_list_enables_only_its_outputs(void **state)
{
	(void)state;
	struct capture capture;
	struct plan *plan = compile_text(BASE "output: {write: [depth, rgb]}\n", &capture);
	assert_non_null(plan);
	assert_true(plan->output.enabled[PLAN_OUT_RGB]);
	assert_false(plan->output.enabled[PLAN_OUT_SEMANTIC]);
	assert_false(plan->output.enabled[PLAN_OUT_INSTANCE]);
	assert_true(plan->output.enabled[PLAN_OUT_DEPTH]);
	plan_destroy(plan);
}

/* Depth takes each of its four formats, as a word or as {format: ...};
 * normals only their two. */
static void depth_takes_exr_png_tiff_and_npy(void **state)
{
	(void)state;
	static const char *const words[] = {"exr", "png", "tiff", "npy", "{format: npy}"};
	static const enum plan_file_format files[] = {PLAN_FILE_EXR, PLAN_FILE_PNG, PLAN_FILE_TIFF,
						      PLAN_FILE_NPY, PLAN_FILE_NPY};
	char text[512];
	struct capture capture;
	for (int i = 0; i < 5; i++) {
		snprintf(text, sizeof text, BASE "output: {depth: %s}\n", words[i]);
		struct plan *plan = compile_text(text, &capture);
		assert_non_null(plan);
		assert_int_equal(plan->output.format[PLAN_OUT_DEPTH], files[i]);
		plan_destroy(plan);
	}
	assert_null(compile_text(BASE "output: {normal: tiff}\n", &capture));
}

/* ---- Errors ------------------------------------------------------------- */

/* A run reports every mistake, not just the first. */
static void every_mistake_is_reported_not_just_the_first(void **state)
{
	(void)state;
	static const char *const text =
		"classes: {background: 0, unlabeled: 255}\n"
		"render: {subframes: 0, max_bouncs: 2}\n"
		"camera: {fov_y: 0, position: [0, 1, 3], look_at: [0, 0]}\n";
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	assert_null(dsl_compile_string("test.yaml", text, strlen(text), &diag));
	assert_int_equal(diag.error_count, 4);
	assert_non_null(strstr(capture.text, "test.yaml:2:21: error: render.subframes must be at least 1, got 0\n"));
	assert_non_null(strstr(capture.text, "test.yaml:2:24: error: unknown key 'max_bouncs' in render (did you mean 'max_bounces'?)\n"));
	assert_non_null(strstr(capture.text, "test.yaml:3:17: error: camera.fov_y must be greater than 0 and less than 180, got 0\n"));
	assert_non_null(strstr(capture.text, "test.yaml:3:50: error: expected a list of 3 numbers for camera.look_at, got a list of 2 items\n"));
}

/* The diag quotes the line and puts a caret under the column. */
static void error_quotes_the_line_with_a_caret(void **state)
{
	(void)state;
	struct capture capture;
	assert_null(compile_text(BASE "render: {subframes: x}\n", &capture));
	assert_string_equal(capture.text,
			    "test.yaml:3:21: error: expected a number for render.subframes, got 'x'\n"
			    "    render: {subframes: x}\n"
			    "                        ^\n");
}

/* The quoted line is the user's bytes: what is not UTF-8, or is a control
 * character, is shown as one '?' each (here an escape sequence and a
 * Latin-1 byte), so the terminal gets only text and the caret keeps its
 * column; valid UTF-8 ("café") is shown as it is. */
static void quoted_line_shows_bad_bytes_as_question_marks(void **state)
{
	(void)state;
	struct capture capture;
	assert_null(compile_text(BASE "render: {subframes: 2} # \x1b[31m caf\xe9 caf\xc3\xa9\n", &capture));
	assert_string_equal(capture.text,
			    "test.yaml:3:26: error: control characters are not allowed\n"
			    "    render: {subframes: 2} # ?[31m caf? caf\xc3\xa9\n"
			    "                             ^\n");
}

static void errors_printed_stop_at_the_cap_but_all_count(void **state)
{
	(void)state;
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	diag.max_errors = 2;
	static const char *const text = BASE "render: {a: 1, b: 2, c: 3, d: 4, e: 5}\n";
	assert_null(dsl_compile_string("test.yaml", text, strlen(text), &diag));
	assert_int_equal(capture.count, 2);
	assert_int_equal(diag.error_count, 5);
}

/* Sections are checked in their own order (render before camera), but
 * their errors come out in the order of the lines; with a cap, the first
 * lines' errors are the ones shown. */
static void errors_come_out_in_line_order(void **state)
{
	(void)state;
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	static const char *const text =
		"classes: {background: 0, unlabeled: 255}\n"
		"camera: {fov_y: wide, position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"render: {subframes: many}\n"
		"lights: [{sphere: {position: [0, 3, 0], radius: 0, power: 60}}]\n";
	assert_null(dsl_compile_string("test.yaml", text, strlen(text), &diag));
	assert_int_equal(capture.count, 3);
	const char *camera = strstr(capture.text, "test.yaml:2:"), *render = strstr(capture.text, "test.yaml:3:"),
		   *light = strstr(capture.text, "test.yaml:4:");
	assert_non_null(camera);
	assert_non_null(render);
	assert_non_null(light);
	assert_true(camera < render && render < light);
	capture_init(&capture, &diag);
	diag.max_errors = 1;
	assert_null(dsl_compile_string("test.yaml", text, strlen(text), &diag));
	assert_int_equal(capture.count, 1);
	assert_non_null(strstr(capture.text, "test.yaml:2:"));
}

static void scene_over_the_size_limit_is_refused(void **state)
{
	(void)state;
	size_t length = DSL_MAX_SCENE_BYTES + 1;
	char *text = malloc(length);
	assert_non_null(text);
	memset(text, ' ', length);
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	assert_null(dsl_compile_string("big.yaml", text, length, &diag));
	assert_string_equal(capture.text, "big.yaml: error: the scene is larger than 16777216 bytes (raise it with --limit scene_bytes=N)\n");
	free(text);
}

static void missing_scene_file_is_an_error(void **state)
{
	(void)state;
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	assert_null(dsl_compile_file("tests/dsl/no-such-scene.yaml", &diag));
	assert_string_equal(capture.text, "tests/dsl/no-such-scene.yaml: error: cannot open the "
			    "scene: No such file or directory\n");
}

/* Text need not end in NUL, and the caller's diag is left as it was. */
static void unterminated_text_compiles_and_diag_is_kept(void **state)
{
	(void)state;
	static const char text[] = BASE "render: {subframes: 8}\nGARBAGE";
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	diag.source = "previous";
	struct plan *plan = dsl_compile_string("test.yaml", text, strlen(text) - 7, &diag);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->render.subframes, 8);
	assert_string_equal(diag.source, "previous");
	plan_destroy(plan);
}

/* Aliases are expanded, but their expansion is bounded: a document that
 * would grow exponentially stops with one error. */
static void alias_bomb_stops_with_one_error(void **state)
{
	(void)state;
	static const char *const text =
		"a: &a [x, x, x, x, x, x, x, x, x]\n"
		"b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
		"c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\n"
		"d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
		"e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]\n"
		"f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]\n"
		"g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]\n"
		"h: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g]\n";
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	assert_null(dsl_compile_string("bomb.yaml", text, strlen(text), &diag));
	assert_int_equal(diag.error_count, 1);
	assert_non_null(strstr(capture.text, "error: aliases expand to more than 100000 nodes"));
}

/* An alias is a copy of its anchor; '<<' merges, the mapping's own keys winning. */
static void alias_copies_and_merge_keeps_own_keys(void **state)
{
	(void)state;
	static const char *const text = BASE
		"materials:\n  grey: &grey {diffuse: [0.5, 0.5, 0.5]}\n  also: *grey\n"
		"assets: {cube: {box: [1, 1, 1]}}\n"
		"objects:\n  - &crate {name: a, asset: cube, material: also, position: [1, 2, 3]}\n"
		"  - {<<: *crate, name: b, position: [4, 5, 6]}\n";
	struct capture capture;
	struct plan *plan = compile_text(text, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->material_count, 2);
	assert_int_equal(plan->object_count, 2);
	assert_int_equal(plan->objects[1].material, 1);
	assert_vec3(plan->objects[1].position.lo, 4, 5, 6);
	assert_vec3(plan->objects[0].position.lo, 1, 2, 3);
	plan_destroy(plan);
}

/* Classes: ids up to 65535, a preview colour, a class on an asset, and the
 * annotate filter that folds unlisted classes into background. */
static void classes_carry_ids_colours_and_annotate_folds_the_rest(void **state)
{
	(void)state;
	static const char *const scene =
		"classes: {background: 0, table: 1, mug: {id: 300, color: [1, 0, 0]}, cap: 40000, unlabeled: 65535}\n"
		"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {cup: {cylinder: {radius: 0.1, height: 0.1}, class: mug}, top: {box: [1, 0.1, 1]}}\n"
		"objects:\n  - {name: a, asset: cup, material: grey}\n"
		"  - {name: b, asset: cup, material: grey, class: cap}\n"
		"  - {name: c, asset: top, material: grey, class: table}\n";
	char text[2048];
	struct capture capture;
	struct plan *plan = compile_text(scene, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->unlabeled_id, 65535);
	assert_true(plan->classes[2].has_color && plan->classes[2].color.x == 1);
	assert_true(plan->assets[0].has_class && plan->assets[0].class_id == 300);
	assert_false(plan->objects[0].class_set);
	assert_true(plan->objects[1].class_set && plan->objects[1].class_id == 40000);
	plan_destroy(plan);
	/* Only the table is annotated: the mug and the cap become background. */
	snprintf(text, sizeof text, "%sannotate: [table]\n", scene);
	plan = compile_text(text, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->assets[0].class_id, 0);
	assert_int_equal(plan->objects[1].class_id, 0);
	assert_int_equal(plan->objects[2].class_id, 1);
	plan_destroy(plan);
}

/* --set: replaces a value, adds a missing key (and the mappings on the
 * way), finds list items by index or name, types values as YAML, and
 * reports a path it cannot follow or a bad value. */
static struct plan *compile_set(const char *text, const char *const *sets, int n, struct capture *capture)
{
	struct diag diag;
	capture_init(capture, &diag);
	return dsl_compile_string_set("test.yaml", text, strlen(text), sets, n, &diag);
}

/* Each override is recorded for the dataset's identity: as given, as the
 * path and compact YAML value it was applied as, and with what the scene
 * had there (NULL where it had nothing). */
static void overrides_are_recorded_as_given_and_as_applied(void **state)
{
	(void)state;
	static const char *const sets[] = {"render.resolution=[64,64]", "render.exposure=0.5",
					   "objects.crate.position={uniform: [[0,0,0], [1,1,1]]}"};
	size_t length;
	char *text = read_file(MINIMAL, &length);
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	struct plan *plan = dsl_compile_string_set(MINIMAL, text, length, sets, 3, &diag);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->override_count, 3);
	assert_string_equal(plan->overrides[0].given, "render.resolution=[64,64]");
	assert_string_equal(plan->overrides[0].path, "render.resolution");
	assert_string_equal(plan->overrides[0].value, "[64, 64]");
	assert_string_equal(plan->overrides[0].scene_value, "[256, 256]");
	assert_string_equal(plan->overrides[1].value, "0.5");
	assert_null(plan->overrides[1].scene_value);
	assert_string_equal(plan->overrides[2].value, "{uniform: [[0, 0, 0], [1, 1, 1]]}");
	assert_string_equal(plan->overrides[2].scene_value, "[0, 0.25, 0]");
	plan_destroy(plan);
	free(text);
}

/* Every file the scene reads -- mesh files, an OBJ's material file, the
 * texture it names -- is hashed once, named relative to the scene. */
static void every_file_a_scene_reads_is_hashed(void **state)
{
	(void)state;
	struct plan *plan = must_compile_file("examples/office-meshes/scene.yaml");
	static const char *const expected[] = {"meshes/mug.obj", "meshes/mug.mtl", "meshes/mug_glaze.png",
					       "meshes/book.ply", "meshes/cad/keyboard.stl"};
	for (size_t e = 0; e < sizeof expected / sizeof expected[0]; e++) {
		char path[200];
		snprintf(path, sizeof path, "examples/office-meshes/%s", expected[e]);
		size_t length;
		char *bytes = read_file(path, &length);
		int found = 0;
		for (int i = 0; i < plan->input_count; i++)
			if (strcmp(plan->inputs[i].path, expected[e]) == 0) {
				found++;
				assert_true(plan->inputs[i].hash == XXH3_64bits(bytes, length));
			}
		if (found != 1)
			fail_msg("%s noted %d times", expected[e], found);
		free(bytes);
	}
	plan_destroy(plan);
}

/* cameras: views in the order listed, each with streams keyed by its
 * name (so listing or adding another changes none of its draws), a
 * follower pointing at its leader, and --set reaching a view by name. */
static void cameras_are_views_in_order_with_streams_by_name(void **state)
{
	(void)state;
	static const char *const text =
		"classes: {background: 0, unlabeled: 255}\n"
		"cameras:\n"
		"  - {name: top, orbit: {target: [0, 0, 0], azimuth: {uniform: [0, 360]}, elevation: 60, distance: 3}}\n"
		"  - {name: left, fov_y: 50, position: {uniform: [[-1, 1, 2], [1, 2, 3]]}, look_at: [0, 0, 0]}\n"
		"  - {name: right, follow: left, offset: [0.12, 0, 0], focal_length: {uniform: [20, 30]}}\n";
	static const char *const sets[] = {"cameras.left.fov_y=40"};
	struct capture capture;
	struct plan *plan = compile_set(text, sets, 1, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->camera_count, 3);
	assert_true(plan_has_views(plan));
	assert_string_equal(plan->cameras[0].name, "top");
	assert_string_equal(plan->cameras[1].name, "left");
	assert_string_equal(plan->cameras[2].name, "right");
	assert_true(plan->cameras[0].orbit);
	assert_true(plan->cameras[0].azimuth.stream == rng_stream_of("cameras.top.orbit.azimuth"));
	assert_true(plan->cameras[1].position.stream == rng_stream_of("cameras.left.position"));
	assert_true(plan->cameras[1].roll.stream == rng_stream_of("cameras.left.roll"));
	assert_true(plan->cameras[1].fov_y_deg == 40);
	assert_int_equal(plan->cameras[0].follows, -1);
	assert_int_equal(plan->cameras[1].follows, -1);
	assert_int_equal(plan->cameras[2].follows, 1);
	assert_vec3(plan->cameras[2].offset, 0.12f, 0, 0);
	assert_true(plan->cameras[2].use_focal);
	assert_true(plan->cameras[2].focal_mm.stream == rng_stream_of("cameras.right.focal_length"));
	plan_destroy(plan);

	/* camera: is one unnamed view, as before cameras existed. */
	plan = compile_text(BASE, &capture);
	assert_non_null(plan);
	assert_int_equal(plan->camera_count, 1);
	assert_false(plan_has_views(plan));
	assert_null(plan->cameras[0].name);
	assert_int_equal(plan->cameras[0].follows, -1);
	plan_destroy(plan);
}

static void set_overrides_values_and_reports_bad_paths(void **state)
{
	(void)state;
	static const char *const text = BASE
		"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {cube: {box: [1, 1, 1]}}\n"
		"objects:\n  - {name: a, asset: cube, material: grey}\n  - {name: b, asset: cube, material: grey}\n";
	static const char *const sets[] = {
		"camera.fov_y=35", "render.subframes=3", "objects.b.position={uniform: [[0, 0, 0], [1, 1, 1]]}",
		"objects[0].probability=0.25", "camera.position=[0, 2, 5]",
	};
	struct capture capture;
	struct plan *plan = compile_set(text, sets, 5, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_true(plan->cameras[0].fov_y_deg == 35);
	assert_int_equal(plan->render.subframes, 3);
	assert_int_equal(plan->objects[1].position.kind, PLAN_DIST_UNIFORM);
	assert_true(plan->objects[0].probability == 0.25f);
	assert_vec3(plan->cameras[0].position.lo, 0, 2, 5);
	plan_destroy(plan);

	static const struct { const char *set, *first; } bad[] = {
		{"camera.fov_y=500", "--set: error: camera.fov_y must be greater than 0 and less than 180, got 500"},
		{"camera.fov_y='50'", "--set: error: expected a number for camera.fov_y, got '50'"},
		{"objects.c.position=[0, 0, 0]", "--set: error: objects.c.position=[0, 0, 0]: no item of the list is named 'c'"},
		{"objects[7].position=[0, 0, 0]", "--set: error: objects[7].position=[0, 0, 0]: there is no list item '[7]'"},
		{"camera.postion=[0, 1, 3]", "--set: error: unknown key 'postion' in camera (did you mean 'position'?)"},
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char line[512];
		assert_null(compile_set(text, &bad[i].set, 1, &capture));
		assert_string_equal(capture_first_line(&capture, line, sizeof line), bad[i].first);
	}
}

/* Deep nesting is refused early: libyaml's time grows with its square. */
static void deep_nesting_is_refused_early(void **state)
{
	(void)state;
	enum { DEPTH = 200000 };
	static char text[2 * DEPTH + 3] = "a: ";
	memset(text + 3, '[', DEPTH);
	memset(text + 3 + DEPTH, ']', DEPTH);
	size_t n = sizeof text;
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	assert_null(dsl_compile_string("deep.yaml", text, n, &diag));
	assert_int_equal(diag.error_count, 1);
	assert_non_null(strstr(capture.text, "deep.yaml:1:35: error: the scene is nested more than 32 levels deep (raise it with --limit yaml_depth=N)\n"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(office_has_its_render_output_and_class_settings),
		cmocka_unit_test(office_objects_have_their_shapes_and_places),
		cmocka_unit_test(office_scatters_have_their_assets_and_laws),
		cmocka_unit_test(office_camera_and_lights_have_their_ranges),
		cmocka_unit_test(scene_hash_is_xxh3_of_the_file_bytes),
		cmocka_unit_test(overrides_are_recorded_as_given_and_as_applied),
		cmocka_unit_test(every_file_a_scene_reads_is_hashed),
		cmocka_unit_test(minimal_example_compiles),
		cmocka_unit_test(every_manual_example_compiles),
		cmocka_unit_test(streams_are_keyed_by_path),
		cmocka_unit_test(inserting_an_object_keeps_the_others_streams),
		cmocka_unit_test(omitted_settings_take_their_defaults),
		cmocka_unit_test(write_list_enables_only_its_outputs),
		cmocka_unit_test(depth_takes_exr_png_tiff_and_npy),
		cmocka_unit_test(every_mistake_is_reported_not_just_the_first),
		cmocka_unit_test(error_quotes_the_line_with_a_caret),
		cmocka_unit_test(quoted_line_shows_bad_bytes_as_question_marks),
		cmocka_unit_test(errors_printed_stop_at_the_cap_but_all_count),
		cmocka_unit_test(errors_come_out_in_line_order),
		cmocka_unit_test(scene_over_the_size_limit_is_refused),
		cmocka_unit_test(missing_scene_file_is_an_error),
		cmocka_unit_test(unterminated_text_compiles_and_diag_is_kept),
		cmocka_unit_test(alias_bomb_stops_with_one_error),
		cmocka_unit_test(alias_copies_and_merge_keeps_own_keys),
		cmocka_unit_test(classes_carry_ids_colours_and_annotate_folds_the_rest),
		cmocka_unit_test(cameras_are_views_in_order_with_streams_by_name),
		cmocka_unit_test(set_overrides_values_and_reports_bad_paths),
		cmocka_unit_test(deep_nesting_is_refused_early),
	};
	return cmocka_run_group_tests_name("dsl_compile", tests, NULL, NULL);
}
