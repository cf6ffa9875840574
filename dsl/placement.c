/* placement.c: the sections that put things in the scene -- objects and
 * scatter groups.
 *
 * Both are lists whose items carry a unique `name`, and the name, not the
 * position in the list, keys their random streams ("objects.lamp.position",
 * "scatter.props"): inserting an object leaves every other object's draws
 * as they were. Objects and groups share one namespace, so a name means
 * one thing in the manifest. The 16-bit instance mask bounds how many
 * instances one frame may hold; that bound is checked here, where the
 * counts are known. */
#include "lower.h"

#include <string.h>

#include "rng.h"

/* Read an item's `name` first: the paths of its other errors use it. */
static bool item_name(struct dsl_ctx *ctx, const struct node *node, const char *section,
		      const char *what, int index, char *path, const char **name)
{
	char name_path[DSL_PATH_MAX];
	const struct node *v = dsl_lookup(node, "name");
	dsl_path(path, "%s[%d]", section, index);
	*name = NULL;
	if (!v)
		return false; /* dsl_check_keys reports it */
	bool ok = dsl_define(ctx, &ctx->instances, v, dsl_path(name_path, "%s.name", path), what,
			     index, name);
	if (ok)
		dsl_path(path, "%s.%s", section, *name);
	return ok;
}

/* A material library named alone: each instance draws one of its
 * members, with equal weights, from the stream of the reference's path. */
static bool library_choice(struct dsl_ctx *ctx, const char *path, int first, struct plan_choice *choice)
{
	int count = ctx->material_span[first];
	if (count <= 1)
		return true;
	int *items = arena_alloc(&ctx->plan->arena, (size_t)count * sizeof(*items));
	if (!items)
		return false;
	for (int i = 0; i < count; i++)
		items[i] = first + i;
	*choice = (struct plan_choice){.count = count, .items = items, .stream = rng_stream_of(path),
				       .cumulative = dsl_equal_weights(ctx, count)};
	return choice->cumulative != NULL;
}

/* material -> name | {choice: [name, ...], weights?: [...]}: one per instance;
 * a library's name draws one of its members */
static bool lower_material_ref(struct dsl_ctx *ctx, const struct node *node, const char *path,
			       int *material, struct plan_choice *choice)
{
	static const char *const keys[] = {"choice", "weights?", NULL};
	char sub[DSL_PATH_MAX];
	if (node->kind != NODE_MAP)
		return dsl_ref(ctx, node, path, &ctx->materials, "material", material) &&
		       library_choice(ctx, path, *material, choice);
	const struct node *list = dsl_lookup(node, "choice"), *weights = dsl_lookup(node, "weights");
	if (!dsl_check_keys(ctx, node, path, keys) || !dsl_want_seq(ctx, list, dsl_path(sub, "%s.choice", path)))
		return false;
	if (list->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, list), "%s is empty: name at least one material", sub);
		return false;
	}
	int *items = arena_alloc(&ctx->plan->arena, (size_t)list->count * sizeof(*items));
	bool ok = items != NULL;
	choice->count = 0;
	node_each(item, list) {
		ok = ok && dsl_ref(ctx, item, sub, &ctx->materials, "material", &items[choice->count++]);
		if (ok && ctx->material_span[items[choice->count - 1]] > 1) {
			diag_error(ctx->diag, dsl_at(ctx, item), "'%s' is a material library: name it alone, "
				   "not in a choice", item->text);
			ok = false;
		}
	}
	choice->items = items;
	choice->stream = rng_stream_of(path);
	*material = ok ? items[0] : 0;
	if (weights)
		return ok && dsl_weights(ctx, weights, dsl_path(sub, "%s.weights", path), list->count,
					 &choice->cumulative);
	return ok && (choice->cumulative = dsl_equal_weights(ctx, list->count)) != NULL;
}

/* What objects and groups both have: material?: material (default: the
 * asset's own look, PLAN_OWN_LOOK), class?: name,
 * probability?: number (0..1, default 1). */
