/* access.c: typed access to the node tree, every error at its node.
 *
 * YAML gives us strings; the scene wants numbers in ranges, vectors, names
 * and distributions. Each accessor here reads one of those from one node,
 * or says precisely why it cannot ("expected a list of 3 numbers for
 * camera.position, got a mapping") at that node's line and column. Only
 * plain (unquoted) scalars are numbers or booleans: "60" in quotes is a
 * string, as YAML means it. */
#include "lower.h"

#include <ctype.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"

struct diag_loc dsl_at(const struct dsl_ctx *ctx, const struct node *node)
{
	/* Nodes of a --set value have no line in the scene (override.c). */
	return (struct diag_loc){node->line ? ctx->file : "--set", node->line, node->col};
}

const char *dsl_path(char *buf, const char *fmt, ...)
{
	va_list args;
	va_start(args, fmt);
	vsnprintf(buf, DSL_PATH_MAX, fmt, args);
	va_end(args);
	return buf;
}

bool dsl_reporting(const struct dsl_ctx *ctx)
{
	return ctx->diag->max_errors <= 0 || ctx->diag->error_count < ctx->diag->max_errors;
}

static bool is_null(const struct node *node)
{
	return node->kind == NODE_SCALAR && node->plain &&
	       (node->len == 0 || strcmp(node->text, "~") == 0 || strcmp(node->text, "null") == 0 ||
		strcmp(node->text, "Null") == 0 || strcmp(node->text, "NULL") == 0);
}

/* What a node is, for "got ..." in a message. */
static const char *describe(const struct node *node, char *buf, size_t cap)
{
	if (node->kind == NODE_MAP)
		return "a mapping";
	if (node->kind == NODE_SEQ)
		return node->count == 1 ? "a list of 1 item" : (snprintf(buf, cap, "a list of %d items", node->count), buf);
	if (is_null(node))
		return "nothing";
	if (node->len > 40)
		snprintf(buf, cap, "'%.37s...'", node->text);
	else
		snprintf(buf, cap, "'%s'", node->text);
	return buf;
}

bool dsl_type_error(struct dsl_ctx *ctx, const struct node *node, const char *expected,
		    const char *path)
{
	char got[64];
	diag_error(ctx->diag, dsl_at(ctx, node), "expected %s for %s, got %s", expected, path,
		   describe(node, got, sizeof got));
	return false;
}

bool dsl_want_map(struct dsl_ctx *ctx, const struct node *node, const char *path)
{
	return node->kind == NODE_MAP || dsl_type_error(ctx, node, "a mapping", path);
}

bool dsl_want_seq(struct dsl_ctx *ctx, const struct node *node, const char *path)
{
	return node->kind == NODE_SEQ || dsl_type_error(ctx, node, "a list", path);
}

const struct node *dsl_lookup(const struct node *map, const char *key)
{
	node_each(value, map)
		if (strcmp(value->key->text, key) == 0)
			return value;
	return NULL;
}

static bool is_allowed(const char *const *keys, const char *key)
{
	for (; *keys; keys++) {
		size_t len = strcspn(*keys, "?");
		if (strncmp(*keys, key, len) == 0 && key[len] == '\0')
			return true;
	}
	return false;
}

/* Keys the language spells otherwise, because YAML 1.1 readers (PyYAML
 * among them) take `on` and `y` for booleans, so a scene written or
 * round-tripped by them would lose the key: each with its spelling here. */
static const char *const boolean_words[][2] = {{"on", "onto"}, {"y", "height"}};

/* The allowed key (as `keys` spells it) that `word` stands for, or NULL. */
static const char *respelt(const char *word, const char *const *keys)
{
	for (size_t i = 0; i < sizeof boolean_words / sizeof boolean_words[0]; i++) {
		if (strcmp(word, boolean_words[i][0]) != 0)
			continue;
		for (const char *const *k = keys; *k; k++)
			if (strncmp(*k, boolean_words[i][1], strcspn(*k, "?")) == 0 &&
			    strlen(boolean_words[i][1]) == strcspn(*k, "?"))
				return *k;
	}
	return NULL;
}

/* The key `key` is probably a misspelling of, or NULL. */
static const char *misspelt(const struct dsl_ctx *ctx, const char *key, const char *const *keys)
{
	const char *respelling = respelt(key, keys);
	if (respelling)
		return respelling;
	return dsl_reporting(ctx) ? dsl_suggest(keys, key) : NULL;
}

static void unknown_key(struct dsl_ctx *ctx, const struct node *key, const char *path,
			const char *const *keys)
{
	const char *hint = misspelt(ctx, key->text, keys);
	if (hint)
		diag_error(ctx->diag, dsl_at(ctx, key), "unknown key '%s' in %s (did you mean '%.*s'?)",
			   key->text, path, (int)strcspn(hint, "?"), hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, key), "unknown key '%s' in %s", key->text, path);
}

