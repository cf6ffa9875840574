/* geometry.c: the sections that define things -- materials and assets.
 *
 * Both are mappings from a name to a definition; the name is entered in a
 * table that objects and scatter groups resolve against (placement.c). An
 * asset is a rigid shape of one or more primitive parts, and its bounds
 * (the box around all parts, in its own frame) are worked out once
 * (asset_store.c), so the sampler can rest a prop on a table without
 * looking at its parts. */
#include "lower.h"
#include "plan_limits.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "import.h"


/* material -> { diffuse: dist3, roughness?: dist, metallic?: dist,
 *               emission?: dist3, texture?: texture set,
 *               normal_map?: texture set, metallic_roughness?: texture set,
 *               alpha_cutoff?: number, transmission?: number, ior?: number,
 *               thin_walled?: bool }
 *   (diffuse: linear RGB base colour, each in [0, 1]; roughness and
 *    metallic in [0, 1], naming either adds the GGX lobe; emission:
 *    radiance, each at least 0; texture: an image whose colour multiplies
 *    diffuse, relative to the scene file, or a folder or choice of them,
 *    drawn per instance: dsl_load_texture_set; the two maps hold numbers,
 *    not colours: dsl_load_map_set; alpha_cutoff: in (0, 1], lower_cut_out;
 *    transmission, ior, thin_walled: lower_dielectric) */
/* alpha_cutoff: where the texture's alpha is below it, the surface is
 * not there. So every image the texture may draw must have an alpha
 * channel, and the material must not glow: a glowing surface is sampled
 * as a light by its area (decision 13), holes and all. */
static bool lower_cut_out(struct dsl_ctx *ctx, const struct node *material, const struct node *v,
			  const char *where, struct plan_material *m)
{
	char path[DSL_PATH_MAX];
	dsl_path(path, "%s.alpha_cutoff", where);
	if (!dsl_float(ctx, v, path, (struct range){0.0f, 1.0f, true, false}, &m->alpha_cutoff))
		return false;
	if (m->texture.count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, v), "%s needs a texture whose alpha it reads", path);
		return false;
	}
	if (dsl_lookup(material, "emission")) {
		diag_error(ctx->diag, dsl_at(ctx, v), "%s cannot cut holes in a glowing material "
			   "(its light is sampled over its whole area)", path);
		return false;
	}
	for (int i = 0; i < m->texture.count; i++)
		if (!m->texture.items[i]->alpha) {
			diag_error(ctx->diag, dsl_at(ctx, v), "%s reads the texture's alpha, but '%s' has "
				   "no alpha channel", path, m->texture.items[i]->name);
			return false;
		}
	return true;
}

/* transmission: the share of a dielectric boundary, 0 to 1; ior: its
 * index of refraction, 1 to 4 (air to germanium), default 1.5, glass;
 * thin_walled: a sheet, seen straight through. ior and thin_walled
 * describe that boundary, so they need transmission; a thin wall is
 * smooth, so it takes no roughness. Unless roughness is named, the
 * boundary is smooth: roughness 0. */
