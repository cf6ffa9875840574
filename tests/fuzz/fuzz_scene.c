/* fuzz_scene.c: libFuzzer target for the scene compiler.
 *
 * Raw bytes go through everything a scene file from the internet reaches
 * before rendering: parse, check, lower, and sampling of one frame (what
 * --plan prints). The promise under test: any input gives either a plan or
 * diagnostics; never a crash, a hang, a leak or undefined behaviour. */
#include <stddef.h>
#include <stdint.h>

#include "diag.h"
#include "dsl.h"
#include "frame.h"
#include "sample.h"

static void discard(void *userdata, enum diag_level level, const char *text)
{
	(void)userdata;
	(void)level;
	(void)text;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct diag diag = {.sink = discard, .max_errors = 20};
	struct plan *plan = dsl_compile_string("fuzz.yaml", (const char *)data, size, &diag);
	if (!plan)
		return 0;
	struct frame frame;
	if (frame_init(&frame, plan)) {
		sample_frame(plan, 0, 0, &frame);
		sample_frame(plan, 1, 12345, &frame);
		frame_finish(&frame);
	}
	plan_destroy(plan);
	return 0;
}
