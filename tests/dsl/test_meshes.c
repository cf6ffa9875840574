/* test_meshes.c: real mesh files, in every format sdgc reads, end to end.
 *
 * The props of examples/office-meshes (written by its generate.py: OBJ +
 * MTL with a texture, PLY, STL in millimetres with Z up, glTF and GLB,
 * COLLADA, FBX) are each
 * compiled into a scene with one object of class "prop" (id 7), imported
 * through the forked assimp child, rendered by the real renderer at 64x64,
 * and the semantic mask must show class 7 where the mesh is. The sizes,
 * triangle counts and base colours the files declare must come through;
 * a file used twice is imported once; and broken files -- missing,
 * garbage, a PLY header claiming 10^12 vertices (docs/design.md, decision 7),
 * a read that never ends, a FIFO -- are errors at their line, not crashes
 * or hangs. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <cmocka.h>

#include "import.h"
#include "dsl.h"
#include "dsl/capture.h"
#include "render.h"
#include "sample.h"
#include "slot.h"

#define DIR "examples/office-meshes/meshes/"
enum { SIZE = 64, PROP = 7 };

struct format {
	const char *file, *options;
	float x, y, z;     /* expected size in metres */
	int triangles;
	bool has_color;
	float r, g, b;     /* expected base colour */
};

static const struct format formats[] = {
	{"mug.obj", "", 0.08f, 0.10f, 0.08f, 64, true, 0.8f, 0.15f, 0.1f},
	{"book.ply", "", 0.20f, 0.04f, 0.28f, 12, true, 0.1f, 0.3f, 0.7f},
	{"cad/keyboard.stl", ", unit: mm, up: z", 0.44f, 0.02f, 0.14f, 12, false, 0, 0, 0},
	{"monitor.gltf", "", 0.55f, 0.35f, 0.15f, 24, true, 0.1f, 0.1f, 0.12f},
	{"lamp.dae", "", 0.16f, 0.33f, 0.16f, 72, true, 0.9f, 0.8f, 0.2f},
	{"crate.fbx", "", 0.12f, 0.12f, 0.12f, 12, true, 0.6f, 0.45f, 0.25f},
	{"stapler.glb", "", 0.04f, 0.045f, 0.16f, 24, true, 0.15f, 0.15f, 0.15f},
};

static struct plan *compile(const char *text, struct capture *capture)
{
	struct diag diag;
	capture_init(capture, &diag);
	/* Named inside the meshes folder, so the scene's paths resolve there. */
	return dsl_compile_string(DIR "probe.yaml", text, strlen(text), &diag);
}

/* A scene with the file as asset "prop", one object of it at the origin,
 * and a camera 3 sizes away looking at its centre. */
static void probe_scene(char *text, size_t cap, const struct format *f)
{
	float size = fmaxf(f->x, fmaxf(f->y, f->z));
	snprintf(text, cap,
		 "render: {resolution: [%d, %d], subframes: 1, max_bounces: 0}\n"
		 "classes: {background: 0, prop: %d, unlabeled: 255}\n"
		 "materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"
		 "assets: {prop: {mesh: %s%s}}\n"
		 "objects: [{name: it, asset: prop, material: grey, class: prop}]\n"
		 "lights: [{dome: {radiance: 1}}]\n"
		 "camera: {fov_y: 40, position: [%g, %g, %g], look_at: [0, %g, 0]}\n",
		 SIZE, SIZE, PROP, f->file, f->options, 0.5 * size, 1.0 * size + 0.5 * f->y, 2.5 * size,
		 0.5 * f->y);
}

static int count_class(const struct slot *slot, uint8_t id)
{
	int n = 0;
	for (int i = 0; i < slot->width * slot->height; i++)
		n += slot->semantic[i] == id;
	return n;
}

