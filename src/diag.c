/* diag.c: see diag.h. The message is assembled in one buffer, with the
 * quoted source line and a caret, before it reaches the sink. */
#include "diag.h"

#include <stdio.h>
#include <string.h>

static void stderr_sink(void *userdata, enum diag_level level, const char *text)
{
	(void)userdata;
	(void)level;
	fputs(text, stderr);
}

void diag_init_stderr(struct diag *diag)
{
	*diag = (struct diag){.sink = stderr_sink, .max_errors = 20};
}

static const char *level_word(enum diag_level level)
{
	switch (level) {
	case DIAG_ERROR: return "error";
	case DIAG_WARNING: return "warning";
	case DIAG_NOTE: return "note";
	}
	return "error";
}

/* Append line `line` of `source` and a caret under column `col`. */
static size_t quote_source(char *buf, size_t cap, const char *source, int line, int col)
{
	const char *p = source;
	for (int n = 1; n < line && p; n++) {
		p = strchr(p, '\n');
		if (p)
			p++;
	}
	if (!p || !*p)
		return 0;
	size_t len = strcspn(p, "\n");
	int caret = col > 0 ? col - 1 : 0;
	int written = snprintf(buf, cap, "    %.*s\n    %*s^\n", (int)len, p, caret, "");
	return written > 0 ? (size_t)written : 0;
}

void diag_vreport(struct diag *diag, enum diag_level level, struct diag_loc loc,
		  const char *fmt, va_list args)
{
	if (level == DIAG_ERROR && diag->error_count++ >= diag->max_errors && diag->max_errors > 0)
		return;
	char buf[2048];
	size_t n = 0;
	if (loc.file && loc.line > 0)
		n = (size_t)snprintf(buf, sizeof buf, "%s:%d:%d: ", loc.file, loc.line, loc.col);
	else if (loc.file)
		n = (size_t)snprintf(buf, sizeof buf, "%s: ", loc.file);
	n += (size_t)snprintf(buf + n, sizeof buf - n, "%s: ", level_word(level));
	if (n < sizeof buf)
		n += (size_t)vsnprintf(buf + n, sizeof buf - n, fmt, args);
	if (n < sizeof buf - 1)
		buf[n++] = '\n', buf[n] = '\0';
	if (diag->source && loc.line > 0 && n < sizeof buf)
		n += quote_source(buf + n, sizeof buf - n, diag->source, loc.line, loc.col);
	if (n >= sizeof buf)
		strcpy(buf + sizeof buf - 5, "...\n");
	diag->sink(diag->userdata, level, buf);
}

void diag_report(struct diag *diag, enum diag_level level, struct diag_loc loc,
		 const char *fmt, ...)
{
	va_list args;
	va_start(args, fmt);
	diag_vreport(diag, level, loc, fmt, args);
	va_end(args);
}
