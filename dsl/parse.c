/* parse.c: libyaml's event stream -> a node tree that keeps line:column.
 *
 * libyaml reports a document as a flat stream of events (mapping start,
 * scalar, ..., mapping end). We fold them into a tree with an explicit
 * stack (each open collection points at its parent), so no input, however
 * deeply nested, can overflow the C stack. Only what YAML itself gets wrong
 * is reported here: syntax errors, duplicate keys, aliases and tags. What
 * the scene means is access.c's business.
 *
 * Nesting is capped at MAX_DEPTH: libyaml's time grows with the square of
 * the depth of flow collections ("[[[[..."), and no scene needs more than
 * a handful of levels.
 *
 * Anchors and aliases are expanded: an alias becomes a copy of the node
 * its anchor named, and a mapping key `<<` merges a mapping (or a list of
 * them) into its own, keys already there winning, as YAML 1.1's merge key
 * does. A copy keeps the lines and columns of the anchored text, so an
 * error in it points where it was written.
 *
 * Every node is counted, the copies included, against MAX_NODES: a
 * "billion laughs" document, whose expansion is exponential in its size,
 * and a plain list of millions of items both stop with one error at the
 * node past the bound, before the tree fills memory. */
#include "node.h"

#include <stdlib.h>
#include <string.h>

#include <yaml.h>

#include "plan_limits.h"

/* The bounds of plan_limits.h: nesting depth and nodes after alias expansion. */
#define MAX_DEPTH plan_limits.yaml_depth
#define MAX_NODES plan_limits.yaml_nodes

/* An anchor and the finished node it names. */
struct anchor {
	struct anchor *next;
	const char *name;
	const struct node *node;
};

struct builder {
	struct arena *arena;
	struct diag *diag;
	const char *file;
	const char *text;
	size_t length;
	struct node *root;
	struct node *open;  /* the innermost collection not yet closed */
	int depth;          /* collections open */
	int documents;
	struct anchor *anchors; /* most recent first: a later anchor of the same name wins */
	long nodes;             /* made so far, alias copies included */
	bool failed;        /* an error was reported: no tree */
	bool stop;          /* the end, or an error after which parsing is pointless */
};

static struct diag_loc mark_loc(const struct builder *b, yaml_mark_t mark)
{
	return (struct diag_loc){b->file, (int)mark.line + 1, (int)mark.column + 1};
}

static struct diag_loc node_loc(const struct builder *b, const struct node *node)
{
	return (struct diag_loc){b->file, node->line, node->col};
}

static struct diag_loc file_loc(const char *file)
{
	return (struct diag_loc){file, 0, 0};
}

/* A reader error has only a byte offset; count lines up to it. */
static struct diag_loc offset_loc(const struct builder *b, size_t offset)
{
	struct diag_loc loc = {b->file, 1, 1};
	for (size_t i = 0; i < offset && i < b->length; i++) {
		if (b->text[i] == '\n')
			loc.line++, loc.col = 1;
		else
			loc.col++;
	}
	return loc;
}

static void report_syntax(struct builder *b, const yaml_parser_t *parser)
{
	const char *problem = parser->problem ? parser->problem : "invalid YAML";
	if (parser->error == YAML_MEMORY_ERROR) {
		diag_error(b->diag, file_loc(b->file), "out of memory while parsing");
		return;
	}
	if (parser->error == YAML_READER_ERROR) {
		diag_error(b->diag, offset_loc(b, parser->problem_offset), "%s", problem);
		return;
	}
	struct diag_loc loc = mark_loc(b, parser->problem_mark);
	if (parser->context)
		diag_error(b->diag, loc, "syntax error: %s (%s at line %d, column %d)", problem,
			   parser->context, (int)parser->context_mark.line + 1,
			   (int)parser->context_mark.column + 1);
	else
		diag_error(b->diag, loc, "syntax error: %s", problem);
}

