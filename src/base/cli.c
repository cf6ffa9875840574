/* cli.c: the suite's shared command-line voice (see cli.h). */
#include "cli.h"

#include <stdarg.h>
#include <stdio.h>

int cli_print_version(const char *program)
{
	printf("%s %s\n", program, SDGC_VERSION);
	return fflush(stdout) == 0 ? CLI_OK : CLI_IOERR;
}

int cli_print_help(const char *text)
{
	fputs(text, stdout);
	return fflush(stdout) == 0 ? CLI_OK : CLI_IOERR;
}

int cli_usage_error(const char *program, const char *fmt, ...)
{
	char message[1024];
	va_list args;
	va_start(args, fmt);
	vsnprintf(message, sizeof message, fmt, args);
	va_end(args);
	fprintf(stderr, "%s: %s\nTry '%s --help' for more information.\n", program, message, program);
	return CLI_USAGE;
}

const char *cli_plural(int64_t count, const char *one, const char *many)
{
	return count == 1 ? one : many;
}
