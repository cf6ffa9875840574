/* lower.c: the scene's top level, and the sections that are settings --
 * render, output, classes, lights and camera. geometry.c and placement.c
 * lower the rest.
 *
 * Sections are lowered in a fixed order, definitions before references
 * (classes, materials and assets before the objects that name them), so a
 * reference always finds its table filled. A definition that is wrong is
 * still entered in its table: one mistake gives one error, not one more for
 * every use of it. */
#include "lower.h"

#include <string.h>

#include "plan_limits.h"
#include "rng.h"

/* An integer of at least 1 and at most a limit of plan_limits.h, whose message
 * says how to raise it. */
static bool int_within_limit(struct dsl_ctx *ctx, const struct node *node, const char *path,
			     int64_t limit, const char *limit_name, int *out)
{
	if (!dsl_int(ctx, node, path, RANGE_AT_LEAST(1), out))
		return false;
	if (*out <= limit)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "%s %d is above the limit of %lld (raise it with "
		   "--limit %s=N)", path, *out, (long long)limit, limit_name);
	return false;
}

/* resolution -> [width, height]   (each 1..plan_limits.resolution, 16384) */
static bool lower_resolution(struct dsl_ctx *ctx, const struct node *node, struct plan_render *r)
{
	if (node->kind != NODE_SEQ || node->count != 2)
		return dsl_type_error(ctx, node, "a list [width, height]", "render.resolution");
	int64_t limit = plan_limits.resolution;
	bool ok = int_within_limit(ctx, node->first, "render.resolution", limit, "resolution", &r->width);
	return int_within_limit(ctx, node->last, "render.resolution", limit, "resolution", &r->height) && ok;
}

/* render -> { resolution?: [width, height], subframes?: integer, max_bounces?: integer,
 *             exposure?: number }   (exposure in stops, -20..20) */
static bool lower_render(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"resolution?", "subframes?", "max_bounces?", "exposure?",
					   NULL};
	struct plan_render *r = &ctx->plan->render;
	const struct node *v;
	if (!dsl_want_map(ctx, node, "render"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "render", keys);
	if ((v = dsl_lookup(node, "resolution")))
		ok = lower_resolution(ctx, v, r) && ok;
	if ((v = dsl_lookup(node, "subframes")))
		ok = int_within_limit(ctx, v, "render.subframes", plan_limits.subframes, "subframes",
				      &r->subframes) && ok;
	if ((v = dsl_lookup(node, "max_bounces")))
		ok = dsl_int(ctx, v, "render.max_bounces", RANGE_CLOSED(0, 64), &r->max_bounces) && ok;
	if ((v = dsl_lookup(node, "exposure")))
		ok = dsl_float(ctx, v, "render.exposure", RANGE_CLOSED(-20, 20), &r->exposure) && ok;
	return ok;
}

/* One entry of output.write: the output it names, or -1. */
static int output_kind(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const names[] = {"rgb", "semantic", "instance", "depth", "normal", NULL};
	const char *name;
	if (!dsl_name(ctx, node, "output.write", "output", &name))
		return -1;
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		if (strcmp(name, plan_output_name((enum plan_output_kind)k)) == 0)
			return k;
	const char *hint = dsl_reporting(ctx) ? dsl_suggest(names, name) : NULL;
	if (hint)
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown output '%s' (did you mean '%s'?)",
			   name, hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "unknown output '%s': outputs are rgb, semantic, instance, depth and normal", name);
	return -1;
}

/* write -> [rgb | semantic | instance | depth | normal, ...]   (each at most once) */
static bool lower_write(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out)
{
	bool seen[PLAN_OUT_COUNT] = {false}, ok = true;
	if (!dsl_want_seq(ctx, node, "output.write"))
		return false;
	if (node->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "output.write is empty: name at least one of rgb, semantic, instance, depth, normal");
		return false;
	}
	node_each(item, node) {
		int k = output_kind(ctx, item);
		if (k >= 0 && seen[k]) {
			diag_error(ctx->diag, dsl_at(ctx, item), "output '%s' is listed twice", item->text);
			k = -1;
		}
		if (k < 0)
			ok = false;
		else
			seen[k] = true;
	}
	memcpy(out->enabled, seen, sizeof seen);
	return ok;
}

