/* embree.c: every Embree call of sdgc (see embree.h for the two-level
 * design).
 *
 * Ownership, as Embree's tutorials state it: rtcNewDevice/rtcNewScene/
 * rtcNewGeometry return objects with a reference count of one; attaching a
 * geometry to a scene makes the scene hold a reference, so we release our
 * own right after attaching. Instance geometries are the exception: we
 * keep a pool of them, one per possible instance, and keep our reference to
 * change their transforms each frame.
 *
 * Primitives become geometry as follows: boxes and cylinders are triangle
 * meshes (a cylinder has CYLINDER_SEGMENTS sides; boxes are exact), spheres
 * are Embree's analytic sphere points, so a ball's silhouette is exact.
 *
 * Where a material's texture cuts holes (its alpha_cutoff), every
 * geometry gets a filter function that turns down the hits in a hole
 * (surface_cut_away), for every query alike -- colour, shadows, labels
 * and the visible-fraction pass. A plan without cut-outs sets none and
 * pays nothing.
 *
 * The same filter lets the labels look through glass: where a class is
 * `see_through`, the exact tree's closest-hit queries -- the ground
 * truth's and the coverage grid's, the only ones made of it -- turn down
 * the hits on that class's transmitting instances, so the pixel-centre
 * ray goes straight on to the first surface behind. Colour and shadows
 * still meet the glass (docs/design.md, decision 24). */
#include "embree.h"
#include "paths.h"

#include <embree3/rtcore.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { CYLINDER_SEGMENTS = 48 };

/* One of the two trees (embree.h): every asset's bottom-level scene,
 * and the frame's instances of them. */
struct embree_tree_scenes {
	RTCScene *assets;        /* bottom level, one per plan asset         */
	RTCScene top;            /* instances of this frame                  */
	RTCGeometry *instances;  /* pool; geometry id i = frame instance i   */
};

struct embree_scene {
	RTCDevice device;
	int asset_count;
	struct embree_tree_scenes trees[EMBREE_TREES];
	int instance_capacity;
	/* A further pool for the visible-fraction pass: a twin of instance i
	 * of the exact tree, alone in a top-level scene of its own, committed
	 * only when the instance is in the frame. */
	RTCScene *solo;
	RTCGeometry *solo_instances;
	bool *enabled;
	bool *moving;            /* per instance: two poses over the shutter  */
	bool any_moving;         /* some instance of the frame moves          */
	xform *to_world;         /* per instance, for hit points in its frame */
	float (*normal_matrix)[3][3]; /* inverse transpose per instance      */
	const struct plan *plan;
	bool cut_outs;             /* some material cuts holes: filter every hit */
	bool see_through;          /* some class's glass is looked through    */
	bool *looked_through;      /* per instance: its hits are not labels'  */
	const struct frame *frame; /* the last embree_scene_update's         */
	char error[256];         /* last message from the error callback     */
};

/* Every query's context: Embree's, then what the cut-out filter needs,
 * which Embree hands back to it as the context's address. */
struct query_context {
	struct RTCIntersectContext embree; /* first, so the two addresses agree */
	const struct embree_scene *scene;
	int solo; /* the instance a one-instance scene holds, else -1       */
	bool labels; /* a closest-hit query of the exact tree: the labels'  */
};

static void init_query(struct query_context *q, const struct embree_scene *scene, int solo,
		       enum RTCIntersectContextFlags flags)
{
	rtcInitIntersectContext(&q->embree);
	q->embree.flags = flags;
	q->scene = scene;
	q->solo = solo;
	q->labels = false;
}

/* Embree reports errors through this callback (registered when the device
 * is created); we keep the message for the next caller that checks. */
static void on_embree_error(void *user, enum RTCError code, const char *message)
{
	struct embree_scene *scene = user;
	snprintf(scene->error, sizeof scene->error, "Embree error %d: %s", (int)code,
		 message ? message : "(no message)");
}

static bool check_device(struct embree_scene *scene, const char *what, char *err, size_t err_size)
{
	if (rtcGetDeviceError(scene->device) == RTC_ERROR_NONE)
		return true;
	snprintf(err, err_size, "%s: %s", what, scene->error[0] ? scene->error : "Embree error");
	return false;
}

/* ---- Primitive meshes --------------------------------------------------- */

/* Each part becomes one committed geometry, which build_asset attaches
 * to both trees' bottom-level scenes: the trees share the vertices. */
static RTCGeometry triangle_geometry(struct embree_scene *scene, const float *vertices,
				     int vertex_count, const unsigned *indices, int triangle_count)
{
	RTCGeometry geom = rtcNewGeometry(scene->device, RTC_GEOMETRY_TYPE_TRIANGLE);
	float *vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
					    3 * sizeof(float), (size_t)vertex_count);
	unsigned *ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
					       3 * sizeof(unsigned), (size_t)triangle_count);
	if (vb && ib) {
		memcpy(vb, vertices, sizeof(float) * 3 * (size_t)vertex_count);
		memcpy(ib, indices, sizeof(unsigned) * 3 * (size_t)triangle_count);
	}
	rtcCommitGeometry(geom);
	return geom;
}

/* A box of full extents `size` centred at `c`: 8 corners, 2 triangles per
 * face, wound counter-clockwise seen from outside. */
