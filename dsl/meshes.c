/* meshes.c: assets made from mesh files, and asset sets.
 *
 * mesh -> { mesh: path, scale?: number, unit?: m | cm | mm | in | ft,
 *           up?: y | z }
 * A path is relative to the scene file's folder. When it names a folder,
 * or holds a glob pattern ("props/\*.glb"), the asset is a *set*: one asset
 * per matching file, in sorted order, named "set/file.ext"; naming the set
 * where an asset is expected means "one of these, with equal weight".
 *
 * Each file is imported once per run (per scale and up axis), however many
 * assets or sets name it: the cache below maps the resolved path to the
 * plan_mesh already made, and the images a file names (its texture and
 * maps) are loaded with the materials' images, once (asset_store.c). The import itself runs in
 * a child process (dsl/import.c), so a malformed file is an error at its
 * line, never a crash of the compiler. */
#include "lower.h"

#include <errno.h>
#include <glob.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "import.h"
#include "input_file.h"

struct dsl_mesh_cache {
	struct dsl_mesh_cache *next;
	const char *key; /* path, scale and up axis */
	struct plan_mesh *mesh;
	struct dsl_mesh_look look;
	/* The texels of look's images, or NULL */
	const struct plan_texture *texture, *normal_map, *metallic_roughness;
};

/* A path as written in the scene, resolved against the scene's folder. */
static char *resolve(struct dsl_ctx *ctx, const char *path)
{
	const char *slash = strrchr(ctx->file, '/');
	size_t dir = path[0] == '/' || !slash ? 0 : (size_t)(slash - ctx->file) + 1;
	char *out = arena_alloc(&ctx->plan->arena, dir + strlen(path) + 1);
	if (out) {
		memcpy(out, ctx->file, dir);
		strcpy(out + dir, path);
	}
	return out;
}

static bool is_mesh_file(const char *name)
{
	return dsl_mesh_format_supported(name);
}

static int list_glob(struct dsl_ctx *ctx, const char *pattern, const char ***out)
{
	glob_t g;
	int count = 0;
	*out = NULL;
	if (glob(pattern, 0, NULL, &g) != 0)
		return 0;
	*out = malloc((g.gl_pathc ? g.gl_pathc : 1) * sizeof(**out));
	for (size_t i = 0; *out && i < g.gl_pathc; i++)
		if (is_mesh_file(g.gl_pathv[i]))
			(*out)[count++] = arena_strdup(&ctx->plan->arena, g.gl_pathv[i]);
	globfree(&g);
	return *out ? count : -1;
}

/* The files a mesh path names: one, a folder's, or a pattern's. Returns
 * the count (0 when nothing matched), *files malloc'ed; *is_set tells a
 * set from a single file. */
static int mesh_files(struct dsl_ctx *ctx, const char *path, const char ***files, bool *is_set)
{
	struct stat st;
	*is_set = strpbrk(path, "*?[") != NULL;
	if (!*is_set && stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
		*is_set = true;
		return dsl_list_folder(ctx, path, is_mesh_file, files);
	}
	if (*is_set)
		return list_glob(ctx, path, files);
	*files = malloc(sizeof(**files));
	if (!*files)
		return -1;
	(*files)[0] = path;
	return 1;
}

/* unit -> m | cm | mm | in | ft: metres per file unit */
static bool lower_unit(struct dsl_ctx *ctx, const struct node *node, const char *path, float *metres)
{
	static const char *const units[] = {"m", "cm", "mm", "in", "ft", NULL};
	static const float factors[] = {1.0f, 0.01f, 0.001f, 0.0254f, 0.3048f};
	for (int i = 0; node->kind == NODE_SCALAR && units[i]; i++) {
		if (strcmp(node->text, units[i]) == 0) {
			*metres = factors[i];
			return true;
		}
	}
	return dsl_type_error(ctx, node, "one of m, cm, mm, in, ft", path);
}

