/* override.c: `--set PATH=VALUE`, applied to the parsed tree.
 *
 * An override replaces (or adds) one value of the scene before anything is
 * checked, so it is checked exactly like the file's own text: VALUE is
 * parsed as YAML ("50" is a number, "{uniform: [100, 400]}" a
 * distribution), and a wrong value gets the same message it would get in
 * the file. PATH is keys joined by '.', with [i] for the i-th item of a
 * list; in a list of named items (objects, scatter) a key picks the item
 * by its name: "objects.lamp.position".
 *
 *   path -> segment { '.' segment }      segment -> key { '[' index ']' }
 *
 * The value's nodes have line 0, so their messages name "--set" instead
 * of quoting a line of the scene that is not theirs.
 *
 * Each override is also recorded for the dataset's identity: the value as
 * compact YAML (so "[64,64]" and "[64, 64]" are one override) and what the
 * scene had at its place, so a refusal can say "0.5 here, 1 in the
 * folder". */
#include "override.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct cursor {
	struct arena *arena;
	struct diag *diag;
	const char *set; /* the whole argument, for messages */
	const struct node *old; /* what the value replaced, or NULL */
};

static bool fail(const struct cursor *c, const char *why, const char *what)
{
	struct diag_loc where = {"--set", 0, 0};
	diag_error(c->diag, where, "%s: %s '%s'", c->set, why, what);
	return false;
}

static void forget_lines(struct node *node)
{
	node->line = node->col = 0;
	if (node->key)
		node->key->line = node->key->col = 0;
	for (struct node *child = node->first; child; child = child->next)
		forget_lines(child);
}

/* Put `value` where `old` was in `parent` (old may be NULL: append). */
static void put(struct node *parent, struct node *old, struct node *value, struct node *key)
{
	value->key = key;
	if (!old) {
		if (parent->last)
			parent->last->next = value;
		else
			parent->first = value;
		parent->last = value;
		parent->count++;
		return;
	}
	value->next = old->next;
	value->key = old->key;
	if (parent->first == old)
		parent->first = value;
	for (struct node *n = parent->first; n; n = n->next)
		if (n->next == old)
			n->next = value;
	if (parent->last == old)
		parent->last = value;
}

static struct node *new_node(struct arena *arena, enum node_kind kind, const char *text)
{
	struct node *node = arena_alloc(arena, sizeof(*node));
	if (!node)
		return NULL;
	memset(node, 0, sizeof(*node));
	node->kind = kind;
	node->plain = true;
	node->text = text ? arena_strdup(arena, text) : NULL;
	node->len = text ? strlen(text) : 0;
	return node;
}

/* The child of a mapping by key, or of a named list by its `name`. */
static struct node *child_named(struct node *node, const char *key)
{
	for (struct node *child = node->first; child; child = child->next) {
		if (node->kind == NODE_MAP && strcmp(child->key->text, key) == 0)
			return child;
		if (node->kind == NODE_SEQ && child->kind == NODE_MAP) {
			for (struct node *field = child->first; field; field = field->next)
				if (strcmp(field->key->text, "name") == 0 && field->kind == NODE_SCALAR &&
				    strcmp(field->text, key) == 0)
					return child;
		}
	}
	return NULL;
}

static struct node *child_at(struct node *node, long index)
{
	struct node *child = node->first;
	for (long i = 0; child && i < index; i++)
		child = child->next;
	return child;
}

/* Step from *node into `key`; the last step puts `value` there. */
static bool step_key(struct cursor *c, struct node **node, const char *key, struct node *value)
{
	struct node *parent = *node;
	if (parent->kind == NODE_SCALAR)
		return fail(c, "there is no mapping to hold", key);
	struct node *child = child_named(parent, key);
	if (!child && parent->kind == NODE_SEQ)
		return fail(c, "no item of the list is named", key);
	if (!value && child) {
		*node = child;
		return true;
	}
	struct node *k = new_node(c->arena, NODE_SCALAR, key);
	struct node *fresh = value ? value : new_node(c->arena, NODE_MAP, NULL);
	if (!k || !fresh)
		return fail(c, "out of memory at", key);
	if (value)
		c->old = child;
	put(parent, child, fresh, k);
	*node = fresh;
	return true;
}