static RTCGeometry box_geometry(struct embree_scene *scene, vec3 size, vec3 c)
{
	float v[8 * 3];
	for (int i = 0; i < 8; i++) {
		v[3 * i + 0] = c.x + ((i & 1) ? 0.5f : -0.5f) * size.x;
		v[3 * i + 1] = c.y + ((i & 2) ? 0.5f : -0.5f) * size.y;
		v[3 * i + 2] = c.z + ((i & 4) ? 0.5f : -0.5f) * size.z;
	}
	static const unsigned faces[12 * 3] = {
		0, 4, 6, 0, 6, 2, /* -x */ 1, 3, 7, 1, 7, 5, /* +x */
		0, 1, 5, 0, 5, 4, /* -y */ 2, 6, 7, 2, 7, 3, /* +y */
		0, 2, 3, 0, 3, 1, /* -z */ 4, 5, 7, 4, 7, 6, /* +z */
	};
	return triangle_geometry(scene, v, 8, faces, 12);
}

/* A cylinder about the Y axis: a ring of vertices at the bottom and one at
 * the top, plus the two cap centres. */
static RTCGeometry cylinder_geometry(struct embree_scene *scene, float radius, float height, vec3 c)
{
	enum { N = CYLINDER_SEGMENTS };
	float v[(2 * N + 2) * 3];
	unsigned idx[4 * N * 3];
	for (int i = 0; i < N; i++) {
		float a = 2.0f * (float)M_PI * (float)i / (float)N;
		for (int level = 0; level < 2; level++) {
			float *p = &v[3 * (i + level * N)];
			p[0] = c.x + radius * cosf(a);
			p[1] = c.y + (level ? 0.5f : -0.5f) * height;
			p[2] = c.z - radius * sinf(a);
		}
	}
	const unsigned bottom = 2 * N, top = 2 * N + 1;
	v[3 * bottom + 0] = c.x, v[3 * bottom + 1] = c.y - 0.5f * height, v[3 * bottom + 2] = c.z;
	v[3 * top + 0] = c.x, v[3 * top + 1] = c.y + 0.5f * height, v[3 * top + 2] = c.z;
	unsigned *t = idx;
	for (unsigned i = 0; i < N; i++) {
		unsigned j = (i + 1) % N;
		unsigned side[12] = {i, j, N + j, i, N + j, N + i, bottom, j, i, top, N + i, N + j};
		memcpy(t, side, sizeof side);
		t += 12;
	}
	return triangle_geometry(scene, v, 2 * N + 2, idx, 4 * N);
}

static RTCGeometry sphere_geometry(const struct embree_scene *scene, float radius, vec3 c)
{
	RTCGeometry geom = rtcNewGeometry(scene->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
	float *vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
					    4 * sizeof(float), 1);
	if (vb)
		vb[0] = c.x, vb[1] = c.y, vb[2] = c.z, vb[3] = radius;
	rtcCommitGeometry(geom);
	return geom;
}

/* A mesh file's triangles, moved by the part's offset. */
static RTCGeometry mesh_geometry(struct embree_scene *scene, const struct plan_mesh *mesh,
				 vec3 offset)
{
	RTCGeometry geom = rtcNewGeometry(scene->device, RTC_GEOMETRY_TYPE_TRIANGLE);
	float *vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
					    3 * sizeof(float), (size_t)mesh->vertex_count);
	unsigned *ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
					       3 * sizeof(unsigned), (size_t)mesh->triangle_count);
	if (vb && ib) {
		for (int v = 0; v < mesh->vertex_count; v++) {
			vb[3 * v + 0] = mesh->positions[3 * v + 0] + offset.x;
			vb[3 * v + 1] = mesh->positions[3 * v + 1] + offset.y;
			vb[3 * v + 2] = mesh->positions[3 * v + 2] + offset.z;
		}
		memcpy(ib, mesh->indices, sizeof(unsigned) * 3 * (size_t)mesh->triangle_count);
	}
	rtcCommitGeometry(geom);
	return geom;
}

static RTCGeometry part_geometry(struct embree_scene *scene, const struct plan_part *part)
{
	switch (part->shape) {
	case PLAN_SHAPE_BOX: return box_geometry(scene, part->size, part->offset);
	case PLAN_SHAPE_CYLINDER: return cylinder_geometry(scene, part->size.x, part->size.y, part->offset);
	case PLAN_SHAPE_SPHERE: return sphere_geometry(scene, part->size.x, part->offset);
	case PLAN_SHAPE_MESH: return mesh_geometry(scene, part->mesh, part->offset);
	}
	return NULL;
}

bool embree_part_triangles(const struct embree_scene *scene, const struct plan *plan, int asset,
			   int part, const float **vertices, const unsigned **indices,
			   int *triangle_count)
{
	const struct plan_part *pp = &plan->assets[asset].parts[part];
	switch (pp->shape) {
	case PLAN_SHAPE_BOX: *triangle_count = 12; break;
	case PLAN_SHAPE_CYLINDER: *triangle_count = 4 * CYLINDER_SEGMENTS; break;
	case PLAN_SHAPE_MESH: *triangle_count = pp->mesh->triangle_count; break;
	case PLAN_SHAPE_SPHERE: return false;
	}
	RTCGeometry geom = rtcGetGeometry(scene->trees[EMBREE_EXACT].assets[asset], (unsigned)part);
	*vertices = rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_VERTEX, 0);
	*indices = rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_INDEX, 0);
	return *vertices && *indices;
}

