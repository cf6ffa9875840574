/* dist.c: distributions -- a number or vector that may vary per frame.
 *
 * Wherever the scene expects a value it accepts a distribution of it: a
 * constant, or a one-key mapping naming the law ({uniform: [min, max]},
 * {normal: {mean, std, clamp}}, {log_uniform: ...}, {choice: [...]}). The
 * path of the key is the distribution's random stream (rng_stream_of), so
 * which values a distribution draws depends on where it is written, never
 * on how many other distributions the scene has. The laws themselves are
 * drawn in sample.c; here they are only checked and stored. */
#include "lower.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rng.h"

bool dsl_value(struct dsl_ctx *ctx, const struct node *node, const char *path, int dim,
	       struct range range, vec3 *out)
{
	double x;
	if (dim == 3)
		return dsl_vec3(ctx, node, path, range, out);
	if (!dsl_number(ctx, node, path, range, &x))
		return false;
	*out = v3((float)x, 0, 0);
	return true;
}

static bool check_order(struct dsl_ctx *ctx, const struct node *node, const char *path,
			int dim, vec3 lo, vec3 hi)
{
	const float l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
	static const char axis[] = "xyz";
	for (int i = 0; i < dim; i++) {
		if (l[i] <= h[i])
			continue;
		if (dim == 1)
			diag_error(ctx->diag, dsl_at(ctx, node), "min %g is greater than max %g in %s",
				   l[i], h[i], path);
		else
			diag_error(ctx->diag, dsl_at(ctx, node),
				   "min %c %g is greater than max %c %g in %s", axis[i], l[i],
				   axis[i], h[i], path);
		return false;
	}
	return true;
}

/* bounds -> [min, max], each a value of the distribution's dimension */
static bool read_bounds(struct dsl_ctx *ctx, const struct node *list, const char *path,
			int dim, struct range range, vec3 *lo, vec3 *hi)
{
	if (!dsl_want_list(ctx, list, path, 2, "a list [min, max]"))
		return false;
	bool ok = dsl_value(ctx, list->first, path, dim, range, lo);
	ok = dsl_value(ctx, list->last, path, dim, range, hi) && ok;
	return ok && check_order(ctx, list, path, dim, *lo, *hi);
}

static bool check_integral(struct dsl_ctx *ctx, const struct node *node, const char *path,
			   float v)
{
	return v == floorf(v) || dsl_type_error(ctx, node, "an integer", path);
}

/* uniform_int -> [a, b], integers, a <= b */
static bool read_uniform_int(struct dsl_ctx *ctx, const struct node *list, const char *path,
			     struct range range, struct plan_dist *out)
{
	if (!read_bounds(ctx, list, path, 1, range, &out->lo, &out->hi))
		return false;
	bool ok = check_integral(ctx, list->first, path, out->lo.x);
	return check_integral(ctx, list->last, path, out->hi.x) && ok;
}

/* log_uniform -> [min, max], 0 < min <= max */
static bool read_log_uniform(struct dsl_ctx *ctx, const struct node *list, const char *path,
			     int dim, struct range range, struct plan_dist *out)
{
	if (range.min < 0 || (range.min == 0 && !range.min_open))
		range = (struct range){0, range.max, true, range.max_open};
	return read_bounds(ctx, list, path, dim, range, &out->lo, &out->hi);
}

/* The closed interval a normal is clamped to when the scene gives none. */
static void range_as_clamp(struct range range, int dim, struct plan_dist *out)
{
	float lo = (float)range.min, hi = (float)range.max;
	if (range.min_open)
		lo = nextafterf(lo, FLT_MAX);
	if (range.max_open)
		hi = nextafterf(hi, -FLT_MAX);
	out->clamp_lo = dim == 3 ? v3(lo, lo, lo) : v3(lo, 0, 0);
	out->clamp_hi = dim == 3 ? v3(hi, hi, hi) : v3(hi, 0, 0);
}

