/* sobol.c: low-discrepancy samples for the path tracer -- Owen-scrambled
 * Sobol points, padded, keyed by (pixel, subframe, dimension).
 *
 * Why: with independent random numbers, the subframes of a pixel can
 * clump (two jitters in one corner, two shadow samples on one side of
 * the lamp), and noise falls as 1/sqrt(subframes). A Sobol sequence
 * places its first 2^k points so that every dyadic box of area 2^-k
 * holds exactly one, so the subframes of a pixel cover the pixel, the
 * lamp and the hemisphere evenly, and the same noise needs fewer of them
 * (docs/design.md, decision 11; test_render_sobol measures how many).
 *
 * How (Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020):
 *   - the random numbers a path uses are grouped in at most 4 dimensions
 *     that belong together: the pixel jitter (2), a bounce (its two
 *     direction numbers, the lobe choice, Russian roulette), one light
 *     sample (2); path.c uses them for the jitter and the path's first
 *     vertex, where they pay;
 *   - each group uses the first 4 dimensions of Sobol's sequence, whose
 *     2D projections are the best stratified, with its own seed drawn
 *     from the pixel's key and the group's number;
 *   - the seed shuffles the subframe index (a nested uniform scramble of
 *     its bits), so the groups of one path are decorrelated -- this is
 *     the "padding" -- and the points of different pixels differ;
 *   - each coordinate is Owen-scrambled with a hash of the seed and its
 *     dimension: random, but still one point per dyadic box.
 * Everything is a pure function of (seed, index, dimension), like the
 * rest of sdgc's randomness (rng.h): no tables per pixel, nothing shared
 * between threads. The renderer asks for its pairs sixteen at a time
 * (render_sobol_pair16, at the end). */
#include "sobol.h"

#include <threads.h>

#include "lanes.h"

/* Generator matrices of Sobol's first 4 dimensions, as 32 direction
 * numbers each (bit 31 is the first binary digit). Dimension 0 is van der
 * Corput's; 1 to 3 come from the primitive polynomials x + 1, x^2 + x + 1
 * and x^3 + x + 1 with initial numbers m = {1}, {1, 3}, {1, 3, 1} (Joe
 * and Kuo's table) by Bratley and Fox's recurrence; test_render_sobol
 * recomputes them. */
const uint32_t render_sobol_matrix[RENDER_SOBOL_DIMENSIONS][32] = {
	{
		0x80000000, 0x40000000, 0x20000000, 0x10000000, 0x08000000, 0x04000000,
		0x02000000, 0x01000000, 0x00800000, 0x00400000, 0x00200000, 0x00100000,
		0x00080000, 0x00040000, 0x00020000, 0x00010000, 0x00008000, 0x00004000,
		0x00002000, 0x00001000, 0x00000800, 0x00000400, 0x00000200, 0x00000100,
		0x00000080, 0x00000040, 0x00000020, 0x00000010, 0x00000008, 0x00000004,
		0x00000002, 0x00000001,
	},
	{
		0x80000000, 0xc0000000, 0xa0000000, 0xf0000000, 0x88000000, 0xcc000000,
		0xaa000000, 0xff000000, 0x80800000, 0xc0c00000, 0xa0a00000, 0xf0f00000,
		0x88880000, 0xcccc0000, 0xaaaa0000, 0xffff0000, 0x80008000, 0xc000c000,
		0xa000a000, 0xf000f000, 0x88008800, 0xcc00cc00, 0xaa00aa00, 0xff00ff00,
		0x80808080, 0xc0c0c0c0, 0xa0a0a0a0, 0xf0f0f0f0, 0x88888888, 0xcccccccc,
		0xaaaaaaaa, 0xffffffff,
	},
	{
		0x80000000, 0xc0000000, 0x60000000, 0x90000000, 0xe8000000, 0x5c000000,
		0x8e000000, 0xc5000000, 0x68800000, 0x9cc00000, 0xee600000, 0x55900000,
		0x80680000, 0xc09c0000, 0x60ee0000, 0x90550000, 0xe8808000, 0x5cc0c000,
		0x8e606000, 0xc5909000, 0x6868e800, 0x9c9c5c00, 0xeeee8e00, 0x5555c500,
		0x8000e880, 0xc0005cc0, 0x60008e60, 0x9000c590, 0xe8006868, 0x5c009c9c,
		0x8e00eeee, 0xc5005555,
	},
	{
		0x80000000, 0xc0000000, 0x20000000, 0x50000000, 0xf8000000, 0x74000000,
		0xa2000000, 0x93000000, 0xd8800000, 0x25400000, 0x59e00000, 0xe6d00000,
		0x78080000, 0xb40c0000, 0x82020000, 0xc3050000, 0x208f8000, 0x51474000,
		0xfbea2000, 0x75d93000, 0xa0858800, 0x914e5400, 0xdbe79e00, 0x25db6d00,
		0x58800080, 0xe54000c0, 0x79e00020, 0xb6d00050, 0x800800f8, 0xc00c0074,
		0x200200a2, 0x50050093,
	},
};

/* A Sobol point is the XOR of the direction numbers of its index's set
 * bits. The shuffled indices have all 32 bits in play, so a loop over
 * them costs a branch per bit; instead each byte looks up the XOR of its
 * 8 direction numbers, made once per process: four loads per coordinate.
 * The tables work in bit-reversed order at both ends -- they take the
 * index reversed and give the point reversed -- because that is the
 * order the Owen scrambles below work in, which saves two reversals per
 * coordinate. */
static uint32_t sobol_by_byte[RENDER_SOBOL_DIMENSIONS][4][256];
static once_flag sobol_tables_made = ONCE_FLAG_INIT;

static uint32_t reverse_bits(uint32_t x);

