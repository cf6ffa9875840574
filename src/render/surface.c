/* surface.c: what a path finds where it meets a surface -- the
 * instance's material as a BSDF, its texture at the hit, and the normal
 * light is shaded with.
 *
 * Used by the path steps (path.c) for every vertex, and once a frame for
 * each instance's look (surface_instance_look), so that a vertex of a
 * plain surface needs no lookups at all. */
#include "paths.h"

#include <math.h>

/* Texture coordinates (v up, OpenGL style) of a hit: a mesh's own UVs,
 * interpolated; for primitives, generated in the part's frame: a box face
 * spans [0, 1]^2, a cylinder's side wraps u around Y with v up its height
 * (caps planar), a sphere is equirectangular. */
static void surface_uv(const struct render_ctx *ctx, const struct embree_hit *hit, vec3 p, float *u,
		       float *v)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	if (part->shape == PLAN_SHAPE_MESH) {
		const struct plan_mesh *m = part->mesh;
		*u = *v = 0.0f;
		if (!m->uvs)
			return;
		const uint32_t *t = m->indices + 3 * hit->prim;
		float w0 = 1.0f - hit->u - hit->v;
		*u = w0 * m->uvs[2 * t[0]] + hit->u * m->uvs[2 * t[1]] + hit->v * m->uvs[2 * t[2]];
		*v = w0 * m->uvs[2 * t[0] + 1] + hit->u * m->uvs[2 * t[1] + 1] + hit->v * m->uvs[2 * t[2] + 1];
		return;
	}
	vec3 q = v3_sub(embree_to_local(ctx->embree, hit->instance, p), part->offset);
	vec3 s = part->size, n = hit->local_normal;
	float ax = fabsf(n.x), ay = fabsf(n.y), az = fabsf(n.z);
	float around = 0.5f + atan2f(q.x, q.z) / (2.0f * (float)M_PI);
	switch (part->shape) {
	case PLAN_SHAPE_BOX:
		if (ax >= ay && ax >= az)
			*u = q.z / s.z + 0.5f, *v = q.y / s.y + 0.5f;
		else if (ay >= az)
			*u = q.x / s.x + 0.5f, *v = q.z / s.z + 0.5f;
		else
			*u = q.x / s.x + 0.5f, *v = q.y / s.y + 0.5f;
		return;
	case PLAN_SHAPE_CYLINDER:
		if (ay > 0.9f * (ax + az + ay))
			*u = q.x / (2.0f * s.x) + 0.5f, *v = q.z / (2.0f * s.x) + 0.5f;
		else
			*u = around, *v = q.y / s.y + 0.5f;
		return;
	case PLAN_SHAPE_SPHERE:
		*u = around, *v = 1.0f - acosf(fmaxf(-1.0f, fminf(1.0f, q.y / s.x))) / (float)M_PI;
		return;
	case PLAN_SHAPE_MESH: return;
	}
}

/* Bilinear, repeating; texel rows run from the top, so v = 1 is row 0. */
static vec3 texture_at(const struct plan_texture *t, float u, float v)
{
	float x = (u - floorf(u)) * (float)t->width - 0.5f;
	float y = (1.0f - (v - floorf(v))) * (float)t->height - 0.5f;
	int x0 = (int)floorf(x), y0 = (int)floorf(y);
	float fx = x - (float)x0, fy = y - (float)y0;
	vec3 sum = v3(0, 0, 0);
	for (int j = 0; j < 2; j++)
		for (int i = 0; i < 2; i++) {
			int xi = ((x0 + i) % t->width + t->width) % t->width;
			int yj = ((y0 + j) % t->height + t->height) % t->height;
			const float *c = t->rgb + 3 * ((size_t)yj * (size_t)t->width + (size_t)xi);
			float w = (i ? fx : 1.0f - fx) * (j ? fy : 1.0f - fy);
			sum = v3_add(sum, v3_scale(v3(c[0], c[1], c[2]), w));
		}
	return sum;
}

/* The normal light is shaded with: a mesh's vertex normals interpolated
 * (smooth surfaces from few triangles), else the geometric one ng. It is
 * turned to ng's side, the side the ray came from; rays still leave from
 * that side, and path.c drops any light or bounce direction below the
 * geometric surface, so smoothing never leaks light through it. The
 * ground truth keeps the geometric normal: it is the exact one. */
vec3 surface_shading_normal(const struct render_ctx *ctx, const struct embree_hit *hit, vec3 ng)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	if (part->shape != PLAN_SHAPE_MESH || !part->mesh->normals)
		return ng;
	const struct plan_mesh *m = part->mesh;
	const uint32_t *t = m->indices + 3 * hit->prim;
	float w0 = 1.0f - hit->u - hit->v, w[3] = {w0, hit->u, hit->v};
	vec3 sum = v3(0, 0, 0);
	for (int k = 0; k < 3; k++) {
		const float *n = m->normals + 3 * t[k];
		sum = v3_add(sum, v3_scale(v3(n[0], n[1], n[2]), w[k]));
	}
	if (v3_dot(sum, sum) <= 0.0f)
		return ng;
	vec3 ns = embree_normal_to_world(ctx->embree, hit->instance, sum);
	return v3_dot(ns, ng) < 0.0f ? v3_scale(ns, -1.0f) : ns;
}

/* An instance's material, or NULL for an asset's own look. */
static const struct plan_material *material_of(const struct plan *plan,
					       const struct frame_instance *fi)
{
	return fi->material == PLAN_OWN_LOOK ? NULL : &plan->materials[fi->material];
}

struct render_bsdf surface_bsdf(const struct render_ctx *ctx, const struct embree_hit *hit,
				vec3 p)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	bool own_look = fi->material == PLAN_OWN_LOOK;
	const struct plan_material *m = material_of(ctx->plan, fi);
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	vec3 base = fi->albedo;
	/* The material's texture, else the one the mesh file names; the
	 * material's colour (or the file's, for an asset's own look: as MTL
	 * has it, Kd times map_Kd) multiplies either. */
	const struct plan_texture *t = fi->texture;
	if (!t) {
		t = part->texture;
		if (t && own_look && !part->has_color)
			base = v3(1, 1, 1);
	}
	if (t) {
		float u = 0.0f, v = 0.0f;
		surface_uv(ctx, hit, p, &u, &v);
		base = v3_mul(base, texture_at(t, u, v));
	}
	return render_bsdf_make(base, fi->roughness, fi->metallic, m && m->glossy);
}

/* Instance i's look this frame: its material's BSDF, and whether that is
 * all there is to know -- no part textured (by the material or the mesh
 * file) and none with vertex normals -- so that reach_vertex can skip
 * the lookups of surface_bsdf and surface_shading_normal. */
struct render_look surface_instance_look(const struct plan *plan, const struct frame_instance *fi)
{
	const struct plan_material *m = material_of(plan, fi);
	const struct plan_asset *asset = &plan->assets[fi->asset];
	bool plain = !fi->texture;
	for (int p = 0; p < asset->part_count; p++) {
		const struct plan_part *part = &asset->parts[p];
		plain = plain && !part->texture && !(part->shape == PLAN_SHAPE_MESH && part->mesh->normals);
	}
	return (struct render_look){render_bsdf_make(fi->albedo, fi->roughness, fi->metallic, m && m->glossy),
				    plain};
}
