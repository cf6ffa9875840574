/* office_fixture.h: the office example, compiled from examples/ and sized
 * down, for the renderer's tests that want a real scene rather than a
 * hand-built plan (plan_fixture.h). */
#ifndef SDGC_TESTS_OFFICE_FIXTURE_H
#define SDGC_TESTS_OFFICE_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>

#include "diag.h"
#include "dsl.h"
#include "plan.h"

/* The office plan at width x height and `subframes` (0: the scene's own);
 * the test fails if it does not compile. */
static inline struct plan *office_plan(int width, int height, int subframes)
{
	char path[512];
	const char *root = getenv("SDGC_SOURCE_ROOT");
	snprintf(path, sizeof path, "%s/examples/office/scene.yaml", root ? root : ".");
	struct diag diag;
	diag_init_stderr(&diag);
	struct plan *plan = dsl_compile_file(path, &diag);
	assert_non_null(plan);
	plan->render.width = width, plan->render.height = height;
	if (subframes > 0)
		plan->render.subframes = subframes;
	return plan;
}

#endif
