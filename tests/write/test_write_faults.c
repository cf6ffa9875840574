/* test_write_faults.c: a full disk in the middle of a run.
 *
 * Linked with -Wl,--wrap=write (as flashrom injects I/O errors), so every
 * write(2) the writer makes goes through __wrap_write below, which fails
 * with ENOSPC for the one file a test names (found from the descriptor via
 * /proc/self/fd). The run must then fail cleanly: write_failed() turns
 * true, write_finish reports the errno, the frame and the file, no
 * temporary is left behind, the failed frame keeps none of its files, and
 * frames.jsonl claims only frames whose files are all in place -- as
 * whole lines. One writer thread keeps the order of events fixed. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fixture.h"

/* ---- The fault ---------------------------------------------------------- */

ssize_t __real_write(int fd, const void *buf, size_t size);
ssize_t __wrap_write(int fd, const void *buf, size_t size);

static struct {
	const char *path_part; /* fail writes to a file whose path has this */
	int countdown;         /* ... starting with the countdown-th such write */
	bool short_first;      /* first write half the bytes, then fail */
} fault;

static bool fd_matches(int fd)
{
	char link[64], target[1024];
	snprintf(link, sizeof(link), "/proc/self/fd/%d", fd);
	ssize_t n = readlink(link, target, sizeof(target) - 1);
	if (n <= 0)
		return false;
	target[n] = '\0';
	return strstr(target, fault.path_part) != NULL;
}

ssize_t __wrap_write(int fd, const void *buf, size_t size)
{
	if (fault.path_part && fd_matches(fd) && --fault.countdown <= 0) {
		if (fault.short_first && size > 1) {
			fault.short_first = false;
			return __real_write(fd, buf, size / 2);
		}
		errno = ENOSPC;
		return -1;
	}
	return __real_write(fd, buf, size);
}

static void inject(const char *path_part, int countdown, bool short_first)
{
	fault.path_part = path_part;
	fault.countdown = countdown;
	fault.short_first = short_first;
}

/* ---- Fixture ------------------------------------------------------------ */

struct fx {
	struct plan *plan;
	char *folder;
};

static int setup(void **state)
{
	struct fx *fx = calloc(1, sizeof(*fx));
	fx->plan = fixture_plan();
	fx->folder = fixture_temp_folder();
	inject(NULL, 0, false);
	*state = fx;
	return fx->plan && fx->folder ? 0 : -1;
}

static int teardown(void **state)
{
	struct fx *fx = *state;
	inject(NULL, 0, false);
	fixture_remove_tree(fx->folder);
	free(fx->folder);
	plan_destroy(fx->plan);
	free(fx);
	return 0;
}

static bool file_exists(const char *folder, const char *name)
{
	char path[512];
	snprintf(path, sizeof(path), "%s/%s", folder, name);
	return fixture_exists(path);
}

/* The indices in frames.jsonl, which must hold whole lines only. */
static int manifest_indices(const char *folder, int64_t *indices, int most)
{
	char path[512];
	snprintf(path, sizeof(path), "%s/frames.jsonl", folder);
	size_t size;
	char *text = fixture_read_file(path, &size);
	assert_non_null(text);
	assert_true(size == 0 || text[size - 1] == '\n');
	int n = 0;
	for (char *line = text; *line && n < most; line = strchr(line, '\n') + 1)
		assert_int_equal(sscanf(line, "{\"index\":%" SCNd64 ",", &indices[n++]), 1);
	free(text);
	return n;
}

/* ---- Tests -------------------------------------------------------------- */

static void full_disk_on_an_image_takes_back_the_whole_frame(void **state)
{
	struct fx *fx = *state;
	inject("semantic/.00000012.png.tmp", 1, false);
	struct write_summary summary;
	assert_false(fixture_run(fx->plan, fx->folder, 10, 5, 2, 1, &summary));

	assert_int_equal(summary.error_errno, ENOSPC);
	assert_int_equal(summary.failed_index, 12);
	char expected[600];
	snprintf(expected, sizeof(expected), "frame 12: %s/semantic/00000012.png: No space left on device",
		 fx->folder);
	assert_string_equal(summary.error, expected);
	assert_int_equal(summary.frames_written, 2);
	int64_t indices[8];
	assert_int_equal(manifest_indices(fx->folder, indices, 8), 2);
	assert_int_equal(indices[0], 10);
	assert_int_equal(indices[1], 11);
	/* Frame 12's RGB was in place before its mask failed: taken back. */
	assert_false(file_exists(fx->folder, "rgb/00000012.png"));
	assert_false(file_exists(fx->folder, "semantic/00000012.png"));
	assert_true(file_exists(fx->folder, "depth/00000011.exr"));
	assert_false(file_exists(fx->folder, "rgb/00000013.png"));
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);
}

static void full_disk_on_the_manifest_keeps_whole_lines(void **state)
{
	struct fx *fx = *state;
	/* The third line is half written, then the disk is full. */
	inject("frames.jsonl", 3, true);
	struct write_summary summary;
	assert_false(fixture_run(fx->plan, fx->folder, 0, 5, 2, 1, &summary));
	assert_int_equal(summary.error_errno, ENOSPC);
	assert_int_equal(summary.failed_index, 2);
	assert_non_null(strstr(summary.error, "frames.jsonl"));
	assert_int_equal(summary.frames_written, 2);
	int64_t indices[8];
	assert_int_equal(manifest_indices(fx->folder, indices, 8), 2);
	assert_int_equal(indices[1], 1);
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);
}

static void full_disk_on_classes_leaves_no_classes_file(void **state)
{
	struct fx *fx = *state;
	inject(".classes.json.", 1, false); /* its temporary, .classes.json.PID.tmp */
	struct write_summary summary;
	assert_false(fixture_run(fx->plan, fx->folder, 0, 5, 2, 1, &summary));
	assert_non_null(strstr(summary.error, "classes.json: No space left on device"));
	assert_false(file_exists(fx->folder, "classes.json"));
	assert_int_equal(fixture_count_temporaries(fx->folder), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(full_disk_on_an_image_takes_back_the_whole_frame, setup, teardown),
		cmocka_unit_test_setup_teardown(full_disk_on_the_manifest_keeps_whole_lines, setup, teardown),
		cmocka_unit_test_setup_teardown(full_disk_on_classes_leaves_no_classes_file, setup, teardown),
	};
	return cmocka_run_group_tests_name("write_faults", tests, NULL, NULL);
}
