/* lower.h: what the lowering files share -- the compile context, typed
 * access to the node tree, name tables, and the section lowerers.
 *
 * Every accessor takes the node it reads and a dotted `path` naming it in
 * the scene ("camera.position"). The path is both the context of any error
 * message and, for a distribution, its random stream (rng_stream_of), so
 * the two can never disagree. Accessors report their own errors and return
 * false; callers go on with the next key, so one run reports many errors. */
#ifndef SDGC_DSL_LOWER_H
#define SDGC_DSL_LOWER_H

#include <float.h>
#include <stdbool.h>

#include "diag.h"
#include "node.h"
#include "plan.h"

/* Long enough for any path: names are at most DSL_MAX_NAME bytes. */
#define DSL_PATH_MAX 256
#define DSL_MAX_NAME 64

/* The instance mask is 16-bit and 0 means "nothing". */
#define DSL_MAX_INSTANCES 65535

/* ---- Name tables -------------------------------------------------------- */

/* Open addressing over FNV-1a, sized once from the section's length, so a
 * scene of many thousands of objects still resolves names in O(1). */
struct name_slot {
	const char *name;
	int index;
	const struct node *where;
};

struct names {
	size_t cap;
	struct name_slot *slots;
};

bool dsl_names_init(struct names *names, struct arena *arena, size_t count);
/* The slot of `name`, or NULL. */
const struct name_slot *dsl_names_find(const struct names *names, const char *name);
/* Add `name`; if it is already there, return the existing slot instead. */
const struct name_slot *dsl_names_add(struct names *names, const char *name, int index,
				      const struct node *where);
/* The closest name within edit distance 2, or NULL. */
const char *dsl_names_suggest(const struct names *names, const char *name);
/* The same over a NULL-terminated list; a trailing '?' on an entry is ignored. */
const char *dsl_suggest(const char *const *candidates, const char *name);

/* ---- The compile context ------------------------------------------------ */

struct dsl_ctx {
	struct diag *diag;
	const char *file;
	struct plan *plan;
	struct arena *scratch;
	struct names classes, materials, assets;
	bool classes_unread;    /* the class file could not be read or parsed:
	                           a class name is then reported nowhere else */
	struct names instances; /* objects and scatter groups share one namespace */
	int instance_total;     /* most instances a frame can hold so far */
	int asset_cap;          /* plan->assets has room for this many */
	int *asset_span;        /* per asset: 1, or a set's member count (meshes.c) */
	int *material_span;     /* per material: 1, or a library's member count */
	struct dsl_mesh_cache *mesh_cache; /* mesh files already imported */
	struct dsl_texture_cache *texture_cache; /* images already loaded (geometry.c) */
};

