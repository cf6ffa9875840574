/* test_write.c: the writer end to end, from filled slots to files on disk.
 *
 * A run of five frames through three slots and three writer threads must
 * leave every file in place with exactly the pixels of its slot, no stray
 * temporaries, a classes.json of known text, and a frames.jsonl with one
 * line per frame in index order. Runs with different thread and slot
 * counts must give byte-identical output, and so must the tar stream and
 * tar files, which a run stopped midway and resumed writes the same. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fixture.h"
#include "image_io.h"
#include "ring.h"
#include "rng.h"
#include "write.h"
#include "write_internal.h"

struct fx {
	struct plan *plan;
	char *folder;
};

static int setup(void **state)
{
	struct fx *fx = calloc(1, sizeof(*fx));
	fx->plan = fixture_plan();
	fx->folder = fixture_temp_folder();
	if (!fx->plan || !fx->folder)
		return -1;
	*state = fx;
	return 0;
}

static int teardown(void **state)
{
	struct fx *fx = *state;
	fixture_remove_tree(fx->folder);
	free(fx->folder);
	plan_destroy(fx->plan);
	free(fx);
	return 0;
}

static char *join(const char *folder, const char *name)
{
	size_t n = strlen(folder) + strlen(name) + 2;
	char *path = malloc(n);
	snprintf(path, n, "%s/%s", folder, name);
	return path;
}

static void assert_image(const char *folder, const char *name, enum image_type type, int channels,
			 const void *expected, size_t bytes)
{
	char *path = join(folder, name);
	int w, h, c;
	void *pixels = NULL;
	char err[256] = "";
	if (!image_read(path, &w, &h, &c, type, &pixels, err, sizeof(err)))
		fail_msg("%s", err);
	assert_int_equal(w, 8);
	assert_int_equal(h, 6);
	assert_int_equal(c, channels);
	assert_memory_equal(pixels, expected, bytes);
	free(pixels);
	free(path);
}

/* Every file of frame `index` holds what fixture_fill put in the slot. */
static void assert_frame_files(const struct plan *plan, const char *folder, int64_t index)
{
	struct slot expected;
	assert_true(slot_init(&expected, plan));
	fixture_fill(&expected, index);
	size_t pixels = 8 * 6;
	char name[64];
	snprintf(name, sizeof(name), "rgb/%08" PRId64 ".png", index);
	assert_image(folder, name, IMAGE_U8, 3, expected.rgb, pixels * 3);
	/* Every class id and instance id of the fixture fits a byte: 8-bit masks. */
	uint8_t semantic[8 * 6], instance[8 * 6];
	for (size_t i = 0; i < pixels; i++) {
		semantic[i] = (uint8_t)expected.semantic[i];
		instance[i] = (uint8_t)expected.instance[i];
	}
	snprintf(name, sizeof(name), "semantic/%08" PRId64 ".png", index);
	assert_image(folder, name, IMAGE_U8, 1, semantic, pixels);
	snprintf(name, sizeof(name), "instance/%08" PRId64 ".png", index);
	assert_image(folder, name, IMAGE_U8, 1, instance, pixels);
	snprintf(name, sizeof(name), "depth/%08" PRId64 ".exr", index);
	assert_image(folder, name, IMAGE_F32, 1, expected.depth, pixels * 4);
	slot_finish(&expected);
}

/* The lines of frames.jsonl, parsed. */
static json_t *read_manifest(const char *folder, int *count)
{
	char *path = join(folder, "frames.jsonl");
	char *text = fixture_read_file(path, NULL);
	assert_non_null(text);
	json_t *lines = json_array();
	*count = 0;
	for (char *line = text, *end; *line; line = end + 1) {
		end = strchr(line, '\n');
		assert_non_null(end); /* every line is whole */
		*end = '\0';
		json_error_t error;
		json_t *o = json_loads(line, 0, &error);
		if (!o)
			fail_msg("frames.jsonl line %d: %s", *count + 1, error.text);
		json_array_append_new(lines, o);
		++*count;
	}
	free(text);
	free(path);
	return lines;
}

