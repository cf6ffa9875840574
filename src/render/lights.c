/* lights.c: every light kind, both ways a path tracer meets it.
 *
 * Next-event estimation asks a light for a direction (render_light_sample);
 * a path that bounces in some direction asks whether it runs into a light
 * (render_light_hit). Both give the same solid-angle pdf for the same
 * direction, which is what lets path.c weigh the two strategies by
 * multiple importance sampling without bias:
 *   - sphere:  directions uniform in the cone the sphere subtends;
 *   - rect:    points uniform on its area, pdf = d^2 / (cos * area);
 *   - distant: directions uniform in the cone of the disc;
 *   - dome:    by the image's luminance (dome.c); a constant dome by
 *              cosine about the normal, used at a path's last vertex only;
 *   - glowing surfaces, when the frame has any: a point on them chosen by
 *     power (emitters.c). A bounce that hits one finds its emission at the
 *     vertex it reaches (path.c), so render_light_hit never reports them.
 * wave.c asks for a packet's samples at once (render_light_sample16):
 * sphere lamps, sampled at every vertex of every path, compute them in
 * vectorised loops over the 16 lanes; the other kinds lane by lane.
 * Lights are not Embree geometry: they are never in the masks, and they do
 * not shadow each other -- only geometry stops a shadow ray -- which both
 * strategies agree on. */
#include "render_internal.h"

#include <math.h>

#include "bsdf.h"
#include "lanes.h"

static const float PI = (float)M_PI;

int render_light_count(const struct frame *frame)
{
	return frame->sphere_light_count + frame->rect_light_count + frame->distant_light_count +
	       (frame->has_dome ? 1 : 0);
}

static vec3 from_local(vec3 n, float x, float y, float z)
{
	vec3 t, b;
	render_basis(n, &t, &b);
	return v3_add(v3_add(v3_scale(t, x), v3_scale(b, y)), v3_scale(n, z));
}

/* A direction uniform in the cone about w whose 1 - cos(half angle) is
 * `one_minus_cos` (kept apart so tiny cones such as the sun's keep their
 * precision). */
static vec3 sample_cone(vec3 w, float one_minus_cos, float u1, float u2)
{
	float cos_t = 1.0f - u1 * one_minus_cos;
	float sin_t = sqrtf(fmaxf(0.0f, u1 * one_minus_cos * (2.0f - u1 * one_minus_cos)));
	float sin_phi, cos_phi;
	render_sincos_turns(u2, &sin_phi, &cos_phi);
	return from_local(w, sin_t * cos_phi, sin_t * sin_phi, cos_t);
}

/* ---- Sphere ------------------------------------------------------------- */

/* One sample of sphere lamp l seen from p, the formula of one lane: the
 * cone the sphere subtends (axis w towards its centre; its 1 - cos,
 * sin^2 / (1 + cos), exact for small cones such as a far lamp's), a
 * direction uniform in it (sample_cone's, with render_basis's basis
 * written out), and the distance along it to the sphere -- with no
 * branch (a test picks a value, never a path), so that sixteen of them
 * vectorise in sphere_lanes. False when p is inside the lamp. */
