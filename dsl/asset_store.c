/* asset_store.c: what the asset lowerers put into the plan -- images,
 * loaded once, sets of them to draw from, room for more assets, and each
 * asset's bounds.
 *
 * geometry.c (materials, primitive assets) and meshes.c (mesh files) both
 * store what they lower through these, so neither has to call the other:
 * geometry.c hands a mesh asset to meshes.c, and nothing comes back. */
#include "lower.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "image_io.h"
#include "plan_limits.h"
#include "rng.h"

/* ---- Images ------------------------------------------------------------ */

const char *dsl_scene_file(struct dsl_ctx *ctx, const char *name)
{
	const char *slash = strrchr(ctx->file, '/');
	if (name[0] == '/' || !slash)
		return name;
	size_t dir = (size_t)(slash - ctx->file) + 1, len = strlen(name);
	char *path = arena_alloc(&ctx->plan->arena, dir + len + 1);
	if (!path)
		return name;
	memcpy(path, ctx->file, dir);
	memcpy(path + dir, name, len + 1);
	return path;
}

/* The images already loaded, by canonical path and how their texels
 * are read: a file that two materials, a dome and a mesh file name is
 * read once. */
struct dsl_texture_cache {
	struct dsl_texture_cache *next;
	const char *key;
	enum image_texels texels;
	const struct plan_texture *texture;
};

/* Enter `t` in plan->textures, every image of the run, growing the table
 * by doubling (--check counts their memory from it). */
static bool note_texture(struct plan *plan, const struct plan_texture *t)
{
	int count = plan->texture_count;
	if ((count & (count - 1)) == 0) { /* 0, 1, 2, 4, ...: full */
		int cap = count ? 2 * count : 4;
		const struct plan_texture **grown = arena_alloc(&plan->arena, (size_t)cap * sizeof(*grown));
		if (!grown)
			return false;
		if (count)
			memcpy(grown, plan->textures, (size_t)count * sizeof(*grown));
		plan->textures = grown;
	}
	plan->textures[plan->texture_count++] = t;
	return true;
}

/* Load the image `file` (a path already resolved) once, into the plan's
 * arena, for a material's texture or maps, a dome's environment or the
 * images a mesh file names. A file that cannot be read, or holds more texels than
 * --limit texture_pixels, is an error at `at`: "cannot read <what>: ...".
 * So every image a run needs is read, and checked, by the compiler, and
 * `sdgc --check` finds the bad one. */
static const struct plan_texture *load_image(struct dsl_ctx *ctx, const struct node *at,
					     const char *file, const char *what,
					     enum image_texels texels)
{
	char err[512], real[4096];
	struct image_texture image;
	const char *key = realpath(file, real) ? real : file;
	for (struct dsl_texture_cache *c = ctx->texture_cache; c; c = c->next)
		if (strcmp(c->key, key) == 0 && c->texels == texels)
			return c->texture;
	if (!image_read_texture(file, plan_limits.texture_pixels, texels, &image, err, sizeof err)) {
		diag_error(ctx->diag, dsl_at(ctx, at), "cannot read %s: %s", what, err);
		return NULL;
	}
	size_t count = (size_t)image.width * (size_t)image.height;
	struct dsl_texture_cache *c = arena_alloc(ctx->scratch, sizeof(*c));
	struct plan_texture *t = arena_alloc(&ctx->plan->arena, sizeof(*t));
	float *rgb = arena_alloc(&ctx->plan->arena, count * 3 * sizeof(float));
	float *alpha = image.alpha ? arena_alloc(&ctx->plan->arena, count * sizeof(float)) : NULL;
	const char *path = arena_strdup(&ctx->plan->arena, file);
	bool ok = dsl_note_input(ctx, at, file) && c && t && rgb && (alpha || !image.alpha) && path &&
		  (c->key = arena_strdup(ctx->scratch, key));
	ok = ok && note_texture(ctx->plan, t);
	if (ok) {
		memcpy(rgb, image.rgb, count * 3 * sizeof(float));
		if (alpha)
			memcpy(alpha, image.alpha, count * sizeof(float));
		*t = (struct plan_texture){.path = path, .name = dsl_input_name(ctx, path),
					   .width = image.width, .height = image.height, .rgb = rgb,
					   .alpha = alpha};
		*c = (struct dsl_texture_cache){.next = ctx->texture_cache, .key = c->key,
						.texels = texels, .texture = t};
		ctx->texture_cache = c;
	}
	free(image.rgb);
	free(image.alpha);
	return ok ? t : NULL;
}

const struct plan_texture *dsl_load_image(struct dsl_ctx *ctx, const struct node *at,
					  const char *file, const char *what)
{
	return load_image(ctx, at, file, what, IMAGE_TEXELS_COLOR);
}