/* One word of `choices`, with "did you mean"; its index, or -1. */
static int lower_choice(struct dsl_ctx *ctx, const struct node *node, const char *path,
			const char *const *choices, const char *listed)
{
	const char *word, *hint;
	if (!dsl_string(ctx, node, path, &word))
		return -1;
	for (int i = 0; choices[i]; i++)
		if (strcmp(word, choices[i]) == 0)
			return i;
	if ((hint = dsl_reporting(ctx) ? dsl_suggest(choices, word) : NULL))
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown %s '%s' (did you mean '%s'?)", path,
			   word, hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown %s '%s': %s", path, word, listed);
	return -1;
}

/* A setting given for a format it does not apply to. */
static bool only_for(struct dsl_ctx *ctx, const struct node *map, const char *key,
		     bool applies, const char *format)
{
	const struct node *v = dsl_lookup(map, key);
	if (!v || applies)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, v->key), "output.rgb.%s applies only to format %s", key,
		   format);
	return false;
}

/* rgb -> png | jpeg | exr
 *      | { format: png, compression?: 0..9 }          (zlib level, default 1)
 *      | { format: jpeg, quality?: 1..100 }           (default 95)
 *      | { format: exr, precision?: half | float }    (linear, default float) */
static bool lower_rgb_file(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out)
{
	static const char *const keys[] = {"format", "compression?", "quality?", "precision?", NULL};
	static const char *const formats[] = {"png", "jpeg", "exr", NULL};
	static const char *const precisions[] = {"half", "float", NULL};
	static const enum plan_file_format files[] = {PLAN_FILE_PNG, PLAN_FILE_JPEG, PLAN_FILE_EXR};
	const char *listed = "rgb is written as png, jpeg or exr";
	const struct node *v;
	if (node->kind == NODE_SCALAR) {
		int f = lower_choice(ctx, node, "output.rgb format", formats, listed);
		if (f >= 0)
			out->format[PLAN_OUT_RGB] = files[f];
		return f >= 0;
	}
	if (!dsl_want_map(ctx, node, "output.rgb"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "output.rgb", keys);
	if (!(v = dsl_lookup(node, "format")))
		return false; /* dsl_check_keys said it is missing */
	int f = lower_choice(ctx, v, "output.rgb format", formats, listed);
	if (f < 0)
		return false;
	out->format[PLAN_OUT_RGB] = files[f];
	ok = only_for(ctx, node, "compression", f == 0, "png") && ok;
	ok = only_for(ctx, node, "quality", f == 1, "jpeg") && ok;
	ok = only_for(ctx, node, "precision", f == 2, "exr") && ok;
	if (f == 0 && (v = dsl_lookup(node, "compression")))
		ok = dsl_int(ctx, v, "output.rgb.compression", RANGE_CLOSED(0, 9), &out->png_compression) && ok;
	if (f == 1 && (v = dsl_lookup(node, "quality")))
		ok = dsl_int(ctx, v, "output.rgb.quality", RANGE_CLOSED(1, 100), &out->jpeg_quality) && ok;
	int p;
	if (f == 2 && (v = dsl_lookup(node, "precision"))) {
		p = lower_choice(ctx, v, "output.rgb.precision", precisions, "it is half or float");
		out->exr_half = p == 0;
		ok = p >= 0 && ok;
	}
	return ok;
}

/* depth -> exr | png | { format: exr | png }
 *          (exr: float32 metres; png: 16-bit millimetres, 0 where rays escaped)
 * normal -> exr | png | { format: exr | png }
 *          (exr: float camera-space vectors; png: 8-bit (n + 1) / 2, 0 where rays escaped) */
static bool lower_exr_or_png(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out,
			     enum plan_output_kind kind, const char *path, const char *listed)
{
	static const char *const keys[] = {"format", NULL};
	static const char *const formats[] = {"exr", "png", NULL};
	char what[64];
	snprintf(what, sizeof what, "%s format", path);
	bool ok = true;
	if (node->kind != NODE_SCALAR) {
		if (!dsl_want_map(ctx, node, path))
			return false;
		ok = dsl_check_keys(ctx, node, path, keys);
		if (!(node = dsl_lookup(node, "format")))
			return false;
	}
	int f = lower_choice(ctx, node, what, formats, listed);
	if (f >= 0)
		out->format[kind] = f == 0 ? PLAN_FILE_EXR : PLAN_FILE_PNG;
	return f >= 0 && ok;
}

/* A scene may come from anywhere, so the folder it names must stay below
 * the working directory: relative, with no '..' part. Writing elsewhere is
 * the user's choice, made with -o on the command line. */
static bool folder_stays_below(struct dsl_ctx *ctx, const struct node *v, const char *folder)
{
	bool up = false;
	for (const char *p = folder; *p; p += strcspn(p, "/"), p += *p == '/') {
		size_t n = strcspn(p, "/");
		up |= n == 2 && p[0] == '.' && p[1] == '.';
	}
	if (folder[0] != '/' && !up)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, v),
		   "output.folder '%s' leaves the working directory: a scene may only name a relative "
		   "folder without '..' (give -o DIR to write elsewhere)", folder);
	return false;
}