static inline __attribute__((always_inline)) bool
sphere_lane(const struct frame_sphere_light *l, vec3 p, float u1, float u2, float *dx, float *dy,
	    float *dz, float *dist, float *pdf)
{
	float cx = l->position.x - p.x, cy = l->position.y - p.y, cz = l->position.z - p.z;
	const float r2 = l->radius * l->radius;
	float dist2 = cx * cx + cy * cy + cz * cz;
	float safe2 = dist2 > r2 ? dist2 : 2.0f * r2 + 1.0f; /* inside: any value, left out */
	float d = sqrtf(safe2), inv = 1.0f / d;
	float wx = cx * inv, wy = cy * inv, wz = cz * inv;
	float sin2_max = r2 / safe2, omc = sin2_max / (1.0f + sqrtf(1.0f - sin2_max));
	float a = u1 * omc, cos_t = 1.0f - a;
	float sin2_t = a * (2.0f - a), sin_t = sqrtf(sin2_t > 0.0f ? sin2_t : 0.0f), sin_phi, cos_phi;
	render_sincos_turns(u2, &sin_phi, &cos_phi);
	float sign = copysignf(1.0f, wz), b0 = -1.0f / (sign + wz), b1 = wx * wy * b0;
	float x = sin_t * cos_phi, y = sin_t * sin_phi;
	*dx = (1.0f + sign * wx * wx * b0) * x + b1 * y + wx * cos_t;
	*dy = sign * b1 * x + (sign + wy * wy * b0) * y + wy * cos_t;
	*dz = -sign * wx * x - wy * y + wz * cos_t;
	/* The distance to the sphere along the sampled direction, from
	 * oc = -c, c - b^2 from the perpendicular part (stable at distance). */
	float b = -(cx * *dx + cy * *dy + cz * *dz);
	float qx = -cx - *dx * b, qy = -cy - *dy * b, qz = -cz - *dz * b;
	float h = r2 - (qx * qx + qy * qy + qz * qz);
	float t = -b - sqrtf(h > 0.0f ? h : 0.0f);
	*dist = ((h >= 0.0f) & (t > 0.0f)) ? t : d; /* grazing the rim: the centre's distance */
	*pdf = 1.0f / (2.0f * PI * omc);
	return (dist2 > r2) & (omc > 0.0f);
}

static bool sphere_sample(const struct frame_sphere_light *l, vec3 p, float u1, float u2,
			  struct render_light_sample *out)
{
	float dx, dy, dz, dist, pdf;
	if (!sphere_lane(l, p, u1, u2, &dx, &dy, &dz, &dist, &pdf))
		return false;
	*out = (struct render_light_sample){.dir = v3(dx, dy, dz), .dist = dist, .radiance = l->radiance, .pdf = pdf};
	return true;
}

/* Whether a ray from p along unit dir meets sphere lamp l before t_max,
 * and the pdf sphere_lane would have drawn dir with (uniform in the cone,
 * as there): the formula of one lane, with no branch, so that sixteen of
 * them vectorise (render_sphere_hit16). The nearest t > 0 on the sphere
 * takes c - b^2 from the perpendicular part, stable at distance. */
static inline __attribute__((always_inline)) int
sphere_hit_lane(const struct frame_sphere_light *l, vec3 p, vec3 dir, float t_max, float *pdf)
{
	vec3 oc = v3_sub(p, l->position);
	float b = v3_dot(oc, dir), r2 = l->radius * l->radius;
	vec3 perp = v3_sub(oc, v3_scale(dir, b));
	float h = r2 - v3_dot(perp, perp);
	float t = -b - sqrtf(h); /* NaN where h < 0: no test below passes it */
	int meets = !(h < 0.0f) & (t > 0.0f) & (t < t_max);
	vec3 to_centre = v3_sub(l->position, p);
	float dist2 = v3_dot(to_centre, to_centre);
	float sin2_max = r2 / dist2, omc = sin2_max / (1.0f + sqrtf(1.0f - sin2_max));
	*pdf = 1.0f / (2.0f * PI * omc);
	return meets & !(dist2 <= r2) & !(omc <= 0.0f);
}

static bool sphere_hit(const struct frame_sphere_light *l, vec3 p, vec3 dir, float t_max,
		       vec3 *radiance, float *pdf)
{
	if (!sphere_hit_lane(l, p, dir, t_max, pdf))
		return false;
	*radiance = l->radiance;
	return true;
}

/* sphere_hit_lane for sixteen rays (origins o and directions d, each an
 * array per coordinate), compiled twice (lanes.h). */
