/* inspect.c: look at a compiled scene without rendering it.
 *
 * Two views, for `sdgc --check` and `sdgc --plan`:
 *   - inspect_print_summary: what the compiler made of the scene -- classes
 *     and their ids, assets with their triangle counts, how many instances
 *     a frame can hold, the cameras, an estimate of the memory a run needs,
 *     and the outputs it writes;
 *   - inspect_print_frame: one sampled frame as one JSON line (camera, or
 *     each named view's camera, lights, objects with their transforms,
 *     classes and colours), the
 *     same values the renderer would receive, so distributions can be
 *     checked with jq before spending any time on rendering. */
#include "inspect.h"

#include <inttypes.h>
#include <jansson.h>
#include <stdlib.h>
#include <unistd.h>

#include "cli.h"
#include "embree.h"
#include "render.h"
#include "sample.h"
#include "write.h"

/* Triangles of one part, as the renderer builds it (embree.c: a cylinder
 * has 48 sides and two caps; a sphere is one analytic primitive). */
static long part_triangles(const struct plan_part *part)
{
	switch (part->shape) {
	case PLAN_SHAPE_BOX: return 12;
	case PLAN_SHAPE_CYLINDER: return 4 * 48;
	case PLAN_SHAPE_SPHERE: return 0;
	case PLAN_SHAPE_MESH: return part->mesh->triangle_count;
	}
	return 0;
}

static long asset_triangles(const struct plan_asset *a)
{
	long n = 0;
	for (int p = 0; p < a->part_count; p++)
		n += part_triangles(&a->parts[p]);
	return n;
}

/* Bytes Embree adds for the meshes: its vertex and index buffers, which
 * the two trees share, and each tree's BVH (about 64 bytes a triangle at
 * the quality we build). Our own copy is in the plan, which
 * resident_bytes counts. */
static double mesh_bytes(const struct plan *plan)
{
	double bytes = 0;
	const struct plan_mesh *seen = NULL;
	for (int a = 0; a < plan->asset_count; a++) {
		for (int p = 0; p < plan->assets[a].part_count; p++) {
			const struct plan_part *part = &plan->assets[a].parts[p];
			long t = part_triangles(part);
			if (part->mesh && part->mesh == seen)
				continue; /* a set's members share nothing, a file's users share one */
			seen = part->mesh;
			long v = part->mesh ? part->mesh->vertex_count : t * 3 / 2;
			bytes += (double)v * 12 + (double)t * (12 + EMBREE_TREES * 64);
		}
	}
	return bytes;
}

/* The process as it stands when the estimate is made: the libraries,
 * loaded (OpenImageIO's format plugins bring OpenVDB, GDAL and more:
 * about 125 MiB on Debian 12), and the compiled plan with its meshes and
 * textures. Linux's /proc/self/statm gives it in pages; elsewhere it
 * counts as 0. It varies by a few hundred KiB from run to run, as pages
 * are faulted in. */
static double resident_bytes(void)
{
	FILE *f = fopen("/proc/self/statm", "r");
	long size = 0, resident = 0, page = sysconf(_SC_PAGE_SIZE);
	if (f) {
		if (fscanf(f, "%ld %ld", &size, &resident) != 2)
			resident = 0;
		fclose(f);
	}
	return (double)resident * (double)(page > 0 ? page : 4096);
}

/* What one possible instance of a frame costs, whether a frame uses it
 * or not: the pool is sized for the plan's largest frame. Embree's
 * figures were measured with Embree 3.13.5 (rtcNewGeometry and
 * rtcAttachGeometryByID in a loop, then rtcCommitScene, reading
 * /proc/self/statm before and after); jansson's is a manifest line of
 * 10 000 instances (sdgc under /usr/bin/time -v, one writer, one frame
 * against none). */
enum {
	EMBREE_INSTANCE_BYTES = 640, /* an instance in a top-level scene, with its share of the tree */
	EMBREE_SOLO_BYTES = 4200,    /* a twin alone in a committed scene (embree.c) */
	EMBREE_STATE_BYTES = 100,    /* embree.c's transform, normal matrix and flag  */
	MANIFEST_TREE_BYTES = 7000,  /* jansson's objects while a writer builds a line */
	MANIFEST_TEXT_BYTES = 800,   /* the line's text, until the reorder buffer writes it */
};

/* What the libraries and threads add once the run starts, whatever the
 * scene: OpenImageIO's first encode (4 MiB), Embree's device, the
 * threads' stacks and malloc arenas. Measured as the peak of a run of 10
 * objects less the resident size at the estimate (tests/e2e/test_memory.c
 * prints both). */
static const double run_start_bytes = 16 << 20;

static double instance_bytes(const struct plan *plan, int slots)
{
	int writers = slots > 2 ? slots - 2 : 1; /* run.c: a slot per writer, and two more */
	double per_slot = sizeof(struct frame_instance) + sizeof(struct slot_instance_stats) +
			  MANIFEST_TEXT_BYTES;
	double one = EMBREE_TREES * EMBREE_INSTANCE_BYTES + EMBREE_SOLO_BYTES + EMBREE_STATE_BYTES +
		     sizeof(struct frame_instance) + (double)writers * MANIFEST_TREE_BYTES +
		     (double)slots * per_slot;
	return one * (double)plan_max_instances(plan);
}