/* up -> y | z */
static bool lower_up_axis(struct dsl_ctx *ctx, const struct node *node, const char *path, bool *z_up)
{
	if (node->kind == NODE_SCALAR && (strcmp(node->text, "y") == 0 || strcmp(node->text, "z") == 0)) {
		*z_up = node->text[0] == 'z';
		return true;
	}
	return dsl_type_error(ctx, node, "y or z", path);
}

/* One image the mesh file names (`image`, NULL for none: *out stays
 * NULL), read as numbers for a map; `kind` says which in errors. */
static bool load_file_image(struct dsl_ctx *ctx, const struct node *at, const char *file,
			    const char *image, const char *kind, bool numbers,
			    const struct plan_texture **out)
{
	*out = NULL;
	if (!image)
		return true;
	char what[4200];
	snprintf(what, sizeof what, "the %s that mesh file '%s' names", kind, file);
	*out = numbers ? dsl_load_map_image(ctx, at, image, what) : dsl_load_image(ctx, at, image, what);
	return *out != NULL;
}

/* The file's own images are read now, like a material's: a missing or
 * broken one is the scene's error, at the mesh's line. Maps are looked
 * up by the mesh's texture coordinates, and bend the normal along
 * them: a file that names a map must give them. */
static bool load_file_images(struct dsl_ctx *ctx, const struct node *at, const char *file,
			     const struct plan_mesh *mesh, struct dsl_mesh_cache *c)
{
	const struct dsl_mesh_look *l = &c->look;
	if (!load_file_image(ctx, at, file, l->texture, "texture", false, &c->texture) ||
	    !load_file_image(ctx, at, file, l->normal_map, "normal map", true, &c->normal_map) ||
	    !load_file_image(ctx, at, file, l->metallic_roughness, "metallic-roughness map", true,
			     &c->metallic_roughness))
		return false;
	const char *map = l->normal_map ? l->normal_map : l->metallic_roughness;
	if (map && !mesh->uvs) {
		diag_error(ctx->diag, dsl_at(ctx, at), "mesh file '%s' names the map '%s' but gives no "
			   "texture coordinates, which a map is looked up by", file, map);
		return false;
	}
	return true;
}

/* The mesh of `file`, imported now or found in the cache. */
static bool load_mesh(struct dsl_ctx *ctx, const struct node *at, const char *file,
		      const struct dsl_import_options *o, struct dsl_mesh_cache **out)
{
	char key[4200], err[1024], real[4096];
	/* The canonical path, so "m/./a.obj" and "m/a.obj" are one file. */
	snprintf(key, sizeof key, "%s|%.9g|%d", realpath(file, real) ? real : file, (double)o->scale,
		 o->z_up);
	for (struct dsl_mesh_cache *c = ctx->mesh_cache; c; c = c->next)
		if (strcmp(c->key, key) == 0)
			return (*out = c) != NULL;
	struct dsl_mesh_cache *c = arena_alloc(ctx->scratch, sizeof(*c));
	struct plan_mesh *mesh = arena_alloc(&ctx->plan->arena, sizeof(*mesh));
	if (!c || !mesh || !(c->key = arena_strdup(ctx->scratch, key)))
		return false;
	if (access(file, R_OK) != 0) {
		diag_error(ctx->diag, dsl_at(ctx, at), "cannot open mesh file '%s': %s", file, strerror(errno));
		return false;
	}
	/* A FIFO would hold the importer until its time limit. */
	const char *kind = input_file_not_regular(file);
	if (kind) {
		diag_error(ctx->diag, dsl_at(ctx, at), "cannot open mesh file '%s': it is %s, not a file",
			   file, kind);
		return false;
	}
	if (!dsl_note_input(ctx, at, file))
		return false;
	if (!dsl_import_mesh(file, o, &ctx->plan->arena, mesh, &c->look, err, sizeof err)) {
		diag_error(ctx->diag, dsl_at(ctx, at), "%s", err);
		return false;
	}
	if (!load_file_images(ctx, at, file, mesh, c))
		return false;
	c->mesh = mesh;
	c->next = ctx->mesh_cache;
	ctx->mesh_cache = c;
	*out = c;
	return true;
}

