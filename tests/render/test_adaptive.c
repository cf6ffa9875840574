/* test_adaptive.c: adaptive subframes (render.subframes: {min, max,
 * error}, src/render/tally.c).
 *
 *   - The rule: the estimate is the standard error of the clipped mean,
 *     over the channels, exactly (a pixel of alternating 0 and 1 after
 *     4 subframes: sqrt(1/12)); it is looked at only every 4 subframes
 *     and from `min` on, and `max` ends a pixel whatever its error; with
 *     fixed subframes it never stops a pixel early.
 *   - On office at 32x32, {min: 8, max: 40, error: 0.03}: every pixel's
 *     count is within [8, 40] and a multiple of 4 or 40, some pixels stop
 *     early and some take all 40 (the rule is in force, and bites).
 *   - A tighter error costs more subframes and brings the picture closer
 *     to a converged reference (512 independent subframes): the RMSE at
 *     error 0.01 is below that at 0.04.
 * That the waves stop each pixel where the one-path reference does, with
 * the same bytes, is test_reference.c's; that threads, shards and
 * --first change no byte, test_e2e.c's. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "office_fixture.h"
#include "paths.h"
#include "render.h"
#include "render_knobs.h"
#include "sample.h"
#include "slot.h"

static struct render_ctx rule_ctx(struct plan_render *r)
{
	static struct plan plan;
	plan.render = *r;
	return (struct render_ctx){.plan = &plan, .exposure_scale = 1.0f};
}

static void error_is_the_standard_error_of_the_clipped_mean(void **state)
{
	(void)state;
	struct plan_render r = {.subframes = 64, .subframes_min = 4, .subframes_error = 0.5f};
	struct render_ctx ctx = rule_ctx(&r);
	struct render_tally t;
	render_tally_start(&t);
	assert_true(isinf(render_tally_error(&t)));
	/* 0, 1, 0, 1 in every channel; 1 is reached by clipping 7. */
	for (int i = 0; i < 4; i++)
		render_tally_add(&ctx, &t, i % 2 ? v3(7, 7, 7) : v3(0, 0, 0));
	assert_float_equal(render_tally_error(&t), sqrtf(1.0f / 12.0f), 1e-6f);
	assert_float_equal(render_tally_mean(&ctx, &t).x, 3.5f, 0.0f); /* the mean is not clipped */
	assert_true(render_tally_done(&ctx, &t)); /* 0.289 <= 0.5 at 4, the minimum */
	r.subframes_error = 0.2f;
	ctx = rule_ctx(&r);
	assert_false(render_tally_done(&ctx, &t));
}

static void min_max_and_every_four_bound_the_stop(void **state)
{
	(void)state;
	struct plan_render r = {.subframes = 10, .subframes_min = 6, .subframes_error = 0.01f};
	struct render_ctx ctx = rule_ctx(&r);
	struct render_tally t;
	render_tally_start(&t);
	int stopped = 0;
	while (!render_tally_done(&ctx, &t)) /* a constant pixel: error 0 from 2 on */
		render_tally_add(&ctx, &t, v3(0.5f, 0.5f, 0.5f)), stopped = t.count;
	assert_int_equal(stopped, 8); /* not 2 (min 6), not 6 or 7 (every 4) */
	render_tally_start(&t);
	for (int i = 0; !render_tally_done(&ctx, &t); i++)
		render_tally_add(&ctx, &t, i % 2 ? v3(1, 1, 1) : v3(0, 0, 0));
	assert_int_equal(t.count, 10); /* never under 0.01: max ends it */
	/* Fixed subframes: every pixel takes them all. */
	struct plan_render fixed = {.subframes = 10, .subframes_min = 10};
	ctx = rule_ctx(&fixed);
	render_tally_start(&t);
	while (!render_tally_done(&ctx, &t))
		render_tally_add(&ctx, &t, v3(0.5f, 0.5f, 0.5f));
	assert_int_equal(t.count, 10);
}

