/* diag.h: one location type and one formatter for every error sdgc prints.
 *
 * A diagnostic is built whole (file:line:col: error: message, then the
 * source line and a caret under the column) and handed to a sink, so tests
 * can assert the exact text and threads never interleave half-lines. The
 * default sink writes to stderr. Lines and columns are 1-based; 0 means
 * "unknown" and is left out of the message. */
#ifndef SDGC_DIAG_H
#define SDGC_DIAG_H

#include <stdarg.h>

struct diag_loc {
	const char *file;
	int line, col;
};

enum diag_level { DIAG_ERROR, DIAG_WARNING, DIAG_NOTE };

/* Receives one complete, newline-terminated diagnostic. */
typedef void (*diag_sink_fn)(void *userdata, enum diag_level level, const char *text);

struct diag_held; /* a diagnostic kept back while the diag is held */

struct diag {
	diag_sink_fn sink;
	void *userdata;
	const char *source;      /* the file's text, for the quoted line; may be NULL */
	int error_count;
	int max_errors;          /* after this many, further errors are counted only */
	struct diag_held *held;  /* while held (diag_hold): kept, in report order */
	int held_count, held_cap;
	int holds;               /* diag_hold calls not yet released */
};

/* A diag that prints to stderr and stops reporting after 20 errors. */
void diag_init_stderr(struct diag *diag);

/* Format and emit one diagnostic. */
void diag_report(struct diag *diag, enum diag_level level, struct diag_loc loc,
		 const char *fmt, ...) __attribute__((format(printf, 4, 5)));
void diag_vreport(struct diag *diag, enum diag_level level, struct diag_loc loc,
		  const char *fmt, va_list args);

#define diag_error(d, loc, ...) diag_report((d), DIAG_ERROR, (loc), __VA_ARGS__)

/* Keep diagnostics back until diag_release, which hands them to the sink
 * in line order (messages without a line first, then by line and column,
 * ties in report order), the first max_errors errors of that order. A
 * checker that looks at a scene section by section finds its errors out
 * of order; a reader fixes them top to bottom. Holds nest; the outermost
 * release sends. */
void diag_hold(struct diag *diag);
void diag_release(struct diag *diag);

#endif
