/* test_dsl_schema.c: the JSON Schema and the compiler know the same keys,
 * and the schema is one the editors' YAML language server reads whole.
 *
 * dsl/sdgc-scene.schema.json is for editors; the compiler is the truth.
 * The compiler's keys are read from its own source: every key table it
 * checks mappings against (the arrays named `keys`, `*_keys`, and the
 * tables of light kinds and distribution laws in dsl/ *.c). The schema's
 * keys are every name under a "properties" object, at any depth. Each
 * set must contain the other, so a key added to one and not the other
 * fails here.
 *
 * The Red Hat YAML language server, which most editors use for YAML,
 * implements JSON Schema draft 7: a keyword of a later draft is silently
 * ignored there (unevaluatedProperties would let every misspelt key
 * through), and so is every keyword beside a $ref. So the schema must
 * declare draft 7, use only its keywords, put nothing beside a $ref, and
 * give every key a description for the editor to show. (That the
 * examples validate against the schema is tests/dsl/schema_examples.sh,
 * and that the language server agrees is tests/dsl/yaml_language_server.py.)
 * Runs from the project root. */
#include <ctype.h>
#include <dirent.h>
#include <jansson.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#define SCHEMA "dsl/sdgc-scene.schema.json"

struct keys {
	int count;
	char names[512][64];
};

static bool has(const struct keys *k, const char *name)
{
	for (int i = 0; i < k->count; i++)
		if (strcmp(k->names[i], name) == 0)
			return true;
	return false;
}

static void add(struct keys *k, const char *name, size_t len)
{
	char plain[64];
	if (len >= sizeof plain)
		return;
	memcpy(plain, name, len);
	plain[len] = '\0';
	if (!has(k, plain) && k->count < 512)
		strcpy(k->names[k->count++], plain);
}

/* Is `name` (of a static array) a table of keys? */
static bool is_key_table(const char *name, size_t len)
{
	static const char *const tables[] = {"kinds", "floats", "vectors", "counts", NULL};
	if (len >= 4 && strncmp(name + len - 4, "keys", 4) == 0)
		return true;
	for (const char *const *t = tables; *t; t++)
		if (strlen(*t) == len && strncmp(*t, name, len) == 0)
			return true;
	return false;
}

/* The string literals of every key table in one source file. */
static void scan_source(const char *path, struct keys *k)
{
	static const char decl[] = "static const char *const ";
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	static char text[1 << 20];
	size_t n = fread(text, 1, sizeof text - 1, f);
	fclose(f);
	text[n] = '\0';
	for (char *p = text; (p = strstr(p, decl)); p += sizeof decl - 1) {
		char *name = p + sizeof decl - 1;
		size_t len = strcspn(name, "[");
		char *open = strstr(name, "= {"), *close = open ? strstr(open, "};") : NULL;
		if (!open || !close || !is_key_table(name, len))
			continue;
		for (char *q = open; q < close && (q = strchr(q, '"')) && q < close;) {
			char *end = strchr(q + 1, '"');
			add(k, q + 1, strcspn(q + 1, "?\""));
			q = end + 1;
		}
	}
}

static void compiler_keys(struct keys *k)
{
	DIR *dir = opendir("dsl");
	assert_non_null(dir);
	char path[512];
	for (struct dirent *e; (e = readdir(dir));) {
		size_t len = strlen(e->d_name);
		if (len < 3 || strcmp(e->d_name + len - 2, ".c") != 0)
			continue;
		snprintf(path, sizeof path, "dsl/%s", e->d_name);
		scan_source(path, k);
	}
	closedir(dir);
}

static json_t *load_schema(void)
{
	json_error_t error;
	json_t *root = json_load_file(SCHEMA, 0, &error);
	if (!root)
		fail_msg("%s:%d: %s", SCHEMA, error.line, error.text);
	return root;
}

/* Every name under a "properties" object, anywhere in the schema. */
static void schema_keys(json_t *node, struct keys *k)
{
	const char *key;
	json_t *value;
	size_t i;
	if (json_is_array(node))
		json_array_foreach(node, i, value) schema_keys(value, k);
	if (!json_is_object(node))
		return;
	json_object_foreach(node, key, value) {
		if (strcmp(key, "properties") == 0 && json_is_object(value)) {
			const char *prop;
			json_t *inner;
			json_object_foreach(value, prop, inner) add(k, prop, strlen(prop));
		}
		schema_keys(value, k);
	}
}

static void schema_and_compiler_know_the_same_keys(void **state)
{
	(void)state;
	static struct keys compiler, schema;
	compiler_keys(&compiler);
	json_t *root = load_schema();
	schema_keys(root, &schema);
	json_decref(root);
	/* So that a scan that finds nothing cannot pass. */
	assert_true(compiler.count > 50);
	assert_true(has(&compiler, "focal_length") && has(&compiler, "log_uniform"));
	char missing[4096] = "";
	for (int i = 0; i < compiler.count; i++)
		if (!has(&schema, compiler.names[i]))
			snprintf(missing + strlen(missing), sizeof missing - strlen(missing), " %s", compiler.names[i]);
	if (missing[0])
		fail_msg("keys the compiler accepts but " SCHEMA " lacks:%s", missing);
	for (int i = 0; i < schema.count; i++)
		if (!has(&compiler, schema.names[i]))
			snprintf(missing + strlen(missing), sizeof missing - strlen(missing), " %s", schema.names[i]);
	if (missing[0])
		fail_msg("keys in " SCHEMA " the compiler does not accept:%s", missing);
}

