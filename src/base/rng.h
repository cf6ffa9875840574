/* rng.h: counter-based random numbers.
 *
 * The one idea of this file: a random number is a *function of where it is
 * used*, not the next value of a generator advanced in sequence. Every value
 * sdgc draws is
 *
 *     rng_u32(key, counter)   with   key = rng_key(seed, frame, stream)
 *
 * where `stream` names the use (a hash of the scene path "camera.position",
 * or a pixel and subframe for the path tracer) and `counter` numbers the
 * values within that use. Nothing is shared between threads and nothing is
 * advanced, so frame 7123 has the same values whether it is rendered alone,
 * in a run of 10 000, on 1 thread or 64, or by shard 3 of 8 elsewhere.
 *
 * The mixing function is the 64-bit finaliser of SplitMix64 (Steele, Lea and
 * Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014),
 * applied twice over the key and counter. It passes BigCrush as a counter
 * generator; its cost is a few multiplies per number. */
#ifndef SDGC_RNG_H
#define SDGC_RNG_H

#include <stdint.h>

static inline uint64_t rng_mix64(uint64_t z)
{
	z += 0x9e3779b97f4a7c15ull;
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

/* A key names one stream of one frame of one seeded run. */
static inline uint64_t rng_key(uint64_t seed, uint64_t frame, uint64_t stream)
{
	return rng_mix64(rng_mix64(rng_mix64(seed) ^ frame) ^ stream);
}

/* Derive a sub-stream (an instance of a group, a pixel of the image). */
static inline uint64_t rng_subkey(uint64_t key, uint64_t sub)
{
	return rng_mix64(key ^ rng_mix64(sub));
}

/* rng_u32 with the counter's half of the work done beforehand:
 * rng_u32(key, c) == rng_u32_mixed(key, rng_mix64(c)). The path tracer
 * draws the same few counters for every pixel, so it hashes each once
 * per wave of paths rather than once per number. */
static inline uint32_t rng_u32_mixed(uint64_t key, uint64_t mixed_counter)
{
	return (uint32_t)(rng_mix64(key + mixed_counter) >> 32);
}

static inline uint32_t rng_u32(uint64_t key, uint32_t counter)
{
	return rng_u32_mixed(key, rng_mix64(counter));
}

/* Uniform in [0, 1): the top 24 bits, so every value is exactly a float. */
static inline float rng_float_mixed(uint64_t key, uint64_t mixed_counter)
{
	return (float)(rng_u32_mixed(key, mixed_counter) >> 8) * 0x1p-24f;
}

static inline float rng_float(uint64_t key, uint32_t counter)
{
	return rng_float_mixed(key, rng_mix64(counter));
}

/* FNV-1a of a string: how a scene path such as "camera.position" becomes a
 * stream number. Streams keyed by name, not by declaration order, mean that
 * adding a distribution to a scene leaves every other value unchanged. */
static inline uint64_t rng_stream_of(const char *name)
{
	uint64_t h = 0xcbf29ce484222325ull;
	for (; *name; name++)
		h = (h ^ (unsigned char)*name) * 0x100000001b3ull;
	return h;
}

#endif
