/* cli.h: what every program of the suite (sdgc and the companion tools)
 * says the same way: its exit statuses, --version, --help, a usage error,
 * and a count with its noun ("1 frame", "2 frames").
 *
 * One table of exit statuses serves them all, so a script or a job
 * scheduler reads any program's status alike; the values are sysexits(3)'s
 * where one fits, and each man page's EXIT STATUS lists those its program
 * uses. Only main exits: these functions print and return the status. */
#ifndef SDGC_BASE_CLI_H
#define SDGC_BASE_CLI_H

#include <getopt.h>
#include <stdint.h>

enum cli_exit {
	CLI_OK = 0,          /* the work is done, and complete               */
	CLI_FAILED = 1,      /* an internal failure: out of memory, Embree,
	                        an encoder                                    */
	CLI_USAGE = 2,       /* a bad command line                           */
	CLI_DATAERR = 65,    /* EX_DATAERR: an input is there but wrong      */
	CLI_NOINPUT = 66,    /* EX_NOINPUT: an input is missing or unreadable */
	CLI_CANTCREAT = 73,  /* EX_CANTCREAT: the folder holds another dataset */
	CLI_IOERR = 74,      /* EX_IOERR: an output could not be written     */
	CLI_INCOMPLETE = 75, /* EX_TEMPFAIL: part of the work is not there yet
	                        (frames missing); the commands that make it
	                        are printed, and running them, then this
	                        again, succeeds                               */
	CLI_SIGNAL = 128,    /* + the signal that stopped the run: 130 SIGINT,
	                        141 SIGPIPE (standard output closed), 143
	                        SIGTERM                                       */
};

/* --version has no short letter in any program: -v and -V mean other
 * things in other tools' worlds, and a version is asked for by name. */
enum { CLI_OPT_VERSION = 0x4000 };
#define CLI_VERSION_OPTION {"version", no_argument, NULL, CLI_OPT_VERSION}

/* "PROGRAM VERSION\n" on standard output. CLI_OK, or CLI_IOERR when
 * standard output cannot take it. */
int cli_print_version(const char *program);

/* The help text on standard output; the same statuses. */
int cli_print_help(const char *text);

/* "PROGRAM: MESSAGE\nTry 'PROGRAM --help' for more information.\n" on
 * standard error, built whole and written once; returns CLI_USAGE. */
int cli_usage_error(const char *program, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The noun for a count: `one` for 1, else `many` (0 frames, 2 frames).
 * Both forms are given, so "class"/"classes" needs no rule. */
const char *cli_plural(int64_t count, const char *one, const char *many);

#endif
