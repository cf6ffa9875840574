/* import_noise.c: an LD_PRELOAD shim for test_import_noise.sh. Its
 * aiImportFile prints a line to standard error first, as assimp's own
 * diagnostics do (an ai_assert failure in some of its steps), then
 * imports as the real one does, so the test can see where an importer's
 * output goes without a file that happens to trip one of assimp's
 * asserts. */
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

struct aiScene;

const struct aiScene *aiImportFile(const char *path, unsigned int flags);

const struct aiScene *aiImportFile(const char *path, unsigned int flags)
{
	fprintf(stderr, "ai_assert failure in TriangulateProcess.cpp(238): from the test's shim\n");
	fflush(stderr);
	/* POSIX's way to a function from dlsym: copy the pointer's bytes. */
	const struct aiScene *(*real)(const char *, unsigned int) = NULL;
	void *found = dlsym(RTLD_NEXT, "aiImportFile");
	memcpy(&real, &found, sizeof real);
	return real ? real(path, flags) : NULL;
}
