/* slow_listing.c: an LD_PRELOAD shim for test_shard_race.sh. The first
 * fdopendir of the process -- sdgc's look for the manifests already in
 * its output folder -- creates the file $SLOW_LISTING_MARK, then waits
 * until $SLOW_LISTING_UNTIL exists (at most a minute) before listing. So
 * the test can let another shard start, and write its dataset.json and
 * its manifest, exactly while this one is preparing the same folder. */
#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

DIR *fdopendir(int fd)
{
	static bool done;
	const char *mark = getenv("SLOW_LISTING_MARK"), *until = getenv("SLOW_LISTING_UNTIL");
	if (!done && mark && until) {
		done = true;
		int m = open(mark, O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
		if (m >= 0)
			close(m);
		const struct timespec step = {0, 10 * 1000 * 1000};
		for (int i = 0; i < 6000 && access(until, F_OK) != 0; i++)
			nanosleep(&step, NULL);
	}
	/* POSIX's way to a function from dlsym: copy the pointer's bytes. */
	DIR *(*real)(int) = NULL;
	void *found = dlsym(RTLD_NEXT, "fdopendir");
	memcpy(&real, &found, sizeof real);
	return real ? real(fd) : NULL;
}