/* A missing key that an unknown key was taken for has been reported. */
static bool suggested(const struct dsl_ctx *ctx, const struct node *map, const char *wanted,
		      const char *const *keys)
{
	node_each(value, map) {
		const char *hint = is_allowed(keys, value->key->text) ? NULL
			: misspelt(ctx, value->key->text, keys);
		if (hint && strcmp(hint, wanted) == 0)
			return true;
	}
	return false;
}

bool dsl_check_keys(struct dsl_ctx *ctx, const struct node *map, const char *path,
		    const char *const *keys)
{
	bool ok = true;
	node_each(value, map) {
		if (!is_allowed(keys, value->key->text)) {
			unknown_key(ctx, value->key, path, keys);
			ok = false;
		}
	}
	for (const char *const *key = keys; *key; key++) {
		if (strchr(*key, '?') || dsl_lookup(map, *key))
			continue;
		if (ok || !suggested(ctx, map, *key, keys))
			diag_error(ctx->diag, dsl_at(ctx, map), "missing required key '%s' in %s",
				   *key, path);
		ok = false;
	}
	return ok;
}

/* ---- Scalars ------------------------------------------------------------ */

/* A decimal number as YAML and JSON write it: [+-] digits [. digits] [e
 * [+-] digits]. strtod alone would also take "0x1p3", "inf" and " 7". */
static bool looks_numeric(const char *s, size_t len)
{
	size_t i = 0, digits = 0;
	if (i < len && (s[i] == '+' || s[i] == '-'))
		i++;
	for (; i < len && isdigit((unsigned char)s[i]); i++)
		digits++;
	if (i < len && s[i] == '.')
		for (i++; i < len && isdigit((unsigned char)s[i]); i++)
			digits++;
	if (digits == 0)
		return false;
	if (i < len && (s[i] == 'e' || s[i] == 'E')) {
		i++;
		if (i < len && (s[i] == '+' || s[i] == '-'))
			i++;
		if (i >= len || !isdigit((unsigned char)s[i]))
			return false;
		while (i < len && isdigit((unsigned char)s[i]))
			i++;
	}
	return i == len;
}

/* "between 0 and 1", "greater than 0", ... */
static const char *describe_range(struct range r, char *buf, size_t cap)
{
	bool has_min = r.min > -FLT_MAX, has_max = r.max < FLT_MAX;
	const char *above = r.min_open ? "greater than" : "at least";
	const char *below = r.max_open ? "less than" : "at most";
	if (has_min && has_max && !r.min_open && !r.max_open)
		snprintf(buf, cap, "between %g and %g", r.min, r.max);
	else if (has_min && has_max)
		snprintf(buf, cap, "%s %g and %s %g", above, r.min, below, r.max);
	else if (has_min)
		snprintf(buf, cap, "%s %g", above, r.min);
	else
		snprintf(buf, cap, "%s %g", below, r.max);
	return buf;
}

static bool in_range(struct range r, double v)
{
	return (r.min_open ? v > r.min : v >= r.min) && (r.max_open ? v < r.max : v <= r.max);
}

static bool check_range(struct dsl_ctx *ctx, const struct node *node, const char *path,
			struct range range, double v)
{
	char want[96];
	if (in_range(range, v))
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "%s must be %s, got %g", path,
		   describe_range(range, want, sizeof want), v);
	return false;
}

/* The number a node holds, range unchecked. */
static bool read_number(struct dsl_ctx *ctx, const struct node *node, const char *path,
			double *out)
{
	if (node->kind != NODE_SCALAR || !node->plain || !looks_numeric(node->text, node->len))
		return dsl_type_error(ctx, node, "a number", path);
	*out = strtod(node->text, NULL);
	if (fabs(*out) > FLT_MAX) {
		diag_error(ctx->diag, dsl_at(ctx, node), "number %s is too large for %s",
			   node->text, path);
		return false;
	}
	return true;
}

bool dsl_number(struct dsl_ctx *ctx, const struct node *node, const char *path,
		struct range range, double *out)
{
	return read_number(ctx, node, path, out) && check_range(ctx, node, path, range, *out);
}

bool dsl_float(struct dsl_ctx *ctx, const struct node *node, const char *path,
	       struct range range, float *out)
{
	double v;
	if (!dsl_number(ctx, node, path, range, &v))
		return false;
	*out = (float)v;
	return true;
}

bool dsl_int(struct dsl_ctx *ctx, const struct node *node, const char *path,
	     struct range range, int *out)
{
	double v;
	if (!read_number(ctx, node, path, &v))
		return false;
	if (v != floor(v))
		return dsl_type_error(ctx, node, "an integer", path);
	if (!check_range(ctx, node, path, range, v))
		return false;
	/* The ranges are doubles; beyond int the conversion is undefined. */
	if (v < INT_MIN || v > INT_MAX) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s %.0f is beyond what an integer holds "
			   "(%d to %d)", path, v, INT_MIN, INT_MAX);
		return false;
	}
	*out = (int)v;
	return true;
}