const struct plan_texture *dsl_load_map_image(struct dsl_ctx *ctx, const struct node *at,
					      const char *file, const char *what)
{
	return load_image(ctx, at, file, what, IMAGE_TEXELS_DATA);
}

/* An image named in the scene by `node`, relative to the scene file. */
static const struct plan_texture *load_named(struct dsl_ctx *ctx, const struct node *node,
					     const char *path, enum image_texels texels)
{
	const char *name;
	char what[DSL_PATH_MAX + 16];
	if (!dsl_string(ctx, node, path, &name))
		return NULL;
	snprintf(what, sizeof what, "the image for %s", path);
	return load_image(ctx, node, dsl_scene_file(ctx, name), what, texels);
}

const struct plan_texture *dsl_load_texture(struct dsl_ctx *ctx, const struct node *node,
					    const char *path)
{
	return load_named(ctx, node, path, IMAGE_TEXELS_COLOR);
}

/* ---- Folders and sets of images ---------------------------------------- */

static int compare_strings(const void *a, const void *b)
{
	return strcmp(*(const char *const *)a, *(const char *const *)b);
}

int dsl_list_folder(struct dsl_ctx *ctx, const char *folder, bool (*wanted)(const char *name),
		    const char ***out)
{
	DIR *dir = opendir(folder);
	int count = 0, cap = 16;
	const char **files = dir ? malloc((size_t)cap * sizeof(*files)) : NULL;
	for (struct dirent *e; files && (e = readdir(dir));) {
		if (e->d_name[0] == '.' || !wanted(e->d_name))
			continue;
		if (count == cap) {
			const char **more = realloc(files, (size_t)(cap *= 2) * sizeof(*files));
			if (!more) {
				free(files);
				files = NULL;
				break;
			}
			files = more;
		}
		char *path = arena_alloc(&ctx->plan->arena, strlen(folder) + strlen(e->d_name) + 2);
		if (path)
			sprintf(path, "%s%s%s", folder, folder[strlen(folder) - 1] == '/' ? "" : "/", e->d_name);
		files[count++] = path;
	}
	if (dir)
		closedir(dir);
	if (files)
		qsort(files, (size_t)count, sizeof(*files), compare_strings);
	*out = files;
	return files ? count : -1;
}

/* The image files a folder of textures or skies holds, by their ending. */
static bool is_image_file(const char *name)
{
	static const char *const endings[] = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", NULL};
	size_t n = strlen(name);
	for (const char *const *e = endings; *e; e++)
		if (n > strlen(*e) && strcasecmp(name + n - strlen(*e), *e) == 0)
			return true;
	return false;
}

static bool is_folder(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* Room for `count` images with equal weights, in the plan's arena. */
static bool set_alloc(struct dsl_ctx *ctx, int count, struct plan_texture_set *set)
{
	set->count = count;
	set->items = arena_alloc(&ctx->plan->arena, (size_t)count * sizeof(*set->items));
	set->cumulative = dsl_equal_weights(ctx, count);
	return set->items && set->cumulative;
}

/* Every image of the folder `folder` (resolved), sorted by name. */
static bool load_folder(struct dsl_ctx *ctx, const struct node *node, const char *folder,
			const char *path, enum image_texels texels, struct plan_texture_set *set)
{
	const char **files = NULL;
	char what[DSL_PATH_MAX + 16];
	int count = dsl_list_folder(ctx, folder, is_image_file, &files);
	bool ok = count > 0 && set_alloc(ctx, count, set);
	if (count == 0)
		diag_error(ctx->diag, dsl_at(ctx, node), "the folder '%s' for %s holds no image "
			   "(.png, .jpg, .jpeg, .exr, .hdr, .tif, .tiff)", folder, path);
	else if (count < 0)
		diag_error(ctx->diag, dsl_at(ctx, node), "cannot read the folder '%s' for %s", folder, path);
	snprintf(what, sizeof what, "an image of %s", path);
	for (int i = 0; ok && i < count; i++)
		ok = (set->items[i] = load_image(ctx, node, files[i], what, texels)) != NULL;
	free(files);
	return ok;
}

/* {choice: [file, ...], weights?: [w, ...]}: each file relative to the scene. */
static bool load_choice(struct dsl_ctx *ctx, const struct node *node, const char *path,
			enum image_texels texels, struct plan_texture_set *set)
{
	static const char *const keys[] = {"choice", "weights?", NULL};
	char item_path[DSL_PATH_MAX];
	const struct node *list = dsl_lookup(node, "choice"), *weights = dsl_lookup(node, "weights");
	bool ok = dsl_check_keys(ctx, node, path, keys);
	if (!list || !dsl_want_seq(ctx, list, dsl_path(item_path, "%s.choice", path)))
		return false;
	if (list->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, list), "%s.choice is empty", path);
		return false;
	}
	if (!set_alloc(ctx, list->count, set))
		return false;
	int i = 0;
	node_each(item, list) {
		dsl_path(item_path, "%s.choice[%d]", path, i);
		ok = (set->items[i++] = load_named(ctx, item, item_path, texels)) && ok;
	}
	if (weights)
		ok = dsl_weights(ctx, weights, dsl_path(item_path, "%s.weights", path), list->count,
				 &set->cumulative) && ok;
	return ok;
}

