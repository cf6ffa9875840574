/* surface.c: what a path finds where it meets a surface -- the
 * instance's material as a BSDF, its texture and maps at the hit, and
 * the normal light is shaded with.
 *
 * Used by the path steps (path.c) for every vertex, and once a frame for
 * each instance's look (surface_instance_look), so that a vertex of a
 * plain surface needs no lookups at all. */
#include "paths.h"

#include <math.h>

/* Where on its texture a hit is: the coordinates (u, v; v up, OpenGL
 * style) and how the surface runs along them, dp/du and dp/dv in the
 * part's frame -- the axes a normal map's x and y follow. Either axis is
 * zero where it is undefined (a mesh without UVs, a sphere's poles). */
struct surface_coords {
	float u, v;
	vec3 dpdu, dpdv;
};

/* A mesh's own UVs, interpolated, and the triangle's axes: solving
 * e1 = du1 dpdu + dv1 dpdv, e2 = du2 dpdu + dv2 dpdv for its edges. */
static struct surface_coords mesh_coords(const struct plan_mesh *m, const struct embree_hit *hit)
{
	struct surface_coords c = {0};
	if (!m->uvs)
		return c;
	const uint32_t *t = m->indices + 3 * hit->prim;
	const float *uv0 = m->uvs + 2 * t[0], *uv1 = m->uvs + 2 * t[1], *uv2 = m->uvs + 2 * t[2];
	float w0 = 1.0f - hit->u - hit->v;
	c.u = w0 * uv0[0] + hit->u * uv1[0] + hit->v * uv2[0];
	c.v = w0 * uv0[1] + hit->u * uv1[1] + hit->v * uv2[1];
	const float *p0 = m->positions + 3 * t[0], *p1 = m->positions + 3 * t[1], *p2 = m->positions + 3 * t[2];
	vec3 e1 = v3(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]);
	vec3 e2 = v3(p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]);
	float du1 = uv1[0] - uv0[0], dv1 = uv1[1] - uv0[1], du2 = uv2[0] - uv0[0], dv2 = uv2[1] - uv0[1];
	float det = du1 * dv2 - du2 * dv1;
	if (fabsf(det) < 1e-12f)
		return c;
	c.dpdu = v3_scale(v3_sub(v3_scale(e1, dv2), v3_scale(e2, dv1)), 1.0f / det);
	c.dpdv = v3_scale(v3_sub(v3_scale(e2, du1), v3_scale(e1, du2)), 1.0f / det);
	return c;
}

/* Coordinates generated in the part's frame for primitives: a box face
 * spans [0, 1]^2, a cylinder's side wraps u around Y with v up its height
 * (caps planar), a sphere is equirectangular. The axes are the
 * derivatives of these formulas (their lengths do not matter). */
static struct surface_coords primitive_coords(const struct plan_part *part, vec3 q, vec3 n)
{
	vec3 s = part->size;
	float ax = fabsf(n.x), ay = fabsf(n.y), az = fabsf(n.z);
	float around = 0.5f + atan2f(q.x, q.z) / (2.0f * (float)M_PI);
	vec3 along_around = v3(q.z, 0.0f, -q.x); /* d p / d atan2(x, z) */
	switch (part->shape) {
	case PLAN_SHAPE_BOX:
		if (ax >= ay && ax >= az)
			return (struct surface_coords){q.z / s.z + 0.5f, q.y / s.y + 0.5f, v3(0, 0, 1), v3(0, 1, 0)};
		if (ay >= az)
			return (struct surface_coords){q.x / s.x + 0.5f, q.z / s.z + 0.5f, v3(1, 0, 0), v3(0, 0, 1)};
		return (struct surface_coords){q.x / s.x + 0.5f, q.y / s.y + 0.5f, v3(1, 0, 0), v3(0, 1, 0)};
	case PLAN_SHAPE_CYLINDER:
		if (ay > 0.9f * (ax + az + ay))
			return (struct surface_coords){q.x / (2.0f * s.x) + 0.5f, q.z / (2.0f * s.x) + 0.5f,
						       v3(1, 0, 0), v3(0, 0, 1)};
		return (struct surface_coords){around, q.y / s.y + 0.5f, along_around, v3(0, 1, 0)};
	case PLAN_SHAPE_SPHERE: {
		/* v = 1 - theta / pi grows towards +Y along the meridian. */
		float y = fmaxf(-1.0f, fminf(1.0f, q.y / s.x));
		float r = sqrtf(q.x * q.x + q.z * q.z);
		vec3 up_meridian = r > 0.0f ? v3(-q.x * y / r, r / s.x, -q.z * y / r) : v3(0, 0, 0);
		return (struct surface_coords){around, 1.0f - acosf(y) / (float)M_PI, along_around, up_meridian};
	}
	case PLAN_SHAPE_MESH: break;
	}
	return (struct surface_coords){0};
}