bool dsl_bool(struct dsl_ctx *ctx, const struct node *node, const char *path, bool *out)
{
	bool plain = node->kind == NODE_SCALAR && node->plain;
	if (plain && (strcmp(node->text, "true") == 0 || strcmp(node->text, "false") == 0)) {
		*out = node->text[0] == 't';
		return true;
	}
	return dsl_type_error(ctx, node, "true or false", path);
}

static bool is_text(const struct node *node)
{
	return node->kind == NODE_SCALAR && !is_null(node) && strlen(node->text) == node->len;
}

bool dsl_string(struct dsl_ctx *ctx, const struct node *node, const char *path,
		const char **out)
{
	if (!is_text(node))
		return dsl_type_error(ctx, node, "a string", path);
	*out = arena_strdup(&ctx->plan->arena, node->text);
	return *out != NULL;
}

static bool valid_name(const char *s, size_t len)
{
	if (len == 0 || len > DSL_MAX_NAME || !(isalpha((unsigned char)s[0]) || s[0] == '_'))
		return false;
	for (size_t i = 1; i < len; i++)
		if (!isalnum((unsigned char)s[i]) && s[i] != '_' && s[i] != '-')
			return false;
	return true;
}

bool dsl_name(struct dsl_ctx *ctx, const struct node *node, const char *path,
	      const char *what, const char **out)
{
	*out = NULL;
	if (!is_text(node))
		return dsl_type_error(ctx, node, "a name", path);
	*out = node->text;
	if (valid_name(node->text, node->len))
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node),
		   "invalid %s name '%.*s': use up to %d letters, digits, '_' and '-', "
		   "starting with a letter or '_'",
		   what, node->len > 40 ? 40 : (int)node->len, node->text, DSL_MAX_NAME);
	return false;
}

/* ---- Vectors ------------------------------------------------------------ */

bool dsl_want_list(struct dsl_ctx *ctx, const struct node *node, const char *path, int n,
		   const char *expected)
{
	return (node->kind == NODE_SEQ && node->count == n) ||
	       dsl_type_error(ctx, node, expected, path);
}

bool dsl_vec3(struct dsl_ctx *ctx, const struct node *node, const char *path,
	      struct range range, vec3 *out)
{
	if (!dsl_want_list(ctx, node, path, 3, "a list of 3 numbers"))
		return false;
	double v[3];
	bool ok = true;
	int i = 0;
	node_each(item, node)
		ok = dsl_number(ctx, item, path, range, &v[i++]) && ok;
	if (ok)
		*out = v3((float)v[0], (float)v[1], (float)v[2]);
	return ok;
}

bool dsl_interval(struct dsl_ctx *ctx, const struct node *node, const char *path,
		  float out[2])
{
	if (!dsl_want_list(ctx, node, path, 2, "a list [min, max]"))
		return false;
	double lo, hi;
	if (!dsl_number(ctx, node->first, path, RANGE_ANY, &lo) ||
	    !dsl_number(ctx, node->last, path, RANGE_ANY, &hi))
		return false;
	if (lo > hi) {
		diag_error(ctx->diag, dsl_at(ctx, node), "min %g is greater than max %g in %s", lo,
			   hi, path);
		return false;
	}
	out[0] = (float)lo, out[1] = (float)hi;
	return true;
}

bool dsl_define(struct dsl_ctx *ctx, struct names *names, const struct node *node,
		const char *path, const char *what, int index, const char **name)
{
	const char *text;
	bool ok = dsl_name(ctx, node, path, what, &text);
	*name = arena_strdup(&ctx->plan->arena, text ? text : "?");
	if (!*name || !text)
		return false;
	const struct name_slot *taken = dsl_names_add(names, *name, index, node);
	if (taken) {
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "%s name '%s' is already used at line %d, column %d", what, *name,
			   taken->where->line, taken->where->col);
		ok = false;
	}
	return ok;
}

bool dsl_ref(struct dsl_ctx *ctx, const struct node *node, const char *path,
	     const struct names *names, const char *what, int *index)
{
	if (!is_text(node))
		return dsl_type_error(ctx, node, "a name", path);
	const struct name_slot *slot = dsl_names_find(names, node->text);
	if (slot) {
		*index = slot->index;
		return true;
	}
	if (names == &ctx->classes && ctx->classes_unread)
		return false; /* the class file's error said it all */
	const char *hint = dsl_reporting(ctx) ? dsl_names_suggest(names, node->text) : NULL;
	if (hint)
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown %s '%s' (did you mean '%s'?)", what,
			   node->text, hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown %s '%s'", what, node->text);
	return false;
}