/* The point a filtered hit lies at, in its part's frame, relative to the
 * part's centre: from the triangle's corners and the barycentrics, or for
 * a sphere from its normal (which Embree gives as the point less the
 * centre, in the instance's own frame, as it does every normal). */
static vec3 hit_point_local(const struct plan_part *part, RTCGeometry geom, unsigned prim, float u,
			    float v, vec3 ng)
{
	if (part->shape == PLAN_SHAPE_SPHERE)
		return v3_scale(v3_norm(ng), part->size.x);
	const float *vb = rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_VERTEX, 0);
	const unsigned *ib = rtcGetGeometryBufferData(geom, RTC_BUFFER_TYPE_INDEX, 0);
	const unsigned *t = ib + 3 * prim;
	vec3 p = v3(0, 0, 0);
	float w[3] = {1.0f - u - v, u, v};
	for (int k = 0; k < 3; k++)
		p = v3_add(p, v3_scale(v3(vb[3 * t[k]], vb[3 * t[k] + 1], vb[3 * t[k] + 2]), w[k]));
	return v3_sub(p, part->offset);
}

/* Lane i of a filter's hit packet, read in C: Embree's RTCHitN_*
 * accessors are C++ only. The layout is the one Embree's ray header gives them,
 * structure of arrays: Ng_x, Ng_y, Ng_z, u, v, primID, geomID, instID. */
struct filter_hit {
	vec3 ng;
	float u, v;
	unsigned prim, geom, inst;
};

static struct filter_hit filter_hit(const struct RTCHitN *hit, unsigned n, unsigned i)
{
	const float *f = (const float *)hit;
	const unsigned *id = (const unsigned *)hit;
	return (struct filter_hit){v3(f[i], f[n + i], f[2 * n + i]), f[3 * n + i], f[4 * n + i],
				   id[5 * n + i], id[6 * n + i], id[7 * n + i]};
}

/* Embree's filter for every hit of every query of a plan with cut-outs
 * or glass the labels look through: a hit in a hole of its instance's
 * texture, or a label's hit on such glass, is turned down, and the ray
 * goes on to whatever lies behind. */
static void hit_filter(const struct RTCFilterFunctionNArguments *args)
{
	const struct query_context *q = (const struct query_context *)args->context;
	const struct embree_scene *scene = q->scene;
	for (unsigned i = 0; i < args->N; i++) {
		if (args->valid[i] != -1)
			continue;
		struct filter_hit h = filter_hit(args->hit, args->N, i);
		int instance = q->solo >= 0 ? q->solo : (int)h.inst;
		if (q->labels && scene->looked_through[instance]) {
			args->valid[i] = 0;
			continue;
		}
		if (!scene->cut_outs)
			continue;
		const struct frame_instance *fi = &scene->frame->instances[instance];
		const struct plan_part *part = &scene->plan->assets[fi->asset].parts[h.geom];
		RTCGeometry geom = rtcGetGeometry(scene->trees[EMBREE_EXACT].assets[fi->asset], h.geom);
		struct embree_hit hit = {.hit = true, .instance = instance, .part = (int)h.geom,
					 .prim = (int)h.prim, .u = h.u, .v = h.v, .local_normal = h.ng};
		vec3 q_local = hit_point_local(part, geom, h.prim, h.u, h.v, h.ng);
		if (surface_cut_away(scene->plan, fi, &hit, q_local))
			args->valid[i] = 0;
	}
}

/* Whether any material of the plan cuts holes. */
static bool plan_has_cut_outs(const struct plan *plan)
{
	for (int m = 0; m < plan->material_count; m++)
		if (plan->materials[m].alpha_cutoff > 0.0f)
			return true;
	return false;
}

/* Whether instance fi is glass whose class the labels look through. */
static bool looked_through(const struct plan *plan, const struct frame_instance *fi)
{
	if (fi->material == PLAN_OWN_LOOK || !(plan->materials[fi->material].transmission > 0.0f))
		return false;
	for (int c = 0; c < plan->class_count; c++)
		if (plan->classes[c].id == fi->class_id)
			return plan->classes[c].see_through;
	return false;
}

/* Whether the plan has a class that is looked through and glass it
 * could be. */
static bool plan_has_see_through(const struct plan *plan)
{
	bool glass = false, through = false;
	for (int m = 0; m < plan->material_count; m++)
		glass = glass || plan->materials[m].transmission > 0.0f;
	for (int c = 0; c < plan->class_count; c++)
		through = through || plan->classes[c].see_through;
	return glass && through;
}

/* Asset a -> its committed bottom-level scene in each tree, the part's
 * index its geometry id in both. */