static struct surface_coords surface_coords(const struct render_ctx *ctx, const struct embree_hit *hit,
					    const struct plan_part *part, vec3 p)
{
	if (part->shape == PLAN_SHAPE_MESH)
		return mesh_coords(part->mesh, hit);
	vec3 q = v3_sub(embree_to_local_at(ctx->embree, hit->instance, hit->time, p), part->offset);
	return primitive_coords(part, q, hit->local_normal);
}

/* Bilinear, repeating: the four texels around (u, v) and their weights;
 * texel rows run from the top, so v = 1 is row 0. */
struct bilinear_taps {
	size_t texel[4];
	float weight[4];
};

static struct bilinear_taps bilinear_taps(const struct plan_texture *t, float u, float v)
{
	struct bilinear_taps taps;
	float x = (u - floorf(u)) * (float)t->width - 0.5f;
	float y = (1.0f - (v - floorf(v))) * (float)t->height - 0.5f;
	int x0 = (int)floorf(x), y0 = (int)floorf(y);
	float fx = x - (float)x0, fy = y - (float)y0;
	for (int j = 0; j < 2; j++)
		for (int i = 0; i < 2; i++) {
			int xi = ((x0 + i) % t->width + t->width) % t->width;
			int yj = ((y0 + j) % t->height + t->height) % t->height;
			taps.texel[2 * j + i] = (size_t)yj * (size_t)t->width + (size_t)xi;
			taps.weight[2 * j + i] = (i ? fx : 1.0f - fx) * (j ? fy : 1.0f - fy);
		}
	return taps;
}

static vec3 texture_at(const struct plan_texture *t, float u, float v)
{
	struct bilinear_taps taps = bilinear_taps(t, u, v);
	vec3 sum = v3(0, 0, 0);
	for (int k = 0; k < 4; k++) {
		const float *c = t->rgb + 3 * taps.texel[k];
		sum = v3_add(sum, v3_scale(v3(c[0], c[1], c[2]), taps.weight[k]));
	}
	return sum;
}

static float alpha_at(const struct plan_texture *t, float u, float v)
{
	struct bilinear_taps taps = bilinear_taps(t, u, v);
	float sum = 0.0f;
	for (int k = 0; k < 4; k++)
		sum += t->alpha[taps.texel[k]] * taps.weight[k];
	return sum;
}

/* The normal interpolated from a mesh's vertex normals (smooth surfaces
 * from few triangles), else the geometric one ng, turned to ng's side. */
static vec3 smooth_normal(const struct render_ctx *ctx, const struct embree_hit *hit,
			  const struct plan_part *part, vec3 ng)
{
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
	vec3 ns = embree_normal_to_world_at(ctx->embree, hit->instance, hit->time, sum);
	return v3_dot(ns, ng) < 0.0f ? v3_scale(ns, -1.0f) : ns;
}