/* normal -> {mean: value, std: value, clamp?: [min, max]}   (std >= 0) */
static bool read_normal(struct dsl_ctx *ctx, const struct node *node, const char *path,
			int dim, struct range range, struct plan_dist *out)
{
	static const char *const keys[] = {"mean", "std", "clamp?", NULL};
	const struct node *v;
	char sub[DSL_PATH_MAX];
	if (!dsl_want_map(ctx, node, dsl_path(sub, "%s.normal", path)))
		return false;
	bool ok = dsl_check_keys(ctx, node, sub, keys);
	range_as_clamp(range, dim, out);
	if ((v = dsl_lookup(node, "mean")))
		ok = dsl_value(ctx, v, path, dim, range, &out->lo) && ok;
	if ((v = dsl_lookup(node, "std")))
		ok = dsl_value(ctx, v, dsl_path(sub, "%s.normal.std", path), dim, RANGE_AT_LEAST(0),
			       &out->hi) && ok;
	if ((v = dsl_lookup(node, "clamp")))
		ok = read_bounds(ctx, v, dsl_path(sub, "%s.normal.clamp", path), dim, range,
				 &out->clamp_lo, &out->clamp_hi) && ok;
	return ok;
}

const float *dsl_equal_weights(struct dsl_ctx *ctx, int count)
{
	float *cumulative = arena_alloc(&ctx->plan->arena, (size_t)count * sizeof(float));
	for (int i = 0; cumulative && i < count; i++)
		cumulative[i] = i == count - 1 ? 1.0f : (float)(i + 1) / (float)count;
	return cumulative;
}

bool dsl_weights(struct dsl_ctx *ctx, const struct node *node, const char *path, int count,
		 const float **cumulative)
{
	char want[64];
	snprintf(want, sizeof want, "a list of %d weights", count);
	if (!dsl_want_list(ctx, node, path, count, want))
		return false;
	float *sums = arena_alloc(&ctx->plan->arena, (size_t)count * sizeof(float));
	double total = 0, w;
	bool ok = sums != NULL;
	int i = 0;
	node_each(item, node) {
		ok = dsl_number(ctx, item, path, RANGE_AT_LEAST(0), &w) && ok;
		total += ok ? w : 0;
		if (sums)
			sums[i++] = (float)total;
	}
	if (ok && total <= 0) {
		diag_error(ctx->diag, dsl_at(ctx, node), "the weights in %s are all 0", path);
		return false;
	}
	for (i = 0; ok && i < count; i++)
		sums[i] = i == count - 1 ? 1.0f : (float)(sums[i] / total);
	*cumulative = sums;
	return ok;
}

/* choice -> [value, ...] (at least one), weights?: [...] in the same mapping */
static bool read_choice(struct dsl_ctx *ctx, const struct node *map, const struct node *list,
			const char *path, int dim, struct range range, bool integers,
			struct plan_dist *out)
{
	char sub[DSL_PATH_MAX];
	if (!dsl_want_seq(ctx, list, dsl_path(sub, "%s.choice", path)))
		return false;
	if (list->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, list), "%s is empty: list at least one value", sub);
		return false;
	}
	vec3 *values = arena_alloc(&ctx->plan->arena, (size_t)list->count * sizeof(vec3));
	if (!values)
		return false;
	bool ok = true;
	int i = 0;
	node_each(item, list) {
		bool read = dsl_value(ctx, item, path, dim, range, &values[i]);
		ok = read && (!integers || check_integral(ctx, item, path, values[i].x)) && ok;
		i++;
	}
	const struct node *weights = dsl_lookup(map, "weights");
	out->choices = values;
	out->choice_count = list->count;
	if (weights)
		return dsl_weights(ctx, weights, dsl_path(sub, "%s.weights", path), list->count,
				   &out->cumulative) && ok;
	return (out->cumulative = dsl_equal_weights(ctx, list->count)) && ok;
}

/* Which laws a key accepts: every law for a float, fewer for a count. */
enum law_set { LAWS_FLOAT, LAWS_VECTOR, LAWS_COUNT };

static const char *const *laws_of(enum law_set set)
{
	static const char *const floats[] = {"uniform", "uniform_int", "normal", "log_uniform", "choice", NULL};
	static const char *const vectors[] = {"uniform", "normal", "log_uniform", "choice", NULL};
	static const char *const counts[] = {"uniform_int", "choice", NULL};
	return set == LAWS_FLOAT ? floats : set == LAWS_VECTOR ? vectors : counts;
}

static void unknown_law(struct dsl_ctx *ctx, const struct node *key, const char *path,
			const char *const *laws)
{
	const char *hint = dsl_reporting(ctx) ? dsl_suggest(laws, key->text) : NULL;
	char list[128] = "";
	for (const char *const *l = laws; *l; l++)
		snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s",
			 l == laws ? "" : l[1] ? ", " : " or ", *l);
	if (hint)
		diag_error(ctx->diag, dsl_at(ctx, key), "unknown distribution '%s' for %s (did you mean '%s'?)",
			   key->text, path, hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, key), "unknown distribution '%s' for %s: use %s",
			   key->text, path, list);
}