static bool load_set(struct dsl_ctx *ctx, const struct node *node, const char *path,
		     enum image_texels texels, struct plan_texture_set *set)
{
	*set = (struct plan_texture_set){.stream = rng_stream_of(path)};
	if (node->kind == NODE_MAP)
		return load_choice(ctx, node, path, texels, set);
	const char *name;
	if (!dsl_string(ctx, node, path, &name))
		return false;
	const char *file = dsl_scene_file(ctx, name);
	if (is_folder(file))
		return load_folder(ctx, node, file, path, texels, set);
	return set_alloc(ctx, 1, set) && (set->items[0] = load_named(ctx, node, path, texels));
}

bool dsl_load_texture_set(struct dsl_ctx *ctx, const struct node *node, const char *path,
			  struct plan_texture_set *set)
{
	return load_set(ctx, node, path, IMAGE_TEXELS_COLOR, set);
}

bool dsl_load_map_set(struct dsl_ctx *ctx, const struct node *node, const char *path,
		      struct plan_texture_set *set)
{
	return load_set(ctx, node, path, IMAGE_TEXELS_DATA, set);
}

/* ---- The asset table --------------------------------------------------- */

bool dsl_reserve_assets(struct dsl_ctx *ctx, int more)
{
	struct plan *plan = ctx->plan;
	if (plan->asset_count + more <= ctx->asset_cap)
		return true;
	int cap = 2 * (plan->asset_count + more);
	struct plan_asset *assets = arena_alloc(&plan->arena, (size_t)cap * sizeof(*assets));
	int *span = arena_alloc(ctx->scratch, (size_t)cap * sizeof(*span));
	if (!assets || !span)
		return false;
	for (int i = 0; i < cap; i++)
		span[i] = i < plan->asset_count ? ctx->asset_span[i] : 1;
	if (plan->asset_count)
		memcpy(assets, plan->assets, (size_t)plan->asset_count * sizeof(*assets));
	plan->assets = assets;
	ctx->asset_span = span;
	ctx->asset_cap = cap;
	return true;
}

/* ---- Bounds ------------------------------------------------------------ */

/* A part's box in the asset's frame: primitives are centred on their
 * offset; a mesh's box is that of its vertices, moved by the offset. */
static void part_bounds(const struct plan_part *part, vec3 *lo, vec3 *hi)
{
	vec3 h = v3(part->size.x, part->size.x, part->size.x);
	switch (part->shape) {
	case PLAN_SHAPE_BOX: h = v3_scale(part->size, 0.5f); break;
	case PLAN_SHAPE_CYLINDER: h = v3(part->size.x, 0.5f * part->size.y, part->size.x); break;
	case PLAN_SHAPE_SPHERE: break;
	case PLAN_SHAPE_MESH: {
		const float *p = part->mesh->positions;
		*lo = *hi = v3(p[0], p[1], p[2]);
		for (int v = 1; v < part->mesh->vertex_count; v++, p += 3) {
			*lo = v3(fminf(lo->x, p[3]), fminf(lo->y, p[4]), fminf(lo->z, p[5]));
			*hi = v3(fmaxf(hi->x, p[3]), fmaxf(hi->y, p[4]), fmaxf(hi->z, p[5]));
		}
		*lo = v3_add(*lo, part->offset), *hi = v3_add(*hi, part->offset);
		return;
	}
	}
	*lo = v3_sub(part->offset, h), *hi = v3_add(part->offset, h);
}

void dsl_asset_bounds(struct plan_asset *asset)
{
	for (int i = 0; i < asset->part_count; i++) {
		const struct plan_part *part = &asset->parts[i];
		vec3 lo, hi;
		part_bounds(part, &lo, &hi);
		if (i == 0) {
			asset->bounds_min = lo, asset->bounds_max = hi;
			continue;
		}
		asset->bounds_min = v3(fminf(asset->bounds_min.x, lo.x), fminf(asset->bounds_min.y, lo.y),
				       fminf(asset->bounds_min.z, lo.z));
		asset->bounds_max = v3(fmaxf(asset->bounds_max.x, hi.x), fmaxf(asset->bounds_max.y, hi.y),
				       fmaxf(asset->bounds_max.z, hi.z));
	}
}
