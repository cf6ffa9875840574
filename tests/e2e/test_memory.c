/* test_memory.c: the memory estimate of `sdgc --check` against what a run
 * really takes, and --max-memory holding to it, through the real program.
 *
 * A scene of a floor and a scatter group of N small crates, 16x16 and one
 * subframe, so that nearly all of a run's memory is the program itself
 * and the instance pool sized for N: for N = 10, 1 000 and 10 000 the
 * estimate is within 25% of the peak resident size the kernel measures
 * (wait4's ru_maxrss) for a run of 3 frames, and not below it by more
 * than the run-to-run noise of the libraries' pages. A --max-memory
 * under the estimate is refused with 65 before anything is written. The
 * program is found through $SDGC. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmocka.h>

#include "test_files.h"

static char work[] = "/tmp/sdgc-memory-XXXXXX";

static const char scene_format[] =
	"classes: {background: 0, box: 1, unlabeled: 255}\n"
	"render: {resolution: [16, 16], subframes: 1}\n"
	"output: {folder: out}\n"
	"materials: {grey: {diffuse: [0.6, 0.6, 0.6]}}\n"
	"assets: {slab: {box: [4, 0.1, 4]}, crate: {box: [0.05, 0.05, 0.05]}}\n"
	"objects: [{name: floor, asset: slab, position: [0, -0.05, 0], material: grey}]\n"
	"scatter:\n"
	"  - {name: crates, assets: [crate], count: %d, class: box, material: grey,\n"
	"     in: {box: [[-2, 0, -2], [2, 0.5, 2]]}}\n"
	"lights: [{dome: {radiance: 0.5}}]\n"
	"camera: {fov_y: 50, position: [0, 3, 3], look_at: [0, 0, 0]}\n";

/* Run sdgc with `argv` (NULL-terminated, argv[0] ignored), its standard
 * output into `out_path` (or nowhere); the exit status, and the peak
 * resident size in bytes in *peak. */
static int run_sdgc(char *const argv[], const char *out_path, double *peak)
{
	const char *sdgc = getenv("SDGC");
	assert_non_null(sdgc);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		int out = open(out_path ? out_path : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0644);
		int null = open("/dev/null", O_WRONLY);
		dup2(out, 1);
		dup2(null, 2);
		execv(sdgc, argv);
		_exit(127);
	}
	int status;
	struct rusage usage;
	assert_int_equal(wait4(pid, &status, 0, &usage), pid);
	if (peak)
		*peak = (double)usage.ru_maxrss * 1024.0; /* Linux: KiB */
	return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static char *write_scene(int count)
{
	static char path[256];
	char text[2048];
	snprintf(path, sizeof path, "%s/scene%d.yaml", work, count);
	snprintf(text, sizeof text, scene_format, count);
	assert_true(test_write_file(path, text));
	return path;
}

/* The total that --check prints, in bytes. */
static double estimate(char *scene)
{
	char out[256];
	snprintf(out, sizeof out, "%s/check.txt", work);
	char *argv[] = {"sdgc", scene, "--check", NULL};
	assert_int_equal(run_sdgc(argv, out, NULL), 0);
	char *text = test_read_file(out, NULL);
	assert_non_null(text);
	const char *at = strstr(text, "estimated memory: ");
	if (!at)
		fail_msg("no estimate in: %s", text);
	double mib = strtod(at + strlen("estimated memory: "), NULL);
	free(text);
	return mib * 1048576.0;
}

static void estimate_is_within_a_quarter_of_the_peak(int count)
{
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
	/* A sanitizer's shadow memory and quarantine are no part of what a
	 * run allocates: the comparison means something in a plain build. */
	skip();
#endif
	char *scene = write_scene(count);
	double guess = estimate(scene), peak;
	char out[256];
	snprintf(out, sizeof out, "%s/out", work);
	char *argv[] = {"sdgc", scene, "-n", "3", "-o", out, "--force", NULL};
	assert_int_equal(run_sdgc(argv, NULL, &peak), 0);
	print_message("%6d objects: estimate %.1f MiB, peak %.1f MiB\n", count, guess / 1048576.0,
		      peak / 1048576.0);
	if (!(guess >= 0.75 * peak && guess <= 1.25 * peak))
		fail_msg("%d objects: estimate %.1f MiB, peak %.1f MiB", count, guess / 1048576.0,
			 peak / 1048576.0);
	/* --max-memory is checked against the estimate: it must not be
	 * below what the run takes, give or take the libraries' pages. */
	if (!(guess >= peak - 4 * 1048576.0))
		fail_msg("%d objects: the estimate %.1f MiB is below the peak %.1f MiB", count,
			 guess / 1048576.0, peak / 1048576.0);
}

static void ten_objects(void **state)
{
	(void)state;
	estimate_is_within_a_quarter_of_the_peak(10);
}

static void a_thousand_objects(void **state)
{
	(void)state;
	estimate_is_within_a_quarter_of_the_peak(1000);
}

static void ten_thousand_objects(void **state)
{
	(void)state;
	estimate_is_within_a_quarter_of_the_peak(10000);
}

/* Half the estimate: refused with 65, and no folder is made. */
static void max_memory_below_the_estimate_is_refused(void **state)
{
	(void)state;
	char *scene = write_scene(10000);
	char limit[64], out[256];
	snprintf(limit, sizeof limit, "%.0f", estimate(scene) / 2);
	snprintf(out, sizeof out, "%s/refused", work);
	char *argv[] = {"sdgc", scene, "-n", "1", "-o", out, "--max-memory", limit, NULL};
	assert_int_equal(run_sdgc(argv, NULL, NULL), 65);
	struct stat st;
	assert_int_not_equal(stat(out, &st), 0);
}

int main(void)
{
	if (!mkdtemp(work))
		return 1;
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(ten_objects),
		cmocka_unit_test(a_thousand_objects),
		cmocka_unit_test(ten_thousand_objects),
		cmocka_unit_test(max_memory_below_the_estimate_is_refused),
	};
	int failed = cmocka_run_group_tests(tests, NULL, NULL);
	char cmd[300];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", work);
	if (system(cmd) != 0)
		return 1;
	return failed;
}