LANES_LOOP uint32_t sphere_hits(const struct frame_sphere_light *l, const float *const o[3],
				const float *const d[3], const float t_max[16], float pdf[16])
{
	const struct frame_sphere_light lamp = *l; /* apart from what is written */
	const float *restrict ox = o[0], *restrict oy = o[1], *restrict oz = o[2];
	const float *restrict dx = d[0], *restrict dy = d[1], *restrict dz = d[2];
	int meets[16];
	for (int k = 0; k < 16; k++)
		meets[k] = sphere_hit_lane(&lamp, v3(ox[k], oy[k], oz[k]), v3(dx[k], dy[k], dz[k]),
					   t_max[k], &pdf[k]);
	uint32_t mask = 0;
	for (int k = 0; k < 16; k++)
		mask |= (uint32_t)(meets[k] != 0) << k;
	return mask;
}

LANES_WIDE("avx2") static uint32_t sphere_hits_avx2(const struct frame_sphere_light *l,
						    const float *const o[3], const float *const d[3],
						    const float t_max[16], float pdf[16])
{
	return sphere_hits(l, o, d, t_max, pdf);
}

uint32_t render_sphere_hit16(const struct render_ctx *ctx, int light, const float *const o[3],
			     const float *const d[3], const float t_max[16], float pdf[16])
{
	const struct frame_sphere_light *l = &ctx->frame->sphere_lights[light];
	return LANES_PICK("avx2", sphere_hits_avx2, sphere_hits)(l, o, d, t_max, pdf);
}

/* sphere_lane for a packet's 16 lanes at once, so the compiler turns the
 * loop into vector instructions and the lanes' long chains of square
 * roots and divisions overlap. This one light kind is worth it: sampled
 * lane by lane, office's lamp at every vertex costs about an eighth of
 * its frame time (sdgc-bench's light-samples stage, with this loop
 * replaced by one over sphere_sample, shows it). Every lane is computed;
 * those not in `lanes`, or with no sample, are left out of the returned
 * mask. Inlined into two builds below (lanes.h), the baseline one and one
 * for AVX2 (eight lanes an instruction instead of four). */
LANES_LOOP uint32_t sphere_lanes(const struct frame_sphere_light *l, uint32_t lanes,
				 const float *const p[3], const float u1[16], const float u2[16],
				 struct render_light_samples16 *out)
{
	/* The lamp and the coordinates copied apart from what is written, so
	 * the compiler knows no store changes them and loads them as vectors. */
	const struct frame_sphere_light lamp = *l;
	const float *restrict x = p[0], *restrict y = p[1], *restrict z = p[2];
	int ok[16];
	for (int k = 0; k < 16; k++) {
		ok[k] = sphere_lane(&lamp, v3(x[k], y[k], z[k]), u1[k], u2[k], &out->dx[k], &out->dy[k],
				    &out->dz[k], &out->dist[k], &out->pdf[k]);
		out->rx[k] = lamp.radiance.x, out->ry[k] = lamp.radiance.y, out->rz[k] = lamp.radiance.z;
		out->qx[k] = out->qy[k] = out->qz[k] = 0.0f;
		out->on_surface[k] = 0;
	}
	uint32_t sampled = 0;
	for (int k = 0; k < 16; k++)
		sampled |= (uint32_t)(ok[k] != 0) << k;
	return sampled & lanes;
}

LANES_WIDE("avx2") static uint32_t
sphere_lanes_avx2(const struct frame_sphere_light *l, uint32_t lanes, const float *const p[3],
		  const float u1[16], const float u2[16], struct render_light_samples16 *out)
{
	return sphere_lanes(l, lanes, p, u1, u2, out);
}

static uint32_t sphere_sample16(const struct frame_sphere_light *l, uint32_t lanes,
				const float *const p[3], const float u1[16], const float u2[16],
				struct render_light_samples16 *out)
{
	return LANES_PICK("avx2", sphere_lanes_avx2, sphere_lanes)(l, lanes, p, u1, u2, out);
}

/* ---- Rectangle ---------------------------------------------------------- */