static void writes_every_frame(void **state)
{
	struct fx *fx = *state;
	struct write_summary summary;
	bool ok = fixture_run(fx->plan, fx->folder, 10, 5, 3, 3, &summary);
	if (!ok)
		fail_msg("%s", summary.error);
	assert_int_equal(summary.frames_written, 5);
	assert_int_equal(summary.error_errno, 0);
	assert_int_equal(summary.failed_index, -1);
	assert_string_equal(summary.error, "");
	assert_true(summary.encode_s > 0.0 && summary.write_s > 0.0);

	for (int64_t i = 10; i < 15; i++)
		assert_frame_files(fx->plan, fx->folder, i);
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);

	int count;
	json_t *lines = read_manifest(fx->folder, &count);
	assert_int_equal(count, 5);
	for (int k = 0; k < 5; k++) {
		json_t *line = json_array_get(lines, (size_t)k);
		assert_int_equal(json_integer_value(json_object_get(line, "index")), 10 + k);
		json_t *files = json_object_get(line, "files");
		static const char *const kinds[4][2] = {
			{"rgb", "png"}, {"semantic", "png"}, {"instance", "png"}, {"depth", "exr"}};
		assert_int_equal(json_object_size(files), 4);
		for (int f = 0; f < 4; f++) {
			char expect[32];
			snprintf(expect, sizeof(expect), "%s/%08d.%s", kinds[f][0], 10 + k, kinds[f][1]);
			assert_string_equal(json_string_value(json_object_get(files, kinds[f][0])), expect);
		}
		json_t *inst = json_array_get(json_object_get(line, "instances"), 0);
		json_t *bbox = json_object_get(inst, "bbox");
		if ((10 + k) % 3 == 2) {
			assert_true(json_is_null(bbox));
			assert_int_equal(json_integer_value(json_object_get(inst, "pixels")), 0);
		} else {
			assert_int_equal(json_integer_value(json_object_get(inst, "pixels")), 9);
			assert_int_equal(json_integer_value(json_array_get(bbox, 0)), 2);
			assert_int_equal(json_integer_value(json_array_get(bbox, 3)), 3);
		}
	}
	json_decref(lines);
}

/* One line exactly as a reader sees it: key order, number format, nulls. */
static const char golden_line_10[] =
	"{\"index\":10,\"seed\":7,\"key\":\"694c658ce37be8d3\","
	"\"files\":{\"rgb\":\"rgb/00000010.png\",\"semantic\":\"semantic/00000010.png\","
	"\"instance\":\"instance/00000010.png\",\"depth\":\"depth/00000010.exr\"},"
	"\"camera\":{\"width\":8,\"height\":6,\"fov_y\":60.0,\"fx\":5.196152,\"fy\":5.196152,"
	"\"cx\":4.0,\"cy\":3.0,"
	"\"K\":[[5.196152,0.0,3.5],[0.0,5.196152,2.5],[0.0,0.0,1.0]],\"distortion_model\":\"pinhole\","
	"\"distortion\":[0.0,0.0,0.0,0.0,0.0],"
	"\"aperture_radius\":0.0,\"focus_distance\":0.0,"
	"\"position\":[1.0,2.0,3.0],\"look_at\":[0.0,0.5,0.0],"
	"\"cam_to_world\":[[1.0,0.0,0.0,1.0],[0.0,1.0,0.0,2.0],[0.0,0.0,1.0,3.0],[0.0,0.0,0.0,1.0]]},"
	"\"lights\":[{\"type\":\"sphere\",\"position\":[0.0,3.0,0.0],\"radius\":0.1,\"power\":60.0,"
	"\"temperature\":3000.0,\"rgb\":[1.0,0.8,0.6]},"
	"{\"type\":\"dome\",\"radiance\":0.2,\"rgb\":[0.2,0.2,0.25],\"rotation_y\":0.0,\"image\":null}],"
	"\"instances\":[{\"id\":1,\"name\":\"crate\",\"class\":\"crate\",\"class_id\":1,"
	"\"asset\":\"crate_box\","
	"\"to_world\":[[1.0,0.0,0.0,0.5],[0.0,1.0,0.0,0.0],[0.0,0.0,1.0,0.0],[0.0,0.0,0.0,1.0]],"
	"\"material\":{\"name\":\"grey\",\"albedo\":[0.5,0.5,0.5],\"roughness\":0.25,\"metallic\":0.0,"
	"\"emission\":[0.0,0.0,0.0],\"texture\":null,\"normal_map\":null,\"metallic_roughness\":null},"
	"\"pixels\":9,\"bbox\":[2,1,4,3],"
	/* The renderer's second pass and projected box; the fixture leaves them 0. */
	"\"unoccluded_pixels\":0,\"visible_fraction\":0.0,"
	"\"box3d\":[[0.0,0.0,0.0],[0.0,0.0,0.0],[0.0,0.0,0.0],[0.0,0.0,0.0],[0.0,0.0,0.0],[0.0,0.0,0.0],[0.0,0.0,0.0],[0.0,0.0,0.0]]}],"
	"\"dropped_placements\":0}\n";

