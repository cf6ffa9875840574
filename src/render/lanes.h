/* lanes.h: a loop over sixteen lanes, compiled twice, chosen at run time.
 *
 * Some of a wave's work is done for sixteen paths at once (Sobol points,
 * hashed numbers, a sphere lamp's samples, Lambertian bounces): a loop
 * over the lanes whose body is the one-lane formula, which the compiler
 * turns into vector instructions. Each such loop is also worth compiling
 * for a wider instruction set than the baseline x86-64's, where the CPU
 * has it. The pattern, once for every such loop:
 *
 *     LANES_WIDE("avx2") static void f_avx2(ARGS) { f(ARGS); }
 *     ... LANES_PICK("avx2", f_avx2, f)(ARGS);
 *
 * f is the always_inline loop; f_avx2 is the same source compiled with
 * the target's instructions; LANES_PICK calls the copy the CPU runs.
 * Floating-point contraction stays off in strict C17, and no libm call is
 * made in a loop, so both copies give the same bits (docs/design.md,
 * decision 10); the tests compare the lanes with the one-lane functions.
 * Elsewhere than x86-64 the wide copy is compiled but never called. */
#ifndef SDGC_RENDER_LANES_H
#define SDGC_RENDER_LANES_H

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LANES_WIDE(isa) __attribute__((target(isa)))
#define LANES_PICK(feature, wide, base) (__builtin_cpu_supports(feature) ? (wide) : (base))
#else
#define LANES_WIDE(isa) __attribute__((unused))
#define LANES_PICK(feature, wide, base) (base)
#endif

/* The loop itself: inlined into both copies. */
#define LANES_LOOP static inline __attribute__((always_inline))

#endif