static bool lower_look(struct dsl_ctx *ctx, const struct node *node, const char *where,
		       int *material, struct plan_choice *choice, uint16_t *class_id, float *probability)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	int index;
	bool ok = true;
	*class_id = ctx->plan->background_id;
	*probability = 1.0f;
	*material = PLAN_OWN_LOOK;
	if ((v = dsl_lookup(node, "material")))
		ok = lower_material_ref(ctx, v, dsl_path(path, "%s.material", where), material, choice) && ok;
	if ((v = dsl_lookup(node, "class")) &&
	    dsl_ref(ctx, v, dsl_path(path, "%s.class", where), &ctx->classes, "class", &index))
		*class_id = ctx->plan->classes[index].id;
	else if (v)
		ok = false;
	if ((v = dsl_lookup(node, "probability")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.probability", where), RANGE_CLOSED(0, 1),
			       probability) && ok;
	return ok;
}

/* An optional dist3 that is the constant 0 when absent. */
static bool lower_placement(struct dsl_ctx *ctx, const struct node *node, const char *where,
			    const char *key, struct plan_dist *out)
{
	char path[DSL_PATH_MAX];
	const struct node *v = dsl_lookup(node, key);
	dsl_path(path, "%s.%s", where, key);
	if (v)
		return dsl_dist(ctx, v, path, 3, RANGE_ANY, out);
	*out = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 3, .stream = rng_stream_of(path)};
	return true;
}

/* velocity?: dist3 (metres a second), angular_velocity?: dist3 (degrees a
 * second about the world's axes), each the constant 0 when absent: how
 * an object, a scatter group's items or a camera move while the shutter
 * is open. */
bool dsl_lower_motion(struct dsl_ctx *ctx, const struct node *node, const char *where,
		      struct plan_motion *motion)
{
	bool ok = lower_placement(ctx, node, where, "velocity", &motion->velocity);
	ok = lower_placement(ctx, node, where, "angular_velocity", &motion->angular_velocity) && ok;
	if (dsl_lookup(node, "velocity") || dsl_lookup(node, "angular_velocity"))
		ctx->plan->motion = true;
	return ok;
}

/* An entry of an asset list: an asset, or a set of `count` from `first`. */
struct entry {
	int first, count;
};

/* names -> [name, ...]   (at least one; a set names all its members) */
static bool lower_names(struct dsl_ctx *ctx, const struct node *node, const char *path,
			struct entry **entries)
{
	if (!dsl_want_seq(ctx, node, path))
		return false;
	if (node->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s is empty: name at least one asset", path);
		return false;
	}
	*entries = arena_alloc(ctx->scratch, (size_t)node->count * sizeof(**entries));
	if (!*entries)
		return false;
	bool ok = true;
	int i = 0;
	node_each(item, node) {
		struct entry *e = &(*entries)[i++];
		ok = dsl_ref_assets(ctx, item, path, &e->first, &e->count) && ok;
	}
	return ok;
}

/* Flatten entries into asset indices; each entry's weight (the step of
 * `weights`, or equal) is shared equally by a set's members. */
static bool flatten(struct dsl_ctx *ctx, const struct entry *entries, int n, const float *weights,
		    int *count, int **assets, const float **cumulative)
{
	int total = 0;
	bool sets = false;
	for (int i = 0; i < n; i++)
		total += entries[i].count, sets = sets || entries[i].count > 1;
	int *out = arena_alloc(&ctx->plan->arena, (size_t)total * sizeof(*out));
	float *sums = arena_alloc(&ctx->plan->arena, (size_t)total * sizeof(*sums));
	if (!out || !sums)
		return false;
	float running = 0;
	int k = 0;
	for (int i = 0; i < n; i++) {
		float w = weights ? weights[i] - (i ? weights[i - 1] : 0) : 1.0f / (float)n;
		for (int m = 0; m < entries[i].count; m++, k++) {
			out[k] = entries[i].first + m;
			running += w / (float)entries[i].count;
			sums[k] = k == total - 1 ? 1.0f : running;
		}
	}
	*count = total;
	*assets = out;
	*cumulative = weights || sets ? sums : NULL;
	return true;
}

/* choice -> [name, ...] | {choice: [name, ...], weights?: [number, ...]}
 * A plain list of assets draws with equal weights (*cumulative NULL). */
