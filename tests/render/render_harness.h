/* render_harness.h: a scene's text compiled and its frame 0 rendered
 * into a slot, for the renderer's tests that measure the picture, and
 * the cmocka group set-up that gives such a test a folder of its own
 * for the images its scenes name. */
#ifndef SDGC_TESTS_RENDER_HARNESS_H
#define SDGC_TESTS_RENDER_HARNESS_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "diag.h"
#include "dsl.h"
#include "plan.h"
#include "render.h"
#include "render_knobs.h"
#include "sample.h"
#include "slot.h"
#include "test_files.h"

/* Compile `text` (errors on stderr, named `name`), render its frame 0
 * on 2 threads into *slot, its colour by the reference integrator where
 * `reference` says (else by the waves); the caller finishes the slot and
 * destroys the plan. */
static inline void harness_render_by(const char *name, const char *text, bool reference,
				     struct plan **plan, struct slot *slot)
{
	struct diag diag;
	diag_init_stderr(&diag);
	*plan = dsl_compile_string(name, text, strlen(text), &diag);
	assert_non_null(*plan);
	char err[256] = "";
	struct render_scene *scene = render_scene_create(*plan, 2, err, sizeof err);
	assert_non_null(scene);
	render_scene_use_reference(scene, reference);
	assert_true(slot_init(slot, *plan));
	sample_frame(*plan, 0, 0, &slot->frame);
	assert_true(render_slot(scene, *plan, slot, err, sizeof err));
	render_scene_destroy(scene);
}

/* harness_render_by with the waves, as a run renders. */
static inline void harness_render(const char *name, const char *text, struct plan **plan,
				  struct slot *slot)
{
	harness_render_by(name, text, false, plan, slot);
}

/* The test's own folder, made fresh by the group set-up and removed by
 * its tear-down (cmocka_run_group_tests(tests, harness_make_folder,
 * harness_remove_folder)). */
static char harness_folder[] = "/tmp/sdgc-render-XXXXXX";

static inline int harness_make_folder(void **state)
{
	(void)state;
	return test_make_dir(harness_folder) ? 0 : -1;
}

static inline int harness_remove_folder(void **state)
{
	(void)state;
	return test_remove_dir(harness_folder) ? 0 : -1;
}

#endif