static const char golden_classes[] =
	"{\n"
	"  \"classes\": [\n"
	"    {\n"
	"      \"name\": \"background\",\n"
	"      \"id\": 0\n"
	"    },\n"
	"    {\n"
	"      \"name\": \"crate\",\n"
	"      \"id\": 1\n"
	"    },\n"
	"    {\n"
	"      \"name\": \"lamp\",\n"
	"      \"id\": 2\n"
	"    }\n"
	"  ],\n"
	"  \"background\": 0,\n"
	"  \"unlabeled\": 255\n"
	"}\n";

static char *read_in(const char *folder, const char *name, size_t *size)
{
	char *path = join(folder, name);
	char *text = fixture_read_file(path, size);
	free(path);
	assert_non_null(text);
	return text;
}

static void manifest_and_classes_match_their_golden_text(void **state)
{
	struct fx *fx = *state;
	struct write_summary summary;
	assert_true(fixture_run(fx->plan, fx->folder, 10, 2, 2, 2, &summary));
	char *classes = read_in(fx->folder, "classes.json", NULL);
	assert_string_equal(classes, golden_classes);
	free(classes);
	char *manifest = read_in(fx->folder, "frames.jsonl", NULL);
	assert_memory_equal(manifest, golden_line_10, strlen(golden_line_10));
	free(manifest);
	/* The key is rng_key(seed, index, 0). */
	char key[17];
	snprintf(key, sizeof(key), "%016" PRIx64, rng_key(7, 10, 0));
	assert_non_null(strstr(golden_line_10, key));
}

/* The whole output folder, as one comparable blob per file. */
static void assert_same_file(const char *a, const char *b, const char *name)
{
	size_t na, nb;
	char *da = read_in(a, name, &na), *db = read_in(b, name, &nb);
	assert_int_equal(na, nb);
	assert_memory_equal(da, db, na);
	free(da);
	free(db);
}

static void same_bytes_any_thread_count(void **state)
{
	struct fx *fx = *state;
	char *one = join(fx->folder, "one"), *many = join(fx->folder, "many");
	struct write_summary summary;
	assert_true(fixture_run(fx->plan, one, 0, 12, 2, 1, &summary));
	assert_true(fixture_run(fx->plan, many, 0, 12, 5, 4, &summary));
	assert_int_equal(summary.frames_written, 12);
	assert_same_file(one, many, "frames.jsonl");
	assert_same_file(one, many, "classes.json");
	for (int i = 0; i < 12; i++) {
		char name[64];
		snprintf(name, sizeof(name), "rgb/%08d.png", i);
		assert_same_file(one, many, name);
		snprintf(name, sizeof(name), "instance/%08d.png", i);
		assert_same_file(one, many, name);
		snprintf(name, sizeof(name), "depth/%08d.exr", i);
		assert_same_file(one, many, name);
	}
	free(one);
	free(many);
}

/* Run the writer with standard output pointed at the file `path`. */
static bool stream_to(const struct fx *fx, const char *path, int slots, int writers,
		      struct write_summary *summary)
{
	fflush(stdout);
	int saved = dup(STDOUT_FILENO), fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	assert_true(saved >= 0 && fd >= 0);
	dup2(fd, STDOUT_FILENO);
	bool ok = fixture_run(fx->plan, "-", 0, 12, slots, writers, summary);
	dup2(saved, STDOUT_FILENO);
	close(fd);
	close(saved);
	return ok;
}

