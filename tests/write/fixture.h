/* fixture.h: a small hand-built plan and frames with known pixels, and the
 * renderer's side of a run, shared by the writer's tests.
 *
 * The plan is 8x6 pixels with three classes, one asset and one object.
 * Frame i's pixels are a simple function of i (fixture_fill), so a test
 * can rebuild what any file must contain and compare it exactly. */
#ifndef SDGC_TEST_FIXTURE_H
#define SDGC_TEST_FIXTURE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "plan.h"
#include "slot.h"
#include "write.h"

struct plan *fixture_plan(void);

/* Fill a slot as the renderer would for frame `index` (seed 7). Frames with
 * index % 3 == 2 show no instance pixels, so their box is null. */
void fixture_fill(struct slot *slot, int64_t index);

/* Render frames first..first+count-1 through a ring of `slots` slots to
 * `writers` writer threads, stopping early if the writer fails, as the run
 * loop does. Returns write_finish's result; *summary is filled. If
 * write_start fails, returns false with its message in summary->error. */
bool fixture_run(const struct plan *plan, const char *folder, int64_t first, int64_t count,
		 int slots, int writers, struct write_summary *summary);
/* The same with the writer's options as given, submitting frames from
 * write_resume_index up to first_index + submit (fewer than the run's
 * frames: a run that stops early). */
bool fixture_run_with(const struct plan *plan, const struct write_options *opts, int64_t submit,
		      int slots, struct write_summary *summary);

/* A fresh folder under $TMPDIR (or /tmp); malloc'd path. */
char *fixture_temp_folder(void);
/* rm -rf, for cleaning up after a test. */
void fixture_remove_tree(const char *path);
/* Whole file into malloc'd memory (NUL-terminated); NULL if unreadable. */
char *fixture_read_file(const char *path, size_t *size);
/* Files under `path` whose names end in ".tmp". */
int fixture_count_temporaries(const char *path);
bool fixture_exists(const char *path);

#endif
