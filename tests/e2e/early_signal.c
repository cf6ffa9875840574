/* early_signal.c: an LD_PRELOAD shim for test_early_signal. Its
 * initialiser raises $EARLY_SIGNAL (2 for SIGINT, 15 for SIGTERM) while
 * the shared libraries are being initialised, the half second before
 * sdgc's main in which a user's Ctrl-C most often lands. */
#include <signal.h>
#include <stdlib.h>

__attribute__((constructor)) static void raise_early(void)
{
	const char *which = getenv("EARLY_SIGNAL");
	if (which)
		raise(atoi(which));
}
