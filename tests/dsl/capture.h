/* capture.h: a diag sink that keeps what it is given, for tests that
 * assert the exact text of a diagnostic (as Lua's testes/errors.lua does). */
#ifndef SDGC_TEST_CAPTURE_H
#define SDGC_TEST_CAPTURE_H

#include <stdio.h>
#include <string.h>

#include "diag.h"

struct capture {
	char text[16384]; /* every diagnostic, in order, truncated if need be */
	size_t used;
	int count;        /* diagnostics received */
};

static void capture_sink(void *userdata, enum diag_level level, const char *text)
{
	struct capture *c = userdata;
	(void)level;
	c->count++;
	size_t n = strlen(text);
	if (n > sizeof c->text - 1 - c->used)
		n = sizeof c->text - 1 - c->used;
	memcpy(c->text + c->used, text, n);
	c->used += n;
	c->text[c->used] = '\0';
}

static inline void capture_init(struct capture *c, struct diag *diag)
{
	memset(c, 0, sizeof(*c));
	*diag = (struct diag){.sink = capture_sink, .userdata = c, .max_errors = 20};
}

/* The first line of the first diagnostic, without its newline. */
static inline const char *capture_first_line(const struct capture *c, char *buf, size_t cap)
{
	size_t n = strcspn(c->text, "\n");
	if (n >= cap)
		n = cap - 1;
	memcpy(buf, c->text, n);
	buf[n] = '\0';
	return buf;
}

#endif
