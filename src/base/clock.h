/* clock.h: the one clock every stage times itself with.
 *
 * CLOCK_MONOTONIC, in seconds as a double: it never jumps with the wall
 * clock, and a double holds its nanoseconds exactly for over a hundred
 * days of uptime. Inline, so a timed loop pays for the system call only. */
#ifndef SDGC_CLOCK_H
#define SDGC_CLOCK_H

#include <time.h>

static inline double clock_seconds(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
