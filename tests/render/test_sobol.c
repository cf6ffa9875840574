/* test_sobol.c: the path tracer's low-discrepancy samples
 * (src/render/sobol.c), and what they are for.
 *
 *   - The generator matrices are Sobol's: recomputed here from the
 *     polynomials and initial numbers by Bratley and Fox's recurrence.
 *   - Every group of 2^k consecutive samples from a multiple of 2^k puts
 *     exactly one point of dimensions (0, 1) in every elementary interval
 *     of area 2^-k (a (0, k, 2)-net), whatever the group's key: the
 *     scrambles keep the stratification.
 *   - Each dimension alone is uniform: 100 000 samples over 64 bins.
 *   - Less noise: at 32x32 with 25 subframes, three office frames are
 *     together at least 25% closer (RMSE) to their 4 096-subframe
 *     references than with independent samples (issue 8), and each frame
 *     at least 20%. The gain is largest for what the first samples decide
 *     (pixel edges, the lamp's soft shadows: 57% with direct light only)
 *     and smallest for the multi-bounce light off the bright ceiling patch
 *     above the lamp, a high-dimensional integral where no point set does
 *     much better than chance; so the three frames range over 24-29%. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "diag.h"
#include "dsl.h"
#include "office_fixture.h"
#include "render.h"
#include "render_knobs.h"
#include "sobol.h"
#include "rng.h"
#include "sample.h"
#include "slot.h"

static void matrices_follow_the_recurrence(void **state)
{
	(void)state;
	/* Degree s, coefficients a (without the leading and trailing 1), m. */
	static const struct { int s; unsigned a; unsigned m[3]; } polys[3] = {
		{1, 0, {1}}, {2, 1, {1, 3}}, {3, 1, {1, 3, 1}},
	};
	for (int i = 0; i < 32; i++)
		assert_int_equal(render_sobol_matrix[0][i], 1u << (31 - i));
	for (int d = 1; d < RENDER_SOBOL_DIMENSIONS; d++) {
		uint32_t v[32];
		int s = polys[d - 1].s;
		for (int i = 0; i < s; i++)
			v[i] = polys[d - 1].m[i] << (31 - i);
		for (int i = s; i < 32; i++) {
			uint32_t x = v[i - s] ^ (v[i - s] >> s);
			for (int k = 1; k < s; k++)
				if (polys[d - 1].a >> (s - 1 - k) & 1u)
					x ^= v[i - k];
			v[i] = x;
		}
		for (int i = 0; i < 32; i++)
			assert_int_equal(render_sobol_matrix[d][i], v[i]);
	}
}

static float sample_of(uint64_t key, uint32_t index, int dim)
{
	struct render_sobol_seeds seeds;
	render_sobol_seeds(key, &seeds);
	return render_sobol_sample(&seeds, index, dim);
}

/* For 2^k points: every split of k into 2^a columns by 2^(k-a) rows has
 * one point per cell. */
static void assert_net(uint64_t key, uint32_t first, int k)
{
	uint32_t n = 1u << k;
	for (int a = 0; a <= k; a++) {
		uint32_t cols = 1u << a, rows = 1u << (k - a);
		unsigned char seen[1 << 10] = {0};
		for (uint32_t i = first; i < first + n; i++) {
			uint32_t cx = (uint32_t)(sample_of(key, i, 0) * (float)cols);
			uint32_t cy = (uint32_t)(sample_of(key, i, 1) * (float)rows);
			uint32_t cell = cy * cols + cx;
			if (seen[cell])
				fail_msg("key %016llx, points %u..%u: two in cell (%u, %u) of %ux%u",
					 (unsigned long long)key, first, first + n - 1, cx, cy, cols, rows);
			seen[cell] = 1;
		}
	}
}

static void scrambled_points_stay_nets(void **state)
{
	(void)state;
	for (uint64_t g = 0; g < 50; g++) {
		uint64_t key = rng_mix64(g);
		for (int k = 1; k <= 10; k++)
			assert_net(key, 0, k);
		assert_net(key, 64, 6);
		assert_net(key, 1024, 8);
	}
}

static void each_dimension_is_uniform(void **state)
{
	(void)state;
	enum { N = 100000, BINS = 64 };
	for (int d = 0; d < RENDER_SOBOL_DIMENSIONS; d++) {
		int bins[BINS] = {0};
		/* One sample per key, many keys: the spread across pixels. */
		for (uint32_t i = 0; i < N; i++) {
			float x = sample_of(rng_mix64(i + 12345u), i % 25u, d);
			assert_true(x >= 0.0f && x < 1.0f);
			bins[(int)(x * BINS)]++;
		}
		double chi2 = 0.0, expected = (double)N / BINS;
		for (int b = 0; b < BINS; b++)
			chi2 += (bins[b] - expected) * (bins[b] - expected) / expected;
		/* 63 degrees of freedom: p = 1e-4 at about 112. */
		if (chi2 > 112.0)
			fail_msg("dimension %d: chi-square %.1f over 64 bins", d, chi2);
	}
}

