/* input_file.c: see input_file.h. */
#include "input_file.h"

#include <stddef.h>
#include <sys/stat.h>

const char *input_file_not_regular(const char *path)
{
	struct stat st;
	if (stat(path, &st) != 0 || S_ISREG(st.st_mode))
		return NULL;
	return S_ISDIR(st.st_mode) ? "a folder" : S_ISFIFO(st.st_mode) ? "a FIFO"
	       : S_ISSOCK(st.st_mode) ? "a socket" : "a device";
}
