/* classes.c: the classes section, with its fixed ids, and annotate.
 *
 * Class ids are declared in the scene, never discovered, so a class has
 * the same id in every run and every shard (docs/design.md, decision 3).
 * annotate names the classes that are labelled; every other class is
 * written as background, which is applied once the whole scene is
 * lowered. */
#include "lower.h"

#include <string.h>

/* The two classes every scene declares: what unlabelled geometry is, and
 * what a ray that hits nothing is. */
static bool require_class(struct dsl_ctx *ctx, const struct node *node, const char *name,
			  const char *meaning, uint16_t *id)
{
	const struct name_slot *slot = dsl_names_find(&ctx->classes, name);
	if (slot) {
		*id = ctx->plan->classes[slot->index].id;
		return true;
	}
	diag_error(ctx->diag, dsl_at(ctx, node), "classes must declare '%s' (%s)", name, meaning);
	return false;
}

/* class -> id | { id: id, color?: [r, g, b] }   (id 0..65535; color sRGB, each 0..1) */
static bool lower_class_value(struct dsl_ctx *ctx, const struct node *value, const char *path,
			      struct plan_class *c, int *id)
{
	static const char *const keys[] = {"id", "color?", NULL};
	const struct range ids = RANGE_CLOSED(0, 65535);
	char sub[DSL_PATH_MAX];
	if (value->kind != NODE_MAP)
		return dsl_int(ctx, value, path, ids, id);
	bool ok = dsl_check_keys(ctx, value, path, keys);
	const struct node *v;
	if ((v = dsl_lookup(value, "color"))) {
		c->has_color = true;
		ok = dsl_vec3(ctx, v, dsl_path(sub, "%s.color", path), RANGE_CLOSED(0, 1), &c->color) && ok;
	}
	v = dsl_lookup(value, "id");
	return v && dsl_int(ctx, v, dsl_path(sub, "%s.id", path), ids, id) && ok;
}

/* One class entry; `owner` maps each id to the entry that took it. */
static bool lower_class(struct dsl_ctx *ctx, const struct node *value,
			const struct node **owner)
{
	struct plan *plan = ctx->plan;
	struct plan_class *c = &plan->classes[plan->class_count];
	char path[DSL_PATH_MAX];
	int id;
	bool ok = dsl_define(ctx, &ctx->classes, value->key, "classes", "class",
			     plan->class_count++, &c->name);
	c->annotated = true;
	if (!lower_class_value(ctx, value, dsl_path(path, "classes.%s", c->name), c, &id))
		return false;
	if (owner[id]) {
		diag_error(ctx->diag, dsl_at(ctx, value), "class id %d is already used by '%s'", id,
			   owner[id]->key->text);
		return false;
	}
	owner[id] = value;
	c->id = (uint16_t)id;
	return ok;
}

/* classes -> { name: class, ... }   (ids 0..65535, each used once; must
 *                                    include background and unlabeled;
 *                                    ids above 255 make the semantic
 *                                    masks 16-bit) */
bool dsl_lower_classes(struct dsl_ctx *ctx, const struct node *node)
{
	struct plan *plan = ctx->plan;
	const struct node **owner = arena_alloc(ctx->scratch, 65536 * sizeof(*owner));
	if (!dsl_want_map(ctx, node, "classes") || !owner)
		return false;
	memset(owner, 0, 65536 * sizeof(*owner));
	plan->classes = arena_alloc(&plan->arena, (size_t)node->count * sizeof(*plan->classes));
	if (!plan->classes || !dsl_names_init(&ctx->classes, ctx->scratch, (size_t)node->count))
		return false;
	bool ok = true;
	node_each(value, node)
		ok = lower_class(ctx, value, owner) && ok;
	ok = require_class(ctx, node, "background", "the class of geometry without one",
			   &plan->background_id) && ok;
	return require_class(ctx, node, "unlabeled", "the class of pixels where rays hit nothing",
			     &plan->unlabeled_id) && ok;
}

/* annotate -> [class name, ...]: only these classes are written; every
 * other is written as background. background and unlabeled always are. */
bool dsl_lower_annotate(struct dsl_ctx *ctx, const struct node *node)
{
	struct plan *plan = ctx->plan;
	if (!dsl_want_seq(ctx, node, "annotate"))
		return false;
	for (int c = 0; c < plan->class_count; c++)
		plan->classes[c].annotated = plan->classes[c].id == plan->background_id ||
					     plan->classes[c].id == plan->unlabeled_id;
	bool ok = true;
	int index;
	node_each(item, node) {
		if (dsl_ref(ctx, item, "annotate", &ctx->classes, "class", &index))
			plan->classes[index].annotated = true;
		else
			ok = false;
	}
	return ok;
}

/* The annotate filter, applied once: a class not annotated becomes
 * background wherever it is used, so no later stage needs to know. */
static uint16_t annotated(const struct plan *plan, uint16_t id)
{
	for (int c = 0; c < plan->class_count; c++)
		if (plan->classes[c].id == id)
			return plan->classes[c].annotated ? id : plan->background_id;
	return id;
}

/* Every object, scatter group and asset class through the filter. */
void dsl_apply_annotate(struct plan *plan)
{
	for (int o = 0; o < plan->object_count; o++)
		plan->objects[o].class_id = annotated(plan, plan->objects[o].class_id);
	for (int g = 0; g < plan->scatter_count; g++)
		plan->scatters[g].class_id = annotated(plan, plan->scatters[g].class_id);
	for (int a = 0; a < plan->asset_count; a++)
		plan->assets[a].class_id = annotated(plan, plan->assets[a].class_id);
}