/* `tar x` of `archive` into `folder`, made if missing. */
static void extract(const char *archive, const char *folder)
{
	char command[1024];
	snprintf(command, sizeof command, "mkdir -p '%s' && tar -x -f '%s' -C '%s'", folder, archive, folder);
	assert_int_equal(system(command), 0);
}

/* Every file of the folder layout in `reference` is in `folder`, byte for
 * byte, and nothing else is but the samples' names, __meta__/ and, when
 * the reference's manifest is not theirs, the manifests the tars hold
 * (`manifests`, a glob). */
static void assert_holds_the_folder(const char *folder, const char *reference, const char *manifests)
{
	char command[2048];
	snprintf(command, sizeof command, "diff -r -x __meta__ -x '[0-9]*.*.*' -x '[0-9]*.json' %s%s%s "
		 "'%s' '%s' >&2", manifests ? "-x '" : "", manifests ? manifests : "", manifests ? "'" : "",
		 reference, folder);
	assert_int_equal(system(command), 0);
}

/* What `command` (a shell command with one %s, a path) prints. */
static char *output_of(const struct fx *fx, const char *command, const char *path)
{
	char *out = join(fx->folder, "output"), line[1024];
	snprintf(line, sizeof line, command, path);
	size_t n = strlen(line);
	snprintf(line + n, sizeof line - n, " > '%s'", out);
	assert_int_equal(system(line), 0);
	char *text = fixture_read_file(out, NULL);
	free(out);
	return text;
}

/* The members the stream of frames 0..count-1 of the fixture holds, in
 * order: the folders and the dataset's files under __meta__/, linked to
 * their names; each frame as one sample, then its files' folder-layout
 * names; the manifest last. */
static char *expected_members(int count)
{
	static const char *const outputs[][2] = {{"rgb", "png"}, {"semantic", "png"}, {"instance", "png"},
						 {"depth", "exr"}};
	size_t size = 4096 + (size_t)count * 512, at = 0;
	char *text = malloc(size);
	at += (size_t)snprintf(text + at, size - at, "__meta__/\nrgb/\nsemantic/\ninstance/\ndepth/\n"
			       "__meta__/classes.json\nclasses.json\n__meta__/dataset.json\ndataset.json\n");
	for (int i = 0; i < count; i++) {
		for (int k = 0; k < 4; k++)
			at += (size_t)snprintf(text + at, size - at, "%08d.%s.%s\n", i, outputs[k][0], outputs[k][1]);
		at += (size_t)snprintf(text + at, size - at, "%08d.json\n", i);
		for (int k = 0; k < 4; k++)
			at += (size_t)snprintf(text + at, size - at, "%s/%08d.%s\n", outputs[k][0], i, outputs[k][1]);
	}
	snprintf(text + at, size - at, "__meta__/frames.jsonl\nframes.jsonl\n");
	return text;
}

/* The tar stream (-o -) from four writers holds each frame as one sample
 * in frame order, and the same bytes as from one writer; tar x of it
 * gives every file one writer puts in a folder, byte for byte, the
 * samples' files being the same files as the folder layout's names. */
static void tar_stream_holds_the_folder(void **state)
{
	struct fx *fx = *state;
	char *folder = join(fx->folder, "folder"), *archive = join(fx->folder, "stream.tar");
	char *again = join(fx->folder, "again.tar"), *untarred = join(fx->folder, "untarred");
	struct write_summary summary;
	assert_true(fixture_run(fx->plan, folder, 0, 12, 2, 1, &summary));
	assert_true(stream_to(fx, archive, 5, 4, &summary));
	assert_int_equal(summary.frames_written, 12);
	assert_true(stream_to(fx, again, 2, 1, &summary));
	size_t na, nb;
	char *a = fixture_read_file(archive, &na), *b = fixture_read_file(again, &nb);
	assert_int_equal(na, nb);
	assert_memory_equal(a, b, na);
	free(a);
	free(b);

	char *members = output_of(fx, "tar -t -f '%s'", archive), *expected = expected_members(12);
	assert_string_equal(members, expected);
	free(members);
	free(expected);

	extract(archive, untarred);
	assert_holds_the_folder(untarred, folder, NULL);
	/* A sample's json is its frame's line, byte for byte; its files are
	 * the folder layout's. */
	char *manifest = read_in(folder, "frames.jsonl", NULL), *line = manifest;
	for (int i = 0; i < 3; i++)
		line = strchr(line, '\n') + 1;
	size_t n;
	char *sample_line = read_in(untarred, "00000003.json", &n);
	assert_int_equal(n, strchr(line, '\n') + 1 - line);
	assert_memory_equal(sample_line, line, n);
	free(sample_line);
	free(manifest);
	struct stat sample, named;
	char *sample_path = join(untarred, "00000003.depth.exr"), *named_path = join(untarred, "depth/00000003.exr");
	assert_int_equal(stat(sample_path, &sample), 0);
	assert_int_equal(stat(named_path, &named), 0);
	assert_true(sample.st_ino == named.st_ino && sample.st_nlink == 2);
	free(sample_path);
	free(named_path);
	free(folder);
	free(archive);
	free(again);
	free(untarred);
}

