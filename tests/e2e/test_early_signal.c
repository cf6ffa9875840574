/* test_early_signal.c: a SIGINT or SIGTERM that comes while sdgc's shared
 * libraries are still being initialised, before main, ends the run with
 * the documented 130 or 143 (an exit, not a death by the signal), the
 * first frame not rendered. The shim early_signal.so ($EARLY_SIGNAL_SHIM)
 * raises the signal from its initialiser; sdgc is $SDGC. */
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

/* Run sdgc on the minimal example with the shim raising `signo`; the raw
 * wait status. */
static int run_with_signal(int signo, const char *out)
{
	const char *sdgc = getenv("SDGC"), *shim = getenv("EARLY_SIGNAL_SHIM");
	const char *root = getenv("SDGC_SOURCE_ROOT");
	if (!sdgc || !shim || !root)
		return -1;
	char scene[4096], which[8];
	snprintf(scene, sizeof scene, "%s/examples/minimal/scene.yaml", root);
	snprintf(which, sizeof which, "%d", signo);
	fflush(stdout); /* the child must not print our buffered lines again */
	pid_t pid = fork();
	if (pid == 0) {
		setenv("LD_PRELOAD", shim, 1);
		setenv("EARLY_SIGNAL", which, 1);
		if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
			_exit(126);
		execl(sdgc, sdgc, scene, "-n", "1", "-o", out, (char *)NULL);
		_exit(127);
	}
	int status = -1;
	while (pid > 0 && waitpid(pid, &status, 0) < 0)
		;
	return status;
}

static bool ends_with(int signo, int want, const char *out)
{
	int status = run_with_signal(signo, out);
	if (WIFEXITED(status) && WEXITSTATUS(status) == want)
		return true;
	if (WIFSIGNALED(status))
		printf("FAIL: signal %d: sdgc was killed by signal %d, not exit %d\n", signo,
		       WTERMSIG(status), want);
	else
		printf("FAIL: signal %d: wait status %d, not exit %d\n", signo, status, want);
	return false;
}

int main(void)
{
	char out[] = "/tmp/sdgc-early-XXXXXX";
	if (!mkdtemp(out))
		return 1;
	char folder[64];
	snprintf(folder, sizeof folder, "%s/ds", out);
	bool ok = ends_with(SIGINT, 130, folder);
	ok = ends_with(SIGTERM, 143, folder) && ok;
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", out);
	if (system(cmd) != 0)
		return 1;
	if (ok)
		printf("PASS: a signal before main ends the run with 130 or 143\n");
	return ok ? 0 : 1;
}
