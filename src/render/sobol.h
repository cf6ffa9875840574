/* sobol.h: Owen-scrambled Sobol samples (see sobol.c for why and how). */
#ifndef SDGC_RENDER_SOBOL_H
#define SDGC_RENDER_SOBOL_H

#include <stdint.h>

enum { RENDER_SOBOL_DIMENSIONS = 4 };

extern const uint32_t render_sobol_matrix[RENDER_SOBOL_DIMENSIONS][32];

/* The seeds of one group of dimensions, from its key (a well-mixed
 * 64-bit hash): one shuffles the index, one scrambles each dimension.
 * They depend on the pixel and the group, not on the subframe, so the
 * renderer makes them once per pixel. */
struct render_sobol_seeds {
	uint32_t shuffle;
	uint32_t scramble[RENDER_SOBOL_DIMENSIONS];
};
void render_sobol_seeds(uint64_t group_key, struct render_sobol_seeds *out);

/* Coordinate `dim` (< 4) of sample `index` of a group, in [0, 1): any
 * 2^k consecutive indices from a multiple of 2^k put one point in every
 * dyadic box of volume 2^-k. */
float render_sobol_sample(const struct render_sobol_seeds *seeds, uint32_t index, int dim);

/* Coordinates 0 and 1 of the same sample, the best stratified pair, for
 * less than the cost of two calls. */
void render_sobol_pair(const struct render_sobol_seeds *seeds, uint32_t index, float *u0, float *u1);

/* render_sobol_pair for sixteen samples at once, each of its own group
 * (seeds[k]) and index: the very same numbers as sixteen calls, in
 * loops over the lanes that the compiler turns into vector instructions
 * (AVX2 where the CPU has it: see sobol.c). */
void render_sobol_pair16(const struct render_sobol_seeds *const seeds[16], const uint32_t index[16],
			 float u0[16], float u1[16]);

#endif