/* output -> { folder?: string, write?: write, rgb?: rgb, depth?: depth } */
static bool lower_output(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"folder?", "write?", "rgb?", "depth?", "normal?", NULL};
	struct plan_output *out = &ctx->plan->output;
	const struct node *v;
	if (!dsl_want_map(ctx, node, "output"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "output", keys);
	if ((v = dsl_lookup(node, "folder")))
		ok = dsl_string(ctx, v, "output.folder", &out->folder) && folder_stays_below(ctx, v, out->folder) && ok;
	if ((v = dsl_lookup(node, "write")))
		ok = lower_write(ctx, v, out) && ok;
	if ((v = dsl_lookup(node, "rgb")))
		ok = lower_rgb_file(ctx, v, out) && ok;
	if ((v = dsl_lookup(node, "depth")))
		ok = lower_exr_or_png(ctx, v, out, PLAN_OUT_DEPTH, "output.depth",
				      "depth is written as exr (metres) or png (16-bit millimetres)") && ok;
	if ((v = dsl_lookup(node, "normal")))
		ok = lower_exr_or_png(ctx, v, out, PLAN_OUT_NORMAL, "output.normal",
				      "normals are written as exr (float) or png (8-bit, (n + 1) / 2)") && ok;
	return ok;
}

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
static bool lower_classes(struct dsl_ctx *ctx, const struct node *node)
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
static bool lower_annotate(struct dsl_ctx *ctx, const struct node *node)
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

static void apply_annotate(struct plan *plan)
{
	for (int o = 0; o < plan->object_count; o++)
		plan->objects[o].class_id = annotated(plan, plan->objects[o].class_id);
	for (int g = 0; g < plan->scatter_count; g++)
		plan->scatters[g].class_id = annotated(plan, plan->scatters[g].class_id);
	for (int a = 0; a < plan->asset_count; a++)
		plan->assets[a].class_id = annotated(plan, plan->assets[a].class_id);
}

/* A light's colour: temperature?: dist, in kelvin, default 6500. */
static bool lower_temperature(struct dsl_ctx *ctx, const struct node *node, const char *light,
			      struct plan_dist *out)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	*out = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .lo = {6500, 0, 0},
		.stream = rng_stream_of(dsl_path(path, "%s.temperature", light))};
	if (!(v = dsl_lookup(node, "temperature")))
		return true;
	return dsl_dist(ctx, v, path, 1, RANGE_CLOSED(1000, 40000), out);
}

/* Room for one more light of a kind that holds at most `max`. */
static bool has_room(struct dsl_ctx *ctx, const struct node *node, int count, int max,
		     const char *kind)
{
	if (count < max)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "too many %s lights: at most %d", kind, max);
	return false;
}

/* sphere -> { position: dist3, radius: number, power: dist, temperature?: dist }
 *           (power in watts, at least 0; temperature in kelvin, 1000..40000) */
