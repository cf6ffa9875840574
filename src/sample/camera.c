/* camera.c: OpenCV's lens distortion, forwards and back (see camera.h).
 *
 * Forwards is the model itself. Back has no closed form: Newton's method
 * on the two equations, from the distorted point, with the model's exact
 * Jacobian, in double precision. Within a lens's useful field it
 * converges to float precision in three to five steps; it stops after
 * twelve, a fixed bound, so a pixel costs the same on every machine and
 * gives the same bits. */
#include "camera.h"

#include <math.h>

void camera_distort(const float k[5], float x, float y, float *xd, float *yd)
{
	float r2 = x * x + y * y;
	float radial = 1.0f + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
	*xd = x * radial + 2.0f * k[2] * x * y + k[3] * (r2 + 2.0f * x * x);
	*yd = y * radial + k[2] * (r2 + 2.0f * y * y) + 2.0f * k[3] * x * y;
}

bool camera_undistort(const float k[5], float xd, float yd, float *x_out, float *y_out)
{
	const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
	double x = xd, y = yd;
	for (int step = 0; step < 12; step++) {
		double r2 = x * x + y * y;
		double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
		double dradial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3); /* d radial / d r^2 */
		double fx = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
		double fy = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
		double a = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
		double b = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y; /* both off-diagonals */
		double d = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
		double det = a * d - b * b;
		if (!(fabs(det) > 1e-12))
			break;
		double dx = (d * fx - b * fy) / det, dy = (a * fy - b * fx) / det;
		x -= dx, y -= dy;
		if (fabs(dx) + fabs(dy) < 1e-9) {
			*x_out = (float)x, *y_out = (float)y;
			return true;
		}
	}
	*x_out = (float)x, *y_out = (float)y;
	return false;
}

/* A point uniform on the unit disc, by Shirley and Chiu's concentric
 * map, which keeps the Sobol points' strata whole. */
static void concentric_disc(float u1, float u2, float *x, float *y)
{
	float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
	if (a == 0.0f && b == 0.0f) {
		*x = *y = 0.0f;
		return;
	}
	float r, phi;
	if (fabsf(a) > fabsf(b))
		r = a, phi = (float)M_PI / 4.0f * (b / a);
	else
		r = b, phi = (float)M_PI / 2.0f - (float)M_PI / 4.0f * (a / b);
	*x = r * cosf(phi), *y = r * sinf(phi);
}

void camera_lens_ray(const struct frame_camera *cam, float px, float py, float u1, float u2,
		     vec3 *origin, vec3 *dir)
{
	vec3 pinhole = camera_ray(cam, px, py);
	vec3 focus = v3_add(cam->position, v3_scale(pinhole, cam->focus_distance / -v3_dot(pinhole, cam->back)));
	float lx, ly;
	concentric_disc(u1, u2, &lx, &ly);
	*origin = v3_add(cam->position, v3_add(v3_scale(cam->right, lx * cam->aperture_radius),
					       v3_scale(cam->true_up, ly * cam->aperture_radius)));
	*dir = v3_norm(v3_sub(focus, *origin));
}

void camera_project(const struct frame_camera *cam, vec3 p, float *u, float *v, float *depth)
{
	vec3 d = v3_sub(p, cam->position);
	*depth = -v3_dot(d, cam->back);
	if (!cam->distorted) {
		*u = cam->cx + cam->fx * v3_dot(d, cam->right) / *depth;
		*v = cam->cy - cam->fy * v3_dot(d, cam->true_up) / *depth;
		return;
	}
	float xd, yd;
	camera_distort(cam->distortion, v3_dot(d, cam->right) / *depth, -v3_dot(d, cam->true_up) / *depth,
		       &xd, &yd);
	*u = cam->cx + cam->fx * xd;
	*v = cam->cy + cam->fy * yd;
}
