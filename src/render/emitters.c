/* emitters.c: the frame's glowing surfaces, sampled as one more light.
 *
 * A material with `emission` makes its surfaces light sources. Found only
 * by the bounces that happen to hit them, a small glowing panel lights a
 * room with far more noise than a lamp of the same power, which is
 * sampled at every vertex. So the glowing surfaces are a light too, the
 * last in the frame's numbering (lights.c): next-event estimation picks a
 * point on them, and a bounce that hits one weighs its emission against
 * that light sample by MIS (path.c), as for every lamp.
 *
 * The light is a table of pieces, built once a frame: every triangle of
 * every glowing instance in world space, and its analytic spheres whole.
 * A piece is chosen with probability proportional to its power --
 * emitted luminance times area -- and a point uniformly on it. So the
 * area density of a point of instance i is the same everywhere on it,
 *     pdf_area(i) = Y(emission_i) / sum_j Y(emission_j) area_j,
 * which is all a bounce that hits the instance needs to know to compute
 * the pdf this light would have drawn its direction with: pdf_area times
 * distance squared over the cosine at the surface. Emission is two-sided,
 * as the bounces see it. */
#include "render_internal.h"

#include <math.h>
#include <stdlib.h>

/* Luminance of linear Rec. 709 RGB: what the pieces are weighed by. */
static float luminance(vec3 c)
{
	return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

static bool reserve(struct render_emitters *e, int count)
{
	if (count <= e->capacity)
		return true;
	int capacity = e->capacity ? e->capacity : 64;
	while (capacity < count)
		capacity *= 2;
	struct render_emitter_piece *pieces = realloc(e->pieces, sizeof(*pieces) * (size_t)capacity);
	if (!pieces)
		return false;
	e->pieces = pieces;
	e->capacity = capacity;
	return true;
}

/* Piece by piece, with its area in `cdf` for now (render_emitters_build
 * turns them into the running sum). */
static bool add_piece(struct render_emitters *e, struct render_emitter_piece piece)
{
	if (!(piece.cdf > 0.0f))
		return true; /* a degenerate triangle can never be hit */
	if (!reserve(e, e->count + 1))
		return false;
	e->pieces[e->count++] = piece;
	return true;
}

static bool add_triangles(struct render_emitters *e, const xform *to_world, int instance,
			  const float *vertices, const unsigned *indices, int triangle_count)
{
	for (int t = 0; t < triangle_count; t++) {
		vec3 p[3];
		for (int k = 0; k < 3; k++) {
			const float *v = &vertices[3 * indices[3 * t + k]];
			p[k] = xform_point(to_world, v3(v[0], v[1], v[2]));
		}
		vec3 e1 = v3_sub(p[1], p[0]), e2 = v3_sub(p[2], p[0]), cross = v3_cross(e1, e2);
		float twice_area = v3_len(cross);
		struct render_emitter_piece piece = {
			.p0 = p[0], .e1 = e1, .e2 = e2, .normal = v3_scale(cross, 1.0f / twice_area),
			.cdf = 0.5f * twice_area, .instance = instance,
		};
		if (!add_piece(e, piece))
			return false;
	}
	return true;
}

/* An analytic sphere part, moved by the instance's rotation, translation
 * and uniform scale. */
static bool add_sphere(struct render_emitters *e, const xform *to_world, int instance,
		       const struct plan_part *part)
{
	float scale = v3_len(xform_vector(to_world, v3(1, 0, 0)));
	float radius = part->size.x * scale;
	struct render_emitter_piece piece = {
		.p0 = xform_point(to_world, part->offset), .radius = radius,
		.cdf = 4.0f * (float)M_PI * radius * radius, .instance = instance, .sphere = true,
	};
	return add_piece(e, piece);
}

static bool add_instance(struct render_emitters *e, const struct embree_scene *embree,
			 const struct plan *plan, const struct frame_instance *fi, int instance)
{
	const struct plan_asset *asset = &plan->assets[fi->asset];
	for (int p = 0; p < asset->part_count; p++) {
		const float *vertices;
		const unsigned *indices;
		int triangles;
		bool ok = embree_part_triangles(embree, plan, fi->asset, p, &vertices, &indices, &triangles)
				  ? add_triangles(e, &fi->to_world, instance, vertices, indices, triangles)
				  : add_sphere(e, &fi->to_world, instance, &asset->parts[p]);
		if (!ok)
			return false;
	}
	return true;
}

bool render_emitters_build(struct render_emitters *e, const struct embree_scene *embree,
			   const struct plan *plan, const struct frame *frame)
{
	e->count = 0;
	e->total = 0.0f;
	for (int i = 0; i < frame->instance_count; i++) {
		e->pdf_area[i] = 0.0f;
		if (luminance(frame->instances[i].emission) > 0.0f &&
		    !add_instance(e, embree, plan, &frame->instances[i], i))
			return false;
	}
	/* Areas to power, summed in double so that a mesh of a million
	 * triangles loses none of its small ones to rounding. */
	double sum = 0.0;
	for (int k = 0; k < e->count; k++) {
		struct render_emitter_piece *piece = &e->pieces[k];
		sum += (double)piece->cdf * luminance(frame->instances[piece->instance].emission);
		piece->cdf = (float)sum;
	}
	e->total = (float)sum;
	if (e->count)
		e->pieces[e->count - 1].cdf = e->total; /* the search never runs off the end */
	for (int k = 0; k < e->count && e->total > 0.0f; k++) {
		int i = e->pieces[k].instance;
		e->pdf_area[i] = luminance(frame->instances[i].emission) / e->total;
	}
	return true;
}

bool render_emitters_init(struct render_emitters *e, int instance_capacity)
{
	*e = (struct render_emitters){0};
	e->pdf_area = calloc((size_t)instance_capacity + 1, sizeof(*e->pdf_area));
	return e->pdf_area != NULL;
}

void render_emitters_finish(struct render_emitters *e)
{
	free(e->pieces);
	free(e->pdf_area);
	*e = (struct render_emitters){0};
}

/* The first piece whose running sum exceeds u * total, and u rescaled to
 * [0, 1) within it, so that one number picks the piece and a point. */
static const struct render_emitter_piece *pick_piece(const struct render_emitters *e, float *u)
{
	float target = *u * e->total;
	int lo = 0, hi = e->count - 1;
	while (lo < hi) {
		int mid = (lo + hi) / 2;
		if (e->pieces[mid].cdf > target)
			hi = mid;
		else
			lo = mid + 1;
	}
	float below = lo ? e->pieces[lo - 1].cdf : 0.0f, width = e->pieces[lo].cdf - below;
	float rescaled = width > 0.0f ? (target - below) / width : 0.5f;
	*u = fminf(fmaxf(rescaled, 0.0f), 0x1.fffffep-1f);
	return &e->pieces[lo];
}

/* A point uniform on the piece's area, and the surface normal there. */
static vec3 point_on(const struct render_emitter_piece *piece, float u1, float u2, vec3 *normal)
{
	if (piece->sphere) {
		float z = 1.0f - 2.0f * u1, r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), sin_phi, cos_phi;
		render_sincos_turns(u2, &sin_phi, &cos_phi);
		*normal = v3(r * cos_phi, r * sin_phi, z);
		return v3_add(piece->p0, v3_scale(*normal, piece->radius));
	}
	float su = sqrtf(u1); /* barycentrics (1 - su, su (1 - u2), su u2) */
	*normal = piece->normal;
	return v3_add(piece->p0, v3_add(v3_scale(piece->e1, su * (1.0f - u2)), v3_scale(piece->e2, su * u2)));
}

bool render_emitters_sample(const struct render_emitters *e, const struct frame *frame, vec3 p,
			    float u1, float u2, struct render_light_sample *out)
{
	if (!(e->total > 0.0f))
		return false;
	const struct render_emitter_piece *piece = pick_piece(e, &u1);
	vec3 normal, q = point_on(piece, u1, u2, &normal);
	vec3 d = v3_sub(q, p);
	float dist2 = v3_dot(d, d);
	if (!(dist2 > 0.0f))
		return false;
	float dist = sqrtf(dist2);
	out->dir = v3_scale(d, 1.0f / dist);
	float cos_l = fabsf(v3_dot(out->dir, normal));
	if (!(cos_l > 0.0f))
		return false; /* edge-on: the surface shows no area */
	out->dist = dist;
	out->on_surface = true;
	out->point = q;
	out->radiance = frame->instances[piece->instance].emission;
	out->pdf = e->pdf_area[piece->instance] * dist2 / cos_l;
	return isfinite(out->pdf);
}

float render_emitters_pdf(const struct render_emitters *e, int instance, float t, float cos_l)
{
	return e->pdf_area[instance] * t * t / fabsf(cos_l);
}