static bool lower_sphere_light(struct dsl_ctx *ctx, const struct node *node, const char *light)
{
	static const char *const keys[] = {"position", "radius", "power", "temperature?", NULL};
	struct plan *plan = ctx->plan;
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	const struct node *v;
	if (!has_room(ctx, node, plan->sphere_light_count, PLAN_MAX_SPHERE_LIGHTS, "sphere"))
		return false;
	if (!dsl_want_map(ctx, node, dsl_path(where, "%s.sphere", light)))
		return false;
	struct plan_sphere_light *l = &plan->sphere_lights[plan->sphere_light_count++];
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "position")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.position", light), 3, RANGE_ANY, &l->position) && ok;
	if ((v = dsl_lookup(node, "radius")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.radius", light), RANGE_ABOVE(0), &l->radius) && ok;
	if ((v = dsl_lookup(node, "power")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.power", light), 1, RANGE_AT_LEAST(0), &l->power) && ok;
	return lower_temperature(ctx, node, light, &l->temperature) && ok;
}

/* size -> [width, height]   (each greater than 0) */
static bool lower_rect_size(struct dsl_ctx *ctx, const struct node *node, const char *path,
			    struct plan_rect_light *l)
{
	if (node->kind != NODE_SEQ || node->count != 2)
		return dsl_type_error(ctx, node, "a list [width, height]", path);
	bool ok = dsl_float(ctx, node->first, path, RANGE_ABOVE(0), &l->width);
	return dsl_float(ctx, node->last, path, RANGE_ABOVE(0), &l->height) && ok;
}

/* rect -> { position: dist3, rotation?: dist3, size: [width, height],
 *           power: dist, temperature?: dist }
 *         (emits from its -Y side; power in watts, at least 0) */
static bool lower_rect_light(struct dsl_ctx *ctx, const struct node *node, const char *light)
{
	static const char *const keys[] = {"position", "rotation?", "size", "power", "temperature?",
					   NULL};
	struct plan *plan = ctx->plan;
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	const struct node *v;
	if (!has_room(ctx, node, plan->rect_light_count, PLAN_MAX_RECT_LIGHTS, "rect"))
		return false;
	if (!dsl_want_map(ctx, node, dsl_path(where, "%s.rect", light)))
		return false;
	struct plan_rect_light *l = &plan->rect_lights[plan->rect_light_count++];
	l->rotation = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 3};
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "position")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.position", light), 3, RANGE_ANY, &l->position) && ok;
	if ((v = dsl_lookup(node, "rotation")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.rotation", light), 3, RANGE_ANY, &l->rotation) && ok;
	if ((v = dsl_lookup(node, "size")))
		ok = lower_rect_size(ctx, v, dsl_path(path, "%s.size", light), l) && ok;
	if ((v = dsl_lookup(node, "power")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.power", light), 1, RANGE_AT_LEAST(0), &l->power) && ok;
	return lower_temperature(ctx, node, light, &l->temperature) && ok;
}

/* distant -> { direction: dist3, angle?: number, irradiance: dist, temperature?: dist }
 *            (direction towards the light, not zero; angle: the disc's
 *             angular diameter in degrees, (0, 90], default 0.53 as the
 *             sun's; irradiance in W m^-2, at least 0) */
static bool lower_distant_light(struct dsl_ctx *ctx, const struct node *node, const char *light)
{
	static const char *const keys[] = {"direction", "angle?", "irradiance", "temperature?", NULL};
	struct plan *plan = ctx->plan;
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	const struct node *v;
	if (!has_room(ctx, node, plan->distant_light_count, PLAN_MAX_DISTANT_LIGHTS, "distant"))
		return false;
	if (!dsl_want_map(ctx, node, dsl_path(where, "%s.distant", light)))
		return false;
	struct plan_distant_light *l = &plan->distant_lights[plan->distant_light_count++];
	l->angle_deg = 0.53f;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "direction"))) {
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.direction", light), 3, RANGE_ANY, &l->direction) && ok;
		if (l->direction.kind == PLAN_DIST_CONST && v3_len(l->direction.lo) == 0.0f) {
			diag_error(ctx->diag, dsl_at(ctx, v), "%s must not be zero", path);
			ok = false;
		}
	}
	if ((v = dsl_lookup(node, "angle")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.angle", light), RANGE_CLOSED(1e-3, 90),
			       &l->angle_deg) && ok;
	if ((v = dsl_lookup(node, "irradiance")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.irradiance", light), 1, RANGE_AT_LEAST(0),
			      &l->irradiance) && ok;
	return lower_temperature(ctx, node, light, &l->temperature) && ok;
}

/* dome -> { radiance: dist, color?: vec3, image?: string, rotation_y?: dist }
 *         (radiance at least 0, color in [0, 1]; image: an equirectangular
 *          environment, relative to the scene file, that radiance scales) */
static bool lower_dome_light(struct dsl_ctx *ctx, const struct node *node, const char *light)
{
	static const char *const keys[] = {"radiance", "color?", "image?", "rotation_y?", NULL};
	struct plan *plan = ctx->plan;
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	const struct node *v;
	if (plan->has_dome) {
		diag_error(ctx->diag, dsl_at(ctx, node), "a scene has at most one dome light");
		return false;
	}
	if (!dsl_want_map(ctx, node, dsl_path(where, "%s.dome", light)))
		return false;
	plan->has_dome = true;
	plan->dome.color = v3(1, 1, 1);
	plan->dome.rotation_y = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1};
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "radiance")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.radiance", light), 1, RANGE_AT_LEAST(0),
			      &plan->dome.radiance) && ok;
	if ((v = dsl_lookup(node, "color")))
		ok = dsl_vec3(ctx, v, dsl_path(path, "%s.color", light), RANGE_CLOSED(0, 1),
			      &plan->dome.color) && ok;
	if ((v = dsl_lookup(node, "image")))
		ok = (plan->dome.image = dsl_load_texture(ctx, v, dsl_path(path, "%s.image", light))) && ok;
	if ((v = dsl_lookup(node, "rotation_y")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.rotation_y", light), 1, RANGE_ANY,
			      &plan->dome.rotation_y) && ok;
	return ok;
}

static const struct {
	const char *kind;
	bool (*lower)(struct dsl_ctx *ctx, const struct node *node, const char *light);
} light_kinds[] = {
	{"sphere", lower_sphere_light},
	{"rect", lower_rect_light},
	{"distant", lower_distant_light},
	{"dome", lower_dome_light},
};
enum { LIGHT_KINDS = sizeof light_kinds / sizeof light_kinds[0] };

static int light_kind(const char *kind)
{
	for (int k = 0; k < LIGHT_KINDS; k++)
		if (strcmp(kind, light_kinds[k].kind) == 0)
			return k;
	return -1;
}

/* A light's one key names its kind. */
static bool check_light_kind(struct dsl_ctx *ctx, const struct node *node, const char *light)
{
	static const char *const kinds[] = {"sphere", "rect", "distant", "dome", NULL};
	bool ok = true;
	node_each(value, node) {
		const char *kind = value->key->text, *hint;
		if (light_kind(kind) >= 0)
			continue;
		if ((hint = dsl_reporting(ctx) ? dsl_suggest(kinds, kind) : NULL))
			diag_error(ctx->diag, dsl_at(ctx, value->key),
				   "unknown light '%s' in %s (did you mean '%s'?)", kind, light, hint);
		else
			diag_error(ctx->diag, dsl_at(ctx, value->key),
				   "unknown light '%s' in %s: lights are 'sphere', 'rect', 'distant' "
				   "or 'dome'", kind, light);
		ok = false;
	}
	return ok;
}

/* light -> { sphere: sphere } | { rect: rect } | { distant: distant } | { dome: dome } */
static bool lower_light(struct dsl_ctx *ctx, const struct node *node, int index)
{
	char light[DSL_PATH_MAX];
	dsl_path(light, "lights[%d]", index);
	if (!dsl_want_map(ctx, node, light) || !check_light_kind(ctx, node, light))
		return false;
	if (node->count > 1) {
		diag_error(ctx->diag, dsl_at(ctx, node->last->key),
			   "%s is both a %s and a %s light: give each light its own list item",
			   light, node->first->key->text, node->last->key->text);
		return false;
	}
	if (node->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "expected 'sphere', 'rect', 'distant' or 'dome' in %s", light);
		return false;
	}
	return light_kinds[light_kind(node->first->key->text)].lower(ctx, node->first, light);
}
/* lights -> [light, ...] */
static bool lower_lights(struct dsl_ctx *ctx, const struct node *node)
{
	int index = 0;
	bool ok = true;
	if (!dsl_want_seq(ctx, node, "lights"))
		return false;
	node_each(item, node)
		ok = lower_light(ctx, item, index++) && ok;
	return ok;
}

/* Every camera function takes `at`, the camera's path in the scene:
 * "camera", or "cameras.NAME" for a named view. It names the camera in
 * messages and keys its random streams ("cameras.left.position"), so a
 * view draws the same values whatever other cameras the scene declares. */

/* A fixed camera must have somewhere to look and a way to stand up. */
static bool check_view(struct dsl_ctx *ctx, const struct node *node, const struct plan_camera *cam,
		       const char *at)
{
	if (cam->position.kind != PLAN_DIST_CONST || cam->look_at.kind != PLAN_DIST_CONST)
		return true;
	vec3 view = v3_sub(cam->look_at.lo, cam->position.lo);
	if (v3_len(view) == 0.0f) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s.look_at is the camera's own position", at);
		return false;
	}
	if (v3_len(v3_cross(view, cam->up)) == 0.0f) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s.up is parallel to the view direction", at);
		return false;
	}
	return true;
}

