/* bsdf.h: how a surface reflects light -- Lambertian diffuse plus an
 * optional GGX microfacet glossy lobe (roughness, metallic) -- and how
 * glass over it transmits it (transmission, ior, thin_walled; below).
 *
 * The one idea: the surface is a convex mix of two lobes that each
 * reflect at most all the light that arrives, so the whole reflects at
 * most all of it, for every roughness and angle (test_render_light checks
 * it by integration). The mix weight is the Fresnel reflectance at the
 * viewing angle,
 *     s = metallic + (1 - metallic) * F_schlick(0.04, cos_o),
 * and
 *     f = (1 - s) * base / pi  +  s * c_spec * D G2 / (4 cos_o cos_i)
 * with D the GGX (Trowbridge-Reitz) distribution of alpha = roughness^2,
 * G2 Smith's height-correlated masking-shadowing and c_spec <= 1 the
 * lobe's colour: for the dielectric part white, for the metal part the
 * Schlick Fresnel of the base colour at the microfacet, F(base, h . wo),
 * with h the half vector (grazing rims of a gold sphere stay gold where
 * its microfacets face the eye). The mix weight uses the view angle, not
 * h, and that is what makes the bound exact: each lobe is a convex
 * combination's term whose weight does not depend on wi. The price is
 * that f is not symmetric in (wo, wi), which a path traced from the
 * camera never needs. This is the "plastic" model (a diffuse base under
 * a clear coat whose reflectance takes its share first), not the
 * Principled BSDF's, which mixes by metallic alone: at the same
 * roughness and colour a dielectric here is a little darker at grazing
 * angles, by the coat's 4% to 100% Fresnel (sdgc-scene(5) says so).
 *
 * Sampling picks the glossy lobe with probability s and then a visible
 * normal (Heitz, "Sampling the GGX Distribution of Visible Normals", JCGT
 * 7(4), 2018), or the diffuse lobe with 1 - s and a cosine direction; the
 * pdf returned is that of the mixture, as multiple importance sampling
 * needs. Directions are unit world vectors; n faces wo.
 *
 * A material that transmits is, with weight `transmission`, a dielectric
 * boundary (glass, water, a screen's cover) mixed over that opaque
 * surface. Its Fresnel reflectance is the exact one of unpolarised light
 * at an index ratio eta (the far side's index over the near side's), and
 * the rest goes through, tinted by the base colour:
 *   - smooth (roughness 0): a mirror direction and a refracted one (Snell),
 *     chosen by their Fresnel shares, both delta directions;
 *   - rough: GGX microfacets (Walter et al., "Microfacet Models for
 *     Refraction through Rough Surfaces", EGSR 2007), each reflecting
 *     or refracting by its own Fresnel share, drawn from the visible
 *     normals as the coat is;
 *   - thin-walled: a sheet too thin to displace what is seen through it,
 *     whose two boundaries and the light between them reflect
 *     2R / (1 + R) as a mirror and transmit the rest straight on.
 * Refraction scales radiance by 1 / eta^2, as light crowds into the
 * denser side, so a slab's two boundaries cancel. A transmitted or delta
 * direction comes with pdf -1: no light sample can draw it (they draw
 * only above the surface, and a delta direction has no density), so what
 * it finds counts whole, as a camera ray's does, and shadow rays stop at
 * glass (docs/design.md, decision 24). Beyond the critical angle all the
 * light reflects (total internal reflection). */
#ifndef SDGC_RENDER_BSDF_H
#define SDGC_RENDER_BSDF_H

#include <stdbool.h>
#include <stdint.h>

#include "vecmath.h"

struct render_bsdf {
	vec3 base;          /* diffuse albedo, the metal's colour, the glass's tint */
	float alpha;        /* GGX roughness: roughness^2, >= 1e-3                  */
	float metallic;     /* 0 dielectric .. 1 metal                              */
	float transmission; /* 0 opaque .. 1 all the dielectric boundary            */
	float eta;          /* the boundary's far index over its near one           */
	bool glossy;        /* false: Lambertian only (no coat, no transmission)    */
	bool coat;          /* the opaque part has the GGX lobe                     */
	bool smooth;        /* the boundary is flat: delta directions               */
	bool thin;          /* thin-walled: straight through, both faces at once    */
};

/* A BSDF from a material's drawn values (opaque; coat: the GGX lobe). */
struct render_bsdf render_bsdf_make(vec3 base, float roughness, float metallic, bool coat);

/* Make b transmit: a share `transmission` (0 .. 1] of a dielectric
 * boundary of index ratio eta, smooth where roughness is 0, thin-walled
 * if `thin` (see above). */
void render_bsdf_transmit(struct render_bsdf *b, float transmission, float eta, float roughness,
			  bool thin);

/* The exact Fresnel reflectance of unpolarised light meeting a boundary
 * at cos_i (> 0) from its near side, eta the far index over the near
 * one; *cos_t the refracted direction's cosine. 1 beyond the critical
 * angle, with *cos_t 0. */
