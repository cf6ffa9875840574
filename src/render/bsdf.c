/* bsdf.c: Lambertian + GGX, and the dielectric boundary of materials
 * that transmit, evaluated and sampled in the local frame of the normal
 * (z along n). See bsdf.h for the model and why its energy is bounded. */
#include "bsdf.h"

#include <math.h>

#include "lanes.h"

static const float PI = (float)M_PI;
/* Multiplied by, not divided by: a division by a constant is not turned
 * into a multiplication (it would round differently), and costs several
 * times as much. */
static const float INV_PI = (float)(1.0 / M_PI);

void render_basis(vec3 n, vec3 *t, vec3 *b)
{
	float sign = copysignf(1.0f, n.z);
	float a = -1.0f / (sign + n.z);
	float c = n.x * n.y * a;
	*t = v3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
	*b = v3(c, sign + n.y * n.y * a, -n.y);
}

struct render_bsdf render_bsdf_make(vec3 base, float roughness, float metallic, bool coat)
{
	float alpha = roughness * roughness;
	return (struct render_bsdf){.base = base, .alpha = alpha > 1e-3f ? alpha : 1e-3f,
				    .metallic = metallic, .glossy = coat, .coat = coat};
}

void render_bsdf_transmit(struct render_bsdf *b, float transmission, float eta, float roughness,
			  bool thin)
{
	b->transmission = transmission;
	b->eta = eta;
	b->smooth = thin || roughness <= 0.0f;
	b->thin = thin;
	b->glossy = true; /* more than Lambertian: never a sixteen-lane bounce */
}

float render_fresnel_dielectric(float cos_i, float eta, float *cos_t)
{
	float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
	if (sin2_t >= 1.0f) {
		*cos_t = 0.0f;
		return 1.0f; /* total internal reflection */
	}
	float ct = sqrtf(1.0f - sin2_t);
	float rs = (cos_i - eta * ct) / (cos_i + eta * ct);
	float rp = (eta * cos_i - ct) / (eta * cos_i + ct);
	*cos_t = ct;
	return 0.5f * (rs * rs + rp * rp);
}

/* ---- The two lobes' weights --------------------------------------------- */

static float schlick(float f0, float cos_o)
{
	float m = 1.0f - cos_o, m2 = m * m;
	return f0 + (1.0f - f0) * m2 * m2 * m;
}

/* The glossy lobe's share s of the light, at the viewing angle. */
static float glossy_share(const struct render_bsdf *b, float cos_o)
{
	if (!b->coat)
		return 0.0f;
	float fd = schlick(0.04f, cos_o), m = b->metallic;
	return m + (1.0f - m) * fd;
}

/* The glossy lobe's colour c (each component <= 1) for the microfacet
 * of half vector h, cos_ho = h . wo: the dielectric part reflects the
 * same share of every colour, the metal part its Fresnel colour at the
 * microfacet, F_schlick(base, h . wo), which whitens towards grazing
 * only as the microfacets themselves turn away from the eye. */
static vec3 glossy_colour(const struct render_bsdf *b, float cos_o, float cos_ho, float s)
{
	float fd = schlick(0.04f, cos_o), m = b->metallic;
	vec3 metal = v3(schlick(b->base.x, cos_ho), schlick(b->base.y, cos_ho), schlick(b->base.z, cos_ho));
	vec3 c = v3_add(v3_scale(metal, m), v3(fd * (1.0f - m), fd * (1.0f - m), fd * (1.0f - m)));
	return s > 0.0f ? v3_scale(c, 1.0f / s) : v3(0, 0, 0);
}

/* ---- GGX ---------------------------------------------------------------- */

static float ggx_d(float alpha, float cos_h)
{
	float a2 = alpha * alpha, c2 = cos_h * cos_h;
	float d = c2 * (a2 - 1.0f) + 1.0f;
	return a2 / (PI * d * d);
}

/* Smith's Lambda for direction w (local, w.z > 0). */
static float ggx_lambda(float alpha, vec3 w)
{
	float c2 = w.z * w.z, s2 = fmaxf(0.0f, 1.0f - c2);
	if (s2 <= 0.0f)
		return 0.0f;
	float tan2 = s2 / c2;
	return 0.5f * (-1.0f + sqrtf(1.0f + alpha * alpha * tan2));
}