static bool lower_asset_choice(struct dsl_ctx *ctx, const struct node *node, const char *path,
			       int *count, int **assets, const float **cumulative)
{
	static const char *const keys[] = {"choice", "weights?", NULL};
	char sub[DSL_PATH_MAX];
	struct entry *entries;
	const float *weights = NULL;
	const struct node *list = node;
	if (node->kind == NODE_MAP) {
		if (!dsl_check_keys(ctx, node, path, keys))
			return false;
		list = dsl_lookup(node, "choice");
		dsl_path(sub, "%s.choice", path);
	}
	if (!lower_names(ctx, list, node == list ? path : sub, &entries))
		return false;
	const struct node *w = node->kind == NODE_MAP ? dsl_lookup(node, "weights") : NULL;
	if (w && !dsl_weights(ctx, w, dsl_path(sub, "%s.weights", path), list->count, &weights))
		return false;
	return flatten(ctx, entries, list->count, weights, count, assets, cumulative);
}

/* assets -> choice */
static bool lower_choices(struct dsl_ctx *ctx, const struct node *node, const char *where,
			  struct plan_scatter *g)
{
	char path[DSL_PATH_MAX];
	return lower_asset_choice(ctx, node, dsl_path(path, "%s.assets", where), &g->asset_count,
				  &g->assets, &g->asset_cumulative);
}

/* asset -> name | {choice: [name, ...], weights?: [...]}: alternatives, one per frame */
static bool lower_object_asset(struct dsl_ctx *ctx, const struct node *node, const char *where,
			       struct plan_object *o)
{
	char path[DSL_PATH_MAX];
	dsl_path(path, "%s.asset", where);
	o->asset_stream = rng_stream_of(path);
	int span = 1;
	if (node->kind != NODE_MAP && !dsl_ref_assets(ctx, node, path, &o->asset, &span))
		return false;
	if (node->kind != NODE_MAP && span == 1)
		return true;
	int *assets = NULL;
	const float *cumulative = NULL;
	struct entry set = {o->asset, span};
	if (node->kind != NODE_MAP) /* a set: one of its members */
		return flatten(ctx, &set, 1, NULL, &o->asset_choice_count, (int **)&o->asset_choices,
			       &o->asset_cumulative);
	if (!lower_asset_choice(ctx, node, path, &o->asset_choice_count, &assets, &cumulative))
		return false;
	o->asset = assets[0];
	o->asset_choices = assets;
	o->asset_cumulative = cumulative ? cumulative : dsl_equal_weights(ctx, o->asset_choice_count);
	return o->asset_cumulative != NULL;
}

/* object -> { name: name, asset: name, material?: name, position?: dist3,
 *             rotation?: dist3, velocity?: dist3, angular_velocity?: dist3,
 *             class?: name, probability?: number }
 *            (rotation in degrees, X then Y then Z; position in metres) */
static bool lower_object(struct dsl_ctx *ctx, const struct node *node, int index,
			 struct plan_object *o)
{
	static const char *const keys[] = {"name",      "asset",  "material?",    "position?",
					   "rotation?", "velocity?", "angular_velocity?",
					   "class?",    "probability?", NULL};
	char where[DSL_PATH_MAX], path[DSL_PATH_MAX];
	const struct node *v;
	if (!dsl_want_map(ctx, node, dsl_path(where, "objects[%d]", index)))
		return false;
	bool ok = item_name(ctx, node, "objects", "object", index, where, &o->name);
	ok = dsl_check_keys(ctx, node, where, keys) && ok;
	if ((v = dsl_lookup(node, "asset")))
		ok = lower_object_asset(ctx, v, where, o) && ok;
	ok = lower_look(ctx, node, where, &o->material, &o->material_choice, &o->class_id,
			&o->probability) && ok;
	o->class_set = dsl_lookup(node, "class") != NULL;
	ok = lower_placement(ctx, node, where, "position", &o->position) && ok;
	ok = lower_placement(ctx, node, where, "rotation", &o->rotation) && ok;
	ok = dsl_lower_motion(ctx, node, where, &o->motion) && ok;
	o->presence_stream = rng_stream_of(dsl_path(path, "%s.probability", where));
	return ok;
}

/* objects -> [object, ...] */
bool dsl_lower_objects(struct dsl_ctx *ctx, const struct node *node)
{
	struct plan *plan = ctx->plan;
	if (!dsl_want_seq(ctx, node, "objects"))
		return false;
	plan->objects = arena_alloc(&plan->arena, (size_t)node->count * sizeof(*plan->objects));
	if (!plan->objects)
		return false;
	bool ok = true;
	node_each(item, node) {
		int index = plan->object_count++;
		ok = lower_object(ctx, item, index, &plan->objects[index]) && ok;
	}
	ctx->instance_total += plan->object_count;
	if (ctx->instance_total > DSL_MAX_INSTANCES) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%d objects are more than the %d the instance "
			   "mask can number", plan->object_count, DSL_MAX_INSTANCES);
		ok = false;
	}
	return ok;
}