static bool rect_sample(const struct frame_rect_light *l, vec3 p, float u1, float u2,
			struct render_light_sample *out)
{
	vec3 q = v3_add(l->position, v3_add(v3_scale(l->half_u, 2.0f * u1 - 1.0f),
					     v3_scale(l->half_v, 2.0f * u2 - 1.0f)));
	vec3 d = v3_sub(q, p);
	float dist2 = v3_dot(d, d);
	if (dist2 <= 0.0f)
		return false;
	float dist = sqrtf(dist2);
	out->dir = v3_scale(d, 1.0f / dist);
	float cos_l = -v3_dot(out->dir, l->normal);
	if (cos_l <= 0.0f)
		return false; /* p is behind the emitting side */
	out->dist = dist;
	out->radiance = l->radiance;
	out->pdf = dist2 / (cos_l * l->area);
	return true;
}

static bool rect_hit(const struct frame_rect_light *l, vec3 p, vec3 dir, float t_max, vec3 *radiance,
		     float *pdf)
{
	float cos_l = -v3_dot(dir, l->normal);
	if (cos_l <= 0.0f)
		return false;
	float t = v3_dot(v3_sub(p, l->position), l->normal) / cos_l;
	if (!(t > 0.0f) || !(t < t_max))
		return false;
	vec3 q = v3_sub(v3_add(p, v3_scale(dir, t)), l->position);
	float a = v3_dot(q, l->half_u) / v3_dot(l->half_u, l->half_u);
	float b = v3_dot(q, l->half_v) / v3_dot(l->half_v, l->half_v);
	if (fabsf(a) > 1.0f || fabsf(b) > 1.0f)
		return false;
	*radiance = l->radiance;
	*pdf = t * t / (cos_l * l->area);
	return true;
}

/* ---- Distant ------------------------------------------------------------ */

static bool distant_sample(const struct frame_distant_light *l, float u1, float u2,
			   struct render_light_sample *out)
{
	out->dir = sample_cone(l->direction, l->solid_angle / (2.0f * PI), u1, u2);
	out->dist = INFINITY;
	out->radiance = l->radiance;
	out->pdf = 1.0f / l->solid_angle;
	return true;
}

static bool distant_hit(const struct frame_distant_light *l, vec3 dir, float t_max, vec3 *radiance,
			float *pdf)
{
	if (isfinite(t_max) || v3_dot(dir, l->direction) < l->cos_max)
		return false;
	*radiance = l->radiance;
	*pdf = 1.0f / l->solid_angle;
	return true;
}

/* ---- Dome --------------------------------------------------------------- */

/* The dome's image is turned about Y by the frame's rotation. */
static vec3 rotate_y(vec3 d, float degrees)
{
	float a = degrees * PI / 180.0f, c = cosf(a), s = sinf(a);
	return v3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
}

/* A constant dome is sampled by cosine about the normal: for a diffuse
 * surface that is exactly what it contributes, so an unshadowed point
 * gets it without noise. path.c gives this sample weight only at a
 * path's last vertex (elsewhere the bounce finds the dome), so its pdf
 * need not match render_light_hit's. */
static bool dome_sample(const struct render_ctx *ctx, vec3 n, float u1, float u2,
			struct render_light_sample *out)
{
	const struct frame *f = ctx->frame;
	out->dist = INFINITY;
	if (ctx->dome->width == 0) {
		float r = sqrtf(u1), z = sqrtf(fmaxf(0.0f, 1.0f - u1)), sin_phi, cos_phi;
		render_sincos_turns(u2, &sin_phi, &cos_phi);
		out->dir = from_local(n, r * cos_phi, r * sin_phi, z);
		out->radiance = f->dome_radiance;
		out->pdf = z / PI;
		return out->pdf > 0.0f;
	}
	vec3 texel;
	vec3 d = render_dome_map_sample(ctx->dome, f->dome_image, u1, u2, &out->pdf, &texel);
	out->dir = rotate_y(d, f->dome_rotation_y);
	out->radiance = v3_mul(f->dome_radiance, texel);
	return out->pdf > 0.0f;
}

