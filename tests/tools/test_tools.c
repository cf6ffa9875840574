/* test_tools.c: the dataset tools on a real dataset that the real sdgc
 * renders here (the office example at 32x32, one subframe, 6 frames).
 *
 * What each must show:
 *   - sdgc-coco: every annotation's RLE, decoded by the decoder below
 *     (written from the COCO format, not shared with the tool), equals one
 *     visible instance's mask pixel for pixel; category ids, area and bbox
 *     agree with the class table and the manifest; --split gives exactly
 *     the frames sdgc-split puts there;
 *   - sdgc-yolo: each label line converts back to its manifest box within
 *     half a pixel; with --segment each polygon, filled, is the object's
 *     mask exactly (for objects in one piece without holes);
 *   - sdgc-split: growing a manifest from 1000 to 2000 frames moves none of
 *     the first 1000, and the fractions come out near the ones asked for;
 *   - sdgc-preview: a PNG with one row per frame, each frame's RGB image
 *     found in it, row below row, at a constant pitch;
 *   - sdgc-report: one HTML page with its SVG charts, no scripts and no
 *     outside resources, and sample frames whose base64 PNGs decode;
 *   - every tool: a truncated manifest line (65, naming the file and
 *     line); the image readers a missing file (66, naming it). (--help,
 *     --version and usage errors, the same in every program, are
 *     tests/tools/suite.py's.) */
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

enum { SIZE = 32, FRAMES = 6 };

static char root[256], ds[300];
static json_t *frames;  /* the manifest's lines */
static json_t *classes; /* classes.json */

static const char *const all_tools[] = {"sdgc-eval", "sdgc-coco", "sdgc-yolo", "sdgc-preview",
					"sdgc-report", "sdgc-split"};

/* ---- Set-up: render the dataset ------------------------------------------- */

static json_t *load_manifest(const char *dir)
{
	char path[800];
	snprintf(path, sizeof path, "%s/frames.jsonl", dir);
	char *text = test_read_file(path, NULL);
	assert_non_null(text);
	json_t *list = json_array();
	for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
		json_error_t error;
		json_t *frame = json_loads(line, 0, &error);
		assert_non_null(frame);
		json_array_append_new(list, frame);
	}
	free(text);
	return list;
}

static int setup(void **state)
{
	(void)state;
	make_scratch(root, sizeof root, "tools");
	snprintf(ds, sizeof ds, "%s/ds", root);
	char scene[400];
	if (!test_small_office(root, "[32, 32]", "1", scene, sizeof scene))
		return -1;
	struct run_result r = run_program(root, "sdgc", scene, "-n", "6", "-o", ds, "-j", "2", NULL);
	if (r.status != 0) {
		fprintf(stderr, "sdgc failed: %s\n", r.err);
		return -1;
	}
	run_result_finish(&r);
	frames = load_manifest(ds);
	char path[800];
	snprintf(path, sizeof path, "%s/classes.json", ds);
	json_error_t error;
	classes = json_load_file(path, 0, &error);
	return json_array_size(frames) == FRAMES && classes ? 0 : -1;
}

static int teardown(void **state)
{
	(void)state;
	json_decref(frames);
	json_decref(classes);
	remove_tree(root);
	return 0;
}

/* ---- Reading the dataset in the test's own way ------------------------------- */

static uint16_t *instance_mask(const json_t *frame)
{
	char path[800], err[256];
	snprintf(path, sizeof path, "%s/%s", ds,
		 json_string_value(json_object_get(json_object_get(frame, "files"), "instance")));
	/* The PNG's own bit depth (the byte after IHDR's width and height):
	 * image_read would scale an 8-bit id to 16 bits (2 becomes 514). */
	unsigned char header[25] = {0};
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	assert_int_equal(fread(header, 1, sizeof header, f), sizeof header);
	fclose(f);
	int w, h, c;
	void *pixels;
	bool narrow = header[24] == 8;
	assert_true(image_read(path, &w, &h, &c, narrow ? IMAGE_U8 : IMAGE_U16, &pixels, err, sizeof err));
	assert_int_equal(w, SIZE);
	assert_int_equal(h, SIZE);
	assert_int_equal(c, 1);
	if (!narrow)
		return pixels;
	uint16_t *ids = malloc(sizeof(uint16_t) * SIZE * SIZE);
	for (int i = 0; i < SIZE * SIZE; i++)
		ids[i] = ((uint8_t *)pixels)[i];
	free(pixels);
	return ids;
}

static int class_id(const char *key)
{
	return (int)json_integer_value(json_object_get(classes, key));
}