/* Scratch memory; running out ends the parse with one error. */
static void *alloc(struct builder *b, size_t size)
{
	void *p = arena_alloc(b->arena, size);
	if (!p) {
		diag_error(b->diag, file_loc(b->file), "out of memory while parsing");
		b->failed = b->stop = true;
	}
	return p;
}

static struct node *new_node(struct builder *b, enum node_kind kind, yaml_mark_t mark)
{
	if (b->stop)
		return NULL;
	if (++b->nodes > MAX_NODES) {
		diag_error(b->diag, mark_loc(b, mark), "the scene has more than %lld YAML nodes (raise the "
			   "limit with --limit yaml_nodes=N)", (long long)MAX_NODES);
		b->failed = b->stop = true;
		return NULL;
	}
	struct node *node = alloc(b, sizeof(*node));
	if (!node)
		return NULL;
	node->kind = kind;
	node->line = (int)mark.line + 1;
	node->col = (int)mark.column + 1;
	return node;
}

/* Hang a finished node under the open collection: in a mapping it is a key
 * or, when a key is waiting, that key's value. */
static void attach(struct builder *b, struct node *node)
{
	struct node *parent = b->open;
	if (!parent) {
		b->root = node;
		return;
	}
	if (parent->kind == NODE_MAP && !parent->pending) {
		if (node->kind != NODE_SCALAR) {
			diag_error(b->diag, node_loc(b, node),
				   "mapping keys must be plain strings");
			b->failed = true;
		}
		parent->pending = node;
		return;
	}
	if (parent->kind == NODE_MAP) {
		node->key = parent->pending;
		parent->pending = NULL;
	}
	if (parent->last)
		parent->last->next = node;
	else
		parent->first = node;
	parent->last = node;
	parent->count++;
}

static int compare_keys(const void *pa, const void *pb)
{
	const struct node *a = *(const struct node *const *)pa;
	const struct node *b = *(const struct node *const *)pb;
	int order = strcmp(a->key->text, b->key->text);
	if (order)
		return order;
	if (a->key->line != b->key->line)
		return a->key->line < b->key->line ? -1 : 1;
	return a->key->col < b->key->col ? -1 : a->key->col > b->key->col;
}

/* YAML forbids a key twice in one mapping; libyaml does not check. Sorting
 * the keys keeps this O(n log n) even for a huge mapping. */
static void check_duplicate_keys(struct builder *b, const struct node *map)
{
	const struct node **keys = map->count < 2 ? NULL : alloc(b, (size_t)map->count * sizeof(*keys));
	if (!keys)
		return;
	size_t n = 0;
	node_each(value, map)
		if (value->key->kind == NODE_SCALAR)
			keys[n++] = value;
	qsort(keys, n, sizeof(*keys), compare_keys);
	for (size_t i = 1; i < n; i++) {
		const struct node *first = keys[i - 1]->key, *again = keys[i]->key;
		if (strcmp(first->text, again->text) != 0)
			continue;
		diag_error(b->diag, node_loc(b, again),
			   "duplicate key '%s' (first at line %d, column %d)", again->text,
			   first->line, first->col);
		b->failed = true;
	}
}

static void refuse_tag(struct builder *b, const yaml_char_t *tag, yaml_mark_t mark)
{
	if (!tag)
		return;
	diag_error(b->diag, mark_loc(b, mark), "YAML tags are not supported (found '%s')",
		   (const char *)tag);
	b->failed = true;
}

static const char *copy_name(struct builder *b, const char *name)
{
	char *copy = alloc(b, strlen(name) + 1);
	return copy ? strcpy(copy, name) : NULL;
}

/* Remember that `name` (may be NULL) names `node`, finished now. */
static void define_anchor(struct builder *b, const yaml_char_t *name, const struct node *node)
{
	if (!name || !node)
		return;
	struct anchor *a = alloc(b, sizeof(*a));
	char *copy = a ? alloc(b, strlen((const char *)name) + 1) : NULL;
	if (!copy)
		return;
	strcpy(copy, (const char *)name);
	*a = (struct anchor){b->anchors, copy, node};
	b->anchors = a;
}

