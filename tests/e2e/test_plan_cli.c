/* test_plan_cli.c: `sdgc --plan`, `--check` and `--set`, through the real
 * program.
 *
 * `sdgc examples/office/scene.yaml -n 1000 --plan` must print 1000 JSON
 * lines, one per frame in index order, and every value in them must lie in
 * the range the scene declares for it (camera box, look-at box, lamp power
 * and temperature, dome radiance, props on the table top, 3 to 12 props,
 * the router in about half the frames). --set must change exactly the
 * value it names, with YAML typing, and a bad override must fail like a
 * bad scene (exit 65). --check must list the classes and assets. The
 * program is found through $SDGC; the test runs from the project root. */
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <cmocka.h>

#include "image_io.h"

#define OFFICE "examples/office/scene.yaml"
enum { FRAMES = 1000 };

/* Run `sdgc ARGS`, return its stdout (malloc'ed) and exit status. */
static char *run_sdgc(const char *args, int *status)
{
	char cmd[2048];
	const char *sdgc = getenv("SDGC");
	assert_non_null(sdgc);
	snprintf(cmd, sizeof cmd, "%s %s 2>/dev/null", sdgc, args);
	FILE *p = popen(cmd, "r");
	assert_non_null(p);
	size_t cap = 1 << 16, n = 0;
	char *out = malloc(cap);
	for (size_t got; (got = fread(out + n, 1, cap - n - 1, p)) > 0;) {
		n += got;
		if (cap - n < 2)
			out = realloc(out, cap *= 2);
	}
	out[n] = '\0';
	int raw = pclose(p);
	*status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
	return out;
}

static double num(json_t *array, size_t i)
{
	return json_number_value(json_array_get(array, i));
}

static void assert_in(double v, double lo, double hi, const char *what)
{
	if (!(v >= lo - 1e-5 && v <= hi + 1e-5))
		fail_msg("%s = %g, outside [%g, %g]", what, v, lo, hi);
}

static void assert_vec_in(json_t *v, const double lo[3], const double hi[3], const char *what)
{
	assert_int_equal(json_array_size(v), 3);
	for (size_t i = 0; i < 3; i++)
		assert_in(num(v, i), lo[i], hi[i], what);
}

static void check_camera(json_t *cam)
{
	static const double pos_lo[3] = {-1.2, 1.0, 1.0}, pos_hi[3] = {1.2, 1.8, 2.2};
	static const double at_lo[3] = {-0.1, 0.65, -0.5}, at_hi[3] = {0.1, 0.85, -0.3};
	assert_vec_in(json_object_get(cam, "position"), pos_lo, pos_hi, "camera.position");
	assert_vec_in(json_object_get(cam, "look_at"), at_lo, at_hi, "camera.look_at");
	assert_in(json_number_value(json_object_get(cam, "fov_y")), 60, 60, "camera.fov_y");
	assert_int_equal(json_integer_value(json_object_get(cam, "width")), 512);
}

static void check_lights(json_t *lights)
{
	static const double lamp_lo[3] = {-0.3, 2.6, -0.3}, lamp_hi[3] = {0.3, 2.6, 0.3};
	assert_int_equal(json_array_size(lights), 2);
	json_t *lamp = json_array_get(lights, 0), *dome = json_array_get(lights, 1);
	assert_vec_in(json_object_get(lamp, "position"), lamp_lo, lamp_hi, "lamp position");
	assert_in(json_number_value(json_object_get(lamp, "power")), 40, 160, "lamp power");
	assert_in(json_number_value(json_object_get(lamp, "temperature")), 2700, 6500, "lamp temperature");
	assert_in(json_number_value(json_object_get(dome, "radiance")), 0.02, 0.2, "dome radiance");
}

/* Returns whether the router is there; counts the props. */
static bool check_objects(json_t *objects, int *props)
{
	static const double top_lo[3] = {-0.75, 0.75, -0.75}, top_hi[3] = {0.75, 0.80, -0.05};
	bool router = false;
	int statics = 0;
	*props = 0;
	for (size_t i = 0; i < json_array_size(objects); i++) {
		json_t *o = json_array_get(objects, i);
		const char *name = json_string_value(json_object_get(o, "name"));
		const char *cls = json_string_value(json_object_get(o, "class"));
		assert_int_equal(json_integer_value(json_object_get(o, "instance")), (json_int_t)i + 1);
		if (strcmp(name, "props") == 0 || strcmp(name, "router") == 0) {
			assert_string_equal(cls, "props");
			assert_vec_in(json_object_get(o, "position"), top_lo, top_hi, name);
			router |= strcmp(name, "router") == 0;
			*props += strcmp(name, "props") == 0;
		} else {
			statics++;
		}
	}
	assert_int_equal(statics, 12);
	return router;
}