/* Object instances: visible, and not background or unlabeled. */
static bool is_object(const json_t *instance)
{
	int id = (int)json_integer_value(json_object_get(instance, "class_id"));
	return json_integer_value(json_object_get(instance, "pixels")) > 0 && id != class_id("background") &&
	       id != class_id("unlabeled");
}

static int bbox(const json_t *instance, int k)
{
	return (int)json_integer_value(json_array_get(json_object_get(instance, "bbox"), (size_t)k));
}

static const json_t *frame_with_index(long index)
{
	size_t i;
	json_t *f;
	json_array_foreach(frames, i, f)
		if (json_integer_value(json_object_get(f, "index")) == index)
			return f;
	fail_msg("no frame %ld", index);
	return NULL;
}

/* ---- sdgc-coco ----------------------------------------------------------------- */

/* COCO's compressed RLE, decoded from the format's description: counts
 * as 5-bit groups from '0', 0x20 = more follows, 0x10 of the last group =
 * negative; from the third count on, each is a difference from the count
 * two before. Runs alternate 0 and 1, column-major, starting with 0. */
static uint8_t *decode_rle(const char *s, int h, int w)
{
	long counts[4096];
	size_t m = 0;
	for (size_t p = 0; s[p];) {
		long x = 0;
		int k = 0, more = 1;
		while (more) {
			long c = s[p] - 48;
			x |= (c & 0x1f) << (5 * k);
			more = (int)(c & 0x20);
			p++, k++;
			if (!more && (c & 0x10))
				x -= 1L << (5 * k); /* sign-extend a 5k-bit number */
		}
		if (m > 2)
			x += counts[m - 2];
		assert_true(m < 4096);
		counts[m++] = x;
	}
	uint8_t *mask = calloc((size_t)w * (size_t)h, 1);
	size_t at = 0;
	for (size_t i = 0; i < m; i++) {
		for (long j = 0; j < counts[i]; j++, at++) {
			assert_true(at < (size_t)w * (size_t)h);
			size_t x = at / (size_t)h, y = at % (size_t)h; /* column-major */
			mask[y * (size_t)w + x] = (uint8_t)(i % 2);
		}
	}
	assert_int_equal(at, (size_t)w * (size_t)h); /* the runs cover the image exactly */
	return mask;
}

/* The instance an annotation's mask is: the id under its first pixel, and
 * then every pixel must agree. */
static const json_t *check_annotation(const json_t *ann, const json_t *frame, const uint16_t *ids)
{
	const json_t *seg = json_object_get(ann, "segmentation");
	assert_int_equal(json_integer_value(json_array_get(json_object_get(seg, "size"), 0)), SIZE);
	uint8_t *mask = decode_rle(json_string_value(json_object_get(seg, "counts")), SIZE, SIZE);
	int id = -1;
	long area = 0;
	for (size_t i = 0; i < SIZE * SIZE; i++) {
		if (mask[i] && id < 0)
			id = ids[i];
		area += mask[i];
	}
	assert_true(id > 0);
	for (size_t i = 0; i < SIZE * SIZE; i++)
		assert_int_equal(mask[i], ids[i] == id);
	free(mask);
	const json_t *instance = NULL, *item;
	size_t i;
	json_array_foreach(json_object_get(frame, "instances"), i, item)
		if (json_integer_value(json_object_get(item, "id")) == id)
			instance = item;
	assert_non_null(instance);
	assert_int_equal(json_integer_value(json_object_get(ann, "category_id")),
			 json_integer_value(json_object_get(instance, "class_id")));
	assert_int_equal(json_integer_value(json_object_get(ann, "area")), area);
	assert_int_equal(area, json_integer_value(json_object_get(instance, "pixels")));
	assert_int_equal(json_integer_value(json_object_get(ann, "iscrowd")), 0);
	const json_t *box = json_object_get(ann, "bbox");
	assert_int_equal(json_integer_value(json_array_get(box, 0)), bbox(instance, 0));
	assert_int_equal(json_integer_value(json_array_get(box, 1)), bbox(instance, 1));
	assert_int_equal(json_integer_value(json_array_get(box, 2)), bbox(instance, 2) - bbox(instance, 0) + 1);
	assert_int_equal(json_integer_value(json_array_get(box, 3)), bbox(instance, 3) - bbox(instance, 1) + 1);
	return instance;
}

static json_t *run_coco(const char *split)
{
	char out[400];
	snprintf(out, sizeof out, "%s/coco.json", root);
	struct run_result r = split ? run_program(root, "sdgc-coco", "-o", out, "--split", split, ds, NULL)
				    : run_program(root, "sdgc-coco", "-o", out, ds, NULL);
	if (r.status)
		fprintf(stderr, "%s", r.err);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
	json_error_t error;
	json_t *coco = json_load_file(out, 0, &error);
	assert_non_null(coco);
	return coco;
}

