/* test_bench.c: sdgc-bench and the run_stats under it, by behaviour only.
 *
 * Timing is measured by the benchmark and never asserted here: these tests
 * check what the report holds, not how fast anything was.
 *   - sdgc-bench on the office example at 32x32, 2 subframes, 2 frames,
 *     with --trace-only: exit 0, a JSON report that parses, frames == 2,
 *     every stage and every ray kind there as a number >= 0, the
 *     trace-only block with its efficiency, and its temporary folder gone;
 *   - --json - puts the JSON alone on standard output;
 *   - --compare of a report with itself: every ratio 1;
 *   - --help (0, standard output), a usage error (2), and a report for
 *     --compare that does not parse (65) or is not there (66), named;
 *   - run() with trace_only: every frame rendered, counted in the stats,
 *     and nothing written -- the output folder is never created;
 *   - --quality at 16x16 against a 64-subframe reference: the 64-subframe
 *     point is the reference itself (RMSE 0), the RMSE falls from 1 to 16
 *     subframes, camera rays per pixel are the subframes; the reference
 *     is kept in the cache folder, found there by a second run with the
 *     same RMSEs, and not used for a scene set otherwise. */
#include <dirent.h>
#include <jansson.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <cmocka.h>

#include "run.h"
#include "tool_run.h"

static const char *const stage_keys[] = {"sample", "visibility", "commit", "truth", "paths", "resolve",
					 "instances", "slot_wait", "encode", "write", "writer_wait",
					 "other", "total"};
static const char *const ray_keys[] = {"truth", "camera", "bounce", "shadow", "visible", "total"};

static char scratch[256];

static void office(char *out, size_t size)
{
	const char *root = getenv("SDGC_SOURCE_ROOT");
	snprintf(out, size, "%s/examples/office/scene.yaml", root ? root : ".");
}

/* Every key of `keys` in object `key` of the report, a number >= 0. */
static void assert_numbers(const json_t *report, const char *key, const char *const *keys, size_t n)
{
	const json_t *object = json_object_get(report, key);
	assert_true(json_is_object(object));
	for (size_t i = 0; i < n; i++) {
		const json_t *v = json_object_get(object, keys[i]);
		if (!json_is_number(v))
			fail_msg("%s.%s is missing or not a number", key, keys[i]);
		assert_true(json_number_value(v) >= 0);
	}
}

/* Path tracing's parts: each one timed (office runs every stage of a
 * wave), and together no more than the whole they are parts of -- a
 * stage's clock that missed a reset, or counted twice, would break it. */
static void assert_paths_split(const json_t *ms)
{
	static const char *const parts[] = {"start", "lights", "shadow", "scatter", "bounce"};
	const json_t *split = json_object_get(ms, "paths_split");
	assert_true(json_is_object(split));
	assert_int_equal(json_object_size(split), sizeof parts / sizeof *parts);
	double sum = 0;
	for (size_t i = 0; i < sizeof parts / sizeof *parts; i++) {
		double v = json_number_value(json_object_get(split, parts[i]));
		if (!(v > 0))
			fail_msg("ms_per_frame.paths_split.%s is %g", parts[i], v);
		sum += v;
	}
	double paths = json_number_value(json_object_get(ms, "paths"));
	if (!(sum <= paths * 1.000001))
		fail_msg("the parts of path tracing add up to %g ms, more than its %g", sum, paths);
}

static int count_entries(const char *dir)
{
	DIR *d = opendir(dir);
	int n = 0;
	for (struct dirent *e; d && (e = readdir(d));)
		n += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
	if (d)
		closedir(d);
	return n;
}

