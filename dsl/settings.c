/* settings.c: the two sections that are settings of the whole run --
 * render (image size, subframes, bounces, exposure, seed) and output (the
 * folder and which images are written, in which format).
 *
 * Neither is random: they are read once into the plan's render and output
 * parts, and every frame of the dataset shares them. */
#include "lower.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "plan_limits.h"

/* An integer of at least 1 and at most a limit of plan_limits.h, whose message
 * says how to raise it. */
static bool int_within_limit(struct dsl_ctx *ctx, const struct node *node, const char *path,
			     int64_t limit, const char *limit_name, int *out)
{
	if (!dsl_int(ctx, node, path, RANGE_AT_LEAST(1), out))
		return false;
	if (*out <= limit)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "%s %d is above the limit of %lld (raise it with "
		   "--limit %s=N)", path, *out, (long long)limit, limit_name);
	return false;
}

/* resolution -> [width, height]   (each 1..plan_limits.resolution, 16384) */
static bool lower_resolution(struct dsl_ctx *ctx, const struct node *node, struct plan_render *r)
{
	if (node->kind != NODE_SEQ || node->count != 2)
		return dsl_type_error(ctx, node, "a list [width, height]", "render.resolution");
	int64_t limit = plan_limits.resolution;
	bool ok = int_within_limit(ctx, node->first, "render.resolution", limit, "resolution", &r->width);
	return int_within_limit(ctx, node->last, "render.resolution", limit, "resolution", &r->height) && ok;
}

/* subframes -> {min: integer, max: integer, error: number}: adaptive
 * subframes (src/render/tally.c). min at least 2, the fewest from which
 * a spread can be estimated; max at least min and within the limit;
 * error, the standard error of a pixel's mean in linear [0, 1] units,
 * above 0 and at most 1. */
static bool lower_adaptive(struct dsl_ctx *ctx, const struct node *node, struct plan_render *r)
{
	static const char *const keys[] = {"min", "max", "error", NULL};
	if (!dsl_check_keys(ctx, node, "render.subframes", keys))
		return false;
	const struct node *min = dsl_lookup(node, "min"), *max = dsl_lookup(node, "max");
	const struct node *error = dsl_lookup(node, "error");
	bool ok = int_within_limit(ctx, max, "render.subframes.max", plan_limits.subframes,
				   "subframes", &r->subframes);
	ok = dsl_int(ctx, min, "render.subframes.min", RANGE_AT_LEAST(2), &r->subframes_min) && ok;
	ok = dsl_float(ctx, error, "render.subframes.error", RANGE_OPEN(0, 1), &r->subframes_error) && ok;
	if (ok && r->subframes_min > r->subframes) {
		diag_error(ctx->diag, dsl_at(ctx, min), "render.subframes.min %d is above max %d",
			   r->subframes_min, r->subframes);
		return false;
	}
	return ok;
}

/* subframes -> integer | {min, max, error} */
static bool lower_subframes(struct dsl_ctx *ctx, const struct node *node, struct plan_render *r)
{
	r->subframes_error = 0.0f;
	if (node->kind == NODE_MAP)
		return lower_adaptive(ctx, node, r);
	bool ok = int_within_limit(ctx, node, "render.subframes", plan_limits.subframes, "subframes",
				   &r->subframes);
	r->subframes_min = r->subframes;
	return ok;
}

/* render -> { resolution?: [width, height], subframes?: integer | {min, max, error},
 *             max_bounces?: integer, exposure?: number }   (exposure in stops, -20..20) */
bool dsl_lower_render(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"resolution?", "subframes?", "max_bounces?", "exposure?",
					   NULL};
	struct plan_render *r = &ctx->plan->render;
	const struct node *v;
	if (!dsl_want_map(ctx, node, "render"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "render", keys);
	if ((v = dsl_lookup(node, "resolution")))
		ok = lower_resolution(ctx, v, r) && ok;
	if ((v = dsl_lookup(node, "subframes")))
		ok = lower_subframes(ctx, v, r) && ok;
	if ((v = dsl_lookup(node, "max_bounces")))
		ok = dsl_int(ctx, v, "render.max_bounces", RANGE_CLOSED(0, 64), &r->max_bounces) && ok;
	if ((v = dsl_lookup(node, "exposure")))
		ok = dsl_float(ctx, v, "render.exposure", RANGE_CLOSED(-20, 20), &r->exposure) && ok;
	return ok;
}