static void on_scalar(struct builder *b, const yaml_event_t *event)
{
	refuse_tag(b, event->data.scalar.tag, event->start_mark);
	struct node *node = new_node(b, NODE_SCALAR, event->start_mark);
	char *text = node ? alloc(b, event->data.scalar.length + 1) : NULL;
	if (!text)
		return;
	memcpy(text, event->data.scalar.value, event->data.scalar.length);
	node->text = text;
	node->len = event->data.scalar.length;
	node->plain = event->data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
	define_anchor(b, event->data.scalar.anchor, node);
	attach(b, node);
}

/* A deep copy of `node`, counted against MAX_NODES. */
static struct node *copy_node(struct builder *b, const struct node *node)
{
	if (++b->nodes > MAX_NODES) {
		b->failed = b->stop = true;
		return NULL;
	}
	struct node *copy = alloc(b, sizeof(*copy));
	if (!copy)
		return NULL;
	*copy = (struct node){.kind = node->kind, .line = node->line, .col = node->col,
			      .text = node->text, .len = node->len, .plain = node->plain};
	for (const struct node *child = node->first; child; child = child->next) {
		struct node *c = copy_node(b, child);
		if (!c)
			return NULL;
		c->key = child->key; /* keys are scalars, never changed: shared */
		if (copy->last)
			copy->last->next = c;
		else
			copy->first = c;
		copy->last = c;
		copy->count++;
	}
	return copy;
}

/* An alias stands for a copy of its anchor's node. An unknown one is
 * reported and stands as a null, so the rest is still checked. */
static void on_alias(struct builder *b, const yaml_event_t *event)
{
	const char *name = (const char *)event->data.alias.anchor;
	const struct anchor *a = b->anchors;
	while (a && strcmp(a->name, name) != 0)
		a = a->next;
	struct node *node = NULL;
	if (a) {
		node = copy_node(b, a->node);
		if (!node && b->nodes > MAX_NODES)
			diag_error(b->diag, mark_loc(b, event->start_mark),
				   "aliases expand to more than %lld nodes: is this an alias bomb? (raise the limit "
				   "with --limit yaml_nodes=N)", (long long)MAX_NODES);
		if (node)
			node->line = (int)event->start_mark.line + 1, node->col = (int)event->start_mark.column + 1;
	} else {
		diag_error(b->diag, mark_loc(b, event->start_mark), "unknown anchor '*%s'%s", name,
			   " (an anchor must be defined, with &name, before its aliases)");
		b->failed = true;
	}
	if (!node && (node = new_node(b, NODE_SCALAR, event->start_mark))) {
		node->text = "";
		node->plain = true;
	}
	if (node)
		attach(b, node);
}

static void on_open(struct builder *b, enum node_kind kind, const yaml_event_t *event)
{
	const yaml_char_t *tag = kind == NODE_MAP ? event->data.mapping_start.tag
						  : event->data.sequence_start.tag;
	refuse_tag(b, tag, event->start_mark);
	if (++b->depth > MAX_DEPTH) {
		diag_error(b->diag, mark_loc(b, event->start_mark),
			   "the scene is nested more than %lld levels deep (raise it with --limit yaml_depth=N)",
			   (long long)MAX_DEPTH);
		b->failed = b->stop = true;
		return;
	}
	struct node *node = new_node(b, kind, event->start_mark);
	if (!node)
		return;
	node->parent = b->open;
	node->anchor = (const char *)(kind == NODE_MAP ? event->data.mapping_start.anchor
						       : event->data.sequence_start.anchor);
	if (node->anchor && !(node->anchor = copy_name(b, node->anchor)))
		return;
	b->open = node;
}

