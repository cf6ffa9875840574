/* classes.c: the classes section, with its fixed ids, and annotate.
 *
 * Class ids are declared in the scene, never discovered, so a class has
 * the same id in every run and every shard (docs/design.md, decision 3).
 * The table may also be a file of its own, a YAML mapping or the
 * classes.json a run wrote, so several scenes share one table and so the
 * same ids: the file is parsed like the scene, and its errors name its own
 * lines. annotate names the classes that are labelled; every other class
 * is written as background, which is applied once the whole scene is
 * lowered. A class marked `distractor` is the other way of leaving
 * things out: its pixels keep its id in the masks, so a model can still
 * be taught what they are, and only the lists of objects to find (COCO's
 * categories and annotations) go without it. */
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

/* distractor?: bool, in a class's mapping or classes.json entry */
static bool lower_distractor(struct dsl_ctx *ctx, const struct node *value, const char *path,
			     struct plan_class *c)
{
	char sub[DSL_PATH_MAX];
	const struct node *v = dsl_lookup(value, "distractor");
	return !v || dsl_bool(ctx, v, dsl_path(sub, "%s.distractor", path), &c->distractor);
}

/* class -> id | { id: id, color?: [r, g, b], distractor?: bool, see_through?: bool }
 * (id 0..65535; color sRGB, each 0..1; see_through: the labels look
 * through the class's transmitting surfaces) */
static bool lower_class_value(struct dsl_ctx *ctx, const struct node *value, const char *path,
			      struct plan_class *c, int *id)
{
	static const char *const keys[] = {"id", "color?", "distractor?", "see_through?", NULL};
	const struct range ids = RANGE_CLOSED(0, 65535);
	char sub[DSL_PATH_MAX];
	if (value->kind != NODE_MAP)
		return dsl_int(ctx, value, path, ids, id);
	bool ok = dsl_check_keys(ctx, value, path, keys);
	const struct node *v;
	if ((v = dsl_lookup(value, "see_through")))
		ok = dsl_bool(ctx, v, dsl_path(sub, "%s.see_through", path), &c->see_through) && ok;
	if ((v = dsl_lookup(value, "color"))) {
		c->has_color = true;
		ok = dsl_vec3(ctx, v, dsl_path(sub, "%s.color", path), RANGE_CLOSED(0, 1), &c->color) && ok;
	}
	ok = lower_distractor(ctx, value, path, c) && ok;
	v = dsl_lookup(value, "id");
	return v && dsl_int(ctx, v, dsl_path(sub, "%s.id", path), ids, id) && ok;
}

/* A classes.json entry -> { name: name, id: id, color?: [r, g, b], distractor?: bool,
 *                           see_through?: bool }
 * (color 8-bit sRGB, each 0..255, as write_classes_json gives it; kept as
 * the 0..1 colour that writes back the same integers). */
static bool lower_json_class(struct dsl_ctx *ctx, const struct node *entry, const char *path,
			     struct plan_class *c, int *id)
{
	static const char *const entry_keys[] = {"name", "id", "color?", "distractor?", "see_through?", NULL};
	char sub[DSL_PATH_MAX];
	if (!dsl_want_map(ctx, entry, path))
		return false;
	bool ok = dsl_check_keys(ctx, entry, path, entry_keys);
	const struct node *v;
	if ((v = dsl_lookup(entry, "see_through")))
		ok = dsl_bool(ctx, v, dsl_path(sub, "%s.see_through", path), &c->see_through) && ok;
	if ((v = dsl_lookup(entry, "color"))) {
		c->has_color = true;
		ok = dsl_vec3(ctx, v, dsl_path(sub, "%s.color", path), RANGE_CLOSED(0, 255), &c->color) && ok;
		c->color = v3_scale(c->color, 1.0f / 255.0f);
	}
	ok = lower_distractor(ctx, entry, path, c) && ok;
	v = dsl_lookup(entry, "id");
	return v && dsl_int(ctx, v, dsl_path(sub, "%s.id", path), RANGE_CLOSED(0, 65535), id) && ok;
}

/* Give class `c` the id `id`; `owner` maps each id to the name that
 * took it. */
static bool take_id(struct dsl_ctx *ctx, const struct node *at, const char **owner, struct plan_class *c,
		    int id)
{
	if (owner[id]) {
		diag_error(ctx->diag, dsl_at(ctx, at), "class id %d is already used by '%s'", id, owner[id]);
		return false;
	}
	owner[id] = c->name;
	c->id = (uint16_t)id;
	return true;
}