/* ---- Less noise ------------------------------------------------------------ */

static float *render_linear(struct plan *plan, struct render_scene *scene, int subframes,
			    bool sobol, int frame)
{
	plan->render.subframes = subframes;
	struct slot slot;
	assert_true(slot_init(&slot, plan));
	sample_frame(plan, 1, frame, &slot.frame);
	render_scene_use_sobol(scene, sobol);
	char err[256];
	assert_true(render_slot(scene, plan, &slot, err, sizeof err));
	size_t n = 3 * (size_t)plan->render.width * (size_t)plan->render.height;
	float *out = malloc(n * sizeof(float));
	assert_non_null(out);
	memcpy(out, slot.rgb_linear, n * sizeof(float));
	slot_finish(&slot);
	return out;
}

/* Sixteen pairs at once are the very pairs one at a time, bit for bit:
 * many pixels' seeds (each lane its own), the subframes of a long run. */
static void sixteen_at_once_are_the_same_bits(void **state)
{
	(void)state;
	enum { SEEDS = 64 };
	struct render_sobol_seeds seeds[SEEDS];
	for (int i = 0; i < SEEDS; i++)
		render_sobol_seeds(0x9e3779b97f4a7c15ull * (uint64_t)(i + 1) ^ 0xd1b54a32d192ed03ull, &seeds[i]);
	for (uint32_t first = 0; first < 4096; first += 7) {
		const struct render_sobol_seeds *lanes[16];
		uint32_t index[16];
		for (int k = 0; k < 16; k++) {
			lanes[k] = &seeds[(first + 5 * (uint32_t)k) % SEEDS];
			index[k] = first * 13 + (uint32_t)k * 1009u;
		}
		float u0[16], u1[16];
		render_sobol_pair16(lanes, index, u0, u1);
		for (int k = 0; k < 16; k++) {
			float v0, v1;
			render_sobol_pair(lanes[k], index[k], &v0, &v1);
			if (memcmp(&u0[k], &v0, sizeof v0) != 0 || memcmp(&u1[k], &v1, sizeof v1) != 0)
				fail_msg("index %u, lane %d: (%.9g, %.9g) at once, (%.9g, %.9g) alone", index[k], k,
					 (double)u0[k], (double)u1[k], (double)v0, (double)v1);
		}
	}
}

static double rmse(const float *a, const float *b, size_t n)
{
	double sum = 0.0;
	for (size_t i = 0; i < n; i++)
		sum += ((double)a[i] - b[i]) * ((double)a[i] - b[i]);
	return sqrt(sum / (double)n);
}

static void sobol_lowers_the_noise(void **state)
{
	(void)state;
	struct plan *plan = office_plan(32, 32, 0);
	char err[256];
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	size_t n = 3 * 32 * 32;
	double sum_independent = 0.0, sum_sobol = 0.0;
	for (int frame = 0; frame < 3; frame++) {
		/* The reference from independent samples, so that it shares no
		 * points with the Sobol image it judges. */
		float *reference = render_linear(plan, scene, 4096, false, frame);
		float *independent = render_linear(plan, scene, 25, false, frame);
		float *sobol = render_linear(plan, scene, 25, true, frame);
		double e_independent = rmse(independent, reference, n), e_sobol = rmse(sobol, reference, n);
		printf("frame %d: RMSE %.5f independent, %.5f Sobol (%.0f%% lower)\n", frame, e_independent,
		       e_sobol, 100.0 * (1.0 - e_sobol / e_independent));
		if (!(e_sobol <= 0.80 * e_independent))
			fail_msg("frame %d: Sobol's RMSE %.5f is not 20%% below %.5f", frame, e_sobol,
				 e_independent);
		sum_independent += e_independent * e_independent, sum_sobol += e_sobol * e_sobol;
		free(reference), free(independent), free(sobol);
	}
	double together = sqrt(sum_sobol / sum_independent);
	printf("three frames: Sobol's RMSE %.0f%% lower\n", 100.0 * (1.0 - together));
	if (!(together <= 0.75))
		fail_msg("three frames: Sobol's RMSE is only %.0f%% lower", 100.0 * (1.0 - together));
	render_scene_destroy(scene);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(matrices_follow_the_recurrence),
		cmocka_unit_test(scrambled_points_stay_nets),
		cmocka_unit_test(each_dimension_is_uniform),
		cmocka_unit_test(sixteen_at_once_are_the_same_bits),
		cmocka_unit_test(sobol_lowers_the_noise),
	};
	return cmocka_run_group_tests_name("render_sobol", tests, NULL, NULL);
}
