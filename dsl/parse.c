/* parse.c: libyaml's event stream -> a node tree that keeps line:column.
 *
 * libyaml reports a document as a flat stream of events (mapping start,
 * scalar, ..., mapping end). We fold them into a tree with an explicit
 * stack (each open collection points at its parent), so no input, however
 * deeply nested, can overflow the C stack. Only what YAML itself gets wrong
 * is reported here: syntax errors, duplicate keys, aliases and tags. What
 * the scene means is check.c's business.
 *
 * Nesting is capped at MAX_DEPTH: libyaml's time grows with the square of
 * the depth of flow collections ("[[[[..."), and no scene needs more than
 * a handful of levels.
 *
 * Aliases are refused rather than expanded: a scene is small enough to
 * write out, and refusing them closes the door on "billion laughs" inputs
 * whose expansion is exponential in their size. Anchors alone are harmless
 * and ignored. */
#include "node.h"

#include <stdlib.h>
#include <string.h>

#include <yaml.h>

enum { MAX_DEPTH = 32 };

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
	attach(b, node);
}

/* An alias is reported and stands in the tree as a null, so the rest of
 * the document is still parsed and its errors reported. */
static void on_alias(struct builder *b, const yaml_event_t *event)
{
	diag_error(b->diag, mark_loc(b, event->start_mark),
		   "YAML aliases are not supported (found '*%s'): write the value out",
		   (const char *)event->data.alias.anchor);
	b->failed = true;
	struct node *node = new_node(b, NODE_SCALAR, event->start_mark);
	if (!node)
		return;
	node->text = "";
	node->plain = true;
	attach(b, node);
}

static void on_open(struct builder *b, enum node_kind kind, const yaml_event_t *event)
{
	const yaml_char_t *tag = kind == NODE_MAP ? event->data.mapping_start.tag
						  : event->data.sequence_start.tag;
	refuse_tag(b, tag, event->start_mark);
	if (++b->depth > MAX_DEPTH) {
		diag_error(b->diag, mark_loc(b, event->start_mark),
			   "the scene is nested more than %d levels deep", MAX_DEPTH);
		b->failed = b->stop = true;
		return;
	}
	struct node *node = new_node(b, kind, event->start_mark);
	if (!node)
		return;
	node->parent = b->open;
	b->open = node;
}

static void on_close(struct builder *b)
{
	struct node *node = b->open;
	b->depth--;
	b->open = node->parent;
	node->parent = NULL;
	if (node->kind == NODE_MAP)
		check_duplicate_keys(b, node);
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