/* Office frame 0 at 32x32, adaptive, rendered on 2 threads; its counts
 * in *counts (malloc'd) and its linear colour returned (malloc'd). */
static float *render_adaptive(int min, int max, float error, bool sobol, uint16_t **counts)
{
	struct plan *plan = office_plan(32, 32, max);
	plan->render.subframes_min = min, plan->render.subframes_error = error;
	plan->output.enabled[PLAN_OUT_SUBFRAMES] = counts != NULL;
	char err[256];
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	render_scene_use_sobol(scene, sobol);
	struct slot slot;
	assert_true(slot_init(&slot, plan));
	sample_frame(plan, 0, 0, &slot.frame);
	assert_true(render_slot(scene, plan, &slot, err, sizeof err));
	size_t n = 32 * 32;
	float *linear = malloc(3 * n * sizeof(float));
	assert_non_null(linear);
	memcpy(linear, slot.rgb_linear, 3 * n * sizeof(float));
	if (counts) {
		*counts = malloc(n * sizeof(uint16_t));
		assert_non_null(*counts);
		memcpy(*counts, slot.subframes, n * sizeof(uint16_t));
	}
	slot_finish(&slot);
	render_scene_destroy(scene);
	plan_destroy(plan);
	return linear;
}

static void office_counts_lie_within_min_and_max(void **state)
{
	(void)state;
	uint16_t *counts;
	free(render_adaptive(8, 40, 0.03f, true, &counts));
	int early = 0, full = 0;
	for (int i = 0; i < 32 * 32; i++) {
		if (counts[i] < 8 || counts[i] > 40 || (counts[i] % 4 != 0 && counts[i] != 40))
			fail_msg("pixel %d took %d subframes", i, counts[i]);
		early += counts[i] < 40, full += counts[i] == 40;
	}
	printf("%d pixels stopped early, %d took all 40\n", early, full);
	assert_true(early > 0 && full > 0);
	free(counts);
}

static float clip01(float v)
{
	return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;
}

static double rmse(const float *a, const float *b)
{
	double sum = 0;
	for (int i = 0; i < 3 * 32 * 32; i++) {
		double d = (double)clip01(a[i]) - (double)clip01(b[i]);
		sum += d * d;
	}
	return sqrt(sum / (3.0 * 32 * 32));
}

static double mean_count(const uint16_t *counts)
{
	double sum = 0;
	for (int i = 0; i < 32 * 32; i++)
		sum += counts[i];
	return sum / (32 * 32);
}

static void tighter_error_is_closer_to_the_converged_picture(void **state)
{
	(void)state;
	/* Fixed: the error is never looked at. Independent numbers, so the
	 * reference shares no sample with the adaptive runs. */
	float *reference = render_adaptive(512, 512, 0.0f, false, NULL);
	uint16_t *loose_counts, *tight_counts;
	float *loose = render_adaptive(4, 256, 0.04f, true, &loose_counts);
	float *tight = render_adaptive(4, 256, 0.01f, true, &tight_counts);
	double e_loose = rmse(loose, reference), e_tight = rmse(tight, reference);
	printf("error 0.04: %.1f subframes, RMSE %.5f; error 0.01: %.1f subframes, RMSE %.5f\n",
	       mean_count(loose_counts), e_loose, mean_count(tight_counts), e_tight);
	assert_true(mean_count(tight_counts) > mean_count(loose_counts));
	assert_true(e_tight < e_loose);
	free(reference), free(loose), free(tight), free(loose_counts), free(tight_counts);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(error_is_the_standard_error_of_the_clipped_mean),
		cmocka_unit_test(min_max_and_every_four_bound_the_stop),
		cmocka_unit_test(office_counts_lie_within_min_and_max),
		cmocka_unit_test(tighter_error_is_closer_to_the_converged_picture),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