static void office_plan_stays_in_the_declared_ranges(void **state)
{
	(void)state;
	int status, routers = 0;
	char *out = run_sdgc(OFFICE " -n 1000 --plan --seed 4", &status);
	assert_int_equal(status, 0);
	char *line = out;
	int frames = 0;
	for (char *end; (end = strchr(line, '\n')); line = end + 1, frames++) {
		*end = '\0';
		json_error_t error;
		json_t *frame = json_loads(line, 0, &error);
		if (!frame)
			fail_msg("line %d is not JSON: %s", frames + 1, error.text);
		assert_int_equal(json_integer_value(json_object_get(frame, "index")), frames);
		check_camera(json_object_get(frame, "camera"));
		check_lights(json_object_get(frame, "lights"));
		int props, dropped = (int)json_integer_value(json_object_get(frame, "dropped"));
		routers += check_objects(json_object_get(frame, "objects"), &props);
		assert_in(props + dropped, 3, 13, "props placed + dropped"); /* + a dropped router */
		json_decref(frame);
	}
	assert_int_equal(frames, FRAMES);
	assert_string_equal(line, "");
	/* probability 0.5: within 5 standard errors (0.079) of half. */
	assert_true(fabs(routers / (double)FRAMES - 0.5) < 0.079);
	free(out);
}

/* The same frame alone and in a run: --plan is a pure function too. */
static void frame_planned_alone_matches_it_in_a_run(void **state)
{
	(void)state;
	int status;
	char *all = run_sdgc(OFFICE " -n 8 --plan", &status);
	char *one = run_sdgc(OFFICE " --first 7 -n 1 --plan", &status);
	assert_int_equal(status, 0);
	char *last = all + strlen(all) - 1;
	*last = '\0';
	last = strrchr(all, '\n');
	assert_non_null(last);
	assert_string_equal(last + 1, strtok(one, "\n"));
	free(all);
	free(one);
}

static void set_changes_only_the_named_value_and_bad_ones_fail(void **state)
{
	(void)state;
	int status;
	char *out = run_sdgc(OFFICE " -n 3 --plan --set camera.fov_y=35 "
			     "--set 'lights[0].sphere.power={uniform: [500, 501]}' "
			     "--set objects.bin.position=[1,0.175,-0.5]", &status);
	assert_int_equal(status, 0);
	json_t *frame = json_loads(strtok(out, "\n"), 0, NULL);
	assert_non_null(frame);
	assert_in(json_number_value(json_object_get(json_object_get(frame, "camera"), "fov_y")), 35, 35, "fov_y");
	json_t *lamp = json_array_get(json_object_get(frame, "lights"), 0);
	assert_in(json_number_value(json_object_get(lamp, "power")), 500, 501, "power");
	json_t *objects = json_object_get(frame, "objects");
	json_t *bin = json_array_get(objects, 11);
	assert_string_equal(json_string_value(json_object_get(bin, "name")), "bin");
	assert_in(num(json_object_get(bin, "position"), 0), 1, 1, "bin x");
	json_decref(frame);
	free(out);
	free(run_sdgc(OFFICE " --check --set camera.fov_y=500", &status));
	assert_int_equal(status, 65);
	free(run_sdgc(OFFICE " --check --set objects.nobody.position=[0,0,0]", &status));
	assert_int_equal(status, 65);
	free(run_sdgc(OFFICE " --check --set nonsense", &status));
	assert_int_equal(status, 2);
}

static void check_lists_the_classes_and_assets(void **state)
{
	(void)state;
	int status;
	char *out = run_sdgc("examples/office/scene.yaml --check", &status);
	assert_int_equal(status, 0);
	assert_non_null(strstr(out, "classes: 4\n"));
	assert_non_null(strstr(out, "  props                    2\n"));
	assert_non_null(strstr(out, "assets: 13, 696 triangles\n"));
	assert_non_null(strstr(out, "at most 25 instances a frame"));
	assert_non_null(strstr(out, "estimated memory: "));
	assert_non_null(strstr(out, "outputs: out/office/ -> rgb semantic instance depth\n"));
	free(out);
	free(run_sdgc("tests/dsl/bad/unknown_key.yaml --check", &status));
	assert_int_equal(status, 65);
}

/* The estimate's render threads: each holds the same wave of paths, so
 * -j 40 needs ten times what -j 4 does (to the printed 0.1 MiB), and the
 * total less the program (the process's resident size, which varies by a
 * few hundred KiB from run to run) grows by the difference. */
static double estimate_field(const char *out, const char *field)
{
	const char *at = strstr(out, field);
	if (!at)
		fail_msg("no '%s' in: %s", field, out);
	return strtod(at + strlen(field), NULL);
}

