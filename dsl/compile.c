/* compile.c: the compiler's front door -- read, parse, check and lower.
 *
 * A scene is compiled whole or not at all: every error found is reported,
 * and any error means no plan. The text is copied once, NUL-terminated, so
 * the diag can quote its lines; the tree and name tables live in a scratch
 * arena freed before returning, and the plan keeps only its own arena. */
#include "dsl.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "content_hash.h"
#include "lower.h"
#include "node.h"
#include "override.h"

/* A message about the whole file: no line, no column. */
static struct diag_loc file_loc(const char *file)
{
	return (struct diag_loc){file, 0, 0};
}

static void file_error(struct diag *diag, const char *file, const char *what)
{
	diag_error(diag, file_loc(file), "%s", what);
}

/* All assets' triangles together, against plan_limits.triangles. Spheres
 * are analytic and count as none, other primitives as at most 200 (a
 * cylinder has 192). */
static bool triangles_within_limit(struct dsl_ctx *ctx)
{
	const struct plan *plan = ctx->plan;
	int64_t total = 0;
	for (int a = 0; a < plan->asset_count; a++) {
		for (int p = 0; p < plan->assets[a].part_count; p++) {
			const struct plan_part *part = &plan->assets[a].parts[p];
			total += part->shape == PLAN_SHAPE_MESH ? part->mesh->triangle_count
				 : part->shape == PLAN_SHAPE_SPHERE ? 0 : 200;
		}
	}
	if (total <= plan_limits.triangles)
		return true;
	char message[200];
	snprintf(message, sizeof message, "the assets have %lld triangles, above the limit of %lld "
		 "(raise it with --limit triangles=N)", (long long)total, (long long)plan_limits.triangles);
	file_error(ctx->diag, ctx->file, message);
	return false;
}

/* Parse the copy, apply the overrides, and lower the tree into `plan`. */
static bool compile(struct dsl_ctx *ctx, const char *text, size_t length,
		    const char *const *sets, int set_count)
{
	bool empty, ok = true;
	struct node *root = dsl_parse(ctx->scratch, ctx->diag, ctx->file, text, length, &empty);
	if (empty)
		file_error(ctx->diag, ctx->file, "the scene is empty: expected a mapping with at least "
			   "'classes' and 'camera'");
	struct plan *plan = ctx->plan;
	if (root && set_count > 0 &&
	    !(plan->overrides = arena_alloc(&plan->arena, (size_t)set_count * sizeof(*plan->overrides)))) {
		file_error(ctx->diag, ctx->file, "out of memory");
		return false;
	}
	for (int i = 0; root && i < set_count; i++) {
		struct plan_override *o = &plan->overrides[plan->override_count];
		bool applied = dsl_apply_set(ctx->scratch, ctx->diag, root, sets[i], &plan->arena, o);
		plan->override_count += applied;
		ok = applied && ok;
	}
	return root && ok && dsl_lower(ctx, root) && triangles_within_limit(ctx);
}

struct plan *dsl_compile_string(const char *name, const char *text, size_t length,
				struct diag *diag)
{
	return dsl_compile_string_set(name, text, length, NULL, 0, diag);
}

struct plan *dsl_compile_string_set(const char *name, const char *text, size_t length,
				    const char *const *sets, int set_count, struct diag *diag)
{
	const char *saved_source = diag->source;
	int errors = diag->error_count;
	diag_hold(diag); /* the sections are checked one by one: report in line order */
	struct arena scratch;
	arena_init(&scratch);
	struct plan *plan = NULL;
	if (length > DSL_MAX_SCENE_BYTES) {
		char message[160];
		snprintf(message, sizeof message, "the scene is larger than %lld bytes (raise it with --limit scene_bytes=N)",
			 (long long)plan_limits.scene_bytes);
		file_error(diag, name, message);
		goto fail;
	}
	char *copy = arena_alloc(&scratch, length + 1);
	plan = copy ? plan_create() : NULL;
	if (!plan || !(plan->scene_path = arena_strdup(&plan->arena, name))) {
		file_error(diag, name, "out of memory");
		goto fail;
	}
	memcpy(copy, text, length);
	plan->scene_hash = content_hash(text, length);
	diag->source = copy;
	struct dsl_ctx ctx = {.diag = diag, .file = name, .plan = plan, .scratch = &scratch};
	if (!compile(&ctx, copy, length, sets, set_count) || diag->error_count != errors)
		goto fail;
	diag_release(diag);
	diag->source = saved_source;
	arena_finish(&scratch);
	return plan;

fail:
	diag_release(diag);
	diag->source = saved_source;
	arena_finish(&scratch);
	plan_destroy(plan);
	return NULL;
}

/* Read at most DSL_MAX_SCENE_BYTES + 1 bytes, so an oversized file is told
 * from one of exactly the limit without reading all of it. */
static char *read_scene(FILE *file, size_t *length)
{
	size_t cap = 64 * 1024, n = 0;
	char *buf = malloc(cap);
	while (buf) {
		n += fread(buf + n, 1, cap - n, file);
		if (n < cap || n > DSL_MAX_SCENE_BYTES)
			break;
		size_t grown = cap * 2 > DSL_MAX_SCENE_BYTES + 1 ? DSL_MAX_SCENE_BYTES + 1 : cap * 2;
		char *bigger = realloc(buf, grown);
		if (!bigger)
			free(buf);
		buf = bigger;
		cap = grown;
	}
	*length = n;
	return buf;
}

struct plan *dsl_compile_file(const char *path, struct diag *diag)
{
	return dsl_compile_file_set(path, NULL, 0, diag);
}

struct plan *dsl_compile_file_set(const char *path, const char *const *sets, int set_count,
				  struct diag *diag)
{
	struct plan *plan = NULL;
	char *text = NULL;
	size_t length = 0;
	FILE *file = fopen(path, "rb");
	if (!file) {
		diag_error(diag, file_loc(path), "cannot open the scene: %s", strerror(errno));
		return NULL;
	}
	if (!(text = read_scene(file, &length)) || ferror(file)) {
		diag_error(diag, file_loc(path), "cannot read the scene: %s",
			   text ? strerror(errno) : "out of memory");
		goto done;
	}
	plan = dsl_compile_string_set(path, text, length, sets, set_count, diag);
done:
	free(text);
	fclose(file);
	return plan;
}