/* The writer's options for tar files of 5 frames of the 12-frame run. */
static struct write_options tar_files(const char *pattern, int writers, enum write_mode mode)
{
	return (struct write_options){.folder = pattern, .first_index = 0, .frame_count = 12,
				      .writer_count = writers, .mode = mode, .frames_per_tar = 5};
}

/* Are the tar files of two runs the same bytes? */
static void assert_same_tar_files(const char *a, const char *b)
{
	static const char *const names[] = {"000000.tar", "000001.tar", "000002.tar", "classes.json",
					    "dataset.json"};
	for (int i = 0; i < 5; i++)
		assert_same_file(a, b, names[i]);
}


/* Tar files of 5 frames: 12 frames make three, the last of 2 frames,
 * beside classes.json and dataset.json and nothing else; extracted into
 * one folder they give the folder run's files and, for each tar, the
 * lines of its frames as a piece's manifest; one writer or four write the
 * same bytes. */
static void tar_files_hold_the_frames_in_pieces(void **state)
{
	struct fx *fx = *state;
	char *folder = join(fx->folder, "folder"), *many = join(fx->folder, "many");
	char *one = join(fx->folder, "one"), *untarred = join(fx->folder, "untarred");
	char *pattern_many = join(many, "%06d.tar"), *pattern_one = join(one, "%06d.tar");
	struct write_summary summary;
	assert_true(fixture_run(fx->plan, folder, 0, 12, 2, 1, &summary));
	struct write_options opts = tar_files(pattern_many, 4, WRITE_NEW);
	assert_true(fixture_run_with(fx->plan, &opts, 12, 5, &summary));
	assert_int_equal(summary.frames_written, 12);
	opts = tar_files(pattern_one, 1, WRITE_NEW);
	assert_true(fixture_run_with(fx->plan, &opts, 12, 2, &summary));
	assert_same_tar_files(one, many);
	char *names = output_of(fx, "ls -A '%s'", many);
	assert_string_equal(names, "000000.tar\n000001.tar\n000002.tar\nclasses.json\ndataset.json\n");
	free(names);

	for (int i = 0; i < 3; i++) {
		char tar[32];
		snprintf(tar, sizeof tar, "%06d.tar", i);
		char *archive = join(many, tar);
		extract(archive, untarred);
		free(archive);
	}
	assert_holds_the_folder(untarred, folder, "frames*.jsonl");
	size_t size;
	char *all = read_in(folder, "frames.jsonl", &size), *at = all;
	for (int i = 0; i < 3; i++) {
		char name[64];
		snprintf(name, sizeof name, "frames.first-%08d.jsonl", 5 * i);
		size_t n;
		char *piece = read_in(untarred, name, &n);
		assert_memory_equal(piece, at, n);
		at += n;
		free(piece);
	}
	assert_int_equal(at - all, size);
	free(all);
	free(pattern_many);
	free(pattern_one);
	free(folder);
	free(many);
	free(one);
	free(untarred);
}

/* A run that stops in the middle of a tar file leaves the ones before it,
 * whole, and no temporary; the same run again is refused, and resumed it
 * writes the rest: the bytes of an uninterrupted run. So does a longer
 * run resumed on a shorter one's tar files, whose short last one it
 * writes again, whole. */