/* One entry of output.write: the output it names, or -1. */
static int output_kind(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const names[] = {"rgb", "semantic", "instance", "depth", "normal", "subframes",
					    NULL};
	const char *name;
	if (!dsl_name(ctx, node, "output.write", "output", &name))
		return -1;
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		if (strcmp(name, plan_output_name((enum plan_output_kind)k)) == 0)
			return k;
	const char *hint = dsl_reporting(ctx) ? dsl_suggest(names, name) : NULL;
	if (hint)
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown output '%s' (did you mean '%s'?)",
			   name, hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "unknown output '%s': outputs are rgb, semantic, instance, depth, normal and "
			   "subframes", name);
	return -1;
}

/* write -> [rgb | semantic | instance | depth | normal | subframes, ...]   (each at most once) */
static bool lower_write(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out)
{
	bool seen[PLAN_OUT_COUNT] = {false}, ok = true;
	if (!dsl_want_seq(ctx, node, "output.write"))
		return false;
	if (node->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "output.write is empty: name at least one of rgb, semantic, instance, depth, "
			   "normal, subframes");
		return false;
	}
	node_each(item, node) {
		int k = output_kind(ctx, item);
		if (k >= 0 && seen[k]) {
			diag_error(ctx->diag, dsl_at(ctx, item), "output '%s' is listed twice", item->text);
			k = -1;
		}
		if (k < 0)
			ok = false;
		else
			seen[k] = true;
	}
	memcpy(out->enabled, seen, sizeof seen);
	return ok;
}

/* One word of `choices`, with "did you mean"; its index, or -1. */
static int lower_choice(struct dsl_ctx *ctx, const struct node *node, const char *path,
			const char *const *choices, const char *listed)
{
	const char *word, *hint;
	if (!dsl_string(ctx, node, path, &word))
		return -1;
	for (int i = 0; choices[i]; i++)
		if (strcmp(word, choices[i]) == 0)
			return i;
	if ((hint = dsl_reporting(ctx) ? dsl_suggest(choices, word) : NULL))
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown %s '%s' (did you mean '%s'?)", path,
			   word, hint);
	else
		diag_error(ctx->diag, dsl_at(ctx, node), "unknown %s '%s': %s", path, word, listed);
	return -1;
}

/* A setting given for a format it does not apply to. */
static bool only_for(struct dsl_ctx *ctx, const struct node *map, const char *key,
		     bool applies, const char *format)
{
	const struct node *v = dsl_lookup(map, key);
	if (!v || applies)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, v->key), "output.rgb.%s applies only to format %s", key,
		   format);
	return false;
}

/* rgb -> png | jpeg | exr
 *      | { format: png, compression?: 0..9 }          (zlib level, default 1)
 *      | { format: jpeg, quality?: count in 1..100 }  (default 95; drawn per frame)
 *      | { format: exr, precision?: half | float }    (linear, default float) */
