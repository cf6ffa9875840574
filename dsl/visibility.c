/* visibility.c: the visibility section -- what every frame must show.
 *
 * Each rule names an object or scatter group, or a class, and bounds how
 * much of the image it covers: at least some pixels, at least or at most
 * some fraction of the image. The names are resolved here, after the
 * classes and the placement sections, so a misspelt one is an error at
 * its line; the frames are checked and drawn again at run time
 * (src/visibility.c, docs/design.md, decision 20). */
#include "lower.h"

#include <string.h>

/* Draws and grid columns unless the scene says otherwise: ten draws meet
 * a rule that one frame in four meets by chance with probability 0.94;
 * 64 columns estimate a prop of 1% of a 512 x 512 image from about 40
 * rays. */
enum { DEFAULT_TRIES = 10, DEFAULT_GRID = 64, MAX_TRIES = 1000, MAX_GRID = 4096 };

/* `object: name` -> the object's or group's own name pointer, which is
 * what a frame's instances carry. */
static bool rule_object(struct dsl_ctx *ctx, const struct node *node, const char *path,
			struct plan_visibility_rule *rule)
{
	int index;
	if (!dsl_ref(ctx, node, path, &ctx->instances, "object or scatter group", &index))
		return false;
	const struct plan *plan = ctx->plan;
	if (index < plan->object_count && strcmp(plan->objects[index].name, node->text) == 0)
		rule->object = plan->objects[index].name;
	else
		rule->object = plan->scatters[index].name;
	rule->what = rule->object;
	return true;
}

/* `class: name` -> its id; a class left out of `annotate` is background
 * in every mask, so a rule on it could never be told apart. */
static bool rule_class(struct dsl_ctx *ctx, const struct node *node, const char *path,
		       struct plan_visibility_rule *rule)
{
	int index;
	if (!dsl_ref(ctx, node, path, &ctx->classes, "class", &index))
		return false;
	const struct plan_class *c = &ctx->plan->classes[index];
	rule->class_id = c->id;
	rule->what = c->name;
	if (c->annotated)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "class '%s' is not in annotate: its pixels are "
		   "background, so %s cannot see it", c->name, path);
	return false;
}

/* The bounds of one rule; at least one, and a minimum fraction not above
 * the maximum. */
static bool rule_bounds(struct dsl_ctx *ctx, const struct node *node, const char *path,
			struct plan_visibility_rule *rule)
{
	char p[DSL_PATH_MAX];
	const struct node *v;
	bool ok = true, any = false;
	rule->max_fraction = 1.0f;
	if ((v = dsl_lookup(node, "min_pixels")))
		any = true, ok = dsl_float(ctx, v, dsl_path(p, "%s.min_pixels", path), RANGE_AT_LEAST(0),
					   &rule->min_pixels) && ok;
	if ((v = dsl_lookup(node, "min_fraction")))
		any = true, ok = dsl_float(ctx, v, dsl_path(p, "%s.min_fraction", path), RANGE_CLOSED(0, 1),
					   &rule->min_fraction) && ok;
	if ((v = dsl_lookup(node, "max_fraction")))
		any = true, ok = dsl_float(ctx, v, dsl_path(p, "%s.max_fraction", path), RANGE_CLOSED(0, 1),
					   &rule->max_fraction) && ok;
	if (!any) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s needs min_pixels, min_fraction or max_fraction",
			   path);
		return false;
	}
	if (ok && rule->min_fraction > rule->max_fraction) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s: min_fraction %g is above max_fraction %g, "
			   "which no frame can meet", path, rule->min_fraction, rule->max_fraction);
		return false;
	}
	return ok;
}

/* rule -> { object: name | class: name, min_pixels?: number >= 0,
 *           min_fraction?: 0..1, max_fraction?: 0..1 } */
static bool lower_rule(struct dsl_ctx *ctx, const struct node *node, const char *path,
		       struct plan_visibility_rule *rule)
{
	static const char *const keys[] = {"object?", "class?", "min_pixels?", "min_fraction?",
					   "max_fraction?", NULL};
	char p[DSL_PATH_MAX];
	*rule = (struct plan_visibility_rule){.class_id = -1, .what = "?"};
	if (!dsl_want_map(ctx, node, path))
		return false;
	bool ok = dsl_check_keys(ctx, node, path, keys);
	const struct node *object = dsl_lookup(node, "object"), *class = dsl_lookup(node, "class");
	if ((object != NULL) == (class != NULL)) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s names either an object or a class, "
			   "not %s", path, object ? "both" : "neither");
		ok = false;
	} else if (object) {
		ok = rule_object(ctx, object, dsl_path(p, "%s.object", path), rule) && ok;
	} else {
		ok = rule_class(ctx, class, dsl_path(p, "%s.class", path), rule) && ok;
	}
	return rule_bounds(ctx, node, path, rule) && ok;
}

/* unmet -> report | skip */
static bool lower_unmet(struct dsl_ctx *ctx, const struct node *node, bool *skip)
{
	if (node->kind == NODE_SCALAR && strcmp(node->text, "report") == 0)
		return *skip = false, true;
	if (node->kind == NODE_SCALAR && strcmp(node->text, "skip") == 0)
		return *skip = true, true;
	return dsl_type_error(ctx, node, "report or skip", "visibility.unmet");
}

/* visibility -> { require: [rule, ...], tries?: 1..1000, grid?: 1..4096,
 *                 unmet?: report | skip } */
bool dsl_lower_visibility(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"require", "tries?", "grid?", "unmet?", NULL};
	struct plan_visibility *vis = &ctx->plan->visibility;
	vis->tries = DEFAULT_TRIES, vis->grid = DEFAULT_GRID;
	if (!dsl_want_map(ctx, node, "visibility"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "visibility", keys);
	const struct node *v;
	if ((v = dsl_lookup(node, "tries")))
		ok = dsl_int(ctx, v, "visibility.tries", RANGE_CLOSED(1, MAX_TRIES), &vis->tries) && ok;
	if ((v = dsl_lookup(node, "grid")))
		ok = dsl_int(ctx, v, "visibility.grid", RANGE_CLOSED(1, MAX_GRID), &vis->grid) && ok;
	if ((v = dsl_lookup(node, "unmet")))
		ok = lower_unmet(ctx, v, &vis->skip_unmet) && ok;
	const struct node *require = dsl_lookup(node, "require");
	if (!require)
		return false; /* dsl_check_keys reported it */
	if (!dsl_want_seq(ctx, require, "visibility.require"))
		return false;
	if (require->count == 0)
		return dsl_type_error(ctx, require, "a list of at least one rule", "visibility.require");
	vis->rules = arena_alloc(&ctx->plan->arena, (size_t)require->count * sizeof(*vis->rules));
	if (!vis->rules)
		return false;
	char path[DSL_PATH_MAX];
	for (const struct node *item = require->first; item; item = item->next, vis->rule_count++)
		ok = lower_rule(ctx, item, dsl_path(path, "visibility.require[%d]", vis->rule_count),
				&vis->rules[vis->rule_count]) && ok;
	return ok;
}
