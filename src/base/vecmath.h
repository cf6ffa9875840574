/* vecmath.h: the few vector and matrix operations the pipeline needs.
 *
 * Everything is float, right-handed, Y up, metres (docs/design.md,
 * "Conventions"). A rigid transform is a 3x4 row-major matrix: rows are
 * x, y, z of the image of a point, the last column is the translation.
 * All functions are inline and pure, so the sampler and renderer can use
 * them without allocation. */
#ifndef SDGC_VECMATH_H
#define SDGC_VECMATH_H

#include <math.h>

typedef struct vec3 { float x, y, z; } vec3;

/* Object-to-world transform: p' = M[0..2][0..2] p + M[.][3]. */
typedef struct xform { float m[3][4]; } xform;

static inline vec3 v3(float x, float y, float z) { return (vec3){x, y, z}; }
static inline vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3 v3_mul(vec3 a, vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline vec3 v3_scale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline float v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline float v3_len(vec3 a) { return sqrtf(v3_dot(a, a)); }
static inline vec3 v3_cross(vec3 a, vec3 b)
{
	return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline vec3 v3_norm(vec3 a)
{
	float len = v3_len(a);
	return len > 0.0f ? v3_scale(a, 1.0f / len) : a;
}

static inline xform xform_identity(void)
{
	return (xform){{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
}

/* Rotation by Euler angles in degrees, applied X first, then Y, then Z
 * (R = Rz * Ry * Rx), followed by a translation. */
static inline xform xform_from_euler(vec3 rotation_deg, vec3 translation)
{
	const float to_rad = (float)M_PI / 180.0f;
	float cx = cosf(rotation_deg.x * to_rad), sx = sinf(rotation_deg.x * to_rad);
	float cy = cosf(rotation_deg.y * to_rad), sy = sinf(rotation_deg.y * to_rad);
	float cz = cosf(rotation_deg.z * to_rad), sz = sinf(rotation_deg.z * to_rad);
	xform t = {{
		{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx, translation.x},
		{sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx, translation.y},
		{-sy, cy * sx, cy * cx, translation.z},
	}};
	return t;
}

static inline vec3 xform_point(const xform *t, vec3 p)
{
	return v3(t->m[0][0] * p.x + t->m[0][1] * p.y + t->m[0][2] * p.z + t->m[0][3],
		  t->m[1][0] * p.x + t->m[1][1] * p.y + t->m[1][2] * p.z + t->m[1][3],
		  t->m[2][0] * p.x + t->m[2][1] * p.y + t->m[2][2] * p.z + t->m[2][3]);
}

static inline vec3 xform_vector(const xform *t, vec3 v)
{
	return v3(t->m[0][0] * v.x + t->m[0][1] * v.y + t->m[0][2] * v.z,
		  t->m[1][0] * v.x + t->m[1][1] * v.y + t->m[1][2] * v.z,
		  t->m[2][0] * v.x + t->m[2][1] * v.y + t->m[2][2] * v.z);
}

#endif
