/* test_shard.c: shards split a dataset into contiguous, balanced ranges
 * that cover every frame exactly once, and --shard auto reads Slurm's and
 * Kubernetes' variables (from a table here, not the real environment). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "shard.h"

static const char *const *env_table;

static char *table_env(const char *name)
{
	for (const char *const *e = env_table; e && *e; e += 2)
		if (strcmp(e[0], name) == 0)
			return (char *)e[1];
	return NULL;
}

static void ranges_cover_every_frame_once(void **state)
{
	(void)state;
	const int64_t totals[] = {0, 1, 7, 40, 1000, 999983};
	for (size_t t = 0; t < sizeof totals / sizeof *totals; t++) {
		for (int64_t n = 1; n <= 13; n++) {
			int64_t next = 5, smallest = INT64_MAX, largest = 0;
			for (int64_t i = 0; i < n; i++) {
				int64_t begin, count;
				shard_range((struct shard){i, n}, 5, totals[t], &begin, &count);
				assert_int_equal(begin, next); /* contiguous, in order */
				next = begin + count;
				smallest = count < smallest ? count : smallest;
				largest = count > largest ? count : largest;
			}
			assert_int_equal(next, 5 + totals[t]);
			assert_true(largest - smallest <= 1); /* balanced */
		}
	}
}

static void explicit_shard_is_parsed_and_checked(void **state)
{
	(void)state;
	struct shard s;
	char err[256];
	env_table = NULL;
	assert_true(shard_resolve("3/8", 0, table_env, &s, err, sizeof err));
	assert_int_equal(s.index, 3);
	assert_int_equal(s.count, 8);
	assert_true(shard_resolve(NULL, 0, table_env, &s, err, sizeof err));
	assert_int_equal(s.count, 1);
	const char *bad[] = {"8/8", "-1/4", "1/0", "1/4x", "a/b", "", "auto2"};
	for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
		assert_false(shard_resolve(bad[i], 0, table_env, &s, err, sizeof err));
}

static void auto_reads_slurm_arrays(void **state)
{
	(void)state;
	struct shard s;
	char err[256];
	const char *const with_count[] = {"SLURM_ARRAY_TASK_ID", "2", "SLURM_ARRAY_TASK_COUNT", "4", NULL};
	env_table = with_count;
	assert_true(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
	assert_int_equal(s.index, 2);
	assert_int_equal(s.count, 4);
	/* --array=5-12: task 7 is shard 2 of 8. */
	const char *const with_range[] = {"SLURM_ARRAY_TASK_ID", "7", "SLURM_ARRAY_TASK_MIN", "5",
					  "SLURM_ARRAY_TASK_MAX", "12", "SLURM_ARRAY_TASK_COUNT", "8", NULL};
	env_table = with_range;
	assert_true(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
	assert_int_equal(s.index, 2);
	assert_int_equal(s.count, 8);
	/* --array=0-10:5: tasks 0, 5 and 10 are shards 0, 1 and 2 of 3. */
	const char *step_ids[] = {"0", "5", "10"};
	for (int i = 0; i < 3; i++) {
		const char *const with_step[] = {"SLURM_ARRAY_TASK_ID", step_ids[i], "SLURM_ARRAY_TASK_MIN", "0",
						 "SLURM_ARRAY_TASK_MAX", "10", "SLURM_ARRAY_TASK_STEP", "5",
						 "SLURM_ARRAY_TASK_COUNT", "3", NULL};
		env_table = with_step;
		assert_true(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
		assert_int_equal(s.index, i);
		assert_int_equal(s.count, 3);
	}
	/* --array=1,4,9: no range with one step holds just these three. */
	const char *const listed[] = {"SLURM_ARRAY_TASK_ID", "4", "SLURM_ARRAY_TASK_MIN", "1",
				      "SLURM_ARRAY_TASK_MAX", "9", "SLURM_ARRAY_TASK_STEP", "1",
				      "SLURM_ARRAY_TASK_COUNT", "3", NULL};
	env_table = listed;
	assert_false(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
	assert_non_null(strstr(err, "SLURM_ARRAY_TASK_COUNT says 3"));
	/* A task id off the step. */
	const char *const off_step[] = {"SLURM_ARRAY_TASK_ID", "3", "SLURM_ARRAY_TASK_MIN", "0",
					"SLURM_ARRAY_TASK_MAX", "10", "SLURM_ARRAY_TASK_STEP", "5", NULL};
	env_table = off_step;
	assert_false(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
	assert_non_null(strstr(err, "not a task of the array 0-10:5"));
	const char *const bad_step[] = {"SLURM_ARRAY_TASK_ID", "0", "SLURM_ARRAY_TASK_MIN", "0",
					"SLURM_ARRAY_TASK_MAX", "10", "SLURM_ARRAY_TASK_STEP", "0", NULL};
	env_table = bad_step;
	assert_false(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
	const char *const no_size[] = {"SLURM_ARRAY_TASK_ID", "1", NULL};
	env_table = no_size;
	assert_false(shard_resolve("auto", 0, table_env, &s, err, sizeof err));
	assert_non_null(strstr(err, "job array"));
}

static void auto_reads_kubernetes_indexed_jobs(void **state)
{
	(void)state;
	struct shard s;
	char err[256];
	const char *const k8s[] = {"JOB_COMPLETION_INDEX", "3", NULL};
	env_table = k8s;
	assert_true(shard_resolve("auto", 10, table_env, &s, err, sizeof err));
	assert_int_equal(s.index, 3);
	assert_int_equal(s.count, 10);
	assert_false(shard_resolve("auto", 0, table_env, &s, err, sizeof err)); /* needs --shards */
	assert_non_null(strstr(err, "--shards"));
	assert_false(shard_resolve("auto", 3, table_env, &s, err, sizeof err)); /* 3 is not below 3 */
	env_table = NULL;
	assert_false(shard_resolve("auto", 3, table_env, &s, err, sizeof err));
	assert_non_null(strstr(err, "SLURM_ARRAY_TASK_ID"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(ranges_cover_every_frame_once),
		cmocka_unit_test(explicit_shard_is_parsed_and_checked),
		cmocka_unit_test(auto_reads_slurm_arrays),
		cmocka_unit_test(auto_reads_kubernetes_indexed_jobs),
	};
	return cmocka_run_group_tests_name("shard", tests, NULL, NULL);
}