static void coco_categories_are_the_class_table(json_t *coco)
{
	size_t expected = 0, i;
	json_t *c;
	json_array_foreach(json_object_get(classes, "classes"), i, c) {
		int id = (int)json_integer_value(json_object_get(c, "id"));
		if (id == class_id("background") || id == class_id("unlabeled"))
			continue;
		bool found = false;
		size_t j;
		json_t *cat;
		json_array_foreach(json_object_get(coco, "categories"), j, cat)
			found |= json_integer_value(json_object_get(cat, "id")) == id &&
				 strcmp(json_string_value(json_object_get(cat, "name")),
					json_string_value(json_object_get(c, "name"))) == 0;
		assert_true(found);
		expected++;
	}
	assert_int_equal(json_array_size(json_object_get(coco, "categories")), expected);
}

static void coco_matches_masks(void **state)
{
	(void)state;
	json_t *coco = run_coco(NULL);
	coco_categories_are_the_class_table(coco);
	assert_int_equal(json_array_size(json_object_get(coco, "images")), FRAMES);
	size_t objects = 0, matched = 0, i;
	json_t *frame, *ann;
	json_array_foreach(frames, i, frame) {
		size_t j;
		json_t *item;
		json_array_foreach(json_object_get(frame, "instances"), j, item)
			objects += is_object(item);
	}
	json_array_foreach(json_object_get(coco, "annotations"), i, ann) {
		const json_t *f = frame_with_index(json_integer_value(json_object_get(ann, "image_id")));
		uint16_t *ids = instance_mask(f);
		const json_t *instance = check_annotation(ann, f, ids);
		assert_true(is_object(instance));
		matched++;
		free(ids);
	}
	assert_true(objects > 10); /* the office has a table and props in view */
	assert_int_equal(matched, objects);
	json_decref(coco);
}

/* sdgc-split -l: "INDEX SPLIT" per line -> the split of frame `index`. */
static void split_list(const char *dir, char splits[][8], size_t count, const char *const *fractions)
{
	struct run_result r = fractions ? run_program(root, "sdgc-split", "-l", "--train", fractions[0], "--val",
						      fractions[1], "--test", fractions[2], dir, NULL)
					: run_program(root, "sdgc-split", "-l", dir, NULL);
	assert_int_equal(r.status, 0);
	size_t lines = 0;
	for (char *line = strtok(r.out, "\n"); line; line = strtok(NULL, "\n"), lines++) {
		long index;
		char name[8];
		assert_int_equal(sscanf(line, "%ld %7s", &index, name), 2);
		assert_true(index >= 0 && (size_t)index < count);
		strcpy(splits[index], name);
	}
	assert_int_equal(lines, count);
	run_result_finish(&r);
}

static void coco_split_matches_sdgc_split(void **state)
{
	(void)state;
	char splits[FRAMES][8];
	split_list(ds, splits, FRAMES, NULL);
	/* Two of the three splits: each COCO run starts OpenImageIO, which is
	 * what this test's time goes on. */
	const char *names[2] = {"train", "val"};
	size_t total = 0;
	for (int k = 0; k < 2; k++) {
		json_t *coco = run_coco(names[k]);
		size_t i, expected = 0;
		json_t *image;
		json_array_foreach(json_object_get(coco, "images"), i, image)
			assert_string_equal(splits[json_integer_value(json_object_get(image, "id"))], names[k]);
		for (size_t f = 0; f < FRAMES; f++)
			expected += strcmp(splits[f], names[k]) == 0;
		assert_int_equal(json_array_size(json_object_get(coco, "images")), expected);
		total += expected;
		json_decref(coco);
	}
	for (size_t f = 0; f < FRAMES; f++)
		total += strcmp(splits[f], "test") == 0;
	assert_int_equal(total, FRAMES); /* and every frame is in one of the three */
}

/* ---- sdgc-eval on a dataset ---------------------------------------------------- */

/* The dataset as the truth: its manifest names the masks; predictions that
 * are the masks themselves score 1 on every class present. */
static void eval_of_a_dataset_against_itself_scores_one(void **state)
{
	(void)state;
	char semantic[400];
	snprintf(semantic, sizeof semantic, "%s/semantic", ds);
	struct run_result r = run_program(root, "sdgc-eval", "--json", semantic, ds, NULL);
	assert_int_equal(r.status, 0);
	json_error_t error;
	json_t *result = json_loads(r.out, 0, &error);
	assert_non_null(result);
	assert_true(json_real_value(json_object_get(result, "miou")) == 1.0);
	assert_int_equal(json_integer_value(json_object_get(result, "pixels")) +
				 json_integer_value(json_object_get(result, "ignored")),
			 FRAMES * SIZE * SIZE);
	assert_int_equal(json_integer_value(json_object_get(result, "classes_in_mean")), 3);
	json_decref(result);
	run_result_finish(&r);
}