static void print_classes(FILE *out, const struct plan *plan)
{
	fprintf(out, "classes: %d\n", plan->class_count);
	for (int c = 0; c < plan->class_count; c++)
		fprintf(out, "  %-20s %5u%s\n", plan->classes[c].name, plan->classes[c].id,
			plan->classes[c].id == plan->background_id ? "  (geometry without a class)"
			: plan->classes[c].id == plan->unlabeled_id ? "  (rays that hit nothing)" : "");
}

/* A camera in a few words: its lens and how it is placed. */
static void print_lens(FILE *out, const struct plan *plan, const struct plan_camera *c)
{
	if (c->use_focal && c->focal_mm.kind == PLAN_DIST_CONST)
		fprintf(out, "focal_length %.3g mm on a %.3g mm sensor", (double)c->focal_mm.lo.x,
			(double)c->sensor_mm);
	else if (c->use_focal)
		fprintf(out, "focal_length drawn each frame, %.3g mm sensor", (double)c->sensor_mm);
	else
		fprintf(out, "fov_y %.3g deg", (double)c->fov_y_deg);
	if (c->follows >= 0)
		fprintf(out, ", follows %s at [%.3g, %.3g, %.3g]\n", plan->cameras[c->follows].name,
			(double)c->offset.x, (double)c->offset.y, (double)c->offset.z);
	else
		fprintf(out, ", %s\n", c->orbit ? "orbit" : "position");
}

/* One camera, or the named views each frame is written from, in the order
 * their lines follow each other in frames.jsonl. */
static void print_cameras(FILE *out, const struct plan *plan)
{
	if (!plan_has_views(plan)) {
		fprintf(out, "camera: ");
		print_lens(out, plan, &plan->cameras[0]);
		return;
	}
	fprintf(out, "cameras: %d views of every frame\n", plan->camera_count);
	for (int v = 0; v < plan->camera_count; v++) {
		fprintf(out, "  %-20s ", plan->cameras[v].name);
		print_lens(out, plan, &plan->cameras[v]);
	}
}

static void print_assets(FILE *out, const struct plan *plan)
{
	long total = 0;
	for (int a = 0; a < plan->asset_count; a++)
		total += asset_triangles(&plan->assets[a]);
	fprintf(out, "assets: %d, %ld %s\n", plan->asset_count, total, cli_plural(total, "triangle", "triangles"));
	for (int a = 0; a < plan->asset_count; a++) {
		const struct plan_asset *asset = &plan->assets[a];
		vec3 lo = asset->bounds_min, hi = asset->bounds_max;
		long triangles = asset_triangles(asset);
		fprintf(out, "  %-24s %8ld %-9s  %.3g x %.3g x %.3g m\n", asset->name, triangles,
			cli_plural(triangles, "triangle", "triangles"), (double)(hi.x - lo.x),
			(double)(hi.y - lo.y), (double)(hi.z - lo.z));
	}
}

/* The images the run holds (textures, skies, a mesh file's own), each
 * loaded once however many materials or sets name it, and their texels'
 * memory, which the program's share of the estimate includes (they are
 * loaded when --check runs). */
static void print_images(FILE *out, const struct plan *plan)
{
	double bytes = 0;
	for (int t = 0; t < plan->texture_count; t++)
		bytes += (double)plan->textures[t]->width * plan->textures[t]->height *
			 (plan->textures[t]->alpha ? 4 : 3) * sizeof(float);
	if (plan->texture_count)
		fprintf(out, "images: %d, %.1f MiB of texels\n", plan->texture_count, bytes / 1048576.0);
}

struct memory_estimate inspect_estimate_memory(const struct plan *plan, int slots, int threads)
{
	/* A slot holds, a pixel: rgb (3 bytes), linear rgb (12), semantic (2),
	 * instance (2), depth (4) and normal (12), and the subframe counts (2)
	 * when they are written. */
	double pixels = (double)plan->render.width * plan->render.height;
	double per_pixel = plan->output.enabled[PLAN_OUT_SUBFRAMES] ? 37.0 : 35.0;
	struct memory_estimate m = {
		.program = resident_bytes() + run_start_bytes,
		.meshes = mesh_bytes(plan),
		.instances = instance_bytes(plan, slots),
		.frames = pixels * per_pixel * slots,
		.threads = (double)render_threads_bytes(threads),
		.sky = (double)render_dome_maps_bytes(plan),
	};
	m.total = m.program + m.meshes + m.instances + m.frames + m.threads + m.sky;
	return m;
}