/* One class entry of a mapping, or (`json`) of classes.json's list. */
static bool lower_class(struct dsl_ctx *ctx, const struct node *value, bool json, const char **owner)
{
	struct plan *plan = ctx->plan;
	struct plan_class *c = &plan->classes[plan->class_count];
	char path[DSL_PATH_MAX];
	int id;
	const struct node *name = json ? (value->kind == NODE_MAP ? dsl_lookup(value, "name") : NULL)
				       : value->key;
	if (json && !name) { /* reports what the entry lacks */
		lower_json_class(ctx, value, dsl_path(path, "classes[%d]", plan->class_count), c, &id);
		return false;
	}
	bool ok = dsl_define(ctx, &ctx->classes, name, "classes", "class", plan->class_count++, &c->name);
	c->annotated = true;
	dsl_path(path, "classes.%s", c->name);
	if (!(json ? lower_json_class(ctx, value, path, c, &id) : lower_class_value(ctx, value, path, c, &id)))
		return false;
	return take_id(ctx, value, owner, c, id) && ok;
}

/* The entries of `list` (a mapping, or classes.json's sequence), then the
 * two classes every scene declares. */
static bool lower_class_entries(struct dsl_ctx *ctx, const struct node *list, bool json)
{
	struct plan *plan = ctx->plan;
	const char **owner = arena_alloc(ctx->scratch, 65536 * sizeof(*owner));
	if (!owner)
		return false;
	memset(owner, 0, 65536 * sizeof(*owner));
	plan->classes = arena_alloc(&plan->arena, (size_t)list->count * sizeof(*plan->classes));
	if (!plan->classes || !dsl_names_init(&ctx->classes, ctx->scratch, (size_t)list->count))
		return false;
	bool ok = true;
	node_each(value, list)
		ok = lower_class(ctx, value, json, owner) && ok;
	ok = require_class(ctx, list, "background", "the class of geometry without one",
			   &plan->background_id) && ok;
	return require_class(ctx, list, "unlabeled", "the class of pixels where rays hit nothing",
			     &plan->unlabeled_id) && ok;
}
/* classes.json's own "background" and "unlabeled" ids, when given, are
 * those of the classes of those names. */
static bool json_ids_agree(struct dsl_ctx *ctx, const struct node *root)
{
	static const char *const names[] = {"background", "unlabeled"};
	const uint16_t ids[] = {ctx->plan->background_id, ctx->plan->unlabeled_id};
	bool ok = true;
	for (int i = 0; i < 2; i++) {
		const struct node *v = dsl_lookup(root, names[i]);
		int id;
		if (v && dsl_int(ctx, v, names[i], RANGE_CLOSED(0, 65535), &id) && id != ids[i]) {
			diag_error(ctx->diag, dsl_at(ctx, v), "%s is %d here, but the class '%s' has id %d",
				   names[i], id, names[i], ids[i]);
			ok = false;
		}
	}
	return ok;
}

/* class file -> { name: class, ... }                   (a scene's classes)
 *             | { classes: [{name, id, color?}, ...],  (classes.json)
 *                 background?: id, unlabeled?: id } */
static bool lower_class_root(struct dsl_ctx *ctx, const struct node *root, void *unused)
{
	(void)unused;
	if (!dsl_want_map(ctx, root, "the class table"))
		return false;
	const struct node *list = dsl_lookup(root, "classes");
	if (list && list->kind == NODE_SEQ)
		return lower_class_entries(ctx, list, true) && json_ids_agree(ctx, root);
	return lower_class_entries(ctx, root, false);
}

/* classes: PATH -- the table of another file, relative to the scene
 * (dsl_lower_file: its errors point into it, its hash joins the inputs). */
static bool lower_class_file(struct dsl_ctx *ctx, const struct node *node)
{
	const char *name;
	if (!dsl_string(ctx, node, "classes", &name))
		return false;
	bool read = false;
	bool ok = dsl_lower_file(ctx, node, dsl_scene_file(ctx, name), "the class table", "a mapping of classes",
				 lower_class_root, NULL, &read);
	ctx->classes_unread = !read;
	return ok;
}

/* classes -> { name: class, ... } | path   (ids 0..65535, each used once;
 *                                          must include background and
 *                                          unlabeled; ids above 255 make
 *                                          the semantic masks 16-bit; a
 *                                          path names a class file) */
bool dsl_lower_classes(struct dsl_ctx *ctx, const struct node *node)
{
	if (node->kind == NODE_SCALAR)
		return lower_class_file(ctx, node);
	return dsl_want_map(ctx, node, "classes") && lower_class_entries(ctx, node, false);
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
