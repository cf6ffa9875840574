/* node.h: the tree parse.c builds from libyaml's events, for the checker.
 *
 * The scene is parsed whole into this tree before anything is checked, so
 * the checker can look keys up in any order and still point each message at
 * the line and column where the text was (libyaml's 0-based marks, plus 1).
 * Every node lives in a scratch arena that is freed when compiling ends. */
#ifndef SDGC_DSL_NODE_H
#define SDGC_DSL_NODE_H

#include <stdbool.h>
#include <stddef.h>

#include "arena.h"
#include "diag.h"

enum node_kind { NODE_SCALAR, NODE_SEQ, NODE_MAP };

struct node {
	enum node_kind kind;
	int line, col;         /* 1-based, where the node's text starts */

	/* Scalars: the text as written (NUL-terminated, `len` bytes), and
	 * whether it was plain, i.e. unquoted: only plain scalars can be
	 * numbers, booleans or null. */
	const char *text;
	size_t len;
	bool plain;

	/* Sequences and mappings: their children in order. In a mapping each
	 * child is a value and `key` is its key, always a scalar. */
	struct node *first, *last;
	int count;
	struct node *next;
	struct node *key;

	struct node *parent;   /* used while parsing only */
	struct node *pending;  /* a mapping's key still waiting for its value */
	const char *anchor;    /* an open collection's &anchor, used while parsing only */
};

#define node_each(child, parent) \
	for (const struct node *child = (parent)->first; child; child = child->next)

/* Parse `length` bytes of YAML into a tree allocated in `arena`. Reports
 * syntax errors, duplicate keys, aliases and tags to `diag` and returns
 * NULL if there was any; an empty stream yields *empty = true. */
struct node *dsl_parse(struct arena *arena, struct diag *diag, const char *file,
		       const char *text, size_t length, bool *empty);

#endif