static void check_estimate_grows_with_render_threads(void **state)
{
	(void)state;
	int status;
	char *four = run_sdgc("examples/office/scene.yaml --check -j 4", &status);
	assert_int_equal(status, 0);
	char *forty = run_sdgc("examples/office/scene.yaml --check -j 40", &status);
	assert_int_equal(status, 0);
	double threads4 = estimate_field(four, "render threads ");
	double threads40 = estimate_field(forty, "render threads ");
	assert_true(threads4 > 0.5); /* MiB: a wave is a few hundred KiB */
	if (!(fabs(threads40 - 10 * threads4) <= 0.5))
		fail_msg("-j 4: %g MiB, -j 40: %g MiB", threads4, threads40);
	double total4 = estimate_field(four, "estimated memory: ") - estimate_field(four, "program ");
	double total40 = estimate_field(forty, "estimated memory: ") - estimate_field(forty, "program ");
	assert_true(fabs((total40 - total4) - (threads40 - threads4)) <= 0.3);
	free(four);
	free(forty);
}

/* Every example runs as it is: --check passes, and one small frame renders
 * (--set makes it 64x64 with one subframe, so the suite stays fast). */
static void every_example_checks_and_renders(void **state)
{
	(void)state;
	static const char *const examples[] = {"minimal", "office", "office-meshes", "office-dr", "real-lens", "warehouse", "stereo"};
	char args[1024], tmp[] = "/tmp/sdgc-examples-XXXXXX";
	assert_non_null(mkdtemp(tmp));
	for (size_t i = 0; i < sizeof examples / sizeof examples[0]; i++) {
		int status;
		snprintf(args, sizeof args, "examples/%s/scene.yaml --check", examples[i]);
		free(run_sdgc(args, &status));
		if (status != 0)
			fail_msg("%s --check: exit %d", examples[i], status);
		snprintf(args, sizeof args, "examples/%s/scene.yaml -n 1 -o %s/%s --set 'render.resolution=[64, 64]' "
			 "--set render.subframes=1", examples[i], tmp, examples[i]);
		free(run_sdgc(args, &status));
		if (status != 0)
			fail_msg("%s: exit %d", examples[i], status);
	}
	snprintf(args, sizeof args, "rm -rf %s", tmp);
	assert_int_equal(system(args), 0);
}

/* office-meshes through the real program: its props, read from mesh files,
 * reach the written semantic masks with their class (props = 2), and the
 * table with its class (1), in nearly every frame. */
static void office_meshes_props_reach_the_masks(void **state)
{
	(void)state;
	enum { FRAMES_OM = 12 };
	char args[1024], path[600], err[256], tmp[] = "/tmp/sdgc-om-XXXXXX";
	int status, with_props = 0, with_table = 0;
	assert_non_null(mkdtemp(tmp));
	snprintf(args, sizeof args, "examples/office-meshes/scene.yaml -n %d -o %s --set 'render.resolution=[64, 64]' "
		 "--set render.subframes=1", FRAMES_OM, tmp);
	free(run_sdgc(args, &status));
	assert_int_equal(status, 0);
	for (int i = 0; i < FRAMES_OM; i++) {
		int w, h, c;
		void *pixels;
		snprintf(path, sizeof path, "%s/semantic/%08d.png", tmp, i);
		if (!image_read(path, &w, &h, &c, IMAGE_U16, &pixels, err, sizeof err))
			fail_msg("%s: %s", path, err);
		bool props = false, table = false;
		for (int p = 0; p < w * h * c; p++) {
			uint16_t id = ((uint16_t *)pixels)[p];
			/* image_read scales 8-bit values to 16 bits: 2 reads as 2 * 257. */
			props |= id == 2 || id == 2 * 257, table |= id == 1 || id == 257;
			assert_true(id != 4 && id != 4 * 257); /* the lamp is not annotated */
		}
		with_props += props, with_table += table;
		free(pixels);
	}
	assert_true(with_props >= FRAMES_OM - 1 && with_table >= FRAMES_OM - 1);
	snprintf(args, sizeof args, "rm -rf %s", tmp);
	assert_int_equal(system(args), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(office_plan_stays_in_the_declared_ranges),
		cmocka_unit_test(frame_planned_alone_matches_it_in_a_run),
		cmocka_unit_test(set_changes_only_the_named_value_and_bad_ones_fail),
		cmocka_unit_test(check_lists_the_classes_and_assets),
		cmocka_unit_test(check_estimate_grows_with_render_threads),
		cmocka_unit_test(every_example_checks_and_renders),
		cmocka_unit_test(office_meshes_props_reach_the_masks),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