static bool lower_rgb_file(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out)
{
	static const char *const keys[] = {"format", "compression?", "quality?", "precision?", NULL};
	static const char *const formats[] = {"png", "jpeg", "exr", NULL};
	static const char *const precisions[] = {"half", "float", NULL};
	static const enum plan_file_format files[] = {PLAN_FILE_PNG, PLAN_FILE_JPEG, PLAN_FILE_EXR};
	const char *listed = "rgb is written as png, jpeg or exr";
	const struct node *v;
	if (node->kind == NODE_SCALAR) {
		int f = lower_choice(ctx, node, "output.rgb format", formats, listed);
		if (f >= 0)
			out->format[PLAN_OUT_RGB] = files[f];
		return f >= 0;
	}
	if (!dsl_want_map(ctx, node, "output.rgb"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "output.rgb", keys);
	if (!(v = dsl_lookup(node, "format")))
		return false; /* dsl_check_keys said it is missing */
	int f = lower_choice(ctx, v, "output.rgb format", formats, listed);
	if (f < 0)
		return false;
	out->format[PLAN_OUT_RGB] = files[f];
	ok = only_for(ctx, node, "compression", f == 0, "png") && ok;
	ok = only_for(ctx, node, "quality", f == 1, "jpeg") && ok;
	ok = only_for(ctx, node, "precision", f == 2, "exr") && ok;
	if (f == 0 && (v = dsl_lookup(node, "compression")))
		ok = dsl_int(ctx, v, "output.rgb.compression", RANGE_CLOSED(0, 9), &out->png_compression) && ok;
	if (f == 1 && (v = dsl_lookup(node, "quality")))
		ok = dsl_count(ctx, v, "output.rgb.quality", RANGE_CLOSED(1, 100), &out->jpeg_quality) && ok;
	int p;
	if (f == 2 && (v = dsl_lookup(node, "precision"))) {
		p = lower_choice(ctx, v, "output.rgb.precision", precisions, "it is half or float");
		out->exr_half = p == 0;
		ok = p >= 0 && ok;
	}
	return ok;
}

/* depth -> exr | png | tiff | npy | { format: ... }
 *          (exr, tiff, npy: float32 metres; png: 16-bit millimetres, 0 where rays escaped)
 * normal's format -> exr | png
 *          (exr: float camera-space vectors; png: 8-bit (n + 1) / 2, 0 where rays escaped)
 * `formats` are the words, `files` the formats they stand for. */
static bool lower_file_format(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out,
			      enum plan_output_kind kind, const char *path, const char *const *formats,
			      const enum plan_file_format *files, const char *listed)
{
	static const char *const keys[] = {"format", NULL};
	char what[64];
	snprintf(what, sizeof what, "%s format", path);
	bool ok = true;
	if (node->kind != NODE_SCALAR) {
		if (!dsl_want_map(ctx, node, path))
			return false;
		ok = dsl_check_keys(ctx, node, path, keys);
		if (!(node = dsl_lookup(node, "format")))
			return false;
	}
	int f = lower_choice(ctx, node, what, formats, listed);
	if (f >= 0)
		out->format[kind] = files[f];
	return f >= 0 && ok;
}

/* normal -> exr | png | { format?: exr | png, surface?: geometric | shading }
 *           (surface: which normal the image holds; default geometric) */
static bool lower_normal_file(struct dsl_ctx *ctx, const struct node *node, struct plan_output *out)
{
	static const char *const formats[] = {"exr", "png", NULL};
	static const enum plan_file_format files[] = {PLAN_FILE_EXR, PLAN_FILE_PNG};
	static const char *const surfaces[] = {"geometric", "shading", NULL};
	static const char *const keys[] = {"format?", "surface?", NULL};
	const char *listed = "normals are written as exr (float) or png (8-bit, (n + 1) / 2)";
	if (node->kind == NODE_SCALAR)
		return lower_file_format(ctx, node, out, PLAN_OUT_NORMAL, "output.normal", formats, files, listed);
	if (!dsl_want_map(ctx, node, "output.normal"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "output.normal", keys);
	const struct node *v;
	if ((v = dsl_lookup(node, "format")))
		ok = lower_file_format(ctx, v, out, PLAN_OUT_NORMAL, "output.normal", formats, files, listed) && ok;
	if ((v = dsl_lookup(node, "surface"))) {
		int surface = lower_choice(ctx, v, "output.normal surface", surfaces,
					   "the normal image holds the geometric normal or the shading one");
		out->shading_normals = surface == 1;
		ok = surface >= 0 && ok;
	}
	return ok;
}

/* Is `real`, a resolved path, the folder `top` or below it? */
static bool is_below(const char *real, const char *top)
{
	size_t n = strlen(top);
	return strncmp(real, top, n) == 0 && (real[n] == '\0' || real[n] == '/' || n == 1);
}

/* The part of the relative `folder` that exists, with every symbolic link
 * in it followed, must lie in the working directory as well: a link
 * named `escape` there may point anywhere. A link that points nowhere
 * fails too, since creating the folder would follow it. On failure the
 * part that leads out is left in `prefix`. The working directory itself
 * cannot be resolved: nothing to compare, true. */
static bool resolves_below(const char *folder, char prefix[PATH_MAX])
{
	char cwd[PATH_MAX], real[PATH_MAX];
	if (!realpath(".", cwd) || snprintf(prefix, PATH_MAX, "%s", folder) >= PATH_MAX)
		return true;
	for (;;) {
		struct stat st;
		if (lstat(prefix, &st) == 0)
			return realpath(prefix, real) && is_below(real, cwd);
		char *slash = strrchr(prefix, '/');
		if (errno != ENOENT || !slash)
			return errno == ENOENT; /* none of it exists yet: made below */
		*slash = '\0';
	}
}

/* A scene may come from anywhere, so the folder it names must stay below
 * the working directory: named, relative, with no '..' part, and not
 * through a symbolic link that leads out. Writing elsewhere is the user's choice,
 * made with -o on the command line. */
static bool folder_stays_below(struct dsl_ctx *ctx, const struct node *v, const char *folder)
{
	bool up = false;
	for (const char *p = folder; *p; p += strcspn(p, "/"), p += *p == '/') {
		size_t n = strcspn(p, "/");
		up |= n == 2 && p[0] == '.' && p[1] == '.';
	}
	char link[PATH_MAX];
	if (!folder[0])
		diag_error(ctx->diag, dsl_at(ctx, v), "output.folder is empty: name a folder below the "
			   "working directory, or '-' for a tar stream on standard output");
	else if (folder[0] == '/' || up)
		diag_error(ctx->diag, dsl_at(ctx, v),
			   "output.folder '%s' leaves the working directory: a scene may only name a "
			   "relative folder without '..' (give -o DIR to write elsewhere)", folder);
	else if (!resolves_below(folder, link))
		diag_error(ctx->diag, dsl_at(ctx, v),
			   "output.folder '%s' leaves the working directory through '%s', a symbolic "
			   "link to outside it or to nothing (give -o DIR to write elsewhere)", folder, link);
	else
		return true;
	return false;
}

/* output -> { folder?: string, write?: write, rgb?: rgb, depth?: depth, normal?: normal } */
bool dsl_lower_output(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"folder?", "write?", "rgb?", "depth?", "normal?", NULL};
	static const char *const depth_formats[] = {"exr", "png", "tiff", "npy", NULL};
	static const enum plan_file_format depth_files[] = {PLAN_FILE_EXR, PLAN_FILE_PNG, PLAN_FILE_TIFF,
							    PLAN_FILE_NPY};
	struct plan_output *out = &ctx->plan->output;
	const struct node *v;
	if (!dsl_want_map(ctx, node, "output"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "output", keys);
	if ((v = dsl_lookup(node, "folder")))
		ok = dsl_string(ctx, v, "output.folder", &out->folder) && folder_stays_below(ctx, v, out->folder) && ok;
	if ((v = dsl_lookup(node, "write")))
		ok = lower_write(ctx, v, out) && ok;
	if ((v = dsl_lookup(node, "rgb")))
		ok = lower_rgb_file(ctx, v, out) && ok;
	if ((v = dsl_lookup(node, "depth")))
		ok = lower_file_format(ctx, v, out, PLAN_OUT_DEPTH, "output.depth", depth_formats, depth_files,
				       "depth is written as exr, tiff or npy (float metres) or png "
				       "(16-bit millimetres)") && ok;
	if ((v = dsl_lookup(node, "normal")))
		ok = lower_normal_file(ctx, v, out) && ok;
	return ok;
}