/* Heitz 2018: a normal drawn from the GGX normals visible from wo. */
static vec3 ggx_sample_visible(float alpha, vec3 wo, float u1, float u2)
{
	vec3 vh = v3_norm(v3(alpha * wo.x, alpha * wo.y, wo.z));
	float lensq = vh.x * vh.x + vh.y * vh.y;
	vec3 t1 = lensq > 0.0f ? v3_scale(v3(-vh.y, vh.x, 0), 1.0f / sqrtf(lensq)) : v3(1, 0, 0);
	vec3 t2 = v3_cross(vh, t1);
	float r = sqrtf(u1), sin_phi, cos_phi;
	render_sincos_turns(u2, &sin_phi, &cos_phi);
	float p1 = r * cos_phi, p2 = r * sin_phi;
	float s = 0.5f * (1.0f + vh.z);
	p2 = (1.0f - s) * sqrtf(fmaxf(0.0f, 1.0f - p1 * p1)) + s * p2;
	vec3 nh = v3_add(v3_add(v3_scale(t1, p1), v3_scale(t2, p2)),
			 v3_scale(vh, sqrtf(fmaxf(0.0f, 1.0f - p1 * p1 - p2 * p2))));
	return v3_norm(v3(alpha * nh.x, alpha * nh.y, fmaxf(1e-6f, nh.z)));
}

/* ---- Local frame -------------------------------------------------------- */

/* The basis about n, computed once per call rather than per vector. */
struct frame3 {
	vec3 t, b, n;
};

static struct frame3 frame_of(vec3 n)
{
	struct frame3 f = {.n = n};
	render_basis(n, &f.t, &f.b);
	return f;
}

static vec3 to_local(const struct frame3 *f, vec3 w)
{
	return v3(v3_dot(w, f->t), v3_dot(w, f->b), v3_dot(w, f->n));
}

static vec3 to_world(const struct frame3 *f, vec3 w)
{
	return v3_add(v3_add(v3_scale(f->t, w.x), v3_scale(f->b, w.y)), v3_scale(f->n, w.z));
}

/* ---- The dielectric boundary -------------------------------------------- */

/* w mirrored about the unit normal m. */
static vec3 reflect_about(vec3 w, vec3 m)
{
	return v3_sub(v3_scale(m, 2.0f * v3_dot(w, m)), w);
}

/* A rough boundary's reflection towards wi (local, wi.z > 0): f cos, and
 * in *pdf the density its sampling draws wi with -- the visible normal's
 * times the microfacet's Fresnel share, with the reflection's Jacobian
 * 1/(4 wo.h), as for the coat. */
static float rough_reflection(const struct render_bsdf *b, vec3 wo, vec3 wi, float *pdf)
{
	vec3 h = v3_norm(v3_add(wo, wi));
	float cos_t, fr = render_fresnel_dielectric(fmaxf(0.0f, v3_dot(wo, h)), b->eta, &cos_t);
	float d = ggx_d(b->alpha, h.z);
	float lo = ggx_lambda(b->alpha, wo), li = ggx_lambda(b->alpha, wi);
	*pdf = fr * d / ((1.0f + lo) * 4.0f * wo.z);
	return fr * d / ((1.0f + lo + li) * 4.0f * wo.z);
}

/* What sample_boundary drew: nothing, a direction whose weight it gives
 * whole (transmitted or delta, pdf -1), or a rough reflection, which
 * the whole mixture weighs (render_bsdf_sample). */
enum boundary_draw { BOUNDARY_NONE, BOUNDARY_WHOLE, BOUNDARY_REFLECTED };

/* The boundary's direction for local wo (wo.z > 0), u choosing between
 * reflection and transmission by the Fresnel share, (u1, u2) the rough
 * boundary's microfacet. */
