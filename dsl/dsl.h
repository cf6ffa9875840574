/* dsl.h: the scene compiler, scene.yaml -> struct plan.
 *
 * The compiler runs in three steps: parse.c turns libyaml's events into a
 * small tree that remembers every line and column (expanding anchors and
 * aliases, within a bound), and override.c applies --set to that tree;
 * access.c and dist.c read it with typed accessors that report wrong keys,
 * types and ranges; lower.c, geometry.c, meshes.c and placement.c fill the
 * plan section by section. The language is described in sdgc-scene(5).
 *
 * Ownership: the caller owns `diag` and the text; a returned plan is the
 * caller's, freed with plan_destroy(). Nothing the compiler allocates
 * outlives the call except that plan. */
#ifndef SDGC_DSL_H
#define SDGC_DSL_H

#include <stddef.h>

#include "diag.h"
#include "plan_limits.h"
#include "plan.h"

/* Scene files larger than this are refused before they are parsed. */
/* The largest scene file: plan_limits.scene_bytes (plan_limits.h), 16 MiB by default. */
#define DSL_MAX_SCENE_BYTES ((size_t)plan_limits.scene_bytes)

/* Compile a scene file. On success returns a plan (caller frees with
 * plan_destroy); on any error reports every error it finds (diag caps the
 * count) and returns NULL. */
struct plan *dsl_compile_file(const char *path, struct diag *diag);

/* Same, from text in memory; `name` is used as the file name in messages
 * and as plan->scene_path. */
struct plan *dsl_compile_string(const char *name, const char *text, size_t length,
				struct diag *diag);

/* The same, with `--set PATH=VALUE` overrides applied in order to the
 * parsed scene before it is checked (override.c). */
struct plan *dsl_compile_file_set(const char *path, const char *const *sets, int set_count,
				  struct diag *diag);
struct plan *dsl_compile_string_set(const char *name, const char *text, size_t length,
				    const char *const *sets, int set_count, struct diag *diag);

#endif