static void report_holds_every_stage_and_self_compare_is_one(void **state)
{
	(void)state;
	char scene[1024], json_path[300], tmp[300];
	office(scene, sizeof scene);
	snprintf(json_path, sizeof json_path, "%s/report.json", scratch);
	snprintf(tmp, sizeof tmp, "%s/tmp", scratch);
	assert_int_equal(mkdir(tmp, 0755), 0);
	setenv("TMPDIR", tmp, 1); /* where the bench puts its own folder */
	struct run_result r = run_program(scratch, "sdgc-bench", "-n", "2", "--set",
					  "render.resolution=[32,32]", "--set", "render.subframes=2",
					  "--trace-only", "--json", json_path, scene, NULL);
	unsetenv("TMPDIR");
	if (r.status != 0)
		fail_msg("sdgc-bench exited %d: %s", r.status, r.err);
	assert_non_null(strstr(r.out, "frames/s"));
	assert_int_equal(count_entries(tmp), 0); /* the temporary folder is gone */

	json_error_t error;
	json_t *report = json_load_file(json_path, 0, &error);
	if (!report)
		fail_msg("%s:%d: %s", json_path, error.line, error.text);
	assert_int_equal(json_integer_value(json_object_get(report, "frames")), 2);
	assert_int_equal(json_integer_value(json_object_get(report, "subframes")), 2);
	assert_numbers(report, "ms_per_frame", stage_keys, sizeof stage_keys / sizeof *stage_keys);
	assert_paths_split(json_object_get(report, "ms_per_frame"));
	assert_numbers(report, "rays_per_frame", ray_keys, sizeof ray_keys / sizeof *ray_keys);
	assert_numbers(report, "rays_per_s", ray_keys, sizeof ray_keys / sizeof *ray_keys);
	static const char *const top[] = {"frames_per_s", "startup_s", "compile_s", "assets_s",
					  "mrays_per_s", "peak_rss_mib"};
	for (size_t i = 0; i < sizeof top / sizeof *top; i++)
		assert_true(json_number_value(json_object_get(report, top[i])) >= 0);
	assert_true(json_number_value(json_object_get(report, "peak_rss_mib")) > 0);
	const json_t *trace = json_object_get(report, "trace_only");
	assert_int_equal(json_integer_value(json_object_get(trace, "frames")), 2);
	assert_true(json_is_number(json_object_get(trace, "efficiency")));
	assert_true(json_number_value(json_object_get(trace, "efficiency")) >= 0);
	assert_true(json_is_string(json_object_get(json_object_get(report, "machine"), "cpu")));
	json_decref(report);
	run_result_finish(&r);

	/* --compare of the report with itself: every ratio is 1. */
	r = run_program(scratch, "sdgc-bench", "--compare", json_path, json_path, NULL);
	assert_int_equal(r.status, 0);
	assert_non_null(strstr(r.out, "ms_per_frame.paths"));
	for (char *line = strtok(r.out, "\n"); line; line = strtok(NULL, "\n")) {
		char *last = strrchr(line, ' ');
		if (last && strcmp(last + 1, "-") != 0 && strcmp(last + 1, "B/A") != 0)
			assert_string_equal(last + 1, "1.000");
	}
	run_result_finish(&r);
}

static void json_dash_puts_the_report_alone_on_stdout(void **state)
{
	(void)state;
	char scene[1024];
	office(scene, sizeof scene);
	struct run_result r = run_program(scratch, "sdgc-bench", "-n", "1", "--set",
					  "render.resolution=[16,16]", "--set", "render.subframes=1",
					  "--json", "-", scene, NULL);
	assert_int_equal(r.status, 0);
	json_error_t error;
	json_t *report = json_loads(r.out, 0, &error);
	if (!report)
		fail_msg("standard output is not one JSON report: %s", error.text);
	assert_int_equal(json_integer_value(json_object_get(report, "frames")), 1);
	assert_non_null(strstr(r.err, "frames/s")); /* the table went to stderr */
	json_decref(report);
	run_result_finish(&r);
}

static void help_is_0_usage_errors_2_unparsable_report_65(void **state)
{
	(void)state;
	struct run_result r = run_program(scratch, "sdgc-bench", "--help", NULL);
	assert_int_equal(r.status, 0);
	assert_non_null(strstr(r.out, "usage: sdgc-bench"));
	run_result_finish(&r);
	r = run_program(scratch, "sdgc-bench", "-n", "0", NULL);
	assert_int_equal(r.status, 2);
	assert_non_null(strstr(r.err, "-n expects"));
	run_result_finish(&r);
	r = run_program(scratch, "sdgc-bench", "--compare", "one.json", NULL);
	assert_int_equal(r.status, 2);
	run_result_finish(&r);
	/* A report that does not parse: 65, naming the file; one that is
	 * not there: 66, naming it. */
	char broken[300], missing[300];
	snprintf(broken, sizeof broken, "%s/broken.json", scratch);
	spit(broken, "{\"frames\": ", 11);
	r = run_program(scratch, "sdgc-bench", "--compare", broken, broken, NULL);
	assert_int_equal(r.status, 65);
	assert_non_null(strstr(r.err, "broken.json"));
	run_result_finish(&r);
	snprintf(missing, sizeof missing, "%s/missing.json", scratch);
	r = run_program(scratch, "sdgc-bench", "--compare", missing, broken, NULL);
	assert_int_equal(r.status, 66);
	assert_non_null(strstr(r.err, "missing.json: No such file"));
	run_result_finish(&r);
}