/* Fill `asset` with one part: the mesh of `file`. */
static bool mesh_asset(struct dsl_ctx *ctx, const struct node *at, const char *file,
		       const struct dsl_import_options *o, struct plan_asset *asset)
{
	struct dsl_mesh_cache *c;
	struct plan_part *part = arena_alloc(&ctx->plan->arena, sizeof(*part));
	if (!part || !load_mesh(ctx, at, file, o, &c))
		return false;
	*part = (struct plan_part){.shape = PLAN_SHAPE_MESH, .size = v3(1, 1, 1), .mesh = c->mesh,
				   .has_color = c->look.has_color, .color = c->look.color,
				   .texture = c->texture, .normal_map = c->normal_map,
				   .metallic_roughness = c->metallic_roughness,
				   .roughness = c->look.roughness, .metallic = c->look.metallic};
	asset->parts = part;
	asset->part_count = 1;
	dsl_asset_bounds(asset);
	return true;
}

/* The set's member names: "set/file.ext". */
static const char *member_name(struct dsl_ctx *ctx, const char *set, const char *file)
{
	const char *base = strrchr(file, '/');
	base = base ? base + 1 : file;
	char *name = arena_alloc(&ctx->plan->arena, strlen(set) + strlen(base) + 2);
	if (name)
		sprintf(name, "%s/%s", set, base);
	return name;
}

/* Lower a mesh asset at plan->assets[index]; a set appends its members
 * after it, and ctx->asset_span[index] says how many there are. */
bool dsl_lower_mesh(struct dsl_ctx *ctx, const struct node *node, const char *where, int index)
{
	static const char *const keys[] = {"mesh", "scale?", "unit?", "up?", "class?", NULL};
	char path[DSL_PATH_MAX];
	const struct node *v, *mesh = dsl_lookup(node, "mesh");
	struct dsl_import_options o = {.scale = 1.0f};
	float scale = 1.0f, unit = 1.0f;
	const char *written;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "scale")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.scale", where), RANGE_ABOVE(0), &scale) && ok;
	if ((v = dsl_lookup(node, "unit")))
		ok = lower_unit(ctx, v, dsl_path(path, "%s.unit", where), &unit) && ok;
	if ((v = dsl_lookup(node, "up")))
		ok = lower_up_axis(ctx, v, dsl_path(path, "%s.up", where), &o.z_up) && ok;
	if (!ok || !dsl_string(ctx, mesh, dsl_path(path, "%s.mesh", where), &written))
		return false;
	o.scale = scale * unit;
	const char **files = NULL;
	bool is_set;
	const char *resolved = resolve(ctx, written);
	int count = resolved ? mesh_files(ctx, resolved, &files, &is_set) : -1;
	if (count == 0)
		diag_error(ctx->diag, dsl_at(ctx, mesh), "no mesh files match '%s'", resolved);
	if (count <= 0 || (is_set && !dsl_reserve_assets(ctx, count))) {
		free(files);
		return false;
	}
	const char *set = ctx->plan->assets[index].name;
	if (!is_set) {
		ok = mesh_asset(ctx, mesh, files[0], &o, &ctx->plan->assets[index]);
		free(files);
		return ok;
	}
	/* The set's own entry stands for its first member. */
	for (int i = 0; i < count; i++) {
		struct plan_asset *member = &ctx->plan->assets[i == 0 ? index : ctx->plan->asset_count++];
		member->name = member_name(ctx, set, files[i]);
		ok = mesh_asset(ctx, mesh, files[i], &o, member) && ok;
	}
	ctx->asset_span[index] = count;
	free(files);
	return ok;
}