static bool lower_dielectric(struct dsl_ctx *ctx, const struct node *node, const char *where,
			     struct plan_material *m)
{
	char path[DSL_PATH_MAX];
	const struct node *t = dsl_lookup(node, "transmission"), *v;
	bool ok = true;
	m->ior = 1.5f;
	if (t)
		ok = dsl_float(ctx, t, dsl_path(path, "%s.transmission", where), RANGE_CLOSED(0, 1),
			       &m->transmission);
	if ((v = dsl_lookup(node, "ior")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.ior", where), RANGE_CLOSED(1, 4), &m->ior) && ok;
	if ((v = dsl_lookup(node, "thin_walled")))
		ok = dsl_bool(ctx, v, dsl_path(path, "%s.thin_walled", where), &m->thin_walled) && ok;
	static const char *const boundary[] = {"ior", "thin_walled"};
	for (int i = 0; i < 2 && !t; i++)
		if ((v = dsl_lookup(node, boundary[i]))) {
			diag_error(ctx->diag, dsl_at(ctx, v), "%s.%s describes the glass of a material that "
				   "transmits: it needs transmission", where, boundary[i]);
			ok = false;
		}
	if (m->thin_walled && (v = dsl_lookup(node, "roughness"))) {
		diag_error(ctx->diag, dsl_at(ctx, v), "%s.roughness: a thin-walled surface is smooth "
			   "(a window, a screen); leave out roughness or thin_walled", where);
		ok = false;
	}
	if (t && !dsl_lookup(node, "roughness") && !dsl_lookup(node, "metallic_roughness"))
		m->roughness = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1};
	return ok;
}

static bool lower_material(struct dsl_ctx *ctx, const struct node *node, struct plan_material *m)
{
	static const char *const keys[] = {"diffuse", "roughness?", "metallic?", "emission?",
					   "texture?", "normal_map?", "metallic_roughness?",
					   "alpha_cutoff?", "transmission?", "ior?", "thin_walled?", NULL};
	char where[DSL_PATH_MAX], path[DSL_PATH_MAX];
	const struct node *v;
	if (!dsl_want_map(ctx, node, dsl_path(where, "materials.%s", m->name)))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	/* A metallic-roughness map is a glossy lobe whose values it gives:
	 * as in glTF, the numbers it is multiplied by default to 1. */
	const struct node *map = dsl_lookup(node, "metallic_roughness");
	m->glossy = map != NULL;
	m->roughness = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .lo = {map ? 1.0f : 0.5f, 0, 0}};
	m->metallic = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1, .lo = {map ? 1.0f : 0.0f, 0, 0}};
	m->emission = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 3};
	if ((v = dsl_lookup(node, "diffuse")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.diffuse", where), 3, RANGE_CLOSED(0, 1),
			      &m->diffuse) && ok;
	if ((v = dsl_lookup(node, "roughness"))) {
		m->glossy = true;
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.roughness", where), 1, RANGE_CLOSED(0, 1),
			      &m->roughness) && ok;
	}
	if ((v = dsl_lookup(node, "metallic"))) {
		m->glossy = true;
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.metallic", where), 1, RANGE_CLOSED(0, 1),
			      &m->metallic) && ok;
	}
	if ((v = dsl_lookup(node, "emission")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.emission", where), 3, RANGE_AT_LEAST(0),
			      &m->emission) && ok;
	if ((v = dsl_lookup(node, "texture")))
		ok = dsl_load_texture_set(ctx, v, dsl_path(path, "%s.texture", where), &m->texture) && ok;
	if ((v = dsl_lookup(node, "normal_map")))
		ok = dsl_load_map_set(ctx, v, dsl_path(path, "%s.normal_map", where), &m->normal_map) && ok;
	if (map)
		ok = dsl_load_map_set(ctx, map, dsl_path(path, "%s.metallic_roughness", where),
				      &m->metallic_roughness) && ok;
	if ((v = dsl_lookup(node, "alpha_cutoff")))
		ok = ok && lower_cut_out(ctx, node, v, where, m);
	return lower_dielectric(ctx, node, where, m) && ok;
}

/* ---- Material libraries ------------------------------------------------ */

static bool is_material_file(const char *name)
{
	size_t n = strlen(name);
	return (n > 5 && strcmp(name + n - 5, ".yaml") == 0) || (n > 4 && strcmp(name + n - 4, ".yml") == 0);
}

/* The library folder a materials entry names, resolved, or NULL when the
 * entry is a material. */
static const char *library_folder(struct dsl_ctx *ctx, const struct node *value)
{
	const struct node *v = value->kind == NODE_MAP ? dsl_lookup(value, "library") : NULL;
	return v && v->kind == NODE_SCALAR && v->len ? dsl_scene_file(ctx, v->text) : NULL;
}

/* How many materials the section lowers into: one per entry, a library's
 * files for a library (at least one, so a bad one still has its slot). */
static int material_slots(struct dsl_ctx *ctx, const struct node *node)
{
	int total = 0;
	node_each(value, node) {
		const char *folder = library_folder(ctx, value);
		const char **files = NULL;
		int count = folder ? dsl_list_folder(ctx, folder, is_material_file, &files) : 1;
		free(files);
		total += count > 1 ? count : 1;
	}
	return total;
}