static void build_asset(struct embree_scene *scene, const struct plan_asset *asset, int a)
{
	for (int tree = 0; tree < EMBREE_TREES; tree++) {
		RTCScene blas = rtcNewScene(scene->device);
		/* ROBUST makes triangle edges watertight, so no ray slips between
		 * the two triangles of a box face and labels have no pinholes. */
		rtcSetSceneFlags(blas, tree == EMBREE_EXACT ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
		rtcSetSceneBuildQuality(blas, RTC_BUILD_QUALITY_HIGH);
		scene->trees[tree].assets[a] = blas;
	}
	for (int p = 0; p < asset->part_count; p++) {
		RTCGeometry geom = part_geometry(scene, &asset->parts[p]);
		if (scene->cut_outs || scene->see_through) {
			rtcSetGeometryIntersectFilterFunction(geom, hit_filter);
			rtcSetGeometryOccludedFilterFunction(geom, hit_filter);
			rtcCommitGeometry(geom);
		}
		for (int tree = 0; tree < EMBREE_TREES; tree++)
			rtcAttachGeometryByID(scene->trees[tree].assets[a], geom, (unsigned)p);
		rtcReleaseGeometry(geom);
	}
	for (int tree = 0; tree < EMBREE_TREES; tree++)
		rtcCommitScene(scene->trees[tree].assets[a]);
}

/* ---- Scene lifecycle ---------------------------------------------------- */

/* A tree's top-level scene, with a pool of instances, all disabled. */
static bool build_top(struct embree_scene *scene, enum embree_tree tree, char *err, size_t err_size)
{
	struct embree_tree_scenes *t = &scene->trees[tree];
	int n = scene->instance_capacity;
	t->instances = calloc((size_t)(n > 0 ? n : 1), sizeof(RTCGeometry));
	if (!t->instances) {
		snprintf(err, err_size, "out of memory for %d instances", n);
		return false;
	}
	t->top = rtcNewScene(scene->device);
	rtcSetSceneFlags(t->top, RTC_SCENE_FLAG_DYNAMIC);
	rtcSetSceneBuildQuality(t->top, RTC_BUILD_QUALITY_LOW);
	for (int i = 0; i < n; i++) {
		RTCGeometry inst = rtcNewGeometry(scene->device, RTC_GEOMETRY_TYPE_INSTANCE);
		rtcSetGeometryInstancedScene(inst, t->assets[0]);
		rtcDisableGeometry(inst);
		rtcCommitGeometry(inst);
		rtcAttachGeometryByID(t->top, inst, (unsigned)i);
		t->instances[i] = inst;
	}
	return true;
}

/* The per-instance state, and each instance's twin for the visible
 * fraction. */
static bool create_instance_pool(struct embree_scene *scene, char *err, size_t err_size)
{
	int n = scene->instance_capacity;
	scene->enabled = calloc((size_t)(n > 0 ? n : 1), sizeof(bool));
	scene->moving = calloc((size_t)(n > 0 ? n : 1), sizeof(bool));
	scene->looked_through = calloc((size_t)(n > 0 ? n : 1), sizeof(bool));
	scene->normal_matrix = calloc((size_t)(n > 0 ? n : 1), sizeof(*scene->normal_matrix));
	scene->to_world = calloc((size_t)(n > 0 ? n : 1), sizeof(*scene->to_world));
	scene->solo = calloc((size_t)(n > 0 ? n : 1), sizeof(RTCScene));
	scene->solo_instances = calloc((size_t)(n > 0 ? n : 1), sizeof(RTCGeometry));
	if (!scene->enabled || !scene->moving || !scene->looked_through || !scene->normal_matrix ||
	    !scene->to_world || !scene->solo || !scene->solo_instances) {
		snprintf(err, err_size, "out of memory for %d instances", n);
		return false;
	}
	for (int i = 0; i < n; i++) {
		/* Alone in a scene: committed only when the instance is in the
		 * frame, so it costs nothing otherwise. It is geometry 0 of its
		 * scene: Embree sizes a scene's geometry table by the largest id
		 * attached, so id i would make the pool's memory grow with the
		 * square of its size. The pass reads only whether a ray is
		 * blocked, never the id. */
		RTCGeometry twin = rtcNewGeometry(scene->device, RTC_GEOMETRY_TYPE_INSTANCE);
		rtcSetGeometryInstancedScene(twin, scene->trees[EMBREE_EXACT].assets[0]);
		rtcCommitGeometry(twin);
		scene->solo[i] = rtcNewScene(scene->device);
		rtcAttachGeometryByID(scene->solo[i], twin, 0);
		scene->solo_instances[i] = twin;
	}
	return true;
}

struct embree_scene *embree_scene_create(const struct plan *plan, int instance_capacity,
					 int threads, char *err, size_t err_size)
{
	struct embree_scene *scene = calloc(1, sizeof(*scene));
	if (!scene) {
		snprintf(err, err_size, "out of memory");
		return NULL;
	}
	/* Embree's own build threads are limited to the same -j as OpenMP. */
	char config[64];
	snprintf(config, sizeof config, "threads=%d,verbose=0", threads > 0 ? threads : 0);
	scene->device = rtcNewDevice(config);
	if (!scene->device) {
		snprintf(err, err_size, "cannot create the Embree device (%s)", config);
		free(scene);
		return NULL;
	}
	rtcSetDeviceErrorFunction(scene->device, on_embree_error, scene);

	scene->asset_count = plan->asset_count;
	scene->instance_capacity = instance_capacity;
	scene->plan = plan;
	scene->cut_outs = plan_has_cut_outs(plan);
	scene->see_through = plan_has_see_through(plan);
	if (plan->asset_count == 0) {
		snprintf(err, err_size, "the scene has no assets");
		goto fail;
	}
	for (int tree = 0; tree < EMBREE_TREES; tree++) {
		scene->trees[tree].assets = calloc((size_t)plan->asset_count, sizeof(RTCScene));
		if (!scene->trees[tree].assets) {
			snprintf(err, err_size, "out of memory");
			goto fail;
		}
	}
	for (int a = 0; a < plan->asset_count; a++)
		build_asset(scene, &plan->assets[a], a);
	if (!check_device(scene, "building the assets", err, err_size))
		goto fail;
	for (int tree = 0; tree < EMBREE_TREES; tree++)
		if (!build_top(scene, (enum embree_tree)tree, err, err_size))
			goto fail;
	if (!create_instance_pool(scene, err, err_size))
		goto fail;
	if (!check_device(scene, "creating the instances", err, err_size))
		goto fail;
	return scene;
fail:
	embree_scene_destroy(scene);
	return NULL;
}

static void release_tree(const struct embree_scene *scene, struct embree_tree_scenes *t)
{
	for (int i = 0; i < scene->instance_capacity && t->instances; i++)
		if (t->instances[i])
			rtcReleaseGeometry(t->instances[i]);
	if (t->top)
		rtcReleaseScene(t->top);
	for (int a = 0; a < scene->asset_count && t->assets; a++)
		if (t->assets[a])
			rtcReleaseScene(t->assets[a]);
	free(t->instances);
	free(t->assets);
}

void embree_scene_destroy(struct embree_scene *scene)
{
	if (!scene)
		return;
	for (int tree = 0; tree < EMBREE_TREES; tree++)
		release_tree(scene, &scene->trees[tree]);
	for (int i = 0; i < scene->instance_capacity && scene->solo; i++) {
		if (scene->solo_instances && scene->solo_instances[i])
			rtcReleaseGeometry(scene->solo_instances[i]);
		if (scene->solo[i])
			rtcReleaseScene(scene->solo[i]);
	}
	if (scene->device)
		rtcReleaseDevice(scene->device);
	free(scene->enabled);
	free(scene->looked_through);
	free(scene->normal_matrix);
	free(scene->to_world);
	free(scene->moving);
	free(scene->solo);
	free(scene->solo_instances);
	free(scene);
}

/* Normals transform by the inverse transpose of the linear part, so they
 * stay perpendicular under non-uniform scale as well as rotation. */
static void inverse_transpose(const xform *t, float out[3][3])
{
	const float(*m)[4] = (const float(*)[4])t->m;
	float c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
	float c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
	float c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
	float det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
	float inv = det != 0.0f ? 1.0f / det : 0.0f;
	out[0][0] = c00 * inv, out[0][1] = c01 * inv, out[0][2] = c02 * inv;
	out[1][0] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
	out[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
	out[1][2] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
	out[2][0] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
	out[2][1] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
	out[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
}

/* A transform that shrinks an asset below 1e-8 of its size (volume below
 * 1e-24) can cover no pixel, and Embree's packet kernels assert on the
 * rays it maps into the asset's space (test_nan's props scaled by 1e-30).
 * Such an instance is left out of the frame's scenes: it is in no mask,
 * and its visible fraction is 0. */
static bool degenerate(const xform *t)
{
	const float(*m)[4] = (const float(*)[4])t->m;
	float det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
		    m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
		    m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
	return !(fabsf(det) > 1e-24f);
}

/* ---- Motion over the shutter ----------------------------------------------
 *
 * A moving instance is given Embree two poses, at the shutter's opening
 * and closing, each as a quaternion decomposition (translation, rotation,
 * and an upper-triangular scale and shear): Embree interpolates the
 * translation linearly and the rotation by slerp, so a ray at time s sees
 * the instance turned by angular velocity x (s - 0.5) x shutter about its
 * origin and moved by velocity x the same, exactly, for turns under half
 * a revolution over the shutter (sdgc-scene(5) says so). */

static vec3 column(const xform *t, int j)
{
	return v3(t->m[0][j], t->m[1][j], t->m[2][j]);
}

/* The linear part of t as Q U: Q a rotation (its columns q), U upper
 * triangular (Gram-Schmidt on the columns; a mirroring t puts its sign
 * in U's last entry). */
static void rotation_and_shear(const xform *t, vec3 q[3], float u[3][3])
{
	vec3 c0 = column(t, 0), c1 = column(t, 1), c2 = column(t, 2);
	u[0][0] = v3_len(c0);
	q[0] = v3_scale(c0, 1.0f / u[0][0]);
	u[0][1] = v3_dot(q[0], c1);
	vec3 r1 = v3_sub(c1, v3_scale(q[0], u[0][1]));
	u[1][1] = v3_len(r1);
	q[1] = v3_scale(r1, 1.0f / u[1][1]);
	u[0][2] = v3_dot(q[0], c2), u[1][2] = v3_dot(q[1], c2);
	vec3 r2 = v3_sub(v3_sub(c2, v3_scale(q[0], u[0][2])), v3_scale(q[1], u[1][2]));
	u[2][2] = v3_len(r2);
	q[2] = v3_scale(r2, 1.0f / u[2][2]);
	if (v3_dot(v3_cross(q[0], q[1]), q[2]) < 0.0f)
		q[2] = v3_scale(q[2], -1.0f), u[2][2] = -u[2][2];
}

/* The unit quaternion (r, i, j, k) of the rotation with columns q
 * (Shepperd's method: from the largest of the four diagonal sums). */
static void quaternion_of(const vec3 q[3], float out[4])
{
	float m00 = q[0].x, m11 = q[1].y, m22 = q[2].z, trace = m00 + m11 + m22;
	if (trace > 0.0f) {
		float s = 2.0f * sqrtf(1.0f + trace);
		out[0] = 0.25f * s, out[1] = (q[1].z - q[2].y) / s, out[2] = (q[2].x - q[0].z) / s,
		out[3] = (q[0].y - q[1].x) / s;
	} else if (m00 > m11 && m00 > m22) {
		float s = 2.0f * sqrtf(1.0f + m00 - m11 - m22);
		out[0] = (q[1].z - q[2].y) / s, out[1] = 0.25f * s, out[2] = (q[1].x + q[0].y) / s,
		out[3] = (q[2].x + q[0].z) / s;
	} else if (m11 > m22) {
		float s = 2.0f * sqrtf(1.0f + m11 - m00 - m22);
		out[0] = (q[2].x - q[0].z) / s, out[1] = (q[1].x + q[0].y) / s, out[2] = 0.25f * s,
		out[3] = (q[2].y + q[1].z) / s;
	} else {
		float s = 2.0f * sqrtf(1.0f + m22 - m00 - m11);
		out[0] = (q[0].y - q[1].x) / s, out[1] = (q[2].x + q[0].z) / s, out[2] = (q[2].y + q[1].z) / s,
		out[3] = 0.25f * s;
	}
}

/* a b for quaternions (r, i, j, k). */
static void quaternion_product(const float a[4], const float b[4], float out[4])
{
	out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
	out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
	out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
	out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* Instance fi's pose `tau` seconds after the shutter's centre. */
static struct RTCQuaternionDecomposition pose_at(const struct frame_instance *fi, float tau)
{
	vec3 q[3];
	float u[3][3], rest[4], spin[4] = {1, 0, 0, 0}, turned[4];
	rotation_and_shear(&fi->to_world, q, u);
	quaternion_of(q, rest);
	float rate = v3_len(fi->angular_velocity); /* degrees a second */
	if (rate > 0.0f) { /* half the angle turned, for the quaternion */
		float half_turns = 0.5f * rate * tau / 360.0f, s, c;
		render_sincos_turns(fabsf(half_turns), &s, &c);
		vec3 axis = v3_scale(fi->angular_velocity, (half_turns < 0.0f ? -s : s) / rate);
		spin[0] = c, spin[1] = axis.x, spin[2] = axis.y, spin[3] = axis.z;
	}
	quaternion_product(spin, rest, turned);
	struct RTCQuaternionDecomposition qd;
	rtcInitQuaternionDecomposition(&qd);
	rtcQuaternionDecompositionSetScale(&qd, u[0][0], u[1][1], u[2][2]);
	rtcQuaternionDecompositionSetSkew(&qd, u[0][1], u[0][2], u[1][2]);
	rtcQuaternionDecompositionSetQuaternion(&qd, turned[0], turned[1], turned[2], turned[3]);
	vec3 p = v3_add(column(&fi->to_world, 3), v3_scale(fi->velocity, tau));
	rtcQuaternionDecompositionSetTranslation(&qd, p.x, p.y, p.z);
	return qd;
}

/* Point an instance at its asset with this frame's transform, or with its
 * poses at the shutter's opening and closing where it moves. */
static void place_instance(RTCGeometry inst, RTCScene asset, const struct frame_instance *fi,
			   float shutter, bool was_moving, bool moving, bool enable)
{
	rtcSetGeometryInstancedScene(inst, asset);
	if (moving != was_moving)
		rtcSetGeometryTimeStepCount(inst, moving ? 2 : 1);
	if (moving) {
		struct RTCQuaternionDecomposition open = pose_at(fi, -0.5f * shutter);
		struct RTCQuaternionDecomposition close = pose_at(fi, 0.5f * shutter);
		rtcSetGeometryTransformQuaternion(inst, 0, &open);
		rtcSetGeometryTransformQuaternion(inst, 1, &close);
	} else {
		rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &fi->to_world.m[0][0]);
	}
	if (enable)
		rtcEnableGeometry(inst);
	rtcCommitGeometry(inst);
}

bool embree_scene_update(struct embree_scene *scene, const struct frame *frame, char *err,
			 size_t err_size)
{
	scene->frame = frame;
	scene->any_moving = false;
	for (int i = 0; i < scene->instance_capacity; i++) {
		bool in_frame = i < frame->instance_count && !degenerate(&frame->instances[i].to_world);
		if (in_frame) {
			const struct frame_instance *fi = &frame->instances[i];
			float shutter = frame->camera.shutter;
			bool moving = shutter > 0.0f && frame_instance_moves(fi);
			/* The labels' tree holds the shutter's centre, exactly
			 * the drawn pose; the light's the motion. */
			place_instance(scene->trees[EMBREE_EXACT].instances[i],
				       scene->trees[EMBREE_EXACT].assets[fi->asset], fi, shutter, false, false,
				       !scene->enabled[i]);
			place_instance(scene->trees[EMBREE_FAST].instances[i],
				       scene->trees[EMBREE_FAST].assets[fi->asset], fi, shutter, scene->moving[i],
				       moving, !scene->enabled[i]);
			scene->moving[i] = moving;
			scene->any_moving = scene->any_moving || moving;
			inverse_transpose(&fi->to_world, scene->normal_matrix[i]);
			scene->looked_through[i] = scene->see_through && looked_through(scene->plan, fi);
			scene->to_world[i] = fi->to_world;
			/* The visible fraction's rays are the labels', at the
			 * shutter's centre: the twin stands still there. */
			place_instance(scene->solo_instances[i], scene->trees[EMBREE_EXACT].assets[fi->asset],
				       fi, shutter, false, false, false);
			rtcCommitScene(scene->solo[i]);
		} else if (scene->enabled[i]) {
			for (int tree = 0; tree < EMBREE_TREES; tree++) {
				rtcDisableGeometry(scene->trees[tree].instances[i]);
				rtcCommitGeometry(scene->trees[tree].instances[i]);
			}
		}
		scene->enabled[i] = in_frame;
	}
	for (int tree = 0; tree < EMBREE_TREES; tree++)
		rtcCommitScene(scene->trees[tree].top);
	return check_device(scene, "committing the frame's instances", err, err_size);
}

/* ---- Queries ------------------------------------------------------------ */

/* Our hit record from Embree's: the normal, which Embree gives in the
 * asset's own space, goes to world space by the instance's inverse
 * transpose. */
static struct embree_hit to_hit(const struct embree_scene *scene, enum embree_tree tree,
				unsigned geom_id, unsigned inst_id, unsigned prim_id, float t, float u,
				float v, vec3 ng, float time)
{
	struct embree_hit hit = {.hit = geom_id != RTC_INVALID_GEOMETRY_ID};
	if (!hit.hit)
		return hit;
	hit.t = t;
	hit.instance = (int)inst_id;
	hit.part = (int)geom_id;
	hit.prim = (int)prim_id;
	hit.u = u, hit.v = v;
	hit.local_normal = ng;
	hit.time = 0.5f;
	hit.normal = embree_normal_to_world(scene, hit.instance, ng);
	/* Only the fast tree moves, and a frame that has nothing moving
	 * pays one test a hit for it. */
	if (scene->any_moving && tree == EMBREE_FAST) {
		hit.time = time;
		hit.normal = embree_normal_to_world_at(scene, hit.instance, time, ng);
	}
	return hit;
}

static vec3 apply_normal_matrix(float (*m)[3], vec3 n)
{
	return v3_norm(v3(m[0][0] * n.x + m[0][1] * n.y + m[0][2] * n.z,
			  m[1][0] * n.x + m[1][1] * n.y + m[1][2] * n.z,
			  m[2][0] * n.x + m[2][1] * n.y + m[2][2] * n.z));
}

vec3 embree_normal_to_world(const struct embree_scene *scene, int instance, vec3 n)
{
	return apply_normal_matrix(scene->normal_matrix[instance], n);
}

/* A moving instance's transform at shutter time `time` and its inverse
 * transpose: Embree's own interpolation of its two poses, the one its
 * rays were traced against. False where the instance stands where it was
 * drawn (it does not move, or the time is the shutter's centre). */
static bool moving_to_world(const struct embree_scene *scene, int instance, float time, xform *t,
			    float n[3][3])
{
	if (!scene->moving[instance] || time == 0.5f)
		return false;
	rtcGetGeometryTransform(scene->trees[EMBREE_FAST].instances[instance], time,
				RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &t->m[0][0]);
	inverse_transpose(t, n);
	return true;
}

vec3 embree_normal_to_world_at(const struct embree_scene *scene, int instance, float time, vec3 n)
{
	xform t;
	float m[3][3];
	if (!moving_to_world(scene, instance, time, &t, m))
		return embree_normal_to_world(scene, instance, n);
	return apply_normal_matrix(m, n);
}

struct embree_hit embree_intersect(const struct embree_scene *scene, enum embree_tree tree,
				   vec3 origin, vec3 dir, float t_max, float time)
{
	struct query_context q;
	init_query(&q, scene, -1, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
	q.labels = tree == EMBREE_EXACT;
	struct RTCRayHit rh = {
		.ray = {.org_x = origin.x, .org_y = origin.y, .org_z = origin.z, .tnear = 0.0f,
			.dir_x = dir.x, .dir_y = dir.y, .dir_z = dir.z, .time = time, .tfar = t_max,
			.mask = 0xffffffffu},
		.hit = {.geomID = RTC_INVALID_GEOMETRY_ID, .instID = {RTC_INVALID_GEOMETRY_ID}},
	};
	rtcIntersect1(scene->trees[tree].top, &q.embree, &rh);
	return to_hit(scene, tree, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.ray.tfar, rh.hit.u,
		      rh.hit.v, v3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), time);
}

/* Embree's 16-wide ray layout from ours: the lanes are copied whole
 * (vector copies), then the few lanes not in use get a harmless ray and a
 * 0 in the valid mask. (Occlusion queries of instanced scenes are never
 * marked coherent: with Embree 3.13.5, rtcOccluded1M with the coherent
 * flag does not return on an instanced scene, so we keep away from the
 * combination.) */
static void fill_ray16(const struct embree_packet *packet, struct RTCRay16 *ray, int valid[16])
{
	memcpy(ray->org_x, packet->org_x, sizeof ray->org_x);
	memcpy(ray->org_y, packet->org_y, sizeof ray->org_y);
	memcpy(ray->org_z, packet->org_z, sizeof ray->org_z);
	memcpy(ray->dir_x, packet->dir_x, sizeof ray->dir_x);
	memcpy(ray->dir_y, packet->dir_y, sizeof ray->dir_y);
	memcpy(ray->dir_z, packet->dir_z, sizeof ray->dir_z);
	memcpy(ray->tfar, packet->t_max, sizeof ray->tfar);
	for (int i = 0; i < 16; i++) {
		valid[i] = -1;
		ray->tnear[i] = 0.0f, ray->time[i] = 0.5f; /* the shutter's centre */
		ray->mask[i] = 0xffffffffu, ray->id[i] = (unsigned)i, ray->flags[i] = 0;
	}
	if (packet->timed)
		memcpy(ray->time, packet->time, sizeof ray->time);
	for (uint32_t off = ~packet->active & 0xffffu; off; off &= off - 1) {
		int i = __builtin_ctz(off);
		valid[i] = 0;
		ray->org_x[i] = ray->org_y[i] = ray->org_z[i] = 0.0f;
		ray->dir_x[i] = ray->dir_y[i] = 0.0f, ray->dir_z[i] = 1.0f;
		ray->tfar[i] = 0.0f, ray->time[i] = 0.5f;
	}
}

void embree_intersect_packet(const struct embree_scene *scene, enum embree_tree tree,
			     const struct embree_packet *packet, struct embree_hit hits[16])
{
	struct query_context q;
	init_query(&q, scene, -1,
		   packet->coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
	q.labels = tree == EMBREE_EXACT;
	struct RTCRayHit16 rh;
	_Alignas(64) int valid[16]; /* Embree reads the mask with aligned vector loads */
	fill_ray16(packet, &rh.ray, valid);
	for (int i = 0; i < 16; i++) {
		rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
		rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
	}
	rtcIntersect16(valid, scene->trees[tree].top, &q.embree, &rh);
	for (int i = 0; i < 16; i++)
		if (packet->active >> i & 1u)
			hits[i] = to_hit(scene, tree, rh.hit.geomID[i], rh.hit.instID[0][i], rh.hit.primID[i],
					 rh.ray.tfar[i], rh.hit.u[i], rh.hit.v[i],
					 v3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]), rh.ray.time[i]);
}

uint32_t embree_occluded_packet(const struct embree_scene *scene, enum embree_tree tree,
				const struct embree_packet *packet)
{
	struct query_context q;
	init_query(&q, scene, -1, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
	struct RTCRay16 ray;
	_Alignas(64) int valid[16];
	fill_ray16(packet, &ray, valid);
	rtcOccluded16(valid, scene->trees[tree].top, &q.embree, &ray);
	uint32_t blocked = 0;
	for (int i = 0; i < 16; i++)
		if ((packet->active >> i & 1u) && ray.tfar[i] < 0.0f) /* Embree's mark: tfar = -inf */
			blocked |= 1u << i;
	return blocked;
}

bool embree_occluded(const struct embree_scene *scene, enum embree_tree tree, vec3 origin, vec3 dir,
		     float t_max, float time)
{
	struct query_context q;
	init_query(&q, scene, -1, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
	struct RTCRay ray = {.org_x = origin.x, .org_y = origin.y, .org_z = origin.z, .tnear = 0.0f,
			     .dir_x = dir.x, .dir_y = dir.y, .dir_z = dir.z, .time = time, .tfar = t_max,
			     .mask = 0xffffffffu};
	rtcOccluded1(scene->trees[tree].top, &q.embree, &ray);
	/* Embree marks an occluded ray by setting tfar to -inf. */
	return ray.tfar < 0.0f;
}

/* The visible-fraction pass: up to 16 rays from one origin against one
 * instance alone (its one-instance scene), as one packet with an
 * incoherent context (see fill_ray16); returns how many it
 * blocks. */
int embree_occluded16_solo(const struct embree_scene *scene, int instance, vec3 origin,
			   const vec3 *dirs, int count)
{
	if (!scene->enabled[instance])
		return 0; /* left out of the frame: see degenerate() */
	struct embree_packet packet = {.active = count >= 16 ? 0xffffu : (1u << count) - 1u};
	for (int i = 0; i < count; i++)
		embree_packet_set(&packet, i, origin, dirs[i], INFINITY);
	struct query_context q;
	init_query(&q, scene, instance, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
	struct RTCRay16 ray;
	_Alignas(64) int valid[16];
	fill_ray16(&packet, &ray, valid);
	rtcOccluded16(valid, scene->solo[instance], &q.embree, &ray);
	int blocked = 0;
	for (int i = 0; i < count; i++)
		blocked += ray.tfar[i] < 0.0f;
	return blocked;
}

/* World point p in the frame of transform t, whose inverse transpose is
 * n: the inverse of a transform is the transpose of its inverse
 * transpose, which embree_scene_update keeps per instance already. */
static vec3 to_local(const xform *t, float (*n)[3], vec3 p)
{
	vec3 d = v3(p.x - t->m[0][3], p.y - t->m[1][3], p.z - t->m[2][3]);
	return v3(n[0][0] * d.x + n[1][0] * d.y + n[2][0] * d.z,
		  n[0][1] * d.x + n[1][1] * d.y + n[2][1] * d.z,
		  n[0][2] * d.x + n[1][2] * d.y + n[2][2] * d.z);
}

vec3 embree_to_local(const struct embree_scene *scene, int instance, vec3 p)
{
	return to_local(&scene->to_world[instance], scene->normal_matrix[instance], p);
}

vec3 embree_to_local_at(const struct embree_scene *scene, int instance, float time, vec3 p)
{
	xform t;
	float n[3][3];
	if (!moving_to_world(scene, instance, time, &t, n))
		return embree_to_local(scene, instance, p);
	return to_local(&t, n, p);
}
