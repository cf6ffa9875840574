/* override.h: `--set PATH=VALUE` on the parsed tree (see override.c). */
#ifndef SDGC_DSL_OVERRIDE_H
#define SDGC_DSL_OVERRIDE_H

#include <stdbool.h>

#include "node.h"
#include "plan.h"

/* Parse VALUE as YAML and put it at PATH in the tree under `root`, adding
 * mappings on the way as needed, and describe it in *out (strings in
 * `keep`, the plan's arena). Reports to diag and returns false when PATH
 * cannot be followed or VALUE does not parse. */
bool dsl_apply_set(struct arena *scratch, struct diag *diag, struct node *root, const char *set,
		   struct arena *keep, struct plan_override *out);

#endif