static void make_sobol_tables(void)
{
	for (int d = 0; d < RENDER_SOBOL_DIMENSIONS; d++)
		for (int byte = 0; byte < 4; byte++)
			for (uint32_t value = 0; value < 256; value++) {
				/* Bit b of the reversed index is bit 31 - b of the index. */
				uint32_t x = 0;
				for (int bit = 0; bit < 8; bit++)
					if (value >> bit & 1u)
						x ^= render_sobol_matrix[d][31 - (8 * byte + bit)];
				sobol_by_byte[d][byte][value] = reverse_bits(x);
			}
}

/* reverse(Sobol point of index reverse(r)), dimension dim. */
static uint32_t sobol_reversed(uint32_t r, int dim)
{
	uint32_t(*t)[256] = sobol_by_byte[dim];
	return t[0][r & 0xffu] ^ t[1][r >> 8 & 0xffu] ^ t[2][r >> 16 & 0xffu] ^ t[3][r >> 24];
}

static uint32_t reverse_bits(uint32_t x)
{
	x = __builtin_bswap32(x);
	x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
	x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
	x = ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
	return x;
}

/* Burley's hash-based Owen scramble: on bit-reversed input, each bit is
 * flipped by a hash of the bits below it (the higher digits of x), which
 * is what an Owen scramble's tree of random flips does. */
static uint32_t laine_karras(uint32_t x, uint32_t seed)
{
	x += seed;
	x ^= x * 0x6c50b47cu;
	x ^= x * 0xb82f1e52u;
	x ^= x * 0xc7afe638u;
	x ^= x * 0x8d22f6e6u;
	return x;
}

/* A 32-bit mixer (Chris Wellons' "lowbias32"): the per-dimension seeds
 * of one group from its key, cheaply. */
static uint32_t mix32(uint32_t x)
{
	x ^= x >> 16;
	x *= 0x7feb352du;
	x ^= x >> 15;
	x *= 0x846ca68bu;
	x ^= x >> 16;
	return x;
}

void render_sobol_seeds(uint64_t group_key, struct render_sobol_seeds *out)
{
	call_once(&sobol_tables_made, make_sobol_tables);
	out->shuffle = (uint32_t)group_key;
	for (int d = 0; d < RENDER_SOBOL_DIMENSIONS; d++)
		out->scramble[d] = mix32((uint32_t)(group_key >> 32) ^ (0x9e3779b9u * (uint32_t)(d + 1)));
}

/* Coordinate dim of the point whose shuffled index, bit-reversed, is r:
 * the scramble is laine_karras on the reversed point, reversed back. */
static float coordinate(const struct render_sobol_seeds *seeds, uint32_t r, int dim)
{
	uint32_t x = reverse_bits(laine_karras(sobol_reversed(r, dim), seeds->scramble[dim]));
	return (float)(x >> 8) * 0x1p-24f;
}

/* The index shuffle, left in reversed order for sobol_reversed. */
static uint32_t shuffled_reversed(const struct render_sobol_seeds *seeds, uint32_t index)
{
	return laine_karras(reverse_bits(index), seeds->shuffle);
}

float render_sobol_sample(const struct render_sobol_seeds *seeds, uint32_t index, int dim)
{
	return coordinate(seeds, shuffled_reversed(seeds, index), dim);
}

void render_sobol_pair(const struct render_sobol_seeds *seeds, uint32_t index, float *u0, float *u1)
{
	uint32_t r = shuffled_reversed(seeds, index);
	*u0 = coordinate(seeds, r, 0);
	*u1 = coordinate(seeds, r, 1);
}

/* ---- Sixteen at once -------------------------------------------------------
 *
 * A pair is a chain of dependent multiplies and table lookups, some 30 ns
 * on its own, and a path needs three at its first vertex (jitter, bounce,
 * lamp). Sixteen chains side by side in loops over the lanes overlap, and
 * with AVX2 the lanes' multiplies, byte swaps and table lookups (gathers)
 * are vector instructions, eight lanes each. Only integer operations and
 * one exact conversion are involved, so every instruction set gives the
 * same bits (test_render_sobol checks them against render_sobol_pair).
 * The baseline x86-64 build has no 32-bit vector multiply and no gather,
 * so the AVX2 version is compiled beside it and chosen at run time. */
LANES_LOOP void pairs16(const struct render_sobol_seeds *const seeds[16], const uint32_t index[16],
			float u0[16], float u1[16])
{
	uint32_t shuffle[16], scramble0[16], scramble1[16], r[16];
	for (int k = 0; k < 16; k++) {
		shuffle[k] = seeds[k]->shuffle;
		scramble0[k] = seeds[k]->scramble[0], scramble1[k] = seeds[k]->scramble[1];
	}
	for (int k = 0; k < 16; k++)
		r[k] = laine_karras(reverse_bits(index[k]), shuffle[k]);
	for (int k = 0; k < 16; k++) {
		uint32_t x0 = reverse_bits(laine_karras(sobol_reversed(r[k], 0), scramble0[k]));
		uint32_t x1 = reverse_bits(laine_karras(sobol_reversed(r[k], 1), scramble1[k]));
		u0[k] = (float)(x0 >> 8) * 0x1p-24f;
		u1[k] = (float)(x1 >> 8) * 0x1p-24f;
	}
}

LANES_WIDE("avx2") static void pairs16_avx2(const struct render_sobol_seeds *const seeds[16],
					    const uint32_t index[16], float u0[16], float u1[16])
{
	pairs16(seeds, index, u0, u1);
}

void render_sobol_pair16(const struct render_sobol_seeds *const seeds[16], const uint32_t index[16],
			 float u0[16], float u1[16])
{
	LANES_PICK("avx2", pairs16_avx2, pairs16)(seeds, index, u0, u1);
}