static void check_format(const struct format *f)
{
	char text[2048], err[512];
	struct capture capture;
	probe_scene(text, sizeof text, f);
	struct plan *plan = compile(text, &capture);
	if (!plan)
		fail_msg("%s: %s", f->file, capture.text);
	const struct plan_asset *a = &plan->assets[0];
	assert_int_equal(a->part_count, 1);
	assert_int_equal(a->parts[0].shape, PLAN_SHAPE_MESH);
	assert_int_equal(a->parts[0].mesh->triangle_count, f->triangles);
	vec3 d = v3_sub(a->bounds_max, a->bounds_min);
	if (fabsf(d.x - f->x) > 1e-4f || fabsf(d.y - f->y) > 1e-4f || fabsf(d.z - f->z) > 1e-4f)
		fail_msg("%s: size %g x %g x %g, expected %g x %g x %g", f->file, d.x, d.y, d.z, f->x, f->y, f->z);
	assert_int_equal(a->parts[0].has_color, f->has_color);
	if (f->has_color)
		assert_true(fabsf(a->parts[0].color.x - f->r) < 5e-3f && fabsf(a->parts[0].color.y - f->g) < 5e-3f &&
			    fabsf(a->parts[0].color.z - f->b) < 5e-3f);

	/* Render it and find it in the mask. */
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	if (!scene)
		fail_msg("%s: %s", f->file, err);
	struct slot slot;
	assert_true(slot_init(&slot, plan));
	sample_frame(plan, 0, 0, &slot.frame);
	assert_true(render_slot(scene, plan, &slot, err, sizeof err));
	int pixels = count_class(&slot, PROP);
	if (pixels < SIZE * SIZE / 25)
		fail_msg("%s: class %d covers %d pixels of %d", f->file, PROP, pixels, SIZE * SIZE);
	assert_int_equal(slot.semantic[(SIZE / 2) * SIZE + SIZE / 2], PROP);
	assert_int_equal(pixels + count_class(&slot, 255) + count_class(&slot, 0), SIZE * SIZE);
	slot_finish(&slot);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

static void obj_keeps_size_and_colour_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[0]); }
static void ply_keeps_size_and_colour_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[1]); }
static void stl_in_mm_z_up_keeps_size_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[2]); }
static void gltf_keeps_size_and_colour_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[3]); }
static void collada_keeps_size_and_colour_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[4]); }
static void fbx_keeps_size_and_colour_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[5]); }
static void glb_keeps_size_and_colour_and_shows_in_the_mask(void **state) { (void)state; check_format(&formats[6]); }