/* ---- sdgc-yolo --------------------------------------------------------------- */

/* Which split folder holds frame `index`'s labels. */
static char *label_file(const char *yolo, const json_t *frame)
{
	char path[900];
	const char *names[3] = {"train", "val", "test"};
	long index = json_integer_value(json_object_get(frame, "index"));
	for (int k = 0; k < 3; k++) {
		snprintf(path, sizeof path, "%s/labels/%s/%08ld.txt", yolo, names[k], index);
		char *text = test_read_file(path, NULL);
		if (text)
			return text;
	}
	fail_msg("no labels for frame %ld", index);
	return NULL;
}

static void run_yolo(const char *out, bool segment)
{
	struct run_result r = segment ? run_program(root, "sdgc-yolo", "--segment", "-o", out, ds, NULL)
				      : run_program(root, "sdgc-yolo", "-o", out, ds, NULL);
	if (r.status)
		fprintf(stderr, "%s", r.err);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
}

/* The YOLO class of an instance: data.yaml lists "  K: name". */
static int yolo_class(const char *yaml, const json_t *instance)
{
	char needle[128];
	snprintf(needle, sizeof needle, ": \"%s\"\n", json_string_value(json_object_get(instance, "class")));
	const char *at = strstr(yaml, needle);
	assert_non_null(at);
	while (at > yaml && at[-1] != ' ')
		at--;
	return atoi(at);
}

static void yolo_boxes_round_trip(void **state)
{
	(void)state;
	char out[400], path[500];
	snprintf(out, sizeof out, "%s/yolo", root);
	run_yolo(out, false);
	snprintf(path, sizeof path, "%s/data.yaml", out);
	char *yaml = test_read_file(path, NULL);
	assert_non_null(yaml);
	assert_non_null(strstr(yaml, "nc: 2\n"));
	size_t i;
	json_t *frame;
	json_array_foreach(frames, i, frame) {
		char *text = label_file(out, frame), *line = strtok(text, "\n");
		size_t j;
		json_t *instance;
		json_array_foreach(json_object_get(frame, "instances"), j, instance) {
			if (!is_object(instance))
				continue;
			assert_non_null(line); /* one line per object, in manifest order */
			int k;
			double cx, cy, w, h;
			assert_int_equal(sscanf(line, "%d %lf %lf %lf %lf", &k, &cx, &cy, &w, &h), 5);
			assert_int_equal(k, yolo_class(yaml, instance));
			/* Back to inclusive pixel indices: edges minus the half-open end. */
			assert_true(fabs((cx - w / 2) * SIZE - bbox(instance, 0)) <= 0.5);
			assert_true(fabs((cy - h / 2) * SIZE - bbox(instance, 1)) <= 0.5);
			assert_true(fabs((cx + w / 2) * SIZE - 1 - bbox(instance, 2)) <= 0.5);
			assert_true(fabs((cy + h / 2) * SIZE - 1 - bbox(instance, 3)) <= 0.5);
			line = strtok(NULL, "\n");
		}
		assert_null(line);
		free(text);
	}
	free(yaml);
}

/* Fill a polygon: pixel centres inside by the even-odd rule. */
static void fill_polygon(const double *xy, size_t n, uint8_t *out)
{
	for (int py = 0; py < SIZE; py++) {
		for (int px = 0; px < SIZE; px++) {
			double x = px + 0.5, y = py + 0.5;
			bool inside = false;
			for (size_t a = 0, b = n - 1; a < n; b = a++) {
				double xa = xy[2 * a] * SIZE, ya = xy[2 * a + 1] * SIZE;
				double xb = xy[2 * b] * SIZE, yb = xy[2 * b + 1] * SIZE;
				if ((ya > y) != (yb > y) && x < xa + (y - ya) * (xb - xa) / (yb - ya))
					inside = !inside;
			}
			out[py * SIZE + px] = inside;
		}
	}
}

/* Flood fill from `start` over pixels where mask == value; the count. */
static size_t flood(const uint8_t *mask, uint8_t value, size_t start, uint8_t *seen)
{
	size_t stack[SIZE * SIZE * 4], top = 0, count = 0;
	stack[top++] = start;
	seen[start] = 1;
	while (top) {
		size_t p = stack[--top];
		count++;
		int x = (int)(p % SIZE), y = (int)(p / SIZE);
		const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
		for (int k = 0; k < 4; k++) {
			if (nx[k] < 0 || ny[k] < 0 || nx[k] >= SIZE || ny[k] >= SIZE)
				continue;
			size_t q = (size_t)(ny[k] * SIZE + nx[k]);
			if (!seen[q] && mask[q] == value)
				seen[q] = 1, stack[top++] = q;
		}
	}
	return count;
}