static bool dome_hit(const struct render_ctx *ctx, vec3 dir, float t_max, vec3 *radiance, float *pdf)
{
	const struct frame *f = ctx->frame;
	if (isfinite(t_max))
		return false;
	if (ctx->dome->width == 0) {
		*radiance = f->dome_radiance;
		*pdf = 1.0f / (4.0f * PI);
		return true;
	}
	vec3 texel = render_dome_map_lookup(ctx->dome, f->dome_image,
					    rotate_y(dir, -f->dome_rotation_y), pdf);
	*radiance = v3_mul(f->dome_radiance, texel);
	return true;
}

/* ---- By number ---------------------------------------------------------- */

bool render_light_sample(const struct render_ctx *ctx, int light, vec3 p, vec3 n, float u1,
			 float u2, struct render_light_sample *out)
{
	const struct frame *f = ctx->frame;
	out->on_surface = false; /* lamps are not geometry */
	out->point = v3(0, 0, 0);
	if (light == ctx->emitter_light)
		return render_emitters_sample(ctx->emitter_table, f, p, u1, u2, out);
	if (light < f->sphere_light_count)
		return sphere_sample(&f->sphere_lights[light], p, u1, u2, out);
	light -= f->sphere_light_count;
	if (light < f->rect_light_count)
		return rect_sample(&f->rect_lights[light], p, u1, u2, out);
	light -= f->rect_light_count;
	if (light < f->distant_light_count)
		return distant_sample(&f->distant_lights[light], u1, u2, out);
	return dome_sample(ctx, n, u1, u2, out);
}

/* Sample s into lane k of out. */
static void put_lane(struct render_light_samples16 *out, int k, const struct render_light_sample *s)
{
	out->dx[k] = s->dir.x, out->dy[k] = s->dir.y, out->dz[k] = s->dir.z, out->dist[k] = s->dist;
	out->rx[k] = s->radiance.x, out->ry[k] = s->radiance.y, out->rz[k] = s->radiance.z;
	out->pdf[k] = s->pdf;
	out->qx[k] = s->point.x, out->qy[k] = s->point.y, out->qz[k] = s->point.z;
	out->on_surface[k] = s->on_surface;
}

uint32_t render_light_sample16(const struct render_ctx *ctx, int light, uint32_t lanes,
			       const float *const p[3], const float *const n[3], const float u1[16],
			       const float u2[16], struct render_light_samples16 *out)
{
	const struct frame *f = ctx->frame;
	if (light < f->sphere_light_count)
		return sphere_sample16(&f->sphere_lights[light], lanes, p, u1, u2, out);
	uint32_t sampled = 0;
	for (int k = 0; k < 16; k++) {
		struct render_light_sample one;
		if ((lanes >> k & 1u) &&
		    render_light_sample(ctx, light, v3(p[0][k], p[1][k], p[2][k]),
					v3(n[0][k], n[1][k], n[2][k]), u1[k], u2[k], &one)) {
			put_lane(out, k, &one);
			sampled |= 1u << k;
		}
	}
	return sampled;
}

bool render_light_hit(const struct render_ctx *ctx, int light, vec3 p, vec3 dir, float t_max,
		      vec3 *radiance, float *pdf)
{
	const struct frame *f = ctx->frame;
	if (light == ctx->emitter_light)
		return false;
	if (light < f->sphere_light_count)
		return sphere_hit(&f->sphere_lights[light], p, dir, t_max, radiance, pdf);
	light -= f->sphere_light_count;
	if (light < f->rect_light_count)
		return rect_hit(&f->rect_lights[light], p, dir, t_max, radiance, pdf);
	light -= f->rect_light_count;
	if (light < f->distant_light_count)
		return distant_hit(&f->distant_lights[light], dir, t_max, radiance, pdf);
	return dome_hit(ctx, dir, t_max, radiance, pdf);
}
