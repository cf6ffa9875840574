/* inputs.c: the files a scene reads, each by the hash of its contents.
 *
 * A dataset is a function of its mesh files and images as much as of its
 * text: editing a texture changes every frame that shows it. So each file
 * the compiler reads is hashed into plan->inputs, and dataset.json lists
 * them; a run that finds a folder made from other contents refuses it. The
 * importer reads an OBJ's material files itself, so they are found here
 * from the OBJ's `mtllib` lines. A path is kept relative to the scene's
 * folder, so the same tree checked out elsewhere is the same dataset.
 * A YAML file the scene names (a class table, a library's material) is
 * read and parsed here too, under its own name, so its errors point into
 * it. */
#include "lower.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "content_hash.h"
#include "input_file.h"
#include "plan_limits.h"

/* The scene's folder with its '/', or "" for a scene in the working one. */
static size_t scene_folder_length(const char *scene)
{
	const char *slash = strrchr(scene, '/');
	return slash ? (size_t)(slash - scene) + 1 : 0;
}

const char *dsl_input_name(const struct dsl_ctx *ctx, const char *file)
{
	size_t n = scene_folder_length(ctx->file);
	return n && strncmp(file, ctx->file, n) == 0 ? file + n : file;
}

static bool noted(const struct plan *plan, const char *name)
{
	for (int i = 0; i < plan->input_count; i++)
		if (strcmp(plan->inputs[i].path, name) == 0)
			return true;
	return false;
}

/* Append one input, growing the table by doubling in the plan's arena. */
static bool append_input(struct plan *plan, const char *name, uint64_t hash)
{
	int count = plan->input_count;
	if ((count & (count - 1)) == 0) { /* 0, 1, 2, 4, ...: full */
		int cap = count ? 2 * count : 4;
		struct plan_input *grown = arena_alloc(&plan->arena, (size_t)cap * sizeof(*grown));
		if (!grown)
			return false;
		if (count)
			memcpy(grown, plan->inputs, (size_t)count * sizeof(*grown));
		plan->inputs = grown;
	}
	const char *kept = arena_strdup(&plan->arena, name);
	if (!kept)
		return false;
	plan->inputs[plan->input_count++] = (struct plan_input){kept, hash};
	return true;
}

static bool is_obj(const char *file)
{
	size_t n = strlen(file);
	return n > 4 && strcasecmp(file + n - 4, ".obj") == 0;
}

/* The material files an OBJ's `mtllib` lines name, relative to the OBJ;
 * one that is not there is the importer's to report (or to do without). */
static bool note_materials(struct dsl_ctx *ctx, const struct node *at, const char *obj)
{
	FILE *file = fopen(obj, "r");
	if (!file)
		return true;
	const char *slash = strrchr(obj, '/');
	int folder = slash ? (int)(slash - obj) + 1 : 0;
	char line[4096], name[4096], path[8200];
	bool ok = true;
	while (ok && fgets(line, sizeof line, file)) {
		if (sscanf(line, " mtllib %4095[^\r\n]", name) != 1)
			continue;
		snprintf(path, sizeof path, "%.*s%s", folder, obj, name);
		/* A FIFO would block the open: the importer refuses it. */
		FILE *probe = input_file_not_regular(path) ? NULL : fopen(path, "rb");
		if (probe) {
			fclose(probe);
			ok = dsl_note_input(ctx, at, path);
		}
	}
	fclose(file);
	return ok;
}

bool dsl_note_input(struct dsl_ctx *ctx, const struct node *at, const char *file)
{
	const char *name = dsl_input_name(ctx, file);
	if (noted(ctx->plan, name))
		return true;
	uint64_t hash;
	if (!content_hash_file(file, &hash)) {
		diag_error(ctx->diag, dsl_at(ctx, at), "cannot read '%s': %s", file, strerror(errno));
		return false;
	}
	if (!append_input(ctx->plan, name, hash)) {
		diag_error(ctx->diag, dsl_at(ctx, at), "out of memory");
		return false;
	}
	return !is_obj(file) || note_materials(ctx, at, file);
}

/* The text of `what`, a YAML file the scene names, NUL-terminated, no
 * longer than a scene may be; NULL after an error at `at`. */
static char *read_yaml_file(struct dsl_ctx *ctx, const struct node *at, const char *file, const char *what,
			    size_t *length)
{
	const char *not_regular = input_file_not_regular(file);
	FILE *f = not_regular ? NULL : fopen(file, "rb");
	if (!f) {
		diag_error(ctx->diag, dsl_at(ctx, at), "cannot read %s '%s': %s", what, file,
			   not_regular ? not_regular : strerror(errno));
		return NULL;
	}
	char *text = NULL;
	long size = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
	if (size > (long)plan_limits.scene_bytes)
		diag_error(ctx->diag, dsl_at(ctx, at), "%s '%s' is larger than %lld bytes "
			   "(raise it with --limit scene_bytes=N)", what, file, (long long)plan_limits.scene_bytes);
	else if (size < 0 || fseek(f, 0, SEEK_SET) != 0 || !(text = arena_alloc(ctx->scratch, (size_t)size + 1)) ||
		 fread(text, 1, (size_t)size, f) != (size_t)size) {
		diag_error(ctx->diag, dsl_at(ctx, at), "cannot read %s '%s': %s", what, file,
			   ferror(f) ? strerror(errno) : "out of memory");
		text = NULL;
	}
	fclose(f);
	if (text)
		text[size] = '\0', *length = (size_t)size;
	return text;
}

bool dsl_lower_file(struct dsl_ctx *ctx, const struct node *at, const char *file, const char *what,
		    const char *expected, bool (*lower)(struct dsl_ctx *ctx, const struct node *root, void *arg),
		    void *arg, bool *read)
{
	size_t length = 0;
	char *text = read_yaml_file(ctx, at, file, what, &length);
	*read = false;
	if (!text || !dsl_note_input(ctx, at, file))
		return false;
	const char *scene = ctx->file, *source = ctx->diag->source;
	ctx->file = file, ctx->diag->source = text;
	bool empty = false;
	struct node *root = dsl_parse(ctx->scratch, ctx->diag, file, text, length, &empty);
	if (empty) {
		struct diag_loc whole = {.file = file};
		diag_error(ctx->diag, whole, "%s is empty: expected %s", what, expected);
	}
	*read = root != NULL;
	bool ok = root && lower(ctx, root, arg);
	ctx->file = scene, ctx->diag->source = source;
	return ok;
}