/* One 4-connected piece, and no holes (the outside, padded by a border,
 * is one 4-connected piece too): then a polygon can be exact. */
static bool simple_shape(const uint8_t *mask)
{
	size_t inside = 0, first = SIZE * SIZE;
	for (size_t i = 0; i < SIZE * SIZE; i++)
		if (mask[i])
			inside++, first = first < i ? first : i;
	uint8_t seen[SIZE * SIZE] = {0};
	if (inside == 0 || flood(mask, 1, first, seen) != inside)
		return false;
	/* Holes: outside pixels not reachable from the image border. */
	memset(seen, 0, sizeof seen);
	size_t reached = 0;
	for (size_t i = 0; i < SIZE * SIZE; i++) {
		int x = (int)(i % SIZE), y = (int)(i / SIZE);
		bool border = x == 0 || y == 0 || x == SIZE - 1 || y == SIZE - 1;
		if (border && !mask[i] && !seen[i])
			reached += flood(mask, 0, i, seen);
	}
	return reached == SIZE * SIZE - inside;
}

static void yolo_polygons_cover_masks(void **state)
{
	(void)state;
	char out[400];
	snprintf(out, sizeof out, "%s/yolo_seg", root);
	run_yolo(out, true);
	size_t i, exact = 0;
	json_t *frame;
	json_array_foreach(frames, i, frame) {
		uint16_t *ids = instance_mask(frame);
		char *text = label_file(out, frame), *save = NULL, *line = strtok_r(text, "\n", &save);
		size_t j;
		json_t *instance;
		json_array_foreach(json_object_get(frame, "instances"), j, instance) {
			if (!is_object(instance))
				continue;
			assert_non_null(line);
			double xy[4096];
			size_t n = 0;
			char *token = strtok(line, " ");
			token = strtok(NULL, " "); /* after the class */
			for (; token && n < 4096; token = strtok(NULL, " "))
				xy[n++] = atof(token);
			assert_true(n >= 8 && n % 2 == 0); /* a rectangle at least */
			uint8_t mask[SIZE * SIZE], filled[SIZE * SIZE];
			int id = (int)json_integer_value(json_object_get(instance, "id"));
			for (size_t p = 0; p < SIZE * SIZE; p++)
				mask[p] = ids[p] == id;
			fill_polygon(xy, n / 2, filled);
			if (simple_shape(mask)) {
				assert_memory_equal(mask, filled, sizeof mask);
				exact++;
			}
			line = strtok_r(NULL, "\n", &save);
		}
		free(text);
		free(ids);
	}
	assert_true(exact >= 10); /* most objects are simple shapes */
}

/* ---- sdgc-split ----------------------------------------------------------------- */

/* Name the frame's files after `index`, as sdgc does: rgb/00000012.png. */
static void frame_files_of(json_t *frame, size_t index)
{
	const char *kind;
	json_t *file;
	json_object_foreach(json_object_get(frame, "files"), kind, file) {
		const char *dot = strrchr(json_string_value(file), '.');
		char name[200];
		snprintf(name, sizeof name, "%s/%08zu%s", kind, index, dot ? dot : "");
		json_string_set(file, name);
	}
}

/* A manifest of `count` frames that differ only in their index and file
 * names (split needs nothing else; the files are not there), with the
 * real classes.json. */
static void fake_dataset(const char *dir, size_t count)
{
	mkdir(dir, 0777);
	char path[800];
	snprintf(path, sizeof path, "%s/classes.json", dir);
	assert_int_equal(json_dump_file(classes, path, 0), 0);
	json_t *frame = json_deep_copy(json_array_get(frames, 0));
	size_t size = 0, capacity = count * 32768; /* a line of the office: about 10 KB */
	char *text = malloc(capacity);
	for (size_t i = 0; i < count; i++) {
		json_object_set_new(frame, "index", json_integer((json_int_t)i));
		frame_files_of(frame, i); /* each frame has files of its own */
		char *line = json_dumps(frame, JSON_COMPACT);
		size_t n = strlen(line);
		assert_true(size + n + 1 < capacity);
		memcpy(text + size, line, n);
		text[size + n] = '\n';
		size += n + 1;
		free(line);
	}
	snprintf(path, sizeof path, "%s/frames.jsonl", dir);
	spit(path, text, size);
	free(text);
	json_decref(frame);
}

