/* test_durability.c: the real `sdgc` killed, interrupted, cut off and
 * starved of disk, and what it leaves behind.
 *
 * A tiny copy of the office example (32x32 pixels, 1 subframe, so a frame
 * takes milliseconds and the writers are busy) is rendered once without
 * interruption as the reference. Then, with real processes and signals:
 *   - SIGKILL at 10 or more random points, each followed by --resume, ends
 *     in a folder identical to the reference, file for file, byte for byte
 *     (`diff -r`);
 *   - SIGINT and SIGTERM stop the run with 130 and 143, leaving only whole
 *     frames, all claimed by whole manifest lines, and no temporary file;
 *   - `sdgc ... --manifest-stdout | head -c 100` ends with 141 and a
 *     consistent folder, and the bytes head saw are the manifest's first
 *     bytes;
 *   - with the writers held up by a slow reader of stdout, the summary
 *     shows the renderer waiting for them, as a share of the run;
 *   - a file-size limit (ulimit -f) ends with 74 and a message that names
 *     the file and the error, and nothing half-written is claimed;
 *   - a folder holding a dataset is refused (73) without --resume or
 *     --force, and --resume refuses a different seed;
 *   - peak memory is the same, within 10%, for 100 and 10 000 frames;
 *   - `-o -` streams a tar that `tar x` extracts to the reference's files,
 *     in frame order, and `| head -c 100` ends it with 141.
 * Random kill points come from a seed printed at the start; set
 * SDGC_TEST_SEED to replay one. */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <jansson.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <cmocka.h>

#include "image_io.h"
#include "rng.h"
#include "test_files.h"

enum { FRAMES = 120, KILLS = 12 };

static char tmp[256], scene[300], reference[300];
static uint64_t test_seed;

/* ---- Processes ---------------------------------------------------------- */

struct child_io {
	int stdout_fd;     /* -1: /dev/null */
	const char *stderr_path; /* NULL: /dev/null */
	rlim_t file_limit; /* 0: none */
};

static pid_t spawn(const struct child_io *io, const char *const *args)
{
	char *argv[40];
	assert_true(test_sdgc_argv(args, argv, 40));
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		int null_fd = open("/dev/null", O_WRONLY);
		dup2(io->stdout_fd >= 0 ? io->stdout_fd : null_fd, STDOUT_FILENO);
		int err_fd = io->stderr_path ? open(io->stderr_path, O_WRONLY | O_CREAT | O_TRUNC, 0644)
					     : null_fd;
		dup2(err_fd, STDERR_FILENO);
		if (io->file_limit) {
			struct rlimit limit = {io->file_limit, io->file_limit};
			setrlimit(RLIMIT_FSIZE, &limit);
		}
		execv(argv[0], argv);
		_exit(127);
	}
	return pid;
}