/* The keys a choice's mapping may have besides its law. */
static bool is_choice_key(const char *key)
{
	static const char *const choice_keys[] = {"weights?", NULL};
	for (const char *const *k = choice_keys; *k; k++)
		if (strncmp(*k, key, strcspn(*k, "?")) == 0 && key[strcspn(*k, "?")] == '\0')
			return true;
	return false;
}

/* The mapping's one law key; other keys are reported (weights go with choice). */
static const struct node *find_law(struct dsl_ctx *ctx, const struct node *node,
				   const char *path, const char *const *laws)
{
	const struct node *law = NULL;
	bool ok = true;
	node_each(value, node) {
		const char *key = value->key->text;
		bool known = false;
		for (const char *const *l = laws; *l; l++)
			known = known || strcmp(*l, key) == 0;
		if (known && law) {
			diag_error(ctx->diag, dsl_at(ctx, value->key), "%s has two distributions, '%s' and '%s'",
				   path, law->key->text, key);
			return NULL;
		}
		if (known)
			law = value;
		else if (!is_choice_key(key))
			unknown_law(ctx, value->key, path, laws), ok = false;
	}
	if (!law && ok)
		diag_error(ctx->diag, dsl_at(ctx, node), "expected {%s: [min, max]} for %s, got %s", laws[0],
			   path, node->count ? "a mapping without a distribution" : "an empty mapping");
	const struct node *weights = dsl_lookup(node, "weights");
	if (law && ok && weights && strcmp(law->key->text, "choice") != 0) {
		diag_error(ctx->diag, dsl_at(ctx, weights->key), "'weights' in %s go with 'choice', not '%s'",
			   path, law->key->text);
		return NULL;
	}
	return ok ? law : NULL;
}

static bool read_law(struct dsl_ctx *ctx, const struct node *node, const char *path, int dim,
		     struct range range, enum law_set set, struct plan_dist *out)
{
	const struct node *law = find_law(ctx, node, path, laws_of(set));
	if (!law)
		return false;
	const char *name = law->key->text;
	if (strcmp(name, "uniform") == 0) {
		out->kind = PLAN_DIST_UNIFORM;
		return read_bounds(ctx, law, path, dim, range, &out->lo, &out->hi);
	}
	if (strcmp(name, "uniform_int") == 0) {
		out->kind = PLAN_DIST_UNIFORM_INT;
		return read_uniform_int(ctx, law, path, range, out);
	}
	if (strcmp(name, "normal") == 0) {
		out->kind = PLAN_DIST_NORMAL;
		return read_normal(ctx, law, path, dim, range, out);
	}
	if (strcmp(name, "log_uniform") == 0) {
		out->kind = PLAN_DIST_LOG_UNIFORM;
		return read_log_uniform(ctx, law, path, dim, range, out);
	}
	out->kind = PLAN_DIST_CHOICE;
	return read_choice(ctx, node, law, path, dim, range, set == LAWS_COUNT, out);
}

bool dsl_dist(struct dsl_ctx *ctx, const struct node *node, const char *path, int dim,
	      struct range range, struct plan_dist *out)
{
	*out = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = dim, .stream = rng_stream_of(path)};
	if (node->kind == NODE_MAP)
		return read_law(ctx, node, path, dim, range, dim == 3 ? LAWS_VECTOR : LAWS_FLOAT, out);
	if (dim == 3 && node->kind != NODE_SEQ)
		return dsl_type_error(ctx, node, "a list of 3 numbers or {uniform: [min, max]}", path);
	if (dim == 1 && node->kind != NODE_SCALAR)
		return dsl_type_error(ctx, node, "a number or {uniform: [min, max]}", path);
	return dsl_value(ctx, node, path, dim, range, &out->lo);
}

bool dsl_count(struct dsl_ctx *ctx, const struct node *node, const char *path,
	       struct range range, struct plan_dist *out)
{
	*out = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .stream = rng_stream_of(path)};
	if (node->kind == NODE_MAP)
		return read_law(ctx, node, path, 1, range, LAWS_COUNT, out);
	if (node->kind != NODE_SCALAR)
		return dsl_type_error(ctx, node, "an integer or {uniform_int: [min, max]}", path);
	int n;
	if (!dsl_int(ctx, node, path, range, &n))
		return false;
	out->lo.x = (float)n;
	return true;
}