static void split_is_stable_as_the_dataset_grows(void **state)
{
	(void)state;
	char small[400], large[400];
	snprintf(small, sizeof small, "%s/small", root);
	snprintf(large, sizeof large, "%s/large", root);
	fake_dataset(small, 1000);
	fake_dataset(large, 2000);
	static char a[1000][8], b[2000][8];
	const char *const fractions[3] = {"0.7", "0.2", "0.1"};
	split_list(small, a, 1000, fractions);
	split_list(large, b, 2000, fractions);
	size_t train = 0, val = 0;
	for (size_t i = 0; i < 1000; i++)
		assert_string_equal(a[i], b[i]); /* no frame moved */
	for (size_t i = 0; i < 2000; i++)
		train += strcmp(b[i], "train") == 0, val += strcmp(b[i], "val") == 0;
	/* Binomial: 2000 draws, p = 0.7, sd 20.5; 0.2 gives sd 17.9. */
	assert_true(train > 1400 - 100 && train < 1400 + 100);
	assert_true(val > 400 - 90 && val < 400 + 90);
	/* The list files: the frames' RGB paths, by split. */
	char out[400], path[500];
	snprintf(out, sizeof out, "%s/lists", root);
	struct run_result r = run_program(root, "sdgc-split", "-o", out, ds, NULL);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
	snprintf(path, sizeof path, "%s/train.txt", out);
	char *list = test_read_file(path, NULL);
	assert_non_null(list);
	assert_non_null(strstr(list, "rgb/0000000"));
	free(list);
}

/* ---- sdgc-preview ---------------------------------------------------------------- */

static uint8_t *rgb_image(const json_t *frame)
{
	char path[800], err[256];
	snprintf(path, sizeof path, "%s/%s", ds, json_string_value(json_object_get(json_object_get(frame, "files"), "rgb")));
	int w, h, c;
	void *pixels;
	assert_true(image_read(path, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof err));
	assert_int_equal(c, 3);
	return pixels;
}

/* Where the SIZE x SIZE image `tile` appears in the sheet, scanning from
 * row `from` down; -1 if nowhere. */
static int find_tile(const uint8_t *sheet, int w, int h, const uint8_t *tile, int from, int *x_at)
{
	for (int y = from; y + SIZE <= h; y++) {
		for (int x = 0; x + SIZE <= w; x++) {
			bool same = true;
			for (int ty = 0; same && ty < SIZE; ty++)
				same = memcmp(sheet + 3 * ((size_t)(y + ty) * (size_t)w + (size_t)x),
					      tile + 3 * (size_t)(ty * SIZE), 3 * SIZE) == 0;
			if (same) {
				*x_at = x;
				return y;
			}
		}
	}
	return -1;
}

static void preview_has_one_row_per_frame(void **state)
{
	(void)state;
	char out[400], err[256];
	snprintf(out, sizeof out, "%s/sheet.png", root);
	struct run_result r = run_program(root, "sdgc-preview", "-o", out, "-n", "4", "--tile", "32", ds, NULL);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
	int w, h, c;
	void *pixels;
	assert_true(image_read(out, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof err));
	assert_int_equal(c, 3);
	int previous = -1, pitch = -1, column = -1;
	for (size_t i = 0; i < 4; i++) {
		uint8_t *tile = rgb_image(json_array_get(frames, i));
		int x, y = find_tile(pixels, w, h, tile, previous + 1, &x);
		assert_true(y > previous); /* frame i is in the row below frame i - 1 */
		if (i == 1)
			pitch = y - previous;
		if (i > 1)
			assert_int_equal(y - previous, pitch);
		if (i > 0)
			assert_int_equal(x, column);
		previous = y, column = x;
		free(tile);
	}
	/* Four rows and nothing after the last but a margin. */
	assert_true(h - (previous + SIZE) < pitch);
	free(pixels);
}

/* ---- sdgc-report ----------------------------------------------------------------- */

static size_t count_of(const char *text, const char *needle)
{
	size_t n = 0;
	for (const char *at = strstr(text, needle); at; at = strstr(at + 1, needle))
		n++;
	return n;
}

static size_t base64_decode(const char *s, uint8_t *out)
{
	size_t n = 0;
	uint32_t v = 0;
	int bits = 0;
	for (; *s && *s != '"'; s++) {
		const char *digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
		const char *d = strchr(digits, *s);
		if (*s == '=' || !d)
			break;
		v = (v << 6) | (uint32_t)(d - digits), bits += 6;
		if (bits >= 8)
			out[n++] = (uint8_t)(v >> (bits - 8)), bits -= 8;
	}
	return n;
}