/* The MTL's map_Kd comes through as a path beside the OBJ, with the UVs. */
static void obj_brings_its_texture_uvs_and_own_colour(void **state)
{
	(void)state;
	char text[2048];
	struct capture capture;
	probe_scene(text, sizeof text, &formats[0]);
	struct plan *plan = compile(text, &capture);
	assert_non_null(plan);
	assert_string_equal(plan->assets[0].parts[0].texture->path, DIR "mug_glaze.png");
	assert_non_null(plan->assets[0].parts[0].mesh->uvs);
	assert_non_null(plan->assets[0].parts[0].mesh->normals);
	plan_destroy(plan);
	/* Without a material, an object keeps the file's own colour. */
	static const char *const own =
		"classes: {background: 0, unlabeled: 255}\n"
		"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"assets: {mug: {mesh: mug.obj}}\n"
		"objects: [{name: it, asset: mug}]\n";
	plan = compile(own, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	struct frame frame;
	assert_true(frame_init(&frame, plan));
	sample_frame(plan, 0, 0, &frame);
	assert_int_equal(frame.instances[0].material, PLAN_OWN_LOOK);
	assert_true(fabsf(frame.instances[0].albedo.x - 0.8f) < 1e-6f && fabsf(frame.instances[0].albedo.y - 0.15f) < 1e-6f);
	frame_finish(&frame);
	plan_destroy(plan);
}

/* A folder is a set of one asset per file, sorted; a file named by two
 * assets (with the same scale) is imported once and shared. */
static void folder_is_a_sorted_set_and_a_shared_file_loads_once(void **state)
{
	(void)state;
	static const char *const text =
		"classes: {background: 0, unlabeled: 255}\n"
		"camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets:\n  props: {mesh: .}\n  mugs: {mesh: 'm*.obj'}\n  again: {mesh: mug.obj}\n"
		"objects: [{name: one, asset: props, material: grey}]\n";
	struct capture capture;
	struct plan *plan = compile(text, &capture);
	if (!plan)
		fail_msg("%s", capture.text);
	assert_int_equal(plan->asset_count, 6 + 1 + 1);
	assert_string_equal(plan->assets[0].name, "props/book.ply");
	assert_string_equal(plan->assets[4].name, "props/mug.obj");
	assert_string_equal(plan->assets[5].name, "props/stapler.glb");
	assert_string_equal(plan->assets[6].name, "mugs/mug.obj");
	assert_ptr_equal(plan->assets[4].parts[0].mesh, plan->assets[7].parts[0].mesh);
	assert_ptr_equal(plan->assets[6].parts[0].mesh, plan->assets[7].parts[0].mesh);
	/* Naming the set draws one of its members. */
	assert_int_equal(plan->objects[0].asset_choice_count, 6);
	plan_destroy(plan);
}

static const char *first_error(const char *asset, char *buf, size_t cap)
{
	char text[1024];
	snprintf(text, sizeof text, "classes: {background: 0, unlabeled: 255}\n"
		 "camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"
		 "assets:\n  bad: {mesh: %s}\n", asset);
	struct capture capture;
	assert_null(compile(text, &capture));
	return capture_first_line(&capture, buf, cap);
}

static char tmp[64];

static const char *write_temp(const char *name, const char *bytes)
{
	static char path[128];
	snprintf(path, sizeof path, "%s/%s", tmp, name);
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	fputs(bytes, f);
	fclose(f);
	return path;
}

static void missing_unmatched_and_garbage_files_are_errors(void **state)
{
	(void)state;
	char line[512], want[512];
	assert_string_equal(first_error("nothing.obj", line, sizeof line),
			    DIR "probe.yaml:4:15: error: cannot open mesh file '" DIR "nothing.obj': No such file or directory");
	assert_string_equal(first_error("'*.xyz'", line, sizeof line),
			    DIR "probe.yaml:4:15: error: no mesh files match '" DIR "*.xyz'");
	const char *garbage = write_temp("garbage.ply", "ply\nthis is not a mesh\n");
	first_error(garbage, line, sizeof line);
	snprintf(want, sizeof want, DIR "probe.yaml:4:15: error: cannot import %s: ", garbage);
	if (strncmp(line, want, strlen(want)) != 0)
		fail_msg("got: %s", line);
}

/* The case of docs/design.md, decision 7: a PLY header claiming 10^12
 * vertices. The header alone is above mesh_vertices, so it is refused
 * before assimp is asked to allocate for it; either way it is an error at
 * the asset's line, and the parent is still here to say so. */
static void vertex_bomb_is_refused_within_seconds(void **state)
{
	(void)state;
	char line[512], want[512];
	const char *bomb = write_temp("bomb.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000000\n"
				      "property float x\nend_header\n");
	time_t start = time(NULL);
	first_error(bomb, line, sizeof line);
	assert_true(time(NULL) - start <= 5);
	snprintf(want, sizeof want, DIR "probe.yaml:4:15: error: cannot import %s: ", bomb);
	if (strncmp(line, want, strlen(want)) != 0)
		fail_msg("got: %s", line);
}

/* An import that never ends -- here a FIFO nobody writes to, on which the
 * child's read blocks -- is killed at the time limit (1 s here) and
 * reported as such. The importer is called directly: a scene that names a
 * FIFO never gets this far (the next test). */
static void hanging_import_is_stopped_at_the_time_limit(void **state)
{
	(void)state;
	char path[128], err[512], want[512];
	snprintf(path, sizeof path, "%s/hang.obj", tmp);
	assert_int_equal(mkfifo(path, 0600), 0);
	struct arena arena;
	arena_init(&arena);
	struct plan_mesh mesh;
	struct dsl_mesh_look look;
	struct dsl_import_options options = {.scale = 1.0f};
	setenv("SDGC_IMPORT_SECONDS", "1", 1);
	time_t start = time(NULL);
	bool imported = dsl_import_mesh(path, &options, &arena, &mesh, &look, err, sizeof err);
	unsetenv("SDGC_IMPORT_SECONDS");
	assert_false(imported);
	assert_true(time(NULL) - start <= 5);
	arena_finish(&arena);
	snprintf(want, sizeof want, "importing %s took more than 1 s: the file is too large or malformed",
		 path);
	assert_string_equal(err, want);
}

/* A scene that names a FIFO (or a folder, or a device) as its mesh file is
 * refused before any importer starts, at once. */
static void fifo_is_refused_before_any_import(void **state)
{
	(void)state;
	char path[128], line[512], want[512];
	snprintf(path, sizeof path, "%s/pipe.obj", tmp);
	assert_int_equal(mkfifo(path, 0600), 0);
	time_t start = time(NULL);
	first_error(path, line, sizeof line);
	assert_true(time(NULL) - start <= 1);
	snprintf(want, sizeof want, DIR "probe.yaml:4:15: error: cannot open mesh file '%s': it is a "
		 "FIFO, not a file", path);
	assert_string_equal(line, want);
}

static int make_tmp(void **state)
{
	(void)state;
	snprintf(tmp, sizeof tmp, "/tmp/sdgc-meshes-XXXXXX");
	return mkdtemp(tmp) ? 0 : -1;
}

static int remove_tmp(void **state)
{
	(void)state;
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
	return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(obj_keeps_size_and_colour_and_shows_in_the_mask),
		cmocka_unit_test(ply_keeps_size_and_colour_and_shows_in_the_mask),
		cmocka_unit_test(stl_in_mm_z_up_keeps_size_and_shows_in_the_mask),
		cmocka_unit_test(gltf_keeps_size_and_colour_and_shows_in_the_mask),
		cmocka_unit_test(collada_keeps_size_and_colour_and_shows_in_the_mask),
		cmocka_unit_test(fbx_keeps_size_and_colour_and_shows_in_the_mask),
		cmocka_unit_test(glb_keeps_size_and_colour_and_shows_in_the_mask),
		cmocka_unit_test(obj_brings_its_texture_uvs_and_own_colour),
		cmocka_unit_test(folder_is_a_sorted_set_and_a_shared_file_loads_once),
		cmocka_unit_test(missing_unmatched_and_garbage_files_are_errors),
		cmocka_unit_test(vertex_bomb_is_refused_within_seconds),
		cmocka_unit_test(hanging_import_is_stopped_at_the_time_limit),
		cmocka_unit_test(fifo_is_refused_before_any_import),
	};
	return cmocka_run_group_tests(tests, make_tmp, remove_tmp);
}
