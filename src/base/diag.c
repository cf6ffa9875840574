/* diag.c: see diag.h. The message is assembled in one buffer, with the
 * quoted source line and a caret, before it reaches the sink. */
#include "diag.h"

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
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

/* The length of the UTF-8 sequence at p (at most `left` bytes), or 0 when
 * it is not one: a stray continuation byte, a bad lead, a cut sequence. */
static size_t utf8_length(const unsigned char *p, size_t left)
{
	size_t n = *p >= 0xf0 && *p <= 0xf4 ? 4 : *p >= 0xe0 ? 3 : *p >= 0xc2 && *p < 0xe0 ? 2 : 0;
	if (n == 0 || n > left)
		return 0;
	for (size_t i = 1; i < n; i++)
		if ((p[i] & 0xc0) != 0x80)
			return 0;
	return n;
}

/* Append line `line` of `source` and a caret under column `col`. The line
 * is the user's file, so what a terminal should not be sent (control
 * characters, bytes that are not UTF-8) is shown as '?', one column each,
 * which keeps the caret under its place. */
static size_t quote_source(char *buf, size_t cap, const char *source, int line, int col)
{
	const char *p = source;
	for (int n = 1; n < line && p; n++) {
		p = strchr(p, '\n');
		if (p)
			p++;
	}
	if (!p || !*p || cap < 8)
		return 0;
	size_t len = strcspn(p, "\n"), n = 0;
	const unsigned char *u = (const unsigned char *)p;
	n += (size_t)snprintf(buf, cap, "    ");
	for (size_t i = 0; i < len && n + 5 < cap;) {
		size_t k = u[i] < 0x80 ? (u[i] >= 0x20 && u[i] != 0x7f) || u[i] == '\t' : utf8_length(u + i, len - i);
		if (k == 0) {
			buf[n++] = '?';
			i++;
			continue;
		}
		memcpy(buf + n, u + i, k);
		n += k, i += k;
	}
	int caret = col > 0 ? col - 1 : 0;
	int written = n < cap ? snprintf(buf + n, cap - n, "\n    %*s^\n", caret, "") : 0;
	return n + (written > 0 ? (size_t)written : 0);
}

struct diag_held {
	int line, col, order;
	enum diag_level level;
	char *text;
};

/* Keep one formatted diagnostic; when memory runs out it goes to the sink
 * at once, out of order but not lost. */
static void hold(struct diag *diag, enum diag_level level, struct diag_loc loc, const char *text)
{
	if (diag->held_count == diag->held_cap) {
		int cap = diag->held_cap ? 2 * diag->held_cap : 16;
		struct diag_held *grown = realloc(diag->held, (size_t)cap * sizeof(*grown));
		if (!grown) {
			diag->sink(diag->userdata, level, text);
			return;
		}
		diag->held = grown, diag->held_cap = cap;
	}
	char *copy = strdup(text);
	if (!copy) {
		diag->sink(diag->userdata, level, text);
		return;
	}
	diag->held[diag->held_count] = (struct diag_held){loc.line, loc.col, diag->held_count, level, copy};
	diag->held_count++;
}

static int by_place(const void *a, const void *b)
{
	const struct diag_held *x = a, *y = b;
	if (x->line != y->line)
		return x->line < y->line ? -1 : 1;
	if (x->col != y->col)
		return x->col < y->col ? -1 : 1;
	return x->order < y->order ? -1 : x->order > y->order;
}

void diag_hold(struct diag *diag)
{
	diag->holds++;
}

void diag_release(struct diag *diag)
{
	if (diag->holds == 0 || --diag->holds > 0)
		return;
	if (diag->held_count > 0) /* qsort of no array is undefined, even of none */
		qsort(diag->held, (size_t)diag->held_count, sizeof(*diag->held), by_place);
	int errors = 0;
	for (int i = 0; i < diag->held_count; i++) {
		struct diag_held *h = &diag->held[i];
		bool shown = h->level != DIAG_ERROR || diag->max_errors <= 0 || errors++ < diag->max_errors;
		if (shown)
			diag->sink(diag->userdata, h->level, h->text);
		free(h->text);
	}
	free(diag->held);
	diag->held = NULL;
	diag->held_count = diag->held_cap = 0;
}

void diag_vreport(struct diag *diag, enum diag_level level, struct diag_loc loc,
		  const char *fmt, va_list args)
{
	bool over = level == DIAG_ERROR && diag->error_count++ >= diag->max_errors && diag->max_errors > 0;
	if (over && !diag->holds)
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
	if (diag->holds)
		hold(diag, level, loc, buf);
	else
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
