/* test_dsl_schema.c: the JSON Schema and the compiler know the same keys.
 *
 * dsl/sdgc-scene.schema.json is for editors; the compiler is the truth.
 * The compiler's keys are read from its own source: every key table it
 * checks mappings against (the arrays named `keys`, `*_keys`, and the
 * tables of light kinds and distribution laws in dsl/ *.c). The schema's
 * keys are every name under a "properties" object, at any depth. Each
 * set must contain the other, so a key added to one and not the other
 * fails here. (That the examples validate against the schema is
 * tests/dsl/schema_examples.sh.) Runs from the project root. */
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
	json_error_t error;
	json_t *root = json_load_file(SCHEMA, 0, &error);
	if (!root)
		fail_msg("%s:%d: %s", SCHEMA, error.line, error.text);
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

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(schema_and_compiler_know_the_same_keys),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
