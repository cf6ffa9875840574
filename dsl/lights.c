/* lights.c: the lights section -- sphere, rect and distant lamps and the
 * environment dome, each with its power (or radiance) and colour
 * temperature drawn per frame. */
#include "lower.h"

#include <string.h>

#include "plan_limits.h"
#include "rng.h"

/* A light's value `key` drawn from a distribution. Messages name it as
 * --set does, by the light's kind ("lights[0].sphere.power"); its random
 * stream is keyed without the kind ("lights[0].power"), the key that the
 * draws of every scene with lights are made from, so a scene's frames
 * stay what they are. */
static bool light_dist(struct dsl_ctx *ctx, const struct node *node, const char *where,
		       const char *light, const char *key, int dim, struct range range,
		       struct plan_dist *out)
{
	char path[DSL_PATH_MAX];
	bool ok = dsl_dist(ctx, node, dsl_path(path, "%s.%s", where, key), dim, range, out);
	out->stream = rng_stream_of(dsl_path(path, "%s.%s", light, key));
	return ok;
}

/* A light's colour: temperature?: dist, in kelvin, default 6500. */
static bool lower_temperature(struct dsl_ctx *ctx, const struct node *node, const char *where,
			      const char *light, struct plan_dist *out)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	*out = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .lo = {6500, 0, 0},
		.stream = rng_stream_of(dsl_path(path, "%s.temperature", light))};
	if (!(v = dsl_lookup(node, "temperature")))
		return true;
	return light_dist(ctx, v, where, light, "temperature", 1, RANGE_CLOSED(1000, 40000), out);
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
		ok = light_dist(ctx, v, where, light, "position", 3, RANGE_ANY, &l->position) && ok;
	if ((v = dsl_lookup(node, "radius")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.radius", where), RANGE_ABOVE(0), &l->radius) && ok;
	if ((v = dsl_lookup(node, "power")))
		ok = light_dist(ctx, v, where, light, "power", 1, RANGE_AT_LEAST(0), &l->power) && ok;
	return lower_temperature(ctx, node, where, light, &l->temperature) && ok;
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
		ok = light_dist(ctx, v, where, light, "position", 3, RANGE_ANY, &l->position) && ok;
	if ((v = dsl_lookup(node, "rotation")))
		ok = light_dist(ctx, v, where, light, "rotation", 3, RANGE_ANY, &l->rotation) && ok;
	if ((v = dsl_lookup(node, "size")))
		ok = lower_rect_size(ctx, v, dsl_path(path, "%s.size", where), l) && ok;
	if ((v = dsl_lookup(node, "power")))
		ok = light_dist(ctx, v, where, light, "power", 1, RANGE_AT_LEAST(0), &l->power) && ok;
	return lower_temperature(ctx, node, where, light, &l->temperature) && ok;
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
		ok = light_dist(ctx, v, where, light, "direction", 3, RANGE_ANY, &l->direction) && ok;
		if (l->direction.kind == PLAN_DIST_CONST && v3_len(l->direction.lo) == 0.0f) {
			diag_error(ctx->diag, dsl_at(ctx, v), "%s must not be zero",
				   dsl_path(path, "%s.direction", where));
			ok = false;
		}
	}
	if ((v = dsl_lookup(node, "angle")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.angle", where), RANGE_CLOSED(1e-3, 90),
			       &l->angle_deg) && ok;
	if ((v = dsl_lookup(node, "irradiance")))
		ok = light_dist(ctx, v, where, light, "irradiance", 1, RANGE_AT_LEAST(0),
			      &l->irradiance) && ok;
	return lower_temperature(ctx, node, where, light, &l->temperature) && ok;
}

/* The dome's image: a file, a folder or a choice (dsl_load_texture_set),
 * drawn per frame from the stream keyed as the dome's other values are
 * ("lights[0].image"). */
static bool lower_dome_image(struct dsl_ctx *ctx, const struct node *node, const char *where,
			     const char *light, struct plan_texture_set *set)
{
	char path[DSL_PATH_MAX];
	bool ok = dsl_load_texture_set(ctx, node, dsl_path(path, "%s.image", where), set);
	set->stream = rng_stream_of(dsl_path(path, "%s.image", light));
	return ok;
}

/* dome -> { radiance: dist, color?: vec3, image?: images, rotation_y?: dist }
 *         (radiance at least 0, color in [0, 1]; image: an equirectangular
 *          environment, relative to the scene file, that radiance scales;
 *          a folder or a choice of them draws one per frame) */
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
		ok = light_dist(ctx, v, where, light, "radiance", 1, RANGE_AT_LEAST(0),
			      &plan->dome.radiance) && ok;
	if ((v = dsl_lookup(node, "color")))
		ok = dsl_vec3(ctx, v, dsl_path(path, "%s.color", where), RANGE_CLOSED(0, 1),
			      &plan->dome.color) && ok;
	if ((v = dsl_lookup(node, "image")))
		ok = lower_dome_image(ctx, v, where, light, &plan->dome.image) && ok;
	if ((v = dsl_lookup(node, "rotation_y")))
		ok = light_dist(ctx, v, where, light, "rotation_y", 1, RANGE_ANY,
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
bool dsl_lower_lights(struct dsl_ctx *ctx, const struct node *node)
{
	int index = 0;
	bool ok = true;
	if (!dsl_want_seq(ctx, node, "lights"))
		return false;
	node_each(item, node)
		ok = lower_light(ctx, item, index++) && ok;
	return ok;
}
