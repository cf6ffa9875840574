/* sobol.h: Owen-scrambled Sobol samples (see sobol.c for why and how). */
#ifndef SDGC_RENDER_SOBOL_H
#define SDGC_RENDER_SOBOL_H

#include <stdint.h>

enum { RENDER_SOBOL_DIMENSIONS = 4 };

extern const uint32_t render_sobol_matrix[RENDER_SOBOL_DIMENSIONS][32];

/* Coordinate `dim` (< 4) of sample `index` of the group of dimensions
 * whose key is `group_key` (a well-mixed 64-bit hash: its low half
 * shuffles the index, its high half seeds the scrambles), in [0, 1):
 * any 2^k consecutive indices from a multiple of 2^k put one point in
 * every dyadic box of volume 2^-k. */
float render_sobol_sample(uint64_t group_key, uint32_t index, int dim);

/* Coordinates 0 and 1 of the same sample, for half the cost of two
 * calls: the best stratified pair of the group. */
void render_sobol_pair(uint64_t group_key, uint32_t index, float *u0, float *u1);

#endif