/* glTF's tangent-space normal map: a texel t gives the normal
 * (2 t - 1) in the frame of the tangent T (along u), the bitangent B
 * (along v) and the normal n it perturbs. T is dp/du made orthogonal to
 * n; B is n x T, turned to dp/dv's side, so a texture mirrored in v
 * stays right. Seen from behind (n turned towards the ray), relief
 * turns inside out, as the back of an embossed sheet does. A flat texel
 * (x and y within FLAT_TEXEL of 0, far below the 1/65535 of a 16-bit
 * file's finest step; z above 0) leaves n as it is, bit for bit: the
 * bilinear weights' rounding and a second normalization would move its
 * last bits. */
#define FLAT_TEXEL 1e-6f

static vec3 mapped_normal(const struct frame_instance *fi, const struct surface_coords *c, vec3 n,
			  vec3 texel)
{
	if (fabsf(2.0f * texel.x - 1.0f) < FLAT_TEXEL && fabsf(2.0f * texel.y - 1.0f) < FLAT_TEXEL &&
	    texel.z > 0.5f)
		return n;
	vec3 t = xform_vector(&fi->to_world, c->dpdu);
	t = v3_sub(t, v3_scale(n, v3_dot(n, t)));
	if (v3_dot(t, t) < 1e-20f)
		return n;
	t = v3_norm(t);
	vec3 b = v3_cross(n, t);
	if (v3_dot(b, xform_vector(&fi->to_world, c->dpdv)) < 0.0f)
		b = v3_scale(b, -1.0f);
	vec3 m = v3_add(v3_add(v3_scale(t, 2.0f * texel.x - 1.0f), v3_scale(b, 2.0f * texel.y - 1.0f)),
			v3_scale(n, 2.0f * texel.z - 1.0f));
	return v3_dot(m, m) > 0.0f ? v3_norm(m) : n;
}

/* A hit in a hole of the instance's texture: its alpha there below the
 * material's alpha_cutoff (glTF's mask mode; alpha is looked up as
 * colour is, bilinearly). `q` is the hit in its part's frame, relative
 * to the part's centre, which is where primitives' coordinates come
 * from. */
bool surface_cut_away(const struct plan *plan, const struct frame_instance *fi,
		      const struct embree_hit *hit, vec3 q)
{
	const struct plan_texture *t = fi->texture;
	if (!t || !t->alpha || fi->material == PLAN_OWN_LOOK)
		return false;
	float cutoff = plan->materials[fi->material].alpha_cutoff;
	if (cutoff <= 0.0f)
		return false;
	const struct plan_part *part = &plan->assets[fi->asset].parts[hit->part];
	struct surface_coords c = part->shape == PLAN_SHAPE_MESH ? mesh_coords(part->mesh, hit)
				  : primitive_coords(part, q, hit->local_normal);
	return alpha_at(t, c.u, c.v) < cutoff;
}

/* An instance's material, or NULL for an asset's own look. */
static const struct plan_material *material_of(const struct plan *plan,
					       const struct frame_instance *fi)
{
	return fi->material == PLAN_OWN_LOOK ? NULL : &plan->materials[fi->material];
}

/* The BSDF of material m (NULL: an asset's own look) with these drawn
 * values: opaque, or with its dielectric boundary. An own look is matte
 * unless `glossy` (its file's metallic-roughness map) says otherwise. */
static struct render_bsdf material_bsdf(const struct plan_material *m, vec3 base, float roughness,
					float metallic, bool glossy)
{
	struct render_bsdf b = render_bsdf_make(base, roughness, metallic, m ? m->glossy : glossy);
	if (m && m->transmission > 0.0f)
		render_bsdf_transmit(&b, m->transmission, m->ior, roughness, m->thin_walled);
	return b;
}

/* What a hit's surface is made of before its images are looked up: the
 * images (the material's own, else the ones the mesh file names) and the
 * values they multiply. An asset's own look is glossy where its file
 * gives a metallic-roughness map, as glTF has it (its values are the
 * file's factors: sample_own_look), and matte otherwise. */