static void a_tar_file_is_in_place_only_whole(void **state)
{
	struct fx *fx = *state;
	char *whole = join(fx->folder, "whole"), *cut = join(fx->folder, "cut");
	char *shorter = join(fx->folder, "shorter");
	char *pattern_whole = join(whole, "%06d.tar"), *pattern_cut = join(cut, "%06d.tar");
	char *pattern_shorter = join(shorter, "%06d.tar");
	struct write_summary summary;
	struct write_options opts = tar_files(pattern_whole, 2, WRITE_NEW);
	assert_true(fixture_run_with(fx->plan, &opts, 12, 3, &summary));

	opts = tar_files(pattern_cut, 2, WRITE_NEW);
	assert_true(fixture_run_with(fx->plan, &opts, 7, 3, &summary));
	assert_int_equal(summary.frames_written, 5);
	char *names = output_of(fx, "ls -A '%s'", cut);
	assert_string_equal(names, "000000.tar\nclasses.json\ndataset.json\n");
	free(names);
	assert_false(fixture_run_with(fx->plan, &opts, 12, 3, &summary));
	assert_non_null(strstr(summary.error, "already holds this run's tar file 000000.tar"));
	opts.mode = WRITE_RESUME;
	assert_true(fixture_run_with(fx->plan, &opts, 12, 3, &summary));
	assert_int_equal(summary.frames_written, 7);
	assert_same_tar_files(whole, cut);

	opts = tar_files(pattern_shorter, 2, WRITE_NEW);
	opts.frame_count = 7;
	assert_true(fixture_run_with(fx->plan, &opts, 7, 3, &summary));
	assert_int_equal(summary.frames_written, 7); /* its tar file 1 holds frames 5 and 6 */
	opts = tar_files(pattern_shorter, 2, WRITE_RESUME);
	assert_true(fixture_run_with(fx->plan, &opts, 12, 3, &summary));
	assert_int_equal(summary.frames_written, 7);
	assert_same_tar_files(whole, shorter);
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);
	free(pattern_whole);
	free(pattern_cut);
	free(pattern_shorter);
	free(whole);
	free(cut);
	free(shorter);
}

/* What --resume keeps of a manifest: the unbroken run of whole lines from
 * the first frame; a gap, a torn last line or a foreign line ends it. */
static struct write_resume scan_views(const struct fx *fx, const struct plan *plan, const char *text,
				      int64_t first, int64_t end)
{
	char *path = join(fx->folder, "frames.jsonl");
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
	int fd = open(path, O_RDONLY);
	assert_true(fd >= 0);
	struct write_resume r;
	assert_int_equal(write_scan_manifest(fd, first, end, plan, &r), 0);
	close(fd);
	free(path);
	return r;
}

static struct write_resume scan(const struct fx *fx, const char *text, int64_t first, int64_t end)
{
	return scan_views(fx, NULL, text, first, end);
}

static void resume_keeps_the_unbroken_start(void **state)
{
	struct fx *fx = *state;
	static const char two[] = "{\"index\":0}\n{\"index\":1}\n";
	char text[256];
	struct write_resume r = scan(fx, "", 0, 10);
	assert_true(r.next == 0 && r.kept == 0 && r.whole && r.starts_at == -1);
	r = scan(fx, two, 0, 10); /* all whole: nothing to cut */
	assert_true(r.next == 2 && r.kept == (off_t)strlen(two) && r.whole && r.starts_at == 0);
	snprintf(text, sizeof text, "%s{\"index\":3}\n", two); /* frame 2 failed: a gap */
	r = scan(fx, text, 0, 10);
	assert_true(r.next == 2 && r.kept == (off_t)strlen(two) && !r.whole);
	snprintf(text, sizeof text, "%s{\"index\":2,\"fi", two); /* killed mid-line */
	r = scan(fx, text, 0, 10);
	assert_true(r.next == 2 && r.kept == (off_t)strlen(two) && !r.whole);
	r = scan(fx, two, 0, 1); /* more than this run: keep it all, append nothing */
	assert_true(r.next == 1 && r.whole);
	r = scan(fx, two, 5, 10); /* another range: the caller refuses it */
	assert_true(r.next == 5 && r.kept == 0 && r.starts_at == 0);
}