/* run() itself: trace-only renders every frame and writes nothing. */
static void trace_only_renders_every_frame_and_writes_nothing(void **state)
{
	(void)state;
	char scene[1024], output[300];
	office(scene, sizeof scene);
	snprintf(output, sizeof output, "%s/never", scratch);
	const char *sets[] = {"render.resolution=[16,16]", "render.subframes=1"};
	struct run_stats stats;
	memset(&stats, 0xff, sizeof stats); /* run() must fill every field */
	struct run_options opt = {
		.scene_path = scene,
		.output = output,
		.frames = 3,
		.shard = {0, 1},
		.threads = 1,
		.sets = sets,
		.set_count = 2,
		.trace_only = true,
		.stats = &stats,
	};
	assert_int_equal(run(&opt, NULL), RUN_OK);
	struct stat st;
	assert_int_equal(stat(output, &st), -1); /* no output folder at all */
	assert_int_equal(stats.frames, 3);
	assert_int_equal(stats.writers, 0);
	assert_int_equal(stats.width, 16);
	assert_int_equal(stats.subframes, 1);
	assert_true(stats.encode_s == 0 && stats.write_s == 0 && stats.slot_wait_s == 0);
	assert_true(stats.render.trace_only_s >= 0 && stats.render.paths_s >= 0);
	assert_true(stats.wall_s >= stats.startup_s && stats.startup_s >= stats.compile_s);
	assert_true(stats.peak_rss_bytes > 0);
}

static int setup(void **state)
{
	(void)state;
	make_scratch(scratch, sizeof scratch, "bench");
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	remove_tree(scratch);
	return 0;
}

/* The points of a --quality report, by label, or NULL. */
static const json_t *quality_point(const json_t *report, const char *label)
{
	const json_t *points = json_object_get(report, "points"), *p;
	size_t i;
	json_array_foreach(points, i, p)
		if (strcmp(json_string_value(json_object_get(p, "point")), label) == 0)
			return p;
	return NULL;
}

static double point_rmse(const json_t *report, const char *label)
{
	const json_t *p = quality_point(report, label);
	assert_non_null(p);
	return json_number_value(json_object_get(p, "rmse"));
}

static json_t *run_quality(const char *scene, const char *json_path, const char *set, char **err)
{
	struct run_result r = run_program(scratch, "sdgc-bench", "--quality", "-n", "1",
					  "--quality-size", "16", "--reference-subframes", "64",
					  "--repeat", "1", "--set", set, "--json", json_path, scene, NULL);
	if (r.status != 0)
		fail_msg("sdgc-bench --quality exited %d: %s", r.status, r.err);
	*err = strdup(r.err);
	run_result_finish(&r);
	json_error_t error;
	json_t *report = json_load_file(json_path, 0, &error);
	if (!report)
		fail_msg("%s:%d: %s", json_path, error.line, error.text);
	return report;
}

static void quality_is_rmse_against_a_cached_reference(void **state)
{
	(void)state;
	char scene[1024], json_path[300], cache[300], *err;
	office(scene, sizeof scene);
	snprintf(json_path, sizeof json_path, "%s/quality.json", scratch);
	snprintf(cache, sizeof cache, "%s/cache", scratch);
	setenv("XDG_CACHE_HOME", cache, 1);
	json_t *report = run_quality(scene, json_path, "render.exposure=0", &err);
	assert_non_null(strstr(err, "rendering the reference"));
	free(err);
	assert_int_equal(json_array_size(json_object_get(report, "points")), 8);
	assert_true(point_rmse(report, "64 subframes") == 0.0);
	assert_true(point_rmse(report, "1 subframes") > point_rmse(report, "16 subframes"));
	assert_true(point_rmse(report, "16 subframes") > 0.0);
	const json_t *p4 = quality_point(report, "4 subframes");
	assert_true(json_number_value(json_object_get(p4, "camera_rays_per_pixel")) == 4.0);
	snprintf(cache, sizeof cache, "%s/cache/sdgc-bench", scratch);
	assert_int_equal(count_entries(cache), 1);

	json_t *again = run_quality(scene, json_path, "render.exposure=0", &err);
	assert_non_null(strstr(err, "the reference, from"));
	free(err);
	assert_true(point_rmse(again, "1 subframes") == point_rmse(report, "1 subframes"));
	json_decref(again);
	json_decref(report);

	report = run_quality(scene, json_path, "render.exposure=0.5", &err);
	assert_non_null(strstr(err, "rendering the reference"));
	free(err);
	assert_int_equal(count_entries(cache), 2);
	assert_true(point_rmse(report, "64 subframes") == 0.0);
	json_decref(report);
	unsetenv("XDG_CACHE_HOME");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(report_holds_every_stage_and_self_compare_is_one),
		cmocka_unit_test(json_dash_puts_the_report_alone_on_stdout),
		cmocka_unit_test(help_is_0_usage_errors_2_unparsable_report_65),
		cmocka_unit_test(trace_only_renders_every_frame_and_writes_nothing),
		cmocka_unit_test(quality_is_rmse_against_a_cached_reference),
	};
	return cmocka_run_group_tests_name("bench", tests, setup, teardown);
}