/* up -> vec3, not zero */
static bool lower_up(struct dsl_ctx *ctx, const struct node *node, vec3 *up, const char *at)
{
	char path[DSL_PATH_MAX];
	if (!dsl_vec3(ctx, node, dsl_path(path, "%s.up", at), RANGE_ANY, up))
		return false;
	if (v3_len(*up) > 0.0f)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "%s.up must not be zero", at);
	return false;
}

/* orbit -> { target: dist3, azimuth: dist, elevation: dist, distance: dist }
 *          (degrees; azimuth about +Y from +Z, elevation -90..90; distance > 0) */
static bool lower_orbit(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			const char *at)
{
	static const char *const keys[] = {"target", "azimuth", "elevation", "distance", NULL};
	char path[DSL_PATH_MAX], orbit[DSL_PATH_MAX];
	const struct node *v;
	dsl_path(orbit, "%s.orbit", at);
	if (!dsl_want_map(ctx, node, orbit))
		return false;
	bool ok = dsl_check_keys(ctx, node, orbit, keys);
	cam->orbit = true;
	if ((v = dsl_lookup(node, "target")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.target", orbit), 3, RANGE_ANY, &cam->target) && ok;
	if ((v = dsl_lookup(node, "azimuth")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.azimuth", orbit), 1, RANGE_ANY, &cam->azimuth) && ok;
	if ((v = dsl_lookup(node, "elevation")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.elevation", orbit), 1, RANGE_CLOSED(-90, 90),
			      &cam->elevation) && ok;
	if ((v = dsl_lookup(node, "distance")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.distance", orbit), 1, RANGE_ABOVE(0),
			      &cam->distance) && ok;
	return ok;
}

/* A camera that follows another takes that camera's pose: none of its
 * own, and `offset` only with `follow`. */
static bool check_follower(struct dsl_ctx *ctx, const struct node *node, const char *at)
{
	static const char *const pose[] = {"position", "orbit", "look_at", "up", "roll", NULL};
	const struct node *follow = dsl_lookup(node, "follow"), *offset = dsl_lookup(node, "offset");
	if (!follow) {
		if (!offset)
			return true;
		diag_error(ctx->diag, dsl_at(ctx, offset->key), "%s has 'offset' but no 'follow': an offset "
			   "is taken from the camera it follows", at);
		return false;
	}
	for (int i = 0; pose[i]; i++) {
		const struct node *v = dsl_lookup(node, pose[i]);
		if (v) {
			diag_error(ctx->diag, dsl_at(ctx, v->key), "%s follows another camera and takes its pose: "
				   "remove '%s'", at, pose[i]);
			return false;
		}
	}
	return true;
}

/* Exactly one of `position` and `orbit`; at most one of `fov_y` and
 * `focal_length`; `look_at` is required without an orbit. A follower
 * has none of these but its lens. */
static bool check_camera_choices(struct dsl_ctx *ctx, const struct node *node, const char *at)
{
	const struct node *position = dsl_lookup(node, "position"), *orbit = dsl_lookup(node, "orbit");
	const struct node *fov = dsl_lookup(node, "fov_y"), *focal = dsl_lookup(node, "focal_length");
	if (fov && focal) {
		diag_error(ctx->diag, dsl_at(ctx, focal->key),
			   "%s has both 'fov_y' and 'focal_length': give one", at);
		return false;
	}
	if (dsl_lookup(node, "follow") || dsl_lookup(node, "offset"))
		return check_follower(ctx, node, at);
	if (position && orbit) {
		diag_error(ctx->diag, dsl_at(ctx, orbit->key), "%s has both 'position' and 'orbit': give one", at);
		return false;
	}
	if (!position && !orbit) {
		diag_error(ctx->diag, dsl_at(ctx, node), "missing required key 'position' (or 'orbit') in %s", at);
		return false;
	}
	if (!orbit && !dsl_lookup(node, "look_at")) {
		diag_error(ctx->diag, dsl_at(ctx, node), "missing required key 'look_at' in %s", at);
		return false;
	}
	return true;
}

/* The lens: focal_length: dist (mm, > 0), sensor_height?: number (mm, default 24). */
static bool lower_lens(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
		       const char *at)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = true;
	cam->sensor_mm = 24.0f;
	if ((v = dsl_lookup(node, "sensor_height")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.sensor_height", at), RANGE_ABOVE(0), &cam->sensor_mm) && ok;
	if ((v = dsl_lookup(node, "focal_length"))) {
		cam->use_focal = true;
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.focal_length", at), 1, RANGE_ABOVE(0), &cam->focal_mm) && ok;
	}
	return ok;
}

/* One camera's keys, into `cam` (which holds the defaults); `keys` is
 * the list to check, which for a named view also allows `name`. */
static bool lower_one_camera(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			     const char *at, const char *const *keys)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = dsl_check_keys(ctx, node, at, keys);
	ok = ok && check_camera_choices(ctx, node, at);
	if ((v = dsl_lookup(node, "fov_y")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.fov_y", at), RANGE_OPEN(0, 180), &cam->fov_y_deg) && ok;
	ok = lower_lens(ctx, node, cam, at) && ok;
	if ((v = dsl_lookup(node, "position")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.position", at), 3, RANGE_ANY, &cam->position) && ok;
	if ((v = dsl_lookup(node, "orbit")))
		ok = lower_orbit(ctx, v, cam, at) && ok;
	if ((v = dsl_lookup(node, "look_at")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.look_at", at), 3, RANGE_ANY, &cam->look_at) && ok;
	cam->look_at_set = v != NULL;
	if ((v = dsl_lookup(node, "up")))
		ok = lower_up(ctx, v, &cam->up, at) && ok;
	cam->roll = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1,
				       .stream = rng_stream_of(dsl_path(path, "%s.roll", at))};
	if ((v = dsl_lookup(node, "roll")))
		ok = dsl_dist(ctx, v, path, 1, RANGE_ANY, &cam->roll) && ok;
	return ok && (cam->orbit || cam->follows >= 0 || check_view(ctx, node, cam, at));
}

/* camera -> { fov_y?: number | focal_length?: dist, sensor_height?: number,
 *             position: dist3 | orbit: orbit, look_at: dist3, up?: vec3, roll?: dist }
 *           (fov_y in degrees, between 0 and 180 exclusive; roll in degrees) */
static bool lower_camera(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"fov_y?", "focal_length?", "sensor_height?", "position?",
					   "orbit?", "look_at?", "up?", "roll?", NULL};
	if (!dsl_want_map(ctx, node, "camera"))
		return false;
	return lower_one_camera(ctx, node, &ctx->plan->cameras[0], "camera", keys);
}

/* follow?: name (a camera listed before this one), offset?: vec3 (metres
 * along that camera's right, up and back; default 0). The names table
 * holds only the cameras before this one, so a view can only follow an
 * earlier one, and a rig can never be a loop. */
static bool lower_follow(struct dsl_ctx *ctx, const struct node *node, const struct names *names,
			 struct plan_camera *cam, const char *at)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = true;
	cam->follows = -1;
	cam->offset = v3(0, 0, 0);
	const char *followed;
	if ((v = dsl_lookup(node, "follow")) && !dsl_name(ctx, v, dsl_path(path, "%s.follow", at), "camera",
							   &followed)) {
		ok = false;
	} else if (v) {
		const struct name_slot *leader = dsl_names_find(names, v->text);
		const char *hint = leader || !dsl_reporting(ctx) ? NULL : dsl_names_suggest(names, v->text);
		if (leader)
			cam->follows = leader->index;
		else if (hint)
			diag_error(ctx->diag, dsl_at(ctx, v), "unknown camera '%s' to follow (did you mean '%s'?)",
				   v->text, hint);
		else
			diag_error(ctx->diag, dsl_at(ctx, v), "unknown camera '%s' to follow: a view follows one "
				   "listed before it", v->text);
		ok = leader != NULL && ok;
	}
	if ((v = dsl_lookup(node, "offset")))
		ok = dsl_vec3(ctx, v, dsl_path(path, "%s.offset", at), RANGE_ANY, &cam->offset) && ok;
	return ok;
}

/* cameras -> [ { name: name, <the keys of camera> | follow: name, offset?: vec3,
 *                <the lens keys of camera> }, ... ]
 *            (1 to PLAN_MAX_CAMERAS views, names unique)
 * Each view starts from the same defaults as `camera:`; the first is the
 * one --plan and the single-view tools see first. */
static bool lower_cameras(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"name",  "fov_y?", "focal_length?", "sensor_height?", "position?",
					   "orbit?", "look_at?", "up?", "roll?", "follow?", "offset?", NULL};
	struct plan *plan = ctx->plan;
	struct names names;
	if (!dsl_want_seq(ctx, node, "cameras"))
		return false;
	if (node->count < 1 || node->count > PLAN_MAX_CAMERAS) {
		diag_error(ctx->diag, dsl_at(ctx, node), "cameras has %d entries: give 1 to %d", node->count,
			   PLAN_MAX_CAMERAS);
		return false;
	}
	if (!dsl_names_init(&names, ctx->scratch, (size_t)node->count))
		return false;
	struct plan_camera defaults = plan->cameras[0];
	bool ok = true;
	int index = 0;
	node_each(item, node) {
		char at[DSL_PATH_MAX];
		struct plan_camera *cam = &plan->cameras[index];
		*cam = defaults;
		dsl_path(at, "cameras[%d]", index);
		if (!dsl_want_map(ctx, item, at)) {
			ok = false, index++;
			continue;
		}
		/* The view's path is its name; it follows only the cameras
		 * before it, so its own name enters the table last. */
		const struct node *name = dsl_lookup(item, "name");
		if (name && name->kind == NODE_SCALAR)
			dsl_path(at, "cameras.%.*s", (int)name->len, name->text);
		ok = lower_follow(ctx, item, &names, cam, at) && ok;
		if (name && !dsl_define(ctx, &names, name, at, "camera", index, &cam->name))
			ok = false;
		ok = lower_one_camera(ctx, item, cam, at, keys) && ok;
		index++;
	}
	plan->camera_count = index;
	return ok;
}

/* The scene has one `camera` or a list of `cameras`, never both. */
static bool check_cameras(struct dsl_ctx *ctx, const struct node *root)
{
	const struct node *one = dsl_lookup(root, "camera"), *many = dsl_lookup(root, "cameras");
	if (one && many) {
		diag_error(ctx->diag, dsl_at(ctx, many->key),
			   "the scene has both 'camera' and 'cameras': give one");
		return false;
	}
	if (!one && !many) {
		diag_error(ctx->diag, dsl_at(ctx, root), "missing required key 'camera' (or 'cameras') in the scene");
		return false;
	}
	return true;
}

/* Objects and scatter groups share one namespace, sized here for both. */
static bool init_instances(struct dsl_ctx *ctx, const struct node *root)
{
	const struct node *objects = dsl_lookup(root, "objects");
	const struct node *scatter = dsl_lookup(root, "scatter");
	size_t count = (objects ? (size_t)objects->count : 0) + (scatter ? (size_t)scatter->count : 0);
	return dsl_names_init(&ctx->instances, ctx->scratch, count);
}

/* scene -> { render?: render, output?: output, classes: classes, annotate?: annotate,
 *            materials?: materials, assets?: assets, objects?: objects,
 *            scatter?: scatter, lights?: lights, camera: camera | cameras: cameras } */
bool dsl_lower(struct dsl_ctx *ctx, const struct node *root)
{
	static const char *const keys[] = {"render?",  "output?",  "classes", "annotate?", "materials?",
					   "assets?", "objects?", "scatter?", "lights?", "camera?", "cameras?",
					   NULL};
	static const struct {
		const char *key;
		bool (*lower)(struct dsl_ctx *ctx, const struct node *node);
	} sections[] = {
		{"render", lower_render},       {"output", lower_output},
		{"classes", lower_classes},     {"annotate", lower_annotate},
		{"materials", dsl_lower_materials},
		{"assets", dsl_lower_assets},   {"objects", dsl_lower_objects},
		{"scatter", dsl_lower_scatter}, {"lights", lower_lights},
		{"camera", lower_camera},       {"cameras", lower_cameras},
	};
	if (!dsl_want_map(ctx, root, "the scene") || !init_instances(ctx, root))
		return false;
	bool ok = dsl_check_keys(ctx, root, "the scene", keys);
	ok = check_cameras(ctx, root) && ok;
	for (size_t i = 0; i < sizeof sections / sizeof sections[0]; i++) {
		const struct node *node = dsl_lookup(root, sections[i].key);
		if (node)
			ok = sections[i].lower(ctx, node) && ok;
	}
	if (ok)
		apply_annotate(ctx->plan);
	return ok;
}
