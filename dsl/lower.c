/* lower.c: the scene's top level: which sections it has, and in which
 * order they are lowered. Each section has a file of its own: settings.c
 * (render, output), classes.c (classes, annotate), geometry.c (materials,
 * assets), placement.c (objects, scatter), lights.c, cameras.c, sensor.c
 * and visibility.c, which names objects and classes and so comes last.
 *
 * Sections are lowered in a fixed order, definitions before references
 * (classes, materials and assets before the objects that name them), so a
 * reference always finds its table filled. A definition that is wrong is
 * still entered in its table: one mistake gives one error, not one more for
 * every use of it. */
#include "lower.h"

/* Objects and scatter groups share one namespace, sized here for both. */
static bool init_instances(struct dsl_ctx *ctx, const struct node *root)
{
	const struct node *objects = dsl_lookup(root, "objects");
	const struct node *scatter = dsl_lookup(root, "scatter");
	size_t count = (objects ? (size_t)objects->count : 0) + (scatter ? (size_t)scatter->count : 0);
	return dsl_names_init(&ctx->instances, ctx->scratch, count);
}

/* scene -> { render?: render, output?: output, classes: classes, annotate?: annotate,
 *            materials?: materials, assets?: assets, objects?: objects,
 *            scatter?: scatter, lights?: lights, camera: camera | cameras: cameras,
 *            sensor?: sensor, visibility?: visibility } */
bool dsl_lower(struct dsl_ctx *ctx, const struct node *root)
{
	static const char *const keys[] = {"render?",  "output?",  "classes", "annotate?", "materials?",
					   "assets?", "objects?", "scatter?", "lights?", "camera?", "cameras?",
					   "sensor?", "visibility?", NULL};
	static const struct {
		const char *key;
		bool (*lower)(struct dsl_ctx *ctx, const struct node *node);
	} sections[] = {
		{"render", dsl_lower_render},       {"output", dsl_lower_output},
		{"classes", dsl_lower_classes},     {"annotate", dsl_lower_annotate},
		{"materials", dsl_lower_materials},
		{"assets", dsl_lower_assets},   {"objects", dsl_lower_objects},
		{"scatter", dsl_lower_scatter}, {"lights", dsl_lower_lights},
		{"camera", dsl_lower_camera},       {"cameras", dsl_lower_cameras},
		{"sensor", dsl_lower_sensor},
		{"visibility", dsl_lower_visibility},
	};
	if (!dsl_want_map(ctx, root, "the scene") || !init_instances(ctx, root))
		return false;
	bool ok = dsl_check_keys(ctx, root, "the scene", keys);
	ok = dsl_check_cameras(ctx, root) && ok;
	for (size_t i = 0; i < sizeof sections / sizeof sections[0]; i++) {
		const struct node *node = dsl_lookup(root, sections[i].key);
		if (node)
			ok = sections[i].lower(ctx, node) && ok;
	}
	if (ok)
		dsl_apply_annotate(ctx->plan);
	return ok;
}