static bool lower_member(struct dsl_ctx *ctx, const struct node *root, void *material)
{
	return lower_material(ctx, root, material);
}

/* The name of a library's member: LIBRARY/FILE without its ending. */
static const char *member_name(struct dsl_ctx *ctx, const char *library, const char *file)
{
	const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
	size_t stem = strcspn(base, ".");
	char *name = arena_alloc(&ctx->plan->arena, strlen(library) + stem + 2);
	if (name)
		sprintf(name, "%s/%.*s", library, (int)stem, base);
	return name;
}

/* library -> { library: folder }: every material file (.yaml, .yml) of
 * the folder, sorted by name, each one material; the entry's own slot
 * holds the first, the others follow it, and a reference to the library
 * draws one of them per instance (placement.c). */
static bool lower_library(struct dsl_ctx *ctx, const struct node *node, int index)
{
	static const char *const keys[] = {"library", NULL};
	struct plan *plan = ctx->plan;
	const char *library = plan->materials[index].name, *folder = library_folder(ctx, node);
	char where[DSL_PATH_MAX], what[DSL_PATH_MAX + 32];
	const char **files = NULL;
	dsl_path(where, "materials.%s", library);
	if (!dsl_check_keys(ctx, node, where, keys) || !folder)
		return !folder ? dsl_type_error(ctx, dsl_lookup(node, "library"), "a folder",
						dsl_path(what, "%s.library", where)) : false;
	int count = dsl_list_folder(ctx, folder, is_material_file, &files);
	if (count <= 0)
		diag_error(ctx->diag, dsl_at(ctx, node), count == 0
			   ? "the folder '%s' for %s.library holds no material file (.yaml, .yml)"
			   : "cannot read the folder '%s' for %s.library", folder, where);
	bool ok = count > 0;
	snprintf(what, sizeof what, "the material file of %s", where);
	for (int i = 0; ok && i < count; i++) {
		struct plan_material *m = &plan->materials[i == 0 ? index : plan->material_count++];
		bool read;
		ok = (m->name = member_name(ctx, library, files[i])) &&
		     dsl_lower_file(ctx, node, files[i], what, "a material", lower_member, m, &read);
	}
	ctx->material_span[index] = count > 0 ? count : 1;
	free(files);
	return ok;
}

/* materials -> { name: material | library, ... } */
bool dsl_lower_materials(struct dsl_ctx *ctx, const struct node *node)
{
	struct plan *plan = ctx->plan;
	if (!dsl_want_map(ctx, node, "materials"))
		return false;
	int slots = material_slots(ctx, node);
	plan->materials = arena_alloc(&plan->arena, (size_t)slots * sizeof(*plan->materials));
	ctx->material_span = arena_alloc(ctx->scratch, (size_t)slots * sizeof(*ctx->material_span));
	if (!plan->materials || !ctx->material_span ||
	    !dsl_names_init(&ctx->materials, ctx->scratch, (size_t)node->count))
		return false;
	memset(plan->materials, 0, (size_t)slots * sizeof(*plan->materials));
	for (int i = 0; i < slots; i++)
		ctx->material_span[i] = 1;
	bool ok = true;
	node_each(value, node) {
		int index = plan->material_count++;
		struct plan_material *m = &plan->materials[index];
		ok = dsl_define(ctx, &ctx->materials, value->key, "materials", "material", index, &m->name) && ok;
		if (value->kind == NODE_MAP && dsl_lookup(value, "library"))
			ok = lower_library(ctx, value, index) && ok;
		else
			ok = lower_material(ctx, value, m) && ok;
	}
	return ok;
}