/* The exit status, or 128 + the signal that ended it, as a shell says. */
static int wait_exit(pid_t pid)
{
	int status;
	assert_int_equal(waitpid(pid, &status, 0), pid);
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static int run_sdgc(const char *stderr_path, const char *const *args)
{
	struct child_io io = {-1, stderr_path, 0};
	return wait_exit(spawn(&io, args));
}

static void sleep_us(long us)
{
	struct timespec t = {us / 1000000, (us % 1000000) * 1000};
	nanosleep(&t, NULL);
}

/* ---- Files -------------------------------------------------------------- */


static int count_lines(const char *folder)
{
	char path[400];
	snprintf(path, sizeof path, "%s/frames.jsonl", folder);
	FILE *f = fopen(path, "r");
	if (!f)
		return 0;
	int lines = 0, c;
	while ((c = getc(f)) != EOF)
		lines += c == '\n';
	fclose(f);
	return lines;
}

static int shell(const char *fmt, const char *a, const char *b)
{
	char command[1024];
	snprintf(command, sizeof command, fmt, a, b);
	int status = system(command);
	return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void assert_same_tree(const char *a, const char *b)
{
	if (shell("diff -r -q '%s' '%s' >&2", a, b) != 0)
		fail_msg("%s and %s differ", a, b);
}

static int count_temporaries(const char *folder)
{
	char command[512];
	snprintf(command, sizeof command, "find '%s' -name '*.tmp' | grep -c . > '%s/count'", folder,
		 tmp);
	(void)system(command);
	char path[300];
	snprintf(path, sizeof path, "%s/count", tmp);
	char *text = test_read_file(path, NULL);
	int n = text ? atoi(text) : -1;
	free(text);
	return n;
}

/* What a stopped run must leave: frames.jsonl of whole lines for frames
 * 0, 1, ..., each of whose files is in place and reads back as an image,
 * and no temporary file. Returns the number of frames. */
static int assert_consistent(const char *folder)
{
	char path[600];
	snprintf(path, sizeof path, "%s/frames.jsonl", folder);
	size_t size = 0;
	char *text = test_read_file(path, &size);
	assert_non_null(text);
	assert_true(size == 0 || text[size - 1] == '\n');
	int frames = 0;
	for (char *line = text; *line; frames++) {
		char *end = strchr(line, '\n');
		json_t *root = json_loadb(line, (size_t)(end - line), 0, NULL);
		assert_non_null(root);
		assert_int_equal(json_integer_value(json_object_get(root, "index")), frames);
		const char *kind;
		json_t *file;
		json_object_foreach(json_object_get(root, "files"), kind, file) {
			snprintf(path, sizeof path, "%s/%s", folder, json_string_value(file));
			int w, h, c;
			void *pixels;
			char err[256];
			enum image_type type = strcmp(kind, "depth") == 0 ? IMAGE_F32 : IMAGE_U16;
			if (!image_read(path, &w, &h, &c, type, &pixels, err, sizeof err))
				fail_msg("frame %d claims %s: %s", frames, path, err);
			free(pixels);
		}
		json_decref(root);
		line = end + 1;
	}
	free(text);
	assert_int_equal(count_temporaries(folder), 0);
	return frames;
}

/* ---- Set-up ------------------------------------------------------------- */

static int setup(void **state)
{
	(void)state;
	const char *seed = getenv("SDGC_TEST_SEED");
	test_seed = seed ? strtoull(seed, NULL, 10) : (uint64_t)time(NULL);
	fprintf(stderr, "test_durability: SDGC_TEST_SEED=%" PRIu64 "\n", test_seed);
	strcpy(tmp, "/tmp/sdgc-durability-XXXXXX");
	if (!mkdtemp(tmp))
		return -1;
	if (!test_small_office(tmp, "[32, 32]", "1", scene, sizeof scene))
		return -1;
	snprintf(reference, sizeof reference, "%s/reference", tmp);
	const char *args[] = {scene, "-n", "120", "-o", reference, NULL};
	return run_sdgc(NULL, args) == 0 ? 0 : -1;
}

static int teardown(void **state)
{
	(void)state;
	return shell("rm -rf '%s'%s", tmp, "");
}

static void folder_in_tmp(char *out, size_t size, const char *name)
{
	snprintf(out, size, "%s/%s", tmp, name);
}

/* ---- Tests -------------------------------------------------------------- */

/* Kill the run when its manifest reaches a random number of frames (plus
 * up to 3 ms, to land anywhere inside a frame's writes), resume, and
 * again; the last resume runs to the end. The targets rise through the
 * run, one in each of KILLS equal stretches of it. */
static void sigkill_then_resume_is_byte_identical(void **state)
{
	(void)state;
	char out[300];
	folder_in_tmp(out, sizeof out, "killed");
	const char *args[] = {scene, "-n", "120", "-o", out, "--resume", NULL};
	int kills = 0, mid_run = 0, last = -1;
	for (uint32_t k = 0; kills < KILLS; k++) {
		uint64_t key = rng_key(test_seed, k, 0);
		int stretch = FRAMES / (KILLS + 1);
		int target = kills * stretch + (int)(rng_u32(key, 0) % (uint32_t)stretch);
		long extra_us = (long)(rng_u32(key, 1) % 3000);
		struct child_io io = {-1, NULL, 0};
		pid_t pid = spawn(&io, args);
		/* Wait for the target, or at most 2 s. */
		for (int waited = 0; count_lines(out) < target && waited < 4000; waited++)
			sleep_us(500);
		sleep_us(extra_us);
		kill(pid, SIGKILL);
		int status = wait_exit(pid);
		int lines = count_lines(out);
		if (status != 128 + SIGKILL)
			continue; /* it finished first: not a kill point */
		kills++;
		mid_run += lines > 0 && lines < FRAMES && lines != last;
		last = lines;
		print_message("kill %d: at %d frames (target %d + %ld us)\n", kills, lines, target,
			      extra_us);
	}
	assert_true(mid_run >= KILLS / 2); /* the kills did land inside the run */
	assert_int_equal(run_sdgc(NULL, args), 0);
	assert_same_tree(reference, out);
}

static void stop_with(int signo, const char *name)
{
	char out[300], err_path[300];
	folder_in_tmp(out, sizeof out, name);
	folder_in_tmp(err_path, sizeof err_path, "stop.err");
	const char *args[] = {scene, "-n", "100000", "-o", out, NULL};
	struct child_io io = {-1, err_path, 0};
	pid_t pid = spawn(&io, args);
	for (int waited = 0; count_lines(out) < 20 && waited < 10000; waited++)
		sleep_us(500);
	kill(pid, signo);
	assert_int_equal(wait_exit(pid), 128 + signo);
	int frames = assert_consistent(out);
	assert_true(frames >= 20 && frames < 100000);
	/* What it left resumes into the reference. */
	const char *resume[] = {scene, "-n", "120", "-o", out, "--resume", NULL};
	if (frames < FRAMES) {
		assert_int_equal(run_sdgc(NULL, resume), 0);
		assert_same_tree(reference, out);
	}
}

static void sigint_drains_and_exits_130(void **state)
{
	(void)state;
	stop_with(SIGINT, "sigint");
}

static void sigterm_drains_and_exits_143(void **state)
{
	(void)state;
	stop_with(SIGTERM, "sigterm");
}

/* `sdgc ... -o DIR --manifest-stdout | head -c 100`: the manifest lines
 * on stdout stop being read, and the run ends as for a signal. */
static void closed_stdout_ends_the_run_141(void **state)
{
	(void)state;
	char out[300];
	folder_in_tmp(out, sizeof out, "pipe");
	int fds[2];
	assert_int_equal(pipe2(fds, O_CLOEXEC), 0); /* the child keeps only its stdout */
	const char *args[] = {scene, "-n", "100000", "-o", out, "--manifest-stdout", NULL};
	struct child_io io = {fds[1], NULL, 0};
	pid_t pid = spawn(&io, args);
	close(fds[1]);
	char head[100];
	size_t got = 0;
	ssize_t n;
	while (got < sizeof head && (n = read(fds[0], head + got, sizeof head - got)) > 0)
		got += (size_t)n;
	close(fds[0]); /* what head -c 100 does */
	assert_int_equal(got, sizeof head);
	assert_int_equal(wait_exit(pid), 141);
	assert_true(assert_consistent(out) >= 1);
	char path[400];
	snprintf(path, sizeof path, "%s/frames.jsonl", out);
	char *manifest = test_read_file(path, NULL);
	assert_memory_equal(manifest, head, sizeof head);
	free(manifest);
}

/* A reader that takes each manifest line slowly holds the writers up (a
 * line goes to stdout before the next is appended), so the renderer waits
 * for free slots, and the summary must say so, as a share of the run. */
static void summary_shows_the_renderer_waiting_for_writers(void **state)
{
	(void)state;
	char out[300], err_path[300];
	folder_in_tmp(out, sizeof out, "slow");
	folder_in_tmp(err_path, sizeof err_path, "slow.err");
	int fds[2];
	assert_int_equal(pipe2(fds, O_CLOEXEC), 0);
	fcntl(fds[0], F_SETPIPE_SZ, 4096); /* a line or two, not 64 KiB of them */
	const char *args[] = {scene, "-n", "24", "-o", out, "--writers", "1", "--manifest-stdout", NULL};
	struct child_io io = {fds[1], err_path, 0};
	pid_t pid = spawn(&io, args);
	close(fds[1]);
	char line[65536];
	FILE *in = fdopen(fds[0], "r");
	while (fgets(line, sizeof line, in))
		sleep_us(150000); /* 150 ms a frame: far above the render, even on a loaded machine */
	fclose(in);
	assert_int_equal(wait_exit(pid), 0);
	char *err = test_read_file(err_path, NULL);
	const char *at = strstr(err, "renderer waited ");
	double waited = -1, share = -1;
	if (!at || sscanf(at, "renderer waited %lf s for the writers, %lf%% of the run", &waited,
			  &share) != 2)
		fail_msg("no renderer wait in the summary: %s", err);
	print_message("%s", err);
	assert_true(waited > 0.5);
	assert_true(share > 25);
	free(err);
}

/* ulimit -f: a file that would pass the limit fails with EFBIG. */
static void file_size_limit_exits_74_naming_the_file(void **state)
{
	(void)state;
	char out[300], err_path[300];
	folder_in_tmp(out, sizeof out, "limit");
	folder_in_tmp(err_path, sizeof err_path, "limit.err");
	const char *args[] = {scene, "-n", "120", "-o", out, "--writers", "2", NULL};
	/* 16 KiB: every image fits, frames.jsonl fills after a few frames. */
	struct child_io io = {-1, err_path, 16384};
	assert_int_equal(wait_exit(spawn(&io, args)), 74);
	int frames = assert_consistent(out);
	assert_true(frames > 0 && frames < FRAMES);
	char *err = test_read_file(err_path, NULL);
	char expected[400];
	snprintf(expected, sizeof expected, "%s/frames.jsonl: File too large", out);
	if (!strstr(err, expected))
		fail_msg("expected '%s' in: %s", expected, err);
	free(err);
}

/* -o -: one tar on stdout that `tar x` turns into the -o DIR files (and
 * the samples' names of the same files, and __meta__/, which are taken
 * away to compare); cut off by the reader, it ends the run as a closed
 * pipe does. */
static void tar_stream_extracts_to_the_same_files(void **state)
{
	(void)state;
	char archive[300], out[300];
	folder_in_tmp(archive, sizeof archive, "dataset.tar");
	folder_in_tmp(out, sizeof out, "untarred");
	int fd = open(archive, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	assert_true(fd >= 0);
	const char *args[] = {scene, "-n", "120", "-o", "-", "--writers", "3", NULL};
	struct child_io io = {fd, NULL, 0};
	assert_int_equal(wait_exit(spawn(&io, args)), 0);
	close(fd);
	assert_int_equal(mkdir(out, 0777), 0);
	assert_int_equal(shell("tar -x -f '%1$s' -C '%2$s' && cd '%2$s' && rm -r __meta__ [0-9]*", archive,
			       out), 0);
	assert_same_tree(reference, out);
	/* In frame order: frame 5's sample and its files' names come before
	 * frame 6's. */
	assert_int_equal(shell("tar -t -f '%s' | grep -n 0000000[56] | cut -d: -f2 | tr '\\n' ' ' | grep -q "
			       "'^00000005.rgb.png 00000005.semantic.png 00000005.instance.png 00000005.depth.exr "
			       "00000005.json rgb/00000005.png semantic/00000005.png instance/00000005.png "
			       "depth/00000005.exr 00000006.rgb.png'%s", archive, ""), 0);

	int fds[2];
	assert_int_equal(pipe2(fds, O_CLOEXEC), 0);
	const char *endless[] = {scene, "-n", "100000", "-o", "-", NULL};
	struct child_io piped = {fds[1], NULL, 0};
	pid_t pid = spawn(&piped, endless);
	close(fds[1]);
	char head[100];
	assert_int_equal(read(fds[0], head, sizeof head), sizeof head);
	close(fds[0]);
	assert_int_equal(wait_exit(pid), 141);
}

/* Peak memory is that of the fixed ring, not of the run's length. At
 * 16x16 pixels, 1 subframe and one render thread a frame takes about a
 * millisecond, so 10 000 frames (40 000 files) take some 10 s; with peak
 * memory near 140 MB (mostly the libraries), a 10% margin catches any
 * leak of 1.4 KB a frame or more. */
static void peak_memory_is_the_same_for_100_and_10000_frames(void **state)
{
	(void)state;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
	/* A sanitizer's allocator holds freed memory back (ASan's quarantine
	 * is 256 MB), so peak memory grows with any run's length there; its
	 * leak checker is the test of this build instead. */
	print_message("skipped: peak memory means nothing under a sanitizer\n");
	skip();
#endif
	char *text = test_read_file(scene, NULL);
	text = test_replace_once(text, "resolution: [32, 32]", "resolution: [16, 16]");
	char tiny[300], out[300];
	snprintf(tiny, sizeof tiny, "%s/tiny.yaml", tmp);
	FILE *f = fopen(tiny, "w");
	fputs(text, f);
	fclose(f);
	free(text);
	long rss[2];
	const char *counts[2] = {"100", "10000"};
	for (int i = 0; i < 2; i++) {
		snprintf(out, sizeof out, "%s/memory-%s", tmp, counts[i]);
		const char *args[] = {tiny, "-n", counts[i], "-j", "1", "-o", out, NULL};
		struct child_io io = {-1, NULL, 0};
		pid_t pid = spawn(&io, args);
		int status;
		struct rusage usage;
		assert_int_equal(wait4(pid, &status, 0, &usage), pid);
		assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
		rss[i] = usage.ru_maxrss;
	}
	assert_int_equal(count_lines(out), 10000);
	print_message("peak RSS: %ld KiB for 100 frames, %ld KiB for 10000\n", rss[0], rss[1]);
	assert_true(rss[1] <= rss[0] * 11 / 10);
}

static void a_dataset_is_never_mixed(void **state)
{
	(void)state;
	char out[300], err_path[300];
	folder_in_tmp(out, sizeof out, "mixed");
	folder_in_tmp(err_path, sizeof err_path, "mixed.err");
	const char *first[] = {scene, "-n", "5", "-o", out, NULL};
	assert_int_equal(run_sdgc(NULL, first), 0);
	/* Again without --resume or --force: refused, and nothing changed. */
	assert_int_equal(run_sdgc(err_path, first), 73);
	char *err = test_read_file(err_path, NULL);
	assert_non_null(strstr(err, "already holds a dataset"));
	free(err);
	/* Resuming with another seed would mix two datasets. */
	const char *other_seed[] = {scene, "-n", "10", "-o", out, "--resume", "--seed", "3", NULL};
	assert_int_equal(run_sdgc(NULL, other_seed), 73);
	assert_int_equal(count_lines(out), 5);
	/* Resuming with more frames extends it; --force starts it again. */
	const char *longer[] = {scene, "-n", "120", "-o", out, "--resume", NULL};
	assert_int_equal(run_sdgc(NULL, longer), 0);
	assert_same_tree(reference, out);
	const char *force[] = {scene, "-n", "3", "-o", out, "--force", NULL};
	assert_int_equal(run_sdgc(NULL, force), 0);
	assert_int_equal(count_lines(out), 3);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(sigkill_then_resume_is_byte_identical),
		cmocka_unit_test(sigint_drains_and_exits_130),
		cmocka_unit_test(sigterm_drains_and_exits_143),
		cmocka_unit_test(closed_stdout_ends_the_run_141),
		cmocka_unit_test(summary_shows_the_renderer_waiting_for_writers),
		cmocka_unit_test(file_size_limit_exits_74_naming_the_file),
		cmocka_unit_test(tar_stream_extracts_to_the_same_files),
		cmocka_unit_test(peak_memory_is_the_same_for_100_and_10000_frames),
		cmocka_unit_test(a_dataset_is_never_mixed),
	};
	return cmocka_run_group_tests_name("durability", tests, setup, teardown);
}