float render_fresnel_dielectric(float cos_i, float eta, float *cos_t);

/* f(wo, wi) * cos(n, wi), and in *pdf the solid-angle pdf with which
 * render_bsdf_sample would have chosen wi. Zero below the surface. */
vec3 render_bsdf_eval(const struct render_bsdf *b, vec3 n, vec3 wo, vec3 wi, float *pdf);

/* render_bsdf_eval of a Lambertian BSDF (not glossy) of albedo `base`,
 * with no branch (a test picks a value), so that sixteen lanes of it
 * vectorise; render_bsdf_eval calls it for such a BSDF, so the lanes
 * give its bits. */
static inline __attribute__((always_inline)) vec3 render_lambert_eval(vec3 base, vec3 n, vec3 wo,
								      vec3 wi, float *pdf)
{
	/* Only the cosines matter, so no basis is built. */
	float cos_i = v3_dot(wi, n), density = cos_i * (float)(1.0 / M_PI);
	int reflects = !(v3_dot(wo, n) <= 1e-6f) & !(cos_i <= 0.0f);
	/* Zero by a product, not a choice of vectors, so that the compiler
	 * keeps one lane test, not one per colour. An albedo is finite and
	 * not negative, so the product is the zero a choice would give. */
	*pdf = reflects ? density : 0.0f;
	return v3_scale(base, *pdf);
}

/* Draw wi from three uniform numbers. *weight = f cos / pdf; *pdf -1
 * for a direction no light sample can draw (transmitted, or delta).
 * False when the sample carries no light (it fell below the surface). */
bool render_bsdf_sample(const struct render_bsdf *b, vec3 n, vec3 wo, float u0, float u1, float u2,
			vec3 *wi, vec3 *weight, float *pdf);

/* render_bsdf_sample's Lambertian lobe for sixteen lanes at once, each
 * input and output an array over the lanes. A wave's bounces are mostly
 * diffuse, and a bounce's direction is one long chain of dependent
 * arithmetic (basis, azimuth, square roots); sixteen chains side by side
 * overlap, in loops the compiler turns into vector instructions (AVX2
 * where the CPU has it). Each lane does the very arithmetic of
 * render_bsdf_sample in the same order, so it gives the same bits
 * (test_render_light checks). */
struct render_lambert16 {
	float nx[16], ny[16], nz[16];    /* in: unit normals, facing wo      */
	float wox[16], woy[16], woz[16]; /* in: unit, towards the eye        */
	float u1[16], u2[16];            /* in: the direction's two numbers  */
	float wix[16], wiy[16], wiz[16]; /* out: the directions drawn        */
	float pdf[16];                   /* out: their pdfs                  */
};

/* The lanes (a bit each) that drew a direction; the others fell below
 * the surface, where render_bsdf_sample returns false. */
uint32_t render_lambert_sample16(struct render_lambert16 *lanes);

/* sin and cos of 2 pi u, for the azimuths of sampled directions: a
 * quarter-turn reduction and two short polynomials, within 1e-7 of the
 * exact values (test_render_light) and cheaper than libm's sincosf. They are our own code,
 * so the numbers are the same on every machine whichever libm variant it
 * picks (a shard on another CPU must give the same bytes: docs/design.md,
 * decision 10). */
static inline void render_sincos_turns(float u, float *s, float *c)
{
	/* u = (q + f) / 4 with q the nearest quarter turn (u >= 0, so the
	 * conversion rounds down) and |f| <= 1/2; 4u - q is exact in float. */
	const float pi = 3.14159265358979323846f;
	int q = (int)(4.0f * u + 0.5f);
	float x = (4.0f * u - (float)q) * (0.5f * pi), x2 = x * x;
	/* sin and cos of x in [-pi/4, pi/4]: their Taylor series to x^9 and
	 * x^8, whose first dropped terms are below 2e-9 and 3e-8 there. Every
	 * coefficient is a constant to multiply by: written as x2 / 362880, a
	 * division by a constant stays a division (it rounds differently), and
	 * two of them at the head of the chain would be most of its cost. */
	float sx = x * (1.0f + x2 * (-1.0f / 6 + x2 * (1.0f / 120 + x2 * (-1.0f / 5040 + x2 * (1.0f / 362880)))));
	float cx = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24 + x2 * (-1.0f / 720 + x2 * (1.0f / 40320))));
	/* Turn by q quarter turns; no branches, so loops over lanes vectorise. */
	float s1 = (q & 1) ? cx : sx, c1 = (q & 1) ? -sx : cx;
	*s = (q & 2) ? -s1 : s1;
	*c = (q & 2) ? -c1 : c1;
}

/* An orthonormal basis (t, b) around unit n, branch-free (Duff et al.,
 * "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017). */
void render_basis(vec3 n, vec3 *t, vec3 *b);

#endif