static bool step_index(struct cursor *c, struct node **node, long index, struct node *value)
{
	struct node *child = (*node)->kind == NODE_SEQ && index >= 0 ? child_at(*node, index) : NULL;
	char number[32];
	snprintf(number, sizeof number, "[%ld]", index);
	if (!child)
		return fail(c, "there is no list item", number);
	if (value) {
		c->old = child;
		put(*node, child, value, NULL);
	}
	*node = value ? value : child;
	return true;
}

/* Walk PATH from the root; the last segment receives `value`. */
static bool walk(struct cursor *c, struct node *root, char *path, struct node *value)
{
	struct node *node = root;
	char *segment = path;
	while (segment) {
		char *dot = strchr(segment, '.');
		if (dot)
			*dot = '\0';
		char *bracket = strchr(segment, '[');
		if (bracket)
			*bracket = '\0';
		if (!*segment && !bracket)
			return fail(c, "empty key in", path);
		bool last_key = !bracket && !dot;
		if (*segment && !step_key(c, &node, segment, last_key ? value : NULL))
			return false;
		while (bracket) {
			char *end;
			long index = strtol(bracket + 1, &end, 10);
			if (end == bracket + 1 || *end != ']')
				return fail(c, "expected [index] in", c->set);
			bracket = end[1] == '[' ? end + 1 : NULL;
			if (!step_index(c, &node, index, !bracket && !dot ? value : NULL))
				return false;
		}
		segment = dot ? dot + 1 : NULL;
	}
	return true;
}

/* A scalar as YAML: as written when it was plain, else double-quoted. */
static void scalar_text(FILE *out, const struct node *node)
{
	if (node->plain) {
		fputs(node->text, out);
		return;
	}
	fputc('"', out);
	for (const char *p = node->text; *p; p++) {
		if (*p == '"' || *p == '\\')
			fputc('\\', out);
		if (*p == '\n')
			fputs("\\n", out);
		else
			fputc(*p, out);
	}
	fputc('"', out);
}

/* A value as compact flow YAML: "[1, 2]", "{uniform: [0, 1]}". */
static void node_text(FILE *out, const struct node *node)
{
	if (node->kind == NODE_SCALAR) {
		scalar_text(out, node);
		return;
	}
	fputc(node->kind == NODE_SEQ ? '[' : '{', out);
	for (const struct node *child = node->first; child; child = child->next) {
		if (child != node->first)
			fputs(", ", out);
		if (node->kind == NODE_MAP) {
			scalar_text(out, child->key);
			fputs(": ", out);
		}
		node_text(out, child);
	}
	fputc(node->kind == NODE_SEQ ? ']' : '}', out);
}

/* node_text into `keep`; NULL for no node (and when out of memory). */
static const char *node_string(struct arena *keep, const struct node *node)
{
	char *text = NULL;
	size_t size = 0;
	FILE *out = node ? open_memstream(&text, &size) : NULL;
	if (!out)
		return NULL;
	node_text(out, node);
	const char *kept = fclose(out) == 0 ? arena_strdup(keep, text) : NULL;
	free(text);
	return kept;
}

/* What the identity records of an applied override. */
static bool record(struct arena *keep, const char *set, const char *path, const struct node *value,
		   const struct node *old, struct plan_override *out)
{
	*out = (struct plan_override){.given = arena_strdup(keep, set), .path = arena_strdup(keep, path),
				      .value = node_string(keep, value), .scene_value = node_string(keep, old)};
	return out->given && out->path && out->value && (!old || out->scene_value);
}

bool dsl_apply_set(struct arena *scratch, struct diag *diag, struct node *root, const char *set,
		   struct arena *keep, struct plan_override *out)
{
	struct cursor c = {scratch, diag, set, NULL};
	const char *eq = strchr(set, '=');
	char *path = arena_strdup(scratch, set);
	if (!eq || eq == set || !path)
		return fail(&c, "expected PATH=VALUE, got", set);
	path[eq - set] = '\0';
	const char *text = eq + 1;
	bool empty;
	const char *scene = diag->source;
	diag->source = text; /* a syntax error quotes the value, not the scene */
	struct node *value = dsl_parse(scratch, diag, "--set", text, strlen(text), &empty);
	diag->source = scene;
	if (!value && empty)
		value = new_node(scratch, NODE_SCALAR, "");
	if (!value)
		return false;
	forget_lines(value);
	const char *whole = arena_strdup(scratch, path); /* walk() cuts `path` up */
	if (!whole || !walk(&c, root, path, value))
		return false;
	if (!record(keep, set, whole, value, c.old, out))
		return fail(&c, "out of memory recording", set);
	return true;
}