/* With named views a frame is kept only when all its views' lines are
 * there, in the cameras' order. */
static void resume_keeps_whole_frames_of_views(void **state)
{
	struct fx *fx = *state;
	struct plan *plan = fx->plan;
	plan->camera_count = 2;
	plan->cameras[0].name = "left";
	plan->cameras[1] = plan->cameras[0];
	plan->cameras[1].name = "right";
	static const char frame0[] = "{\"index\":0,\"view\":\"left\"}\n{\"index\":0,\"view\":\"right\"}\n";
	char text[512];
	struct write_resume r = scan_views(fx, plan, frame0, 0, 10);
	assert_true(r.next == 1 && r.kept == (off_t)strlen(frame0) && r.whole && r.starts_at == 0);
	snprintf(text, sizeof text, "%s{\"index\":1,\"view\":\"left\"}\n", frame0); /* cut between views */
	r = scan_views(fx, plan, text, 0, 10);
	assert_true(r.next == 1 && r.kept == (off_t)strlen(frame0) && !r.whole);
	snprintf(text, sizeof text, "%s{\"index\":1,\"view\":\"right\"}\n", frame0); /* left missing */
	r = scan_views(fx, plan, text, 0, 10);
	assert_true(r.next == 1 && r.kept == (off_t)strlen(frame0) && !r.whole);
	r = scan_views(fx, plan, "{\"index\":0}\n", 0, 10); /* a line without a view */
	assert_true(r.next == 0 && r.kept == 0 && !r.whole);
	r = scan(fx, frame0, 0, 10); /* and a view where the plan has none */
	assert_true(r.next == 0 && r.kept == 0 && !r.whole);
	plan->camera_count = 1;
	plan->cameras[0].name = NULL;
}

/* classes.json gives a class's preview colour in 8-bit sRGB, rounded,
 * and nothing for a class without one. */
static void classes_json_has_declared_colours(void **state)
{
	struct fx *fx = *state;
	struct plan_class *crate = &fx->plan->classes[1];
	crate->has_color = true;
	crate->color = v3(1.0f, 0.5f, 0.2f);
	char *text = write_classes_json(fx->plan);
	assert_non_null(text);
	assert_non_null(strstr(text, "\"name\": \"crate\",\n      \"id\": 1,\n      \"color\": [\n        255,\n"
				     "        128,\n        51\n      ]\n    },"));
	assert_int_equal(strstr(strstr(text, "\"color\"") + 1, "\"color\"") != NULL, 0); /* only crate's */
	free(text);
	crate->has_color = false;
}

static void only_enabled_outputs_are_written(void **state)
{
	struct fx *fx = *state;
	fx->plan->output.enabled[PLAN_OUT_SEMANTIC] = false;
	fx->plan->output.enabled[PLAN_OUT_INSTANCE] = false;
	struct write_summary summary;
	assert_true(fixture_run(fx->plan, fx->folder, 0, 3, 2, 2, &summary));
	char *path = join(fx->folder, "semantic");
	assert_false(fixture_exists(path));
	free(path);
	path = join(fx->folder, "rgb/00000002.png");
	assert_true(fixture_exists(path));
	free(path);
	int count;
	json_t *lines = read_manifest(fx->folder, &count);
	assert_int_equal(count, 3);
	json_t *files = json_object_get(json_array_get(lines, 0), "files");
	assert_int_equal(json_object_size(files), 2);
	assert_string_equal(json_string_value(json_object_get(files, "depth")), "depth/00000000.exr");
	json_decref(lines);
}

/* A temporary left by a crashed run is replaced, not appended to. */
static void stale_temporary_is_replaced(void **state)
{
	struct fx *fx = *state;
	char *rgb = join(fx->folder, "rgb");
	assert_int_equal(mkdir(rgb, 0777), 0);
	char *stale = join(rgb, ".00000001.png.tmp");
	FILE *f = fopen(stale, "w");
	assert_non_null(f);
	fputs("half a PNG from yesterday", f);
	fclose(f);
	struct write_summary summary;
	assert_true(fixture_run(fx->plan, fx->folder, 0, 3, 2, 2, &summary));
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);
	assert_frame_files(fx->plan, fx->folder, 1);
	free(stale);
	free(rgb);
}