static enum boundary_draw sample_boundary(const struct render_bsdf *b, vec3 wo, float u, float u1,
					  float u2, vec3 *wi, vec3 *weight, float *pdf)
{
	float cos_t;
	*pdf = -1.0f;
	if (b->thin) {
		/* Both faces and the light between them: R + T^2 R / (1 - R^2). */
		float r = render_fresnel_dielectric(wo.z, b->eta, &cos_t);
		bool through = !(u < 2.0f * r / (1.0f + r));
		*wi = through ? v3_scale(wo, -1.0f) : v3(-wo.x, -wo.y, wo.z);
		*weight = through ? b->base : v3(1, 1, 1);
		return BOUNDARY_WHOLE;
	}
	vec3 m = b->smooth ? v3(0, 0, 1) : ggx_sample_visible(b->alpha, wo, u1, u2);
	float cos_o = v3_dot(wo, m);
	if (u < render_fresnel_dielectric(cos_o, b->eta, &cos_t)) {
		*wi = reflect_about(wo, m);
		*weight = v3(1, 1, 1);
		if (wi->z <= 0.0f)
			return BOUNDARY_NONE;
		return b->smooth ? BOUNDARY_WHOLE : BOUNDARY_REFLECTED;
	}
	/* Snell's law about m; radiance crowds by 1/eta^2 into the far side. */
	*wi = v3_sub(v3_scale(m, cos_o / b->eta - cos_t), v3_scale(wo, 1.0f / b->eta));
	if (wi->z >= 0.0f)
		return BOUNDARY_NONE;
	float shadowing = 1.0f;
	if (!b->smooth) { /* G2 / G1(wo), which visible normals leave */
		float lo = ggx_lambda(b->alpha, wo);
		shadowing = (1.0f + lo) / (1.0f + lo + ggx_lambda(b->alpha, *wi));
	}
	*weight = v3_scale(b->base, shadowing / (b->eta * b->eta));
	return BOUNDARY_WHOLE;
}

/* ---- Both parts ---------------------------------------------------------- */

/* f cos and the mixture pdf, all local. */
static vec3 eval_local(const struct render_bsdf *b, vec3 wo, vec3 wi, float *pdf)
{
	*pdf = 0.0f;
	if (wo.z <= 1e-6f || wi.z <= 0.0f)
		return v3(0, 0, 0);
	float s = glossy_share(b, wo.z);
	vec3 f = v3_scale(b->base, (1.0f - s) * wi.z * INV_PI);
	*pdf = (1.0f - s) * wi.z * INV_PI;
	if (s > 0.0f) {
		vec3 h = v3_norm(v3_add(wo, wi));
		float d = ggx_d(b->alpha, h.z);
		float lo = ggx_lambda(b->alpha, wo), li = ggx_lambda(b->alpha, wi);
		float g2 = 1.0f / (1.0f + lo + li);
		vec3 colour = glossy_colour(b, wo.z, fmaxf(0.0f, v3_dot(h, wo)), s);
		f = v3_add(f, v3_scale(colour, s * d * g2 / (4.0f * wo.z)));
		/* Visible-normal pdf with the reflection's Jacobian 1/(4 wo.h):
		 * G1(wo) D(h) / (4 cos_o). */
		*pdf += s * d / ((1.0f + lo) * 4.0f * wo.z);
	}
	if (b->transmission > 0.0f) {
		/* The boundary's share: a rough one reflects towards wi too; a
		 * smooth one's directions are deltas, which no wi hits. Its
		 * transmission is never evaluated: the lights are sampled only
		 * above the surface. */
		float t = b->transmission, pdf_r = 0.0f;
		float fr = b->smooth ? 0.0f : t * rough_reflection(b, wo, wi, &pdf_r);
		f = v3_add(v3_scale(f, 1.0f - t), v3(fr, fr, fr));
		*pdf = (1.0f - t) * *pdf + t * pdf_r;
	}
	return f;
}

vec3 render_bsdf_eval(const struct render_bsdf *b, vec3 n, vec3 wo, vec3 wi, float *pdf)
{
	if (!b->glossy)
		return render_lambert_eval(b->base, n, wo, wi, pdf);
	struct frame3 f = frame_of(n);
	return eval_local(b, to_local(&f, wo), to_local(&f, wi), pdf);
}

/* The Lambertian lobe's direction for one lane, as plain floats: the
 * basis of render_basis around the unit normal n, the cosine-weighted
 * direction from (u1, u2) and its pdf. False where the sample carries no
 * light (wo or the direction below the surface). render_bsdf_sample
 * calls it for one path and lambert16 for sixteen, so the formula is
 * written once; without branches, so the sixteen vectorise. */