/* rectangle -> { x: [min, max], z: [min, max], height: number } */
static bool lower_rectangle(struct dsl_ctx *ctx, const struct node *node, const char *where,
			    struct plan_scatter *g)
{
	static const char *const keys[] = {"x", "z", "height", NULL};
	char path[DSL_PATH_MAX];
	const struct node *v;
	float x[2] = {0, 0}, z[2] = {0, 0};
	if (!dsl_want_map(ctx, node, where))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "x")))
		ok = dsl_interval(ctx, v, dsl_path(path, "%s.x", where), x) && ok;
	if ((v = dsl_lookup(node, "z")))
		ok = dsl_interval(ctx, v, dsl_path(path, "%s.z", where), z) && ok;
	if ((v = dsl_lookup(node, "height")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.height", where), RANGE_ANY, &g->y) && ok;
	g->x0 = x[0], g->x1 = x[1], g->z0 = z[0], g->z1 = z[1];
	return ok;
}

bool dsl_ref_object(struct dsl_ctx *ctx, const struct node *node, const char *path, int *index)
{
	if (!dsl_ref(ctx, node, path, &ctx->instances, "object", index))
		return false;
	if (*index < ctx->plan->object_count && ctx->plan->objects[*index].name &&
	    strcmp(ctx->plan->objects[*index].name, node->text) == 0)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "'%s' is a scatter group: %s names a static object",
		   node->text, path);
	return false;
}

/* Every asset a resting group, or one others stack on, can draw gets its
 * hull's face table. */
static bool rest_assets(struct dsl_ctx *ctx, const struct node *node, const char *path,
			const struct plan_scatter *g, bool support)
{
	bool ok = true;
	for (int i = 0; i < g->asset_count; i++)
		ok = dsl_rest_asset(ctx, g->assets[i], node, path, support) && ok;
	return ok;
}

/* on_object -> { object: name, margin?: number }   (margin in metres, >= 0) */
static bool lower_on_object(struct dsl_ctx *ctx, const struct node *node, const char *path,
			    struct plan_scatter *g)
{
	char sub[DSL_PATH_MAX];
	const struct node *v;
	bool ok = dsl_ref_object(ctx, dsl_lookup(node, "object"), dsl_path(sub, "%s.object", path), &g->on_object);
	g->surface = PLAN_ON_OBJECT;
	if ((v = dsl_lookup(node, "margin")))
		ok = dsl_float(ctx, v, dsl_path(sub, "%s.margin", path), RANGE_AT_LEAST(0), &g->margin) && ok;
	return ok;
}

/* on_group -> { group: name, margin?: number }: the group is resolved
 * once every group has its name (resolve_supports). */
static bool lower_on_group(struct dsl_ctx *ctx, const struct node *node, const char *path,
			   struct plan_scatter *g)
{
	char sub[DSL_PATH_MAX];
	const struct node *v = dsl_lookup(node, "margin");
	g->surface = PLAN_ON_GROUP;
	g->on_group = -1;
	return !v || dsl_float(ctx, v, dsl_path(sub, "%s.margin", path), RANGE_AT_LEAST(0), &g->margin);
}

/* surface -> { rectangle: rectangle } | on_object | on_group */
static bool lower_surface(struct dsl_ctx *ctx, const struct node *node, const char *where,
			  struct plan_scatter *g)
{
	static const char *const keys[] = {"rectangle?", "object?", "group?", "margin?", NULL};
	static const char *const kinds[] = {"rectangle", "object", "group"};
	char path[DSL_PATH_MAX];
	dsl_path(path, "%s.onto", where);
	if (!dsl_want_map(ctx, node, path) || !dsl_check_keys(ctx, node, path, keys))
		return false;
	const struct node *given[3], *first = NULL;
	for (int k = 0; k < 3; k++) {
		given[k] = dsl_lookup(node, kinds[k]);
		if (given[k] && first) {
			diag_error(ctx->diag, dsl_at(ctx, given[k]->key), "%s has both '%s' and '%s': give one",
				   path, first->key->text, kinds[k]);
			return false;
		}
		first = first ? first : given[k];
	}
	const struct node *rectangle = given[0];
	if (given[1])
		return lower_on_object(ctx, node, path, g);
	if (given[2])
		return lower_on_group(ctx, node, path, g);
	if (!rectangle) {
		diag_error(ctx->diag, dsl_at(ctx, node), "expected 'rectangle', 'object' or 'group' in %s", path);
		return false;
	}
	dsl_path(path, "%s.onto.rectangle", where);
	return lower_rectangle(ctx, rectangle, path, g);
}

