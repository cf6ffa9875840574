/* identity.c: two dataset.json texts compared part by part (identity.h).
 *
 * The parts are compared in the order a user is most likely to have
 * changed them, and the first difference is the message: the program,
 * the seed, the scene text, the overrides, the files the scene reads, the
 * views. Overrides are compared by their effect, path by path: a path set
 * on one side only has, on the other, the value the scene itself gives
 * it, so `--set render.exposure=0.5` against none reads "0.5 here, 1 in
 * the folder". */
#include "identity.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct side {
	json_t *root;
	const char *where;
};

/* A member as text for a message: strings as they are, others as JSON. */
static char *member_text(json_t *root, const char *key)
{
	json_t *value = json_object_get(root, key);
	if (!value)
		return strdup("none");
	if (json_is_string(value))
		return strdup(json_string_value(value));
	return json_dumps(value, JSON_COMPACT | JSON_ENCODE_ANY);
}

/* A plain member (version, seed, scene hash, views): equal, or a message. */
static bool same_member(const struct side *a, const struct side *b, const char *key,
			const char *what, char *why, size_t size)
{
	json_t *x = json_object_get(a->root, key), *y = json_object_get(b->root, key);
	if ((!x && !y) || (x && y && json_equal(x, y)))
		return true;
	char *tx = member_text(a->root, key), *ty = member_text(b->root, key);
	snprintf(why, size, "%s: %s %s, %s %s", what, tx ? tx : "?", a->where, ty ? ty : "?", b->where);
	free(tx);
	free(ty);
	return false;
}

/* The path of an override: its "resolved" up to the first '='. */
static size_t override_path(json_t *o, const char **path)
{
	*path = json_string_value(json_object_get(o, "resolved"));
	const char *eq = *path ? strchr(*path, '=') : NULL;
	return eq ? (size_t)(eq - *path) : 0;
}

/* The value side `s` gives `path`: its last override of it, else what the
 * scene has there (as `other` recorded it), else "nothing". */
static const char *value_at(json_t *mine, json_t *other, const char *path, size_t n)
{
	const char *found = NULL, *p;
	size_t i;
	json_t *o;
	json_array_foreach(mine, i, o)
		if (override_path(o, &p) == n && strncmp(p, path, n) == 0)
			found = p + n + 1;
	if (found)
		return found;
	json_array_foreach(other, i, o) {
		if (override_path(o, &p) == n && strncmp(p, path, n) == 0) {
			const char *scene = json_string_value(json_object_get(o, "scene_value"));
			return scene ? scene : "not set (the default)";
		}
	}
	return "nothing";
}

/* One path's effect on both sides; false with a message when it differs. */
static bool same_path(const struct side *a, const struct side *b, json_t *oa, json_t *ob, json_t *o,
		      char *why, size_t size)
{
	const char *path;
	size_t n = override_path(o, &path);
	if (!n)
		return true;
	const char *va = value_at(oa, ob, path, n), *vb = value_at(ob, oa, path, n);
	if (strcmp(va, vb) == 0)
		return true;
	snprintf(why, size, "override %.*s: %s %s, %s %s", (int)n, path, va, a->where, vb, b->where);
	return false;
}

static bool same_overrides(const struct side *a, const struct side *b, char *why, size_t size)
{
	json_t *oa = json_object_get(a->root, "overrides"), *ob = json_object_get(b->root, "overrides");
	size_t i;
	json_t *o;
	json_array_foreach(oa, i, o)
		if (!same_path(a, b, oa, ob, o, why, size))
			return false;
	json_array_foreach(ob, i, o)
		if (!same_path(a, b, oa, ob, o, why, size))
			return false;
	/* The same values by another order of overlapping paths. */
	bool same = json_array_size(oa) == json_array_size(ob);
	for (i = 0; same && i < json_array_size(oa); i++)
		same = json_equal(json_object_get(json_array_get(oa, i), "resolved"),
				  json_object_get(json_array_get(ob, i), "resolved"));
	if (!same)
		snprintf(why, size, "overrides: %zu %s, %zu %s, in another order", json_array_size(oa),
			 a->where, json_array_size(ob), b->where);
	return same;
}

/* The hash `side` records for the input `path`, or NULL. */
static const char *input_hash(json_t *inputs, const char *path)
{
	size_t i;
	json_t *input;
	json_array_foreach(inputs, i, input)
		if (json_is_string(json_object_get(input, "path")) &&
		    strcmp(json_string_value(json_object_get(input, "path")), path) == 0)
			return json_string_value(json_object_get(input, "hash"));
	return NULL;
}

/* Every input of `a` read by `b` with the same contents. */
static bool inputs_within(const struct side *a, const struct side *b, char *why, size_t size)
{
	json_t *ia = json_object_get(a->root, "inputs"), *ib = json_object_get(b->root, "inputs");
	size_t i;
	json_t *input;
	json_array_foreach(ia, i, input) {
		const char *path = json_string_value(json_object_get(input, "path"));
		const char *ha = json_string_value(json_object_get(input, "hash"));
		const char *hb = path ? input_hash(ib, path) : NULL;
		if (!path || !ha)
			continue;
		if (!hb) {
			snprintf(why, size, "file %s: read %s, not %s", path, a->where, b->where);
			return false;
		}
		if (strcmp(ha, hb) != 0) {
			snprintf(why, size, "file %s: its contents differ (hash %s %s, %s %s)", path, ha,
				 a->where, hb, b->where);
			return false;
		}
	}
	return true;
}

bool identity_same(const char *a, const char *a_where, const char *b, const char *b_where,
		   char *why, size_t why_size)
{
	struct side x = {json_loads(a, 0, NULL), a_where}, y = {json_loads(b, 0, NULL), b_where};
	bool same = x.root && y.root;
	if (!same)
		snprintf(why, why_size, "dataset.json %s is not JSON", x.root ? b_where : a_where);
	same = same && same_member(&x, &y, "sdgc_version", "sdgc version", why, why_size) &&
	       same_member(&x, &y, "seed", "seed", why, why_size) &&
	       same_member(&x, &y, "scene_hash", "scene text (its hash)", why, why_size) &&
	       same_overrides(&x, &y, why, why_size) && inputs_within(&x, &y, why, why_size) &&
	       inputs_within(&y, &x, why, why_size) && same_member(&x, &y, "views", "views", why, why_size);
	json_decref(x.root);
	json_decref(y.root);
	return same;
}

char *identity_shell_word(const char *text)
{
	static const char plain[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
				    "0123456789@%+=:,./-_";
	if (text[0] && strspn(text, plain) == strlen(text))
		return strdup(text);
	char *out = malloc(4 * strlen(text) + 3), *o = out;
	if (!out)
		return NULL;
	*o++ = '\'';
	for (const char *p = text; *p; p++) {
		if (*p == '\'') {
			memcpy(o, "'\\''", 4);
			o += 4;
		} else {
			*o++ = *p;
		}
	}
	*o++ = '\'';
	*o = '\0';
	return out;
}
