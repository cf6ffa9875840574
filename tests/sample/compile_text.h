/* compile_text.h: a scene given as text, compiled by the real compiler
 * for the sampler's tests; one that does not compile fails the test with
 * the scene and its diagnostics. Include it after cmocka's header. */
#ifndef SDGC_TEST_COMPILE_TEXT_H
#define SDGC_TEST_COMPILE_TEXT_H

#include <string.h>

#include "dsl.h"
#include "dsl/capture.h"

static inline struct plan *compile(const char *text)
{
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	struct plan *plan = dsl_compile_string("test.yaml", text, strlen(text), &diag);
	if (!plan)
		fail_msg("scene does not compile:\n%s\n%s", text, capture.text);
	return plan;
}

#endif