/* volume -> { box: [[x, y, z], [x, y, z]] }   (min <= max) */
static bool lower_volume(struct dsl_ctx *ctx, const struct node *node, const char *where,
			 struct plan_scatter *g)
{
	static const char *const keys[] = {"box", NULL};
	char path[DSL_PATH_MAX];
	dsl_path(path, "%s.in", where);
	if (!dsl_want_map(ctx, node, path) || !dsl_check_keys(ctx, node, path, keys))
		return false;
	const struct node *box = dsl_lookup(node, "box");
	dsl_path(path, "%s.in.box", where);
	if (!dsl_want_list(ctx, box, path, 2, "a list [[x, y, z], [x, y, z]]"))
		return false;
	bool ok = dsl_vec3(ctx, box->first, path, RANGE_ANY, &g->box_min);
	ok = dsl_vec3(ctx, box->last, path, RANGE_ANY, &g->box_max) && ok;
	if (ok && (g->box_min.x > g->box_max.x || g->box_min.y > g->box_max.y || g->box_min.z > g->box_max.z)) {
		diag_error(ctx->diag, dsl_at(ctx, box), "the first corner of %s must be the lower one", path);
		return false;
	}
	g->surface = PLAN_IN_BOX;
	return ok;
}

static bool is_word(const struct node *node, const char *word)
{
	return node && node->kind == NODE_SCALAR && node->plain && strcmp(node->text, word) == 0;
}

/* Exactly one of onto and in; at most one of rotation_y and rotation,
 * unless the rotation is `resting`, which rotation_y then turns about Y;
 * a resting prop needs a surface to lie on. */
static bool check_layout_choices(struct dsl_ctx *ctx, const struct node *node, const char *where)
{
	const struct node *on = dsl_lookup(node, "onto"), *in = dsl_lookup(node, "in");
	const struct node *ry = dsl_lookup(node, "rotation_y"), *r = dsl_lookup(node, "rotation");
	if (on && in)
		diag_error(ctx->diag, dsl_at(ctx, in->key), "%s has both 'onto' and 'in': give one", where);
	else if (!on && !in && !dsl_lookup(node, "on")) /* 'on' is told its spelling already */
		diag_error(ctx->diag, dsl_at(ctx, node), "missing required key 'onto' (or 'in') in %s", where);
	else if (ry && r && !is_word(r, "resting"))
		diag_error(ctx->diag, dsl_at(ctx, r->key), "%s has both 'rotation_y' and 'rotation': give one",
			   where);
	else if (in && is_word(r, "resting"))
		diag_error(ctx->diag, dsl_at(ctx, r), "%s.rotation 'resting' lays props on a surface: "
			   "give 'onto', not 'in'", where);
	else
		return true;
	return false;
}



/* rotation -> random | resting | dist3 (Euler degrees) */
static bool lower_rotation(struct dsl_ctx *ctx, const struct node *node, const char *path,
			   struct plan_scatter *g)
{
	if (is_word(node, "random")) {
		g->random_rotation = true;
		return true;
	}
	if (is_word(node, "resting")) {
		g->resting = true;
		g->rest_stream = rng_stream_of(path);
		return rest_assets(ctx, node, path, g, false);
	}
	if (node->kind == NODE_SCALAR)
		return dsl_type_error(ctx, node, "'random', 'resting' or a list of 3 angles", path);
	g->euler_rotation = true;
	return dsl_dist(ctx, node, path, 3, RANGE_ANY, &g->rotation);
}

