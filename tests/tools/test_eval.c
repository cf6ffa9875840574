/* test_eval.c: sdgc-eval against confusions worked out by hand.
 *
 * Masks are written as real PNG files (truth 8-bit, predictions 16-bit,
 * since the tool must take either) with a classes.json beside them, and
 * the real program is run on them:
 *   - a 4x4 truth/prediction pair with a known confusion, plus a 2x2 pair
 *     that agrees, gives IoUs 3/5, 9/11, 3/5, pixel accuracy 15/18 and two
 *     ignored (unlabeled) pixels, in the JSON and in the table;
 *   - identical masks give IoU 1 for every class present and none for a
 *     class that is absent;
 *   - a size mismatch, a missing prediction and a bad option fail with
 *     their exit statuses and say which file. */
#include <jansson.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <cmocka.h>

#include "image_io.h"
#include "tool_run.h"

static char root[256], truth_dir[300], pred_dir[300];

static const char classes_json[] =
	"{\"classes\":[{\"name\":\"background\",\"id\":0},{\"name\":\"cat\",\"id\":1},"
	"{\"name\":\"dog\",\"id\":2},{\"name\":\"bird\",\"id\":3},{\"name\":\"unlabeled\",\"id\":255}],"
	"\"background\":0,\"unlabeled\":255}\n";

/* Truth and prediction, row by row. Counting by hand (truth -> pred):
 *   background (4 px): 3 -> 0, 1 -> cat
 *   cat        (6 px): 5 -> 1, 1 -> dog
 *   dog        (4 px): 3 -> 2, 1 -> background
 *   unlabeled  (2 px): ignored
 * so IoU(background) = 3 / (3 + 1 + 1) = 3/5, IoU(dog) = 3/5 and, with the
 * 2x2 all-cat pair adding 4 true positives, IoU(cat) = 9 / (9 + 1 + 1). */
static const uint8_t truth_a[16] = {0, 0, 1, 1, 0, 0, 1, 1, 2, 2, 1, 1, 2, 2, 255, 255};
static const uint16_t pred_a[16] = {0, 1, 1, 1, 0, 0, 1, 2, 2, 0, 1, 1, 2, 2, 0, 1};
static const uint8_t truth_b[4] = {1, 1, 1, 1};
static const uint16_t pred_b[4] = {1, 1, 1, 1};

static void write_mask8(const char *dir, const char *name, int w, int h, const uint8_t *ids)
{
	char path[800], err[256];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	assert_true(image_write(path, IMAGE_PNG, w, h, 1, IMAGE_U8, ids, err, sizeof err));
}

static void write_mask16(const char *dir, const char *name, int w, int h, const uint16_t *ids)
{
	char path[800], err[256];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	assert_true(image_write(path, IMAGE_PNG, w, h, 1, IMAGE_U16, ids, err, sizeof err));
}

static int setup(void **state)
{
	(void)state;
	make_scratch(root, sizeof root, "eval");
	snprintf(truth_dir, sizeof truth_dir, "%s/truth", root);
	snprintf(pred_dir, sizeof pred_dir, "%s/pred", root);
	mkdir(truth_dir, 0777);
	mkdir(pred_dir, 0777);
	char path[800];
	snprintf(path, sizeof path, "%s/classes.json", truth_dir);
	spit(path, classes_json, strlen(classes_json));
	write_mask8(truth_dir, "a.png", 4, 4, truth_a);
	write_mask16(pred_dir, "a.png", 4, 4, pred_a);
	write_mask8(truth_dir, "b.png", 2, 2, truth_b);
	write_mask16(pred_dir, "b.png", 2, 2, pred_b);
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	remove_tree(root);
	return 0;
}

/* The "classes" entry of the JSON output with this id. */
static json_t *class_entry(json_t *result, int id)
{
	size_t i;
	json_t *c;
	json_array_foreach(json_object_get(result, "classes"), i, c)
		if (json_integer_value(json_object_get(c, "id")) == id)
			return c;
	fail_msg("class %d missing from the output", id);
	return NULL;
}

static void assert_iou(json_t *result, int id, double expected)
{
	json_t *iou = json_object_get(class_entry(result, id), "iou");
	assert_true(json_is_real(iou));
	assert_true(fabs(json_real_value(iou) - expected) < 1e-9);
}

static json_t *run_json(const char *pred, const char *truth)
{
	struct run_result r = run_program(root, "sdgc-eval", "--json", pred, truth, NULL);
	if (r.status != 0)
		fprintf(stderr, "%s", r.err);
	assert_int_equal(r.status, 0);
	json_error_t error;
	json_t *result = json_loads(r.out, 0, &error);
	assert_non_null(result);
	run_result_finish(&r);
	return result;
}