void inspect_print_summary(FILE *out, const struct plan *plan, int slots, int threads)
{
	const struct plan_render *r = &plan->render;
	fprintf(out, "%s: ok\n", plan->scene_path);
	print_classes(out, plan);
	print_assets(out, plan);
	print_images(out, plan);
	int most = plan_max_instances(plan);
	fprintf(out, "objects: %d, scatter groups: %d, at most %d %s a frame\n", plan->object_count,
		plan->scatter_count, most, cli_plural(most, "instance", "instances"));
	fprintf(out, "lights: %d sphere, %d rect, %d distant%s\n", plan->sphere_light_count,
		plan->rect_light_count, plan->distant_light_count, plan->has_dome ? ", 1 dome" : "");
	print_cameras(out, plan);
	fprintf(out, "render: %d x %d, %d %s, %d %s\n", r->width, r->height, r->subframes,
		cli_plural(r->subframes, "subframe", "subframes"), r->max_bounces,
		cli_plural(r->max_bounces, "bounce", "bounces"));
	struct memory_estimate m = inspect_estimate_memory(plan, slots, threads);
	fprintf(out, "estimated memory: %.1f MiB (program %.1f MiB, meshes %.1f MiB, instances %.1f "
		"MiB, %d frame slots %.1f MiB, render threads %.1f MiB, sky tables %.1f MiB)\n",
		m.total / 1048576.0, m.program / 1048576.0, m.meshes / 1048576.0, m.instances / 1048576.0,
		slots, m.frames / 1048576.0, m.threads / 1048576.0, m.sky / 1048576.0);
	fprintf(out, "outputs: %s/ ->", plan->output.folder);
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		if (plan->output.enabled[k])
			fprintf(out, " %s", plan_output_name((enum plan_output_kind)k));
	fputc('\n', out);
}

/* ---- One frame as JSON -------------------------------------------------- */

static json_t *vec(vec3 v)
{
	return json_pack("[f, f, f]", (double)v.x, (double)v.y, (double)v.z);
}

static json_t *matrix(const xform *t)
{
	json_t *rows = json_array();
	for (int r = 0; r < 3; r++)
		json_array_append_new(rows, json_pack("[f, f, f, f]", (double)t->m[r][0], (double)t->m[r][1],
						      (double)t->m[r][2], (double)t->m[r][3]));
	return rows;
}

static json_t *camera_json(const struct frame_camera *c)
{
	return json_pack("{s:o, s:o, s:o, s:f, s:f, s:f, s:f, s:f, s:i, s:i, s:o, s:o, s:o}",
			 "position", vec(c->position), "look_at", vec(c->look_at), "up", vec(c->up),
			 "fov_y", (double)c->fov_y_deg, "fx", (double)c->fx, "fy", (double)c->fy,
			 "cx", (double)c->cx, "cy", (double)c->cy, "width", c->width, "height", c->height,
			 "right", vec(c->right), "true_up", vec(c->true_up), "back", vec(c->back));
}

static json_t *object_json(const struct plan *plan, const struct frame_instance *fi, int i)
{
	const char *class_name = plan_class_name(plan, fi->class_id);
	const char *material = fi->material >= 0 ? plan->materials[fi->material].name : "(the asset's own)";
	vec3 position = v3(fi->to_world.m[0][3], fi->to_world.m[1][3], fi->to_world.m[2][3]);
	return json_pack("{s:i, s:s, s:s, s:s?, s:i, s:s, s:o, s:o, s:o}", "instance", i + 1, "name",
			 fi->name, "asset", plan->assets[fi->asset].name, "class", class_name, "class_id",
			 fi->class_id, "material", material,
			 "position", vec(position), "matrix", matrix(&fi->to_world), "albedo", vec(fi->albedo));
}

/* With named views, "cameras": {"left": {...}, ...}: the frame seen from
 * each, in the scene's order. */
static json_t *views_json(const struct plan *plan, const struct frame *frame)
{
	json_t *views = json_object();
	for (int v = 0; views && v < plan->camera_count; v++) {
		struct frame seen = *frame; /* sample_view changes only the camera */
		sample_view(plan, v, &seen);
		json_object_set_new(views, plan->cameras[v].name, camera_json(&seen.camera));
	}
	return views;
}

bool inspect_print_frame(FILE *out, const struct plan *plan, const struct frame *frame)
{
	json_t *objects = json_array();
	for (int i = 0; i < frame->instance_count; i++)
		json_array_append_new(objects, object_json(plan, &frame->instances[i], i));
	json_t *root = json_pack("{s:I, s:I, s:o, s:o, s:o, s:i}", "index", (json_int_t)frame->index,
				 "seed", (json_int_t)frame->seed,
				 plan_has_views(plan) ? "cameras" : "camera",
				 plan_has_views(plan) ? views_json(plan, frame) : camera_json(&frame->camera),
				 "lights", write_lights_json(frame), "objects", objects, "dropped",
				 frame->dropped_placements);
	char *text = root ? json_dumps(root, JSON_COMPACT | JSON_REAL_PRECISION(9)) : NULL;
	json_decref(root);
	bool ok = text && fprintf(out, "%s\n", text) >= 0;
	free(text);
	return ok;
}