/* avoid -> [object name, ...] */
static bool lower_avoid(struct dsl_ctx *ctx, const struct node *node, const char *path,
			struct plan_scatter *g)
{
	if (!dsl_want_seq(ctx, node, path))
		return false;
	int *avoid = arena_alloc(&ctx->plan->arena, (size_t)(node->count ? node->count : 1) * sizeof(int));
	if (!avoid)
		return false;
	bool ok = true;
	node_each(item, node)
		ok = dsl_ref_object(ctx, item, path, &avoid[g->avoid_count++]) && ok;
	g->avoid = avoid;
	return ok;
}

/* The group's largest count, added to what one frame may hold. */
static bool count_instances(struct dsl_ctx *ctx, const struct node *node, const struct plan_scatter *g)
{
	int most = (int)plan_dist_max(&g->count);
	ctx->instance_total += most;
	if (ctx->instance_total <= DSL_MAX_INSTANCES)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "one frame could hold %d instances, more than the %d "
		   "the instance mask can number", ctx->instance_total, DSL_MAX_INSTANCES);
	return false;
}

/* How a group places its items: count, onto, rotation?: random |
 * resting | dist3, rotation_y?: dist (degrees, default 0), no_overlap?:
 * bool (default false), max_tries?: integer (1..100000, default 100). */