/* The count the chart labelled `chart` gives `name`: the number in the
 * text after the name's bar, or -1 when the chart has no such name. */
static long report_tally(const char *html, const char *chart, const char *name)
{
	char label[200], entry[200];
	snprintf(label, sizeof label, "aria-label=\"%s\"", chart);
	snprintf(entry, sizeof entry, ">%s</text><rect", name);
	const char *at = strstr(html, label), *end = at ? strstr(at, "</svg>") : NULL;
	const char *bar = at ? strstr(at, entry) : NULL;
	if (!bar || bar > end)
		return -1;
	const char *count = strstr(bar + strlen(entry), "<text");
	count = count ? strchr(count, '>') : NULL;
	return count ? strtol(count + 1, NULL, 10) : -1;
}

/* How many of the manifest's instances drew the material `name`. */
static long instances_with_material(const char *name)
{
	long n = 0;
	size_t i, j;
	json_t *frame, *instance;
	json_array_foreach(frames, i, frame) {
		json_array_foreach(json_object_get(frame, "instances"), j, instance) {
			const char *drawn = json_string_value(json_object_get(json_object_get(instance, "material"), "name"));
			n += drawn && strcmp(drawn, name) == 0;
		}
	}
	return n;
}

/* sdgc-report's page for the test's dataset, with `samples` sample frames,
 * written as `name` in the scratch folder and read back. */
static char *report_page(const char *name, const char *samples)
{
	char out[400];
	snprintf(out, sizeof out, "%s/%s", root, name);
	struct run_result r = run_program(root, "sdgc-report", "-o", out, "--samples", samples, ds, NULL);
	assert_int_equal(r.status, 0);
	run_result_finish(&r);
	char *html = test_read_file(out, NULL);
	assert_non_null(html);
	return html;
}

/* What domain randomization drew is counted from the manifest: each
 * material by its instances, the sky (here none: the office's dome has no
 * image) by its frames. */
static void report_counts_what_was_drawn(void **state)
{
	(void)state;
	char *html = report_page("report-drawn.html", "0");
	assert_true(instances_with_material("prop") > 0);
	assert_int_equal(report_tally(html, "materials drawn", "prop"), instances_with_material("prop"));
	assert_int_equal(report_tally(html, "materials drawn", "wall"), instances_with_material("wall"));
	assert_int_equal(report_tally(html, "materials drawn", "glass"), -1);
	assert_int_equal(report_tally(html, "skies drawn", "(no image)"), FRAMES);
	assert_non_null(strstr(strstr(html, "aria-label=\"textures and maps drawn\""), ">none drawn<"));
	free(html);
}

static void report_is_self_contained(void **state)
{
	(void)state;
	char png[400], err[256];
	char *html = report_page("report.html", "2");
	assert_true(strncmp(html, "<!DOCTYPE html>", 15) == 0);
	/* share, objects, cameras, power, temperature, drops, materials,
	 * roughness, metallic, textures, skies, sky radiance, fov, draws */
	assert_int_equal(count_of(html, "<svg"), 14);
	assert_int_equal(count_of(html, "</svg>"), 14);
	assert_int_equal(count_of(html, "<script"), 0);
	/* Nothing loaded from anywhere: the only URL is SVG's namespace. */
	assert_int_equal(count_of(html, "http"), count_of(html, "xmlns=\"http://www.w3.org/2000/svg\""));
	assert_non_null(strstr(html, ">props<"));
	assert_int_equal(count_of(html, "src=\"data:image/png;base64,"), 4); /* rgb + semantic, 2 frames */
	const char *at = strstr(html, "base64,") + 7;
	uint8_t *bytes = malloc(strlen(at));
	size_t n = base64_decode(at, bytes);
	snprintf(png, sizeof png, "%s/sample.png", root);
	spit(png, (const char *)bytes, n);
	int w, h, c;
	void *pixels;
	assert_true(image_read(png, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof err));
	assert_int_equal(w, SIZE);
	uint8_t *rgb = rgb_image(json_array_get(frames, 0));
	assert_memory_equal(pixels, rgb, SIZE * SIZE * 3); /* the first sample is frame 0 */
	free(rgb);
	free(pixels);
	free(bytes);
	free(html);
}

/* ---- Errors, for every tool ------------------------------------------------------- */

/* Start `tool` on `dataset` (sdgc-eval reads its masks), each with its own
 * output and captured streams, so several can run at once. */