static inline __attribute__((always_inline)) bool
lambert_lane(float nx, float ny, float nz, float wox, float woy, float woz, float u1, float u2,
	     float *wix, float *wiy, float *wiz, float *pdf)
{
	float sign = copysignf(1.0f, nz), a = -1.0f / (sign + nz), c = nx * ny * a;
	float tx = 1.0f + sign * nx * nx * a, ty = sign * c, tz = -sign * nx;
	float bx = c, by = sign + ny * ny * a, bz = -ny;
	float cos_o = wox * nx + woy * ny + woz * nz;
	float r = sqrtf(u1), sin_phi, cos_phi, rest = 1.0f - u1;
	render_sincos_turns(u2, &sin_phi, &cos_phi);
	float x = r * cos_phi, y = r * sin_phi, z = sqrtf(rest > 0.0f ? rest : 0.0f);
	*wix = tx * x + bx * y + nx * z;
	*wiy = ty * x + by * y + ny * z;
	*wiz = tz * x + bz * y + nz * z;
	*pdf = z * INV_PI;
	return !(cos_o <= 1e-6f) & !(z <= 0.0f);
}

/* The opaque part's direction: the coat's visible normal's mirror with
 * probability s, else a cosine one. */
static vec3 opaque_direction(const struct render_bsdf *b, vec3 lo, float u0, float u1, float u2)
{
	if (u0 < glossy_share(b, lo.z)) {
		vec3 h = ggx_sample_visible(b->alpha, lo, u1, u2);
		return reflect_about(lo, h);
	}
	float r = sqrtf(u1), sin_phi, cos_phi;
	render_sincos_turns(u2, &sin_phi, &cos_phi);
	return v3(r * cos_phi, r * sin_phi, sqrtf(fmaxf(0.0f, 1.0f - u1)));
}

bool render_bsdf_sample(const struct render_bsdf *b, vec3 n, vec3 wo, float u0, float u1, float u2,
			vec3 *wi, vec3 *weight, float *pdf)
{
	if (!b->glossy) {
		/* Lambertian, cosine-sampled: f cos / pdf is the albedo itself. */
		*weight = b->base;
		return lambert_lane(n.x, n.y, n.z, wo.x, wo.y, wo.z, u1, u2, &wi->x, &wi->y, &wi->z, pdf);
	}
	struct frame3 frame = frame_of(n);
	vec3 lo = to_local(&frame, wo), li;
	if (lo.z <= 1e-6f)
		return false;
	float t = b->transmission;
	if (t > 0.0f && u0 < t) {
		enum boundary_draw d = sample_boundary(b, lo, u0 / t, u1, u2, &li, weight, pdf);
		if (d != BOUNDARY_REFLECTED) {
			*wi = to_world(&frame, li);
			return d == BOUNDARY_WHOLE;
		}
	} else {
		li = opaque_direction(b, lo, t > 0.0f ? (u0 - t) / (1.0f - t) : u0, u1, u2);
	}
	if (li.z <= 0.0f)
		return false;
	vec3 f = eval_local(b, lo, li, pdf);
	if (!(*pdf > 0.0f))
		return false;
	*weight = v3_scale(f, 1.0f / *pdf);
	*wi = to_world(&frame, li);
	return true;
}

/* ---- Sixteen Lambertian samples at once --------------------------------- */

/* lambert_lane over the sixteen lanes, inlined into both builds below
 * (lanes.h): the AVX2 one and the baseline. */
LANES_LOOP uint32_t lambert16(struct render_lambert16 *l)
{
	uint32_t drawn = 0;
	for (int k = 0; k < 16; k++)
		drawn |= (uint32_t)lambert_lane(l->nx[k], l->ny[k], l->nz[k], l->wox[k], l->woy[k], l->woz[k],
						l->u1[k], l->u2[k], &l->wix[k], &l->wiy[k], &l->wiz[k],
						&l->pdf[k])
			 << k;
	return drawn;
}

LANES_WIDE("avx2") static uint32_t lambert16_avx2(struct render_lambert16 *l)
{
	return lambert16(l);
}

uint32_t render_lambert_sample16(struct render_lambert16 *lanes)
{
	return LANES_PICK("avx2", lambert16_avx2, lambert16)(lanes);
}