static bool lower_layout(struct dsl_ctx *ctx, const struct node *node, const char *where,
			 struct plan_scatter *g)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = true;
	g->max_tries = 100;
	g->rotation_y = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1,
		.stream = rng_stream_of(dsl_path(path, "%s.rotation_y", where))};
	if ((v = dsl_lookup(node, "count")))
		ok = dsl_count(ctx, v, dsl_path(path, "%s.count", where), RANGE_CLOSED(0, DSL_MAX_INSTANCES),
			       &g->count) && count_instances(ctx, v, g) && ok;
	g->scale = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .lo = {1, 0, 0},
		.stream = rng_stream_of(dsl_path(path, "%s.scale", where))};
	if (!check_layout_choices(ctx, node, where))
		ok = false;
	if ((v = dsl_lookup(node, "onto")))
		ok = lower_surface(ctx, v, where, g) && ok;
	if ((v = dsl_lookup(node, "in")))
		ok = lower_volume(ctx, v, where, g) && ok;
	if ((v = dsl_lookup(node, "rotation")))
		ok = lower_rotation(ctx, v, dsl_path(path, "%s.rotation", where), g) && ok;
	if ((v = dsl_lookup(node, "scale")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.scale", where), 1, RANGE_ABOVE(0), &g->scale) && ok;
	if ((v = dsl_lookup(node, "avoid")))
		ok = lower_avoid(ctx, v, dsl_path(path, "%s.avoid", where), g) && ok;
	if ((v = dsl_lookup(node, "rotation_y")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.rotation_y", where), 1, RANGE_ANY,
			      &g->rotation_y) && ok;
	if ((v = dsl_lookup(node, "no_overlap")))
		ok = dsl_bool(ctx, v, dsl_path(path, "%s.no_overlap", where), &g->no_overlap) && ok;
	if ((v = dsl_lookup(node, "max_tries")))
		ok = dsl_int(ctx, v, dsl_path(path, "%s.max_tries", where), RANGE_CLOSED(1, 100000),
			     &g->max_tries) && ok;
	return dsl_lower_motion(ctx, node, where, &g->motion) && ok;
}

/* group -> { name: name, assets: [name, ...], count: count, onto: surface,
 *            rotation_y?: dist, no_overlap?: bool, max_tries?: integer,
 *            velocity?: dist3, angular_velocity?: dist3,
 *            material?: name, class?: name, probability?: number } */
static bool lower_group(struct dsl_ctx *ctx, const struct node *node, int index,
			struct plan_scatter *g)
{
	static const char *const keys[] = {"name", "assets", "count", "onto?", "in?", "rotation_y?",
					   "rotation?", "scale?", "no_overlap?", "avoid?", "max_tries?",
					   "velocity?", "angular_velocity?",
					   "material?", "class?", "probability?", NULL};
	char where[DSL_PATH_MAX];
	const struct node *v;
	if (!dsl_want_map(ctx, node, dsl_path(where, "scatter[%d]", index)))
		return false;
	bool ok = item_name(ctx, node, "scatter", "scatter group", index, where, &g->name);
	ok = dsl_check_keys(ctx, node, where, keys) && ok;
	g->stream = rng_stream_of(where);
	if ((v = dsl_lookup(node, "assets")))
		ok = lower_choices(ctx, v, where, g) && ok;
	ok = lower_look(ctx, node, where, &g->material, &g->material_choice, &g->class_id,
			&g->probability) && ok;
	g->class_set = dsl_lookup(node, "class") != NULL;
	return lower_layout(ctx, node, where, g) && ok;
}

/* The index of the scatter group of this name, or -1. */
static int group_named(const struct plan *plan, const char *name)
{
	for (int i = 0; i < plan->scatter_count; i++)
		if (plan->scatters[i].name && strcmp(plan->scatters[i].name, name) == 0)
			return i;
	return -1;
}

/* The group group `from` stacks on, by the name its scene text gives;
 * -1 when it stacks on none or on an unknown name. */
static int stacked_on(const struct plan *plan, const struct node *list, int from)
{
	int i = 0;
	node_each(item, list)
		if (i++ == from && plan->scatters[from].surface == PLAN_ON_GROUP) {
			const struct node *v = dsl_lookup(dsl_lookup(item, "onto"), "group");
			return v && v->kind == NODE_SCALAR ? group_named(plan, v->text) : -1;
		}
	return -1;
}

/* Why group `g` (index `self`) cannot stack on group `under`, listed
 * after it: a cycle back to it, or only the order. */
static void report_order(struct dsl_ctx *ctx, const struct node *list, const struct node *at, int self,
			 int under)
{
	const struct plan *plan = ctx->plan;
	for (int j = under, steps = 0; j >= 0 && steps <= plan->scatter_count; steps++) {
		int next = stacked_on(plan, list, j);
		if (next == self) {
			diag_error(ctx->diag, dsl_at(ctx, at), "scatter.%s.onto.group: '%s' stacks on '%s' "
				   "in turn, a cycle: a stack needs a group at its foot", plan->scatters[self].name,
				   plan->scatters[j].name, plan->scatters[self].name);
			return;
		}
		j = next;
	}
	diag_error(ctx->diag, dsl_at(ctx, at), "scatter.%s.onto.group: '%s' is listed after '%s'; list "
		   "the group stacked on first, as groups are placed in their order",
		   plan->scatters[self].name, plan->scatters[under].name, plan->scatters[self].name);
}

/* Each stacking group's support: a group listed before it, whose assets
 * then get the hull faces their tops are found by. */
static bool resolve_supports(struct dsl_ctx *ctx, const struct node *list)
{
	struct plan *plan = ctx->plan;
	char path[DSL_PATH_MAX];
	bool ok = true;
	int i = 0;
	node_each(item, list) {
		struct plan_scatter *g = &plan->scatters[i++];
		if (g->surface != PLAN_ON_GROUP || !g->name)
			continue;
		const struct node *v = dsl_lookup(dsl_lookup(item, "onto"), "group");
		int under;
		dsl_path(path, "scatter.%s.onto.group", g->name);
		if (!dsl_ref(ctx, v, path, &ctx->instances, "scatter group", &under)) {
			ok = false;
		} else if ((under = group_named(plan, v->text)) < 0) {
			diag_error(ctx->diag, dsl_at(ctx, v), "'%s' is a static object: %s names a scatter "
				   "group (onto: {object: %s} stands on an object)", v->text, path, v->text);
			ok = false;
		} else if (under == i - 1) {
			diag_error(ctx->diag, dsl_at(ctx, v), "%s: '%s' cannot stack on itself; name another "
				   "group, listed before it", path, v->text);
			ok = false;
		} else if (under > i - 1) {
			report_order(ctx, list, v, i - 1, under);
			ok = false;
		} else {
			g->on_group = under;
			ok = rest_assets(ctx, v, path, &plan->scatters[under], true) && ok;
		}
	}
	return ok;
}

/* scatter -> [group, ...] */
bool dsl_lower_scatter(struct dsl_ctx *ctx, const struct node *node)
{
	struct plan *plan = ctx->plan;
	if (!dsl_want_seq(ctx, node, "scatter"))
		return false;
	plan->scatters = arena_alloc(&plan->arena, (size_t)node->count * sizeof(*plan->scatters));
	if (!plan->scatters)
		return false;
	bool ok = true;
	node_each(item, node) {
		int index = plan->scatter_count++;
		ok = lower_group(ctx, item, index, &plan->scatters[index]) && ok;
	}
	return resolve_supports(ctx, node) && ok;
}