static struct started start_on(const char *tool, const char *dataset)
{
	char out[500], sem[500];
	snprintf(out, sizeof out, "%s/%s-output", dataset, tool);
	snprintf(sem, sizeof sem, "%s/semantic", dataset);
	const char *eval[] = {sem, sem, NULL}, *split[] = {"-l", dataset, NULL}, *other[] = {"-o", out, dataset, NULL};
	const char *const *args = strcmp(tool, "sdgc-eval") == 0 ? eval : strcmp(tool, "sdgc-split") == 0 ? split : other;
	char scratch[500];
	snprintf(scratch, sizeof scratch, "%s", dataset);
	return start_program(scratch, tool, tool, args);
}

static void truncated_manifest_line_exits_65_naming_the_line(void **state)
{
	(void)state;
	char bad[400], path[500], command[1200];
	snprintf(bad, sizeof bad, "%s/truncated", root);
	snprintf(command, sizeof command, "cp -r '%s' '%s'", ds, bad);
	assert_int_equal(system(command), 0);
	/* Cut the last line in half, as a crash during a copy would. */
	snprintf(path, sizeof path, "%s/frames.jsonl", bad);
	size_t length = 0;
	char *text = test_read_file(path, &length);
	char *last = text + length - 1;
	while (last > text && last[-1] != '\n')
		last--;
	spit(path, text, (size_t)(last - text) + (length - (size_t)(last - text)) / 2);
	free(text);
	struct started s[sizeof all_tools / sizeof *all_tools];
	for (size_t i = 1; i < sizeof all_tools / sizeof *all_tools; i++)
		s[i] = start_on(all_tools[i], bad);
	for (size_t i = 1; i < sizeof all_tools / sizeof *all_tools; i++) {
		struct run_result r = finish_program(&s[i]);
		assert_int_equal(r.status, 65);
		char expected[600];
		snprintf(expected, sizeof expected, "%s: %s/frames.jsonl:%d: ", all_tools[i], bad, FRAMES);
		if (!strstr(r.err, expected))
			fail_msg("%s said: %s", all_tools[i], r.err);
		run_result_finish(&r);
	}
}

static void missing_file_exits_66_naming_it(void **state)
{
	(void)state;
	char bad[400], path[500], command[1200];
	snprintf(bad, sizeof bad, "%s/missing", root);
	snprintf(command, sizeof command, "cp -r '%s' '%s'", ds, bad);
	assert_int_equal(system(command), 0);
	snprintf(path, sizeof path, "%s/instance/00000000.png", bad);
	assert_int_equal(unlink(path), 0);
	snprintf(path, sizeof path, "%s/semantic/00000000.png", bad);
	assert_int_equal(unlink(path), 0);
	const char *tools[] = {"sdgc-coco", "sdgc-preview", "sdgc-report"};
	struct started s[3];
	for (size_t i = 0; i < 3; i++)
		s[i] = start_on(tools[i], bad);
	for (size_t i = 0; i < 3; i++) {
		struct run_result r = finish_program(&s[i]);
		assert_int_equal(r.status, 66);
		if (!strstr(r.err, "/missing/instance/00000000.png: No such file") &&
		    !strstr(r.err, "/missing/semantic/00000000.png: No such file"))
			fail_msg("%s said: %s", tools[i], r.err);
		run_result_finish(&r);
	}
	/* A missing manifest. */
	snprintf(path, sizeof path, "%s/frames.jsonl", bad);
	unlink(path);
	struct started split = start_on("sdgc-split", bad);
	struct run_result r = finish_program(&split);
	assert_int_equal(r.status, 66);
	assert_non_null(strstr(r.err, "frames.jsonl: No such file"));
	run_result_finish(&r);
	/* A dataset still in shards: the error says how to join them. */
	snprintf(path, sizeof path, "%s/frames.shard-00000-of-00002.jsonl", bad);
	spit(path, "", 0);
	split = start_on("sdgc-split", bad);
	r = finish_program(&split);
	assert_int_equal(r.status, 66);
	assert_non_null(strstr(r.err, "frames.jsonl: missing, but there are shard manifests: join them first with 'sdgc-merge"));
	run_result_finish(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(coco_matches_masks),
		cmocka_unit_test(coco_split_matches_sdgc_split),
		cmocka_unit_test(eval_of_a_dataset_against_itself_scores_one),
		cmocka_unit_test(yolo_boxes_round_trip),
		cmocka_unit_test(yolo_polygons_cover_masks),
		cmocka_unit_test(split_is_stable_as_the_dataset_grows),
		cmocka_unit_test(preview_has_one_row_per_frame),
		cmocka_unit_test(report_is_self_contained),
		cmocka_unit_test(report_counts_what_was_drawn),
		cmocka_unit_test(truncated_manifest_line_exits_65_naming_the_line),
		cmocka_unit_test(missing_file_exits_66_naming_it),
	};
	return cmocka_run_group_tests_name("sdgc tools on a rendered dataset", tests, setup, teardown);
}