/* cylinder -> { radius: number, height: number }   (both greater than 0) */
static bool lower_cylinder(struct dsl_ctx *ctx, const struct node *node, const char *where,
			   vec3 *size)
{
	static const char *const keys[] = {"radius", "height", NULL};
	char path[DSL_PATH_MAX];
	const struct node *v;
	if (!dsl_want_map(ctx, node, where))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "radius")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.radius", where), RANGE_ABOVE(0), &size->x) && ok;
	if ((v = dsl_lookup(node, "height")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.height", where), RANGE_ABOVE(0), &size->y) && ok;
	size->z = size->x;
	return ok;
}

/* sphere -> { radius: number }   (greater than 0) */
static bool lower_sphere(struct dsl_ctx *ctx, const struct node *node, const char *where,
			 vec3 *size)
{
	static const char *const keys[] = {"radius", NULL};
	char path[DSL_PATH_MAX];
	const struct node *v;
	if (!dsl_want_map(ctx, node, where))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	if ((v = dsl_lookup(node, "radius")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.radius", where), RANGE_ABOVE(0), &size->x) && ok;
	size->y = size->z = size->x;
	return ok;
}

/* The one shape key of a part; reports none or several. */
static const struct node *part_shape(struct dsl_ctx *ctx, const struct node *node,
				     const char *where, bool keys_ok)
{
	static const char *const shapes[] = {"box", "cylinder", "sphere", "plane"};
	const struct node *found = NULL;
	for (int s = 0; s < 4; s++) {
		const struct node *v = dsl_lookup(node, shapes[s]);
		if (v && found) {
			diag_error(ctx->diag, dsl_at(ctx, v->key),
				   "%s has two shapes, '%s' and '%s': make each a part of 'parts'",
				   where, found->key->text, v->key->text);
			return NULL;
		}
		found = v ? v : found;
	}
	if (!found && keys_ok)
		diag_error(ctx->diag, dsl_at(ctx, node),
			   "missing shape in %s: expected 'box', 'cylinder', 'sphere', 'plane' or 'mesh'", where);
	return found;
}

/* plane -> [size_x, size_z]: a square in the XZ plane facing +Y, made a
 * two-triangle mesh here so the renderer needs no plane of its own. */
static bool lower_plane(struct dsl_ctx *ctx, const struct node *node, const char *path,
			struct plan_part *part)
{
	struct plan_mesh *mesh = arena_alloc(&ctx->plan->arena, sizeof(*mesh));
	float size[2] = {0, 0};
	if (!mesh || !dsl_want_list(ctx, node, path, 2, "a list [size_x, size_z]"))
		return false;
	if (!dsl_float(ctx, node->first, path, RANGE_ABOVE(0), &size[0]) ||
	    !dsl_float(ctx, node->last, path, RANGE_ABOVE(0), &size[1]))
		return false;
	part->shape = PLAN_SHAPE_MESH;
	part->size = v3(size[0], 0, size[1]);
	part->mesh = mesh;
	return dsl_mesh_plane(&ctx->plan->arena, size[0], size[1], mesh);
}

/* part -> { box: vec3, offset?: vec3 }
 *       | { cylinder: cylinder, offset?: vec3 }
 *       | { sphere: sphere, offset?: vec3 }
 *       | { plane: [x, z], offset?: vec3 }      (sizes greater than 0) */
static bool lower_part(struct dsl_ctx *ctx, const struct node *node, const char *where,
		       const char *const *keys, struct plan_part *part)
{
	char path[DSL_PATH_MAX];
	if (!dsl_want_map(ctx, node, where))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	const struct node *v = dsl_lookup(node, "offset");
	if (v)
		ok = dsl_vec3(ctx, v, dsl_path(path, "%s.offset", where), RANGE_ANY, &part->offset) && ok;
	if (!(v = part_shape(ctx, node, where, ok)))
		return false;
	dsl_path(path, "%s.%s", where, v->key->text);
	if (strcmp(v->key->text, "box") == 0) {
		part->shape = PLAN_SHAPE_BOX;
		return dsl_vec3(ctx, v, path, RANGE_ABOVE(0), &part->size) && ok;
	}
	if (strcmp(v->key->text, "plane") == 0)
		return lower_plane(ctx, v, path, part) && ok;
	if (strcmp(v->key->text, "cylinder") == 0) {
		part->shape = PLAN_SHAPE_CYLINDER;
		return lower_cylinder(ctx, v, path, &part->size) && ok;
	}
	part->shape = PLAN_SHAPE_SPHERE;
	return lower_sphere(ctx, v, path, &part->size) && ok;
}

/* parts -> [part, ...]   (at least one) */
static bool lower_parts(struct dsl_ctx *ctx, const struct node *node, const char *where,
			struct plan_asset *asset)
{
	static const char *const keys[] = {"box?", "cylinder?", "sphere?", "plane?", "offset?", NULL};
	char path[DSL_PATH_MAX];
	if (!dsl_want_seq(ctx, node, dsl_path(path, "%s.parts", where)))
		return false;
	if (node->count == 0) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s.parts is empty", where);
		return false;
	}
	asset->parts = arena_alloc(&ctx->plan->arena, (size_t)node->count * sizeof(*asset->parts));
	if (!asset->parts)
		return false;
	bool ok = true;
	node_each(item, node) {
		dsl_path(path, "%s.parts[%d]", where, asset->part_count);
		ok = lower_part(ctx, item, path, keys, &asset->parts[asset->part_count++]) && ok;
	}
	return ok;
}

/* asset -> part | { parts: parts } | mesh (meshes.c) */
static bool lower_asset(struct dsl_ctx *ctx, const struct node *node, int index)
{
	static const char *const part_keys[] = {"box?", "cylinder?", "sphere?", "plane?", "offset?",
						"parts?", "mesh?", "class?", NULL};
	static const char *const parts_keys[] = {"parts", "class?", NULL};
	struct plan_asset *asset = &ctx->plan->assets[index];
	char where[DSL_PATH_MAX];
	bool ok;
	if (!dsl_want_map(ctx, node, dsl_path(where, "assets.%s", asset->name)))
		return false;
	if (dsl_lookup(node, "mesh"))
		return dsl_lower_mesh(ctx, node, where, index);
	const struct node *parts = dsl_lookup(node, "parts");
	if (parts) {
		ok = dsl_check_keys(ctx, node, where, parts_keys);
		ok = lower_parts(ctx, parts, where, asset) && ok;
	} else {
		asset->parts = arena_alloc(&ctx->plan->arena, sizeof(*asset->parts));
		if (!asset->parts)
			return false;
		asset->part_count = 1;
		ok = lower_part(ctx, node, where, part_keys, asset->parts);
	}
	dsl_asset_bounds(asset);
	return ok;
}

/* class?: name -- the class of objects of this asset (or set) that give none */
static bool lower_asset_class(struct dsl_ctx *ctx, const struct node *node, int index)
{
	char path[DSL_PATH_MAX];
	const struct node *v = node->kind == NODE_MAP ? dsl_lookup(node, "class") : NULL;
	int c;
	if (!v)
		return true;
	if (!dsl_ref(ctx, v, dsl_path(path, "assets.%s.class", ctx->plan->assets[index].name), &ctx->classes,
		     "class", &c))
		return false;
	for (int i = index; i < index + ctx->asset_span[index]; i++) {
		ctx->plan->assets[i].has_class = true;
		ctx->plan->assets[i].class_id = ctx->plan->classes[c].id;
	}
	return true;
}

bool dsl_ref_assets(struct dsl_ctx *ctx, const struct node *node, const char *path, int *first,
		    int *count)
{
	if (!dsl_ref(ctx, node, path, &ctx->assets, "asset", first))
		return false;
	*count = ctx->asset_span[*first];
	return true;
}

/* assets -> { name: asset, ... } */
bool dsl_lower_assets(struct dsl_ctx *ctx, const struct node *node)
{
	struct plan *plan = ctx->plan;
	if (!dsl_want_map(ctx, node, "assets"))
		return false;
	if (!dsl_reserve_assets(ctx, node->count) ||
	    !dsl_names_init(&ctx->assets, ctx->scratch, (size_t)node->count))
		return false;
	bool ok = true;
	node_each(value, node) {
		int index = plan->asset_count++;
		ok = dsl_define(ctx, &ctx->assets, value->key, "assets", "asset", index,
				&plan->assets[index].name) && ok;
		ok = lower_asset(ctx, value, index) && ok;
		ok = lower_asset_class(ctx, value, index) && ok;
	}
	return ok;
}