struct surface_inputs {
	const struct plan_texture *texture, *normal_map, *metallic_roughness;
	vec3 base;
	float roughness, metallic;
	bool glossy; /* for an own look only: a material says for itself */
};

static struct surface_inputs surface_inputs(const struct frame_instance *fi, const struct plan_material *m,
					    const struct plan_part *part)
{
	struct surface_inputs in = {
		.texture = fi->texture ? fi->texture : part->texture,
		.normal_map = fi->normal_map ? fi->normal_map : part->normal_map,
		.metallic_roughness = fi->metallic_roughness ? fi->metallic_roughness : part->metallic_roughness,
		.base = fi->albedo, .roughness = fi->roughness, .metallic = fi->metallic,
		.glossy = !m && part->metallic_roughness};
	if (!m && part->texture && !part->has_color)
		in.base = v3(1, 1, 1);
	return in;
}

/* The BSDF at the hit and the normal light is shaded with there. The
 * base colour is the texture (surface_inputs) times the material's colour
 * (or the file's, for an asset's own look: as MTL has it, Kd times
 * map_Kd); a metallic-roughness map multiplies roughness (green) and
 * metallic (blue). The shading normal is the smooth one, bent by the
 * normal map: rays still leave from the geometric normal's side, and
 * path.c drops any light or bounce direction below the geometric
 * surface, so neither leaks light through it. The ground truth keeps the
 * geometric normal: it is the exact one. */
void surface_shade(const struct render_ctx *ctx, const struct embree_hit *hit, vec3 p, vec3 ng,
		   struct render_bsdf *bsdf, vec3 *ns)
{
	const struct frame_instance *fi = &ctx->frame->instances[hit->instance];
	const struct plan_material *m = material_of(ctx->plan, fi);
	const struct plan_part *part = &ctx->plan->assets[fi->asset].parts[hit->part];
	struct surface_inputs in = surface_inputs(fi, m, part);
	*ns = smooth_normal(ctx, hit, part, ng);
	if (in.texture || in.normal_map || in.metallic_roughness) {
		struct surface_coords c = surface_coords(ctx, hit, part, p);
		if (in.texture)
			in.base = v3_mul(in.base, texture_at(in.texture, c.u, c.v));
		if (in.metallic_roughness) {
			vec3 mr = texture_at(in.metallic_roughness, c.u, c.v);
			in.roughness *= fminf(fmaxf(mr.y, 0.0f), 1.0f);
			in.metallic *= fminf(fmaxf(mr.z, 0.0f), 1.0f);
		}
		if (in.normal_map)
			*ns = mapped_normal(fi, &c, *ns, texture_at(in.normal_map, c.u, c.v));
	}
	*bsdf = material_bsdf(m, in.base, in.roughness, in.metallic, in.glossy);
}

/* Instance i's look this frame: its material's BSDF, and whether that is
 * all there is to know -- no part textured or mapped (by the material or
 * the mesh file) and no part with vertex normals -- so that reach_vertex
 * can skip the lookups of surface_shade. */
struct render_look surface_instance_look(const struct plan *plan, const struct frame_instance *fi)
{
	const struct plan_material *m = material_of(plan, fi);
	const struct plan_asset *asset = &plan->assets[fi->asset];
	bool plain = !fi->texture && !fi->normal_map && !fi->metallic_roughness;
	for (int p = 0; p < asset->part_count; p++) {
		const struct plan_part *part = &asset->parts[p];
		plain = plain && !part->texture && !part->normal_map && !part->metallic_roughness &&
			!(part->shape == PLAN_SHAPE_MESH && part->mesh->normals);
	}
	return (struct render_look){material_bsdf(m, fi->albedo, fi->roughness, fi->metallic, false), plain};
}