/* What a walk over the schema's subschemas found wrong, as "where: what"
 * lines; `where` is the JSON pointer of the subschema. */
struct findings {
	int count;
	char text[8192];
};

static void found(struct findings *f, const char *where, const char *what, const char *name)
{
	f->count++;
	size_t used = strlen(f->text);
	snprintf(f->text + used, sizeof f->text - used, "\n  %s: %s%s", where[0] ? where : "/", what, name);
}

/* Every keyword of JSON Schema draft 7 (its validation and core
 * vocabularies, annotations included). */
static bool is_draft7_keyword(const char *key)
{
	static const char *const draft7[] = {
		"$schema", "$id", "$ref", "$comment", "title", "description", "default", "readOnly",
		"writeOnly", "examples", "multipleOf", "maximum", "exclusiveMaximum", "minimum",
		"exclusiveMinimum", "maxLength", "minLength", "pattern", "additionalItems", "items",
		"maxItems", "minItems", "uniqueItems", "contains", "maxProperties", "minProperties",
		"required", "additionalProperties", "definitions", "properties", "patternProperties",
		"dependencies", "propertyNames", "const", "enum", "type", "format", "contentMediaType",
		"contentEncoding", "if", "then", "else", "allOf", "anyOf", "oneOf", "not", NULL};
	for (const char *const *k = draft7; *k; k++)
		if (strcmp(*k, key) == 0)
			return true;
	return false;
}

typedef void check_fn(json_t *schema, const char *where, struct findings *f);

static void walk_subschemas(json_t *schema, const char *where, check_fn *check, struct findings *f);

/* A keyword's value, when it holds subschemas: one (items, not, ...), a
 * list of them (allOf, ...) or a map of them (properties, ...). */
static void walk_keyword(const char *key, json_t *value, const char *where, check_fn *check, struct findings *f)
{
	static const char *const one[] = {"items", "additionalItems", "additionalProperties", "contains",
		"propertyNames", "not", "if", "then", "else", NULL};
	static const char *const list[] = {"allOf", "anyOf", "oneOf", "items", NULL};
	static const char *const map[] = {"properties", "patternProperties", "definitions", "dependencies", NULL};
	char inner[512];
	const char *name;
	json_t *sub;
	size_t i;
	for (const char *const *k = one; *k; k++)
		if (strcmp(*k, key) == 0 && json_is_object(value)) {
			snprintf(inner, sizeof inner, "%s/%s", where, key);
			walk_subschemas(value, inner, check, f);
		}
	for (const char *const *k = list; *k; k++)
		if (strcmp(*k, key) == 0 && json_is_array(value))
			json_array_foreach(value, i, sub) {
				snprintf(inner, sizeof inner, "%s/%s/%zu", where, key, i);
				walk_subschemas(sub, inner, check, f);
			}
	for (const char *const *k = map; *k; k++)
		if (strcmp(*k, key) == 0 && json_is_object(value))
			json_object_foreach(value, name, sub) {
				snprintf(inner, sizeof inner, "%s/%s/%s", where, key, name);
				walk_subschemas(sub, inner, check, f);
			}
}

/* Calls `check` on the schema and on every subschema within it. */
static void walk_subschemas(json_t *schema, const char *where, check_fn *check, struct findings *f)
{
	if (!json_is_object(schema))
		return;
	check(schema, where, f);
	const char *key;
	json_t *value;
	json_object_foreach(schema, key, value) walk_keyword(key, value, where, check, f);
}

static void check_draft7_keywords(json_t *schema, const char *where, struct findings *f)
{
	const char *key;
	json_t *value;
	json_object_foreach(schema, key, value) {
		if (!is_draft7_keyword(key))
			found(f, where, "not a keyword of draft 7: ", key);
		if (strcmp(key, "$ref") != 0 && json_object_get(schema, "$ref"))
			found(f, where, "draft 7 ignores what sits beside a $ref: ", key);
	}
}

static void check_descriptions(json_t *schema, const char *where, struct findings *f)
{
	json_t *properties = json_object_get(schema, "properties");
	const char *name;
	json_t *property;
	json_object_foreach(properties, name, property) {
		const char *text = json_string_value(json_object_get(property, "description"));
		if (!text || !text[0])
			found(f, where, "no description for the key ", name);
	}
}

static void schema_is_draft_7_with_nothing_beside_a_ref(void **state)
{
	(void)state;
	json_t *root = load_schema();
	assert_string_equal(json_string_value(json_object_get(root, "$schema")),
		"http://json-schema.org/draft-07/schema#");
	static struct findings f;
	walk_subschemas(root, "", check_draft7_keywords, &f);
	json_decref(root);
	if (f.count)
		fail_msg("%d keywords the YAML language server would ignore in " SCHEMA ":%s", f.count, f.text);
}

static void every_key_of_the_schema_has_a_description(void **state)
{
	(void)state;
	json_t *root = load_schema();
	static struct findings f;
	walk_subschemas(root, "", check_descriptions, &f);
	json_decref(root);
	if (f.count)
		fail_msg("%d keys of " SCHEMA " without a description:%s", f.count, f.text);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(schema_and_compiler_know_the_same_keys),
		cmocka_unit_test(schema_is_draft_7_with_nothing_beside_a_ref),
		cmocka_unit_test(every_key_of_the_schema_has_a_description),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