/* Move the entries of `from` whose keys `map` lacks to the end of `map`. */
static void merge_one(struct builder *b, struct node *map, struct node *from)
{
	if (from->kind == NODE_SCALAR && from->len == 0)
		return; /* a null (or an unknown alias, already reported) merges nothing */
	if (from->kind != NODE_MAP) {
		diag_error(b->diag, node_loc(b, from), "'<<' merges a mapping or a list of mappings");
		b->failed = true;
		return;
	}
	for (struct node *entry = from->first, *next; entry; entry = next) {
		next = entry->next;
		bool present = false;
		for (const struct node *mine = map->first; mine && !present; mine = mine->next)
			present = strcmp(mine->key->text, entry->key->text) == 0;
		if (present)
			continue;
		/* An anchored mapping may be aliased later: merge copies of it. */
		struct node *moved = from->anchor ? copy_node(b, entry) : entry;
		if (!moved)
			return;
		moved->key = entry->key;
		moved->next = NULL;
		if (map->last)
			map->last->next = moved;
		else
			map->first = moved;
		map->last = moved;
		map->count++;
	}
}

/* merge -> '<<': mapping | [mapping, ...]: the earlier mapping wins. */
static void merge_keys(struct builder *b, struct node *map)
{
	struct node *merges[16];
	int n = 0;
	struct node **link = &map->first;
	map->last = NULL;
	while (*link) { /* take the '<<' entries out of the list */
		struct node *entry = *link;
		if (entry->key->kind == NODE_SCALAR && entry->key->plain && strcmp(entry->key->text, "<<") == 0 &&
		    n < 16) {
			merges[n++] = entry;
			*link = entry->next;
			map->count--;
			continue;
		}
		map->last = entry;
		link = &entry->next;
	}
	for (int i = 0; i < n; i++) {
		if (merges[i]->kind != NODE_SEQ) {
			merge_one(b, map, merges[i]);
			continue;
		}
		for (struct node *item = merges[i]->first, *next; item; item = next) {
			next = item->next;
			merge_one(b, map, item);
		}
	}
}

static void on_close(struct builder *b)
{
	struct node *node = b->open;
	b->depth--;
	b->open = node->parent;
	node->parent = NULL;
	if (node->kind == NODE_MAP && !b->failed) /* a failed tree may hold keys that are not scalars */
		merge_keys(b, node);
	if (node->kind == NODE_MAP)
		check_duplicate_keys(b, node);
	define_anchor(b, (const yaml_char_t *)node->anchor, node);
	attach(b, node);
}

static void on_document(struct builder *b, const yaml_event_t *event)
{
	if (++b->documents == 1)
		return;
	diag_error(b->diag, mark_loc(b, event->start_mark),
		   "a scene file holds one YAML document; this is a second one");
	b->failed = b->stop = true;
}

static void on_event(struct builder *b, const yaml_event_t *event)
{
	switch (event->type) {
	case YAML_STREAM_END_EVENT: b->stop = true; break;
	case YAML_DOCUMENT_START_EVENT: on_document(b, event); break;
	case YAML_SCALAR_EVENT: on_scalar(b, event); break;
	case YAML_ALIAS_EVENT: on_alias(b, event); break;
	case YAML_SEQUENCE_START_EVENT: on_open(b, NODE_SEQ, event); break;
	case YAML_MAPPING_START_EVENT: on_open(b, NODE_MAP, event); break;
	case YAML_SEQUENCE_END_EVENT:
	case YAML_MAPPING_END_EVENT: on_close(b); break;
	default: break;
	}
}

struct node *dsl_parse(struct arena *arena, struct diag *diag, const char *file,
		       const char *text, size_t length, bool *empty)
{
	struct builder b = {.arena = arena, .diag = diag, .file = file, .text = text, .length = length};
	yaml_parser_t parser;
	*empty = false;
	if (!yaml_parser_initialize(&parser)) {
		diag_error(diag, file_loc(file), "out of memory while parsing");
		return NULL;
	}
	yaml_parser_set_input_string(&parser, (const unsigned char *)text, length);
	while (!b.stop) {
		yaml_event_t event;
		if (!yaml_parser_parse(&parser, &event)) {
			report_syntax(&b, &parser);
			b.failed = true;
			break;
		}
		on_event(&b, &event);
		yaml_event_delete(&event);
	}
	yaml_parser_delete(&parser);
	if (b.failed)
		return NULL;
	*empty = b.root == NULL;
	return b.root;
}