static void start_errors_are_messages(void **state)
{
	struct fx *fx = *state;
	struct write_summary summary;
	/* The output folder is a file. */
	char *file = join(fx->folder, "file");
	FILE *f = fopen(file, "w");
	fclose(f);
	assert_false(fixture_run(fx->plan, file, 0, 1, 1, 1, &summary));
	assert_non_null(strstr(summary.error, file));
	/* A folder inside a file. */
	char *inside = join(file, "out");
	assert_false(fixture_run(fx->plan, inside, 0, 1, 1, 1, &summary));
	assert_non_null(strstr(summary.error, "Not a directory"));
	/* No writer threads. */
	assert_false(fixture_run(fx->plan, fx->folder, 0, 1, 1, 0, &summary));
	assert_non_null(strstr(summary.error, "writer thread"));
	/* A pattern of tar files with no number, or a run that begins inside
	 * a tar file. */
	struct write_options opts = tar_files("x/%s.tar", 1, WRITE_NEW);
	assert_false(fixture_run_with(fx->plan, &opts, 1, 1, &summary));
	assert_non_null(strstr(summary.error, "'x/%s.tar': a pattern of tar files holds one %d"));
	opts = tar_files("x/%06d.tar", 1, WRITE_NEW);
	opts.first_index = 3;
	assert_false(fixture_run_with(fx->plan, &opts, 1, 1, &summary));
	assert_non_null(strstr(summary.error, "a multiple of it"));
	assert_false(write_finish(NULL, &summary));
	assert_false(write_failed(NULL));
	free(inside);
	free(file);
}

/* A frame outside the run is refused and fails the run instead of
 * stalling it; the frames after it are not written. */
static void frame_outside_run_fails(void **state)
{
	struct fx *fx = *state;
	struct ring *ring = ring_create(2, fx->plan);
	struct write_options opts = {.folder = fx->folder, .first_index = 10, .frame_count = 3,
				     .writer_count = 1};
	char err[256];
	struct writer *writer = write_start(fx->plan, &opts, ring, err, sizeof(err));
	assert_non_null(writer);
	int64_t order[] = {99, 10, 11, 12};
	for (int i = 0; i < 4; i++) {
		struct slot *slot = ring_acquire(ring);
		fixture_fill(slot, order[i]);
		ring_submit(ring, slot);
	}
	ring_close(ring);
	struct write_summary summary;
	assert_false(write_finish(writer, &summary));
	assert_int_equal(summary.error_errno, EINVAL);
	assert_int_equal(summary.failed_index, 99);
	assert_non_null(strstr(summary.error, "frame 99"));
	assert_int_equal(summary.frames_written, 0);
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);
	char *stray = join(fx->folder, "rgb/00000099.png");
	assert_false(fixture_exists(stray));
	free(stray);
	ring_destroy(ring);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(writes_every_frame, setup, teardown),
		cmocka_unit_test_setup_teardown(manifest_and_classes_match_their_golden_text, setup, teardown),
		cmocka_unit_test_setup_teardown(same_bytes_any_thread_count, setup, teardown),
		cmocka_unit_test_setup_teardown(tar_stream_holds_the_folder, setup, teardown),
		cmocka_unit_test_setup_teardown(tar_files_hold_the_frames_in_pieces, setup, teardown),
		cmocka_unit_test_setup_teardown(a_tar_file_is_in_place_only_whole, setup, teardown),
		cmocka_unit_test_setup_teardown(resume_keeps_the_unbroken_start, setup, teardown),
		cmocka_unit_test_setup_teardown(resume_keeps_whole_frames_of_views, setup, teardown),
		cmocka_unit_test_setup_teardown(classes_json_has_declared_colours, setup, teardown),
		cmocka_unit_test_setup_teardown(only_enabled_outputs_are_written, setup, teardown),
		cmocka_unit_test_setup_teardown(stale_temporary_is_replaced, setup, teardown),
		cmocka_unit_test_setup_teardown(start_errors_are_messages, setup, teardown),
		cmocka_unit_test_setup_teardown(frame_outside_run_fails, setup, teardown),
	};
	return cmocka_run_group_tests_name("write", tests, NULL, NULL);
}