static void known_confusion_gives_the_hand_counted_ious(void **state)
{
	(void)state;
	json_t *result = run_json(pred_dir, truth_dir);
	assert_iou(result, 0, 3.0 / 5.0);
	assert_iou(result, 1, 9.0 / 11.0);
	assert_iou(result, 2, 3.0 / 5.0);
	assert_true(json_is_null(json_object_get(class_entry(result, 3), "iou"))); /* bird: nowhere */
	double miou = (3.0 / 5 + 9.0 / 11 + 3.0 / 5) / 3.0;
	assert_true(fabs(json_real_value(json_object_get(result, "miou")) - miou) < 1e-9);
	assert_true(fabs(json_real_value(json_object_get(result, "pixel_accuracy")) - 15.0 / 18.0) < 1e-9);
	assert_int_equal(json_integer_value(json_object_get(result, "pixels")), 18);
	assert_int_equal(json_integer_value(json_object_get(result, "ignored")), 2);
	assert_int_equal(json_integer_value(json_object_get(result, "ignore_id")), 255);
	/* The matrix, rows truth, columns prediction, ids in increasing order. */
	json_t *ids = json_object_get(json_object_get(result, "confusion"), "ids");
	json_t *matrix = json_object_get(json_object_get(result, "confusion"), "matrix");
	static const int expected_ids[5] = {0, 1, 2, 3, 255};
	static const int expected[5][5] = {
		{3, 1, 0, 0, 0}, {0, 9, 1, 0, 0}, {1, 0, 3, 0, 0}, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}};
	assert_int_equal(json_array_size(ids), 5);
	for (size_t r = 0; r < 5; r++) {
		assert_int_equal(json_integer_value(json_array_get(ids, r)), expected_ids[r]);
		for (size_t c = 0; c < 5; c++)
			assert_int_equal(json_integer_value(json_array_get(json_array_get(matrix, r), c)),
					 expected[r][c]);
	}
	assert_string_equal(json_string_value(json_object_get(class_entry(result, 1), "name")), "cat");
	json_decref(result);
}

static void table_shows_the_same_ious(void **state)
{
	(void)state;
	struct run_result r = run_program(root, "sdgc-eval", pred_dir, truth_dir, NULL);
	assert_int_equal(r.status, 0);
	assert_non_null(strstr(r.out, "cat"));
	assert_non_null(strstr(r.out, "0.8182")); /* 9/11 */
	assert_non_null(strstr(r.out, "0.6000"));
	assert_non_null(strstr(r.out, "mIoU 0.6727")); /* (0.6 + 0.8182 + 0.6) / 3 */
	run_result_finish(&r);
}

static void identical_masks_score_one(void **state)
{
	(void)state;
	json_t *result = run_json(truth_dir, truth_dir);
	assert_iou(result, 0, 1.0);
	assert_iou(result, 1, 1.0);
	assert_iou(result, 2, 1.0);
	assert_true(json_is_null(json_object_get(class_entry(result, 3), "iou")));
	assert_true(json_real_value(json_object_get(result, "miou")) == 1.0);
	assert_true(json_real_value(json_object_get(result, "pixel_accuracy")) == 1.0);
	json_decref(result);
}

static void size_mismatch_exits_65_naming_the_file(void **state)
{
	(void)state;
	char dir[400];
	snprintf(dir, sizeof dir, "%s/wrong_size", root);
	mkdir(dir, 0777);
	write_mask16(dir, "a.png", 2, 2, pred_b);
	write_mask16(dir, "b.png", 2, 2, pred_b);
	struct run_result r = run_program(root, "sdgc-eval", dir, truth_dir, NULL);
	assert_int_equal(r.status, 65);
	assert_non_null(strstr(r.err, "sdgc-eval: "));
	assert_non_null(strstr(r.err, "wrong_size/a.png: size 2x2, but the truth"));
	run_result_finish(&r);
}

static void missing_prediction_exits_66_naming_the_file(void **state)
{
	(void)state;
	char dir[400];
	snprintf(dir, sizeof dir, "%s/half", root);
	mkdir(dir, 0777);
	write_mask16(dir, "a.png", 4, 4, pred_a);
	struct run_result r = run_program(root, "sdgc-eval", dir, truth_dir, NULL);
	assert_int_equal(r.status, 66);
	assert_non_null(strstr(r.err, "half/b.png: No such file"));
	run_result_finish(&r);
}

static void help_exits_0_and_usage_errors_2(void **state)
{
	(void)state;
	struct run_result r = run_program(root, "sdgc-eval", "--help", NULL);
	assert_int_equal(r.status, 0);
	assert_true(strncmp(r.out, "usage: sdgc-eval", 16) == 0);
	run_result_finish(&r);
	r = run_program(root, "sdgc-eval", "--bogus", pred_dir, truth_dir, NULL);
	assert_int_equal(r.status, 2);
	assert_non_null(strstr(r.err, "Try 'sdgc-eval --help'"));
	run_result_finish(&r);
	r = run_program(root, "sdgc-eval", pred_dir, NULL);
	assert_int_equal(r.status, 2);
	run_result_finish(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(known_confusion_gives_the_hand_counted_ious),
		cmocka_unit_test(table_shows_the_same_ious),
		cmocka_unit_test(identical_masks_score_one),
		cmocka_unit_test(size_mismatch_exits_65_naming_the_file),
		cmocka_unit_test(missing_prediction_exits_66_naming_the_file),
		cmocka_unit_test(help_exits_0_and_usage_errors_2),
	};
	return cmocka_run_group_tests_name("sdgc-eval", tests, setup, teardown);
}