struct diag_loc dsl_at(const struct dsl_ctx *ctx, const struct node *node);
/* Format a path ("objects.%s.position") into buf, DSL_PATH_MAX bytes. */
const char *dsl_path(char *buf, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* False once diag has reported its last error: skip costly suggestions. */
bool dsl_reporting(const struct dsl_ctx *ctx);

/* ---- Structure ---------------------------------------------------------- */

/* "expected <expected> for <path>, got ..." at node; returns false. */
bool dsl_type_error(struct dsl_ctx *ctx, const struct node *node, const char *expected,
		    const char *path);
bool dsl_want_map(struct dsl_ctx *ctx, const struct node *node, const char *path);
bool dsl_want_seq(struct dsl_ctx *ctx, const struct node *node, const char *path);
/* The value of `key` in a mapping, or NULL. */
const struct node *dsl_lookup(const struct node *map, const char *key);
/* Report keys not in `keys` (with a suggestion) and missing required keys;
 * `keys` is NULL-terminated and an entry ending in '?' is optional. */
bool dsl_check_keys(struct dsl_ctx *ctx, const struct node *map, const char *path,
		    const char *const *keys);

/* ---- Scalars and vectors ------------------------------------------------ */

/* An interval a number must lie in; an open end excludes its bound. */
struct range {
	double min, max;
	bool min_open, max_open;
};

#define RANGE_ANY ((struct range){-FLT_MAX, FLT_MAX, false, false})
#define RANGE_CLOSED(a, b) ((struct range){(a), (b), false, false})
#define RANGE_OPEN(a, b) ((struct range){(a), (b), true, true})
#define RANGE_AT_LEAST(a) ((struct range){(a), FLT_MAX, false, false})
#define RANGE_ABOVE(a) ((struct range){(a), FLT_MAX, true, false})

bool dsl_number(struct dsl_ctx *ctx, const struct node *node, const char *path,
		struct range range, double *out);
bool dsl_float(struct dsl_ctx *ctx, const struct node *node, const char *path,
	       struct range range, float *out);
bool dsl_int(struct dsl_ctx *ctx, const struct node *node, const char *path,
	     struct range range, int *out);
bool dsl_bool(struct dsl_ctx *ctx, const struct node *node, const char *path, bool *out);
/* Any non-empty string, copied into the plan's arena. */
bool dsl_string(struct dsl_ctx *ctx, const struct node *node, const char *path,
		const char **out);
/* A name: letters, digits, '_' and '-', starting with a letter or '_'. On a
 * scalar, *out is set (to the text) even when the name is invalid. */
bool dsl_name(struct dsl_ctx *ctx, const struct node *node, const char *path,
	      const char *what, const char **out);
bool dsl_vec3(struct dsl_ctx *ctx, const struct node *node, const char *path,
	      struct range range, vec3 *out);
/* A list of exactly n items, or "expected <expected> for <path>". */
bool dsl_want_list(struct dsl_ctx *ctx, const struct node *node, const char *path, int n,
		   const char *expected);
/* A number (dim 1, in .x) or a list of 3 numbers (dim 3), each in range. */
bool dsl_value(struct dsl_ctx *ctx, const struct node *node, const char *path, int dim,
	       struct range range, vec3 *out);
/* [min, max] with min <= max. */
bool dsl_interval(struct dsl_ctx *ctx, const struct node *node, const char *path,
		  float out[2]);

/* ---- Distributions ------------------------------------------------------ */

/* dist -> value | {uniform: [min, max]} | {uniform_int: [a, b]} (dim 1)
 *       | {normal: {mean: value, std: value, clamp?: [min, max]}}
 *       | {log_uniform: [min, max]} | {choice: [value, ...], weights?: [w, ...]}
 * where value is a number (dim 1) or [x, y, z] (dim 3). Every value drawn,
 * and a normal's clamp, lies in `range`; a normal without a clamp is
 * clamped to `range`. (dist.c) */
bool dsl_dist(struct dsl_ctx *ctx, const struct node *node, const char *path, int dim,
	      struct range range, struct plan_dist *out);
/* count -> integer | {uniform_int: [a, b]} | {choice: [integer, ...], weights?: [...]} */
bool dsl_count(struct dsl_ctx *ctx, const struct node *node, const char *path,
	       struct range range, struct plan_dist *out);
/* weights -> [number >= 0, ...], `count` of them, not all 0: stored as
 * their running sum scaled to end in 1 (plan_dist.cumulative). */
bool dsl_weights(struct dsl_ctx *ctx, const struct node *node, const char *path, int count,
		 const float **cumulative);
/* Equal weights for `count` entries. */
const float *dsl_equal_weights(struct dsl_ctx *ctx, int count);
/* Enter the name held by `node` (a mapping key or a `name:` value) in
 * `names` at `index`, copied into the plan; *name is set to it even when it
 * is invalid or taken, so the caller can still name its paths. */
bool dsl_define(struct dsl_ctx *ctx, struct names *names, const struct node *node,
		const char *path, const char *what, int index, const char **name);
/* A reference by name to an entry of `names`; `what` is "asset",
 * "material", ... for the message. */
bool dsl_ref(struct dsl_ctx *ctx, const struct node *node, const char *path,
	     const struct names *names, const char *what, int *index);

/* ---- Sections, one file each (lower.c calls them in order) -------------- */

bool dsl_lower(struct dsl_ctx *ctx, const struct node *root);
/* settings.c */
bool dsl_lower_render(struct dsl_ctx *ctx, const struct node *node);
bool dsl_lower_output(struct dsl_ctx *ctx, const struct node *node);
/* classes.c; dsl_apply_annotate runs once every section is lowered. */
bool dsl_lower_classes(struct dsl_ctx *ctx, const struct node *node);
bool dsl_lower_annotate(struct dsl_ctx *ctx, const struct node *node);
void dsl_apply_annotate(struct plan *plan);
/* lights.c */
bool dsl_lower_lights(struct dsl_ctx *ctx, const struct node *node);
/* cameras.c: `camera` or `cameras`, and that the scene has exactly one. */
bool dsl_lower_camera(struct dsl_ctx *ctx, const struct node *node);
bool dsl_lower_cameras(struct dsl_ctx *ctx, const struct node *node);
bool dsl_check_cameras(struct dsl_ctx *ctx, const struct node *root);
/* sensor.c */
bool dsl_lower_sensor(struct dsl_ctx *ctx, const struct node *node);
/* geometry.c, meshes.c, placement.c */
bool dsl_lower_materials(struct dsl_ctx *ctx, const struct node *node);
bool dsl_lower_assets(struct dsl_ctx *ctx, const struct node *node);
/* A mesh asset (or set) at plan->assets[index] (meshes.c). */
bool dsl_lower_mesh(struct dsl_ctx *ctx, const struct node *node, const char *where, int index);
/* A reference to an asset or a set: its first index and member count. */
bool dsl_ref_assets(struct dsl_ctx *ctx, const struct node *node, const char *path, int *first,
		    int *count);
bool dsl_lower_objects(struct dsl_ctx *ctx, const struct node *node);
/* A static object by name, its index in plan->objects; a scatter group's
 * name is refused (objects are lowered before groups and cameras). */
bool dsl_ref_object(struct dsl_ctx *ctx, const struct node *node, const char *path, int *index);
/* velocity? and angular_velocity? of the mapping at `where` (placement.c). */
bool dsl_lower_motion(struct dsl_ctx *ctx, const struct node *node, const char *where,
		      struct plan_motion *motion);
bool dsl_lower_scatter(struct dsl_ctx *ctx, const struct node *node);
/* visibility.c: after every section it names */
bool dsl_lower_visibility(struct dsl_ctx *ctx, const struct node *node);
/* The hull face table of plan->assets[index] for resting poses and for
 * props stacked on it (`support`), once per asset (rest.c); errors at
 * `where` (path) when the asset is flat. */
bool dsl_rest_asset(struct dsl_ctx *ctx, int index, const struct node *where, const char *path,
		    bool support);

/* ---- What the asset lowerers store (asset_store.c) ---------------------- */

/* A file named in the scene, relative to the scene file's folder (an
 * absolute name as it is), in the plan's arena. */
const char *dsl_scene_file(struct dsl_ctx *ctx, const char *name);
/* An image file named by `node` (relative to the scene), loaded once. */
const struct plan_texture *dsl_load_texture(struct dsl_ctx *ctx, const struct node *node,
					    const char *path);
/* The same for a resolved path (a mesh file's texture); errors say
 * "cannot read <what>" at `at`. */
const struct plan_texture *dsl_load_image(struct dsl_ctx *ctx, const struct node *at,
					  const char *file, const char *what);
/* dsl_load_image for a map of numbers (IMAGE_TEXELS_DATA). */
const struct plan_texture *dsl_load_map_image(struct dsl_ctx *ctx, const struct node *at,
					      const char *file, const char *what);
/* texture -> file | folder | {choice: [file, ...], weights?: [w, ...]}:
 * one image, every image of a folder (sorted by name, equal weights) or a
 * weighted choice, each loaded once; `path` is also the set's stream. */
bool dsl_load_texture_set(struct dsl_ctx *ctx, const struct node *node, const char *path,
			  struct plan_texture_set *set);
/* The same for a map of numbers (a normal or metallic-roughness map):
 * integer texels as they are, not sRGB-decoded (IMAGE_TEXELS_DATA). */
bool dsl_load_map_set(struct dsl_ctx *ctx, const struct node *node, const char *path,
		      struct plan_texture_set *set);
/* Every file of `folder` whose name `wanted` accepts, hidden ones left
 * out, sorted by name so a set is the same on every machine. Returns the
 * count, *out malloc'ed (the paths in the plan's arena), or -1 when the
 * folder cannot be read. */
int dsl_list_folder(struct dsl_ctx *ctx, const char *folder, bool (*wanted)(const char *name),
		    const char ***out);
/* Room for `more` assets after plan->asset_count (moves plan->assets). */
bool dsl_reserve_assets(struct dsl_ctx *ctx, int more);
/* An asset's bounds, from its parts. */
void dsl_asset_bounds(struct plan_asset *asset);

/* ---- The files a scene reads (inputs.c) --------------------------------- */

/* Hash `file` (a resolved path) into plan->inputs, once, for the dataset's
 * identity; a file that cannot be read is an error at `at`. An OBJ's
 * material files (`mtllib`) are noted with it. */
bool dsl_note_input(struct dsl_ctx *ctx, const struct node *at, const char *file);
/* Read and parse the YAML file `file` (resolved), named `what` in
 * messages ("the class table"), note it as an input, and call `lower` on
 * its root, `expected` saying what an empty one lacks. While `lower` runs
 * diagnostics name the file and quote its lines. *read: whether it was
 * read and parsed at all. */
bool dsl_lower_file(struct dsl_ctx *ctx, const struct node *at, const char *file, const char *what,
		    const char *expected, bool (*lower)(struct dsl_ctx *ctx, const struct node *root, void *arg),
		    void *arg, bool *read);
/* `file` as the identity names it: relative to the scene's folder when it
 * is inside it (a pointer into `file`). */
const char *dsl_input_name(const struct dsl_ctx *ctx, const char *file);

#endif
