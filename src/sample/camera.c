/* camera.c: OpenCV's lens distortion and its fisheye model, forwards and
 * back (see camera.h).
 *
 * Forwards is the model itself. Back has no closed form: Newton's method
 * on the two equations (the fisheye's one, in theta), from the distorted
 * point, with the model's exact derivatives, in double precision. Within a lens's useful field it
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

/* sin and cos of x in [0, pi], in double: quarter turns off, then the
 * Taylor series to x^21 and x^20 on [-pi/4, pi/4], whose first dropped
 * terms are below 1e-22. Our own, not libm's, whose variant can change
 * with the CPU (docs/design.md, decision 10). */
static void sin_cos(double x, double *s, double *c)
{
	const double quarter = M_PI / 2.0;
	int q = (int)(x / quarter + 0.5);
	double r = x - (double)q * quarter, r2 = r * r;
	double sr = r, cr = 1.0, ts = r, tc = 1.0;
	for (int k = 1; k <= 10; k++) {
		ts *= -r2 / (double)((2 * k) * (2 * k + 1));
		tc *= -r2 / (double)((2 * k - 1) * (2 * k));
		sr += ts, cr += tc;
	}
	double s1 = (q & 1) ? cr : sr, c1 = (q & 1) ? -sr : cr;
	*s = (q & 2) ? -s1 : s1;
	*c = (q & 2) ? -c1 : c1;
}

/* The angle between the +z axis and (rho, z), rho >= 0, in [0, pi]: four
 * halvings, tan(a / 2) = rho / (r + z) = (r - z) / rho and then
 * tan(a / 2) = t / (1 + sqrt(1 + t^2)), take it below pi / 16, where
 * atan's series to t^23 is exact to 1e-18. Our own, as sin_cos is. */
static double angle_from_axis(double rho, double z)
{
	double r = sqrt(rho * rho + z * z);
	if (rho == 0.0)
		return z >= 0.0 ? 0.0 : M_PI;
	double t = z >= 0.0 ? rho / (r + z) : (r - z) / rho;
	for (int halving = 0; halving < 3; halving++)
		t = t / (1.0 + sqrt(1.0 + t * t));
	double t2 = t * t, sum = 0.0, power = t;
	for (int k = 0; k < 12; k++, power *= -t2)
		sum += power / (double)(2 * k + 1);
	return 16.0 * sum;
}

/* theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8) */
static double fisheye_theta_d(const float k[4], double theta)
{
	double t2 = theta * theta;
	return theta * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

vec3 camera_fisheye_ray(const struct frame_camera *cam, float xd, float yd)
{
	const float *k = cam->distortion;
	double theta_d = sqrt((double)xd * xd + (double)yd * yd), theta = theta_d;
	if (theta_d == 0.0)
		return v3_scale(cam->back, -1.0f);
	for (int step = 0; step < 12; step++) {
		double t2 = theta * theta;
		double slope = 1.0 + t2 * (3.0 * k[0] + t2 * (5.0 * k[1] + t2 * (7.0 * k[2] + t2 * 9.0 * k[3])));
		if (!(slope > 1e-12))
			break; /* past the lens's widest ray: keep the last estimate */
		double delta = (fisheye_theta_d(k, theta) - theta_d) / slope;
		theta = fmin(fmax(theta - delta, 0.0), M_PI);
		if (fabs(delta) < 1e-12)
			break;
	}
	double s, c;
	sin_cos(theta, &s, &c);
	float across = (float)(s / theta_d);
	vec3 d = v3_sub(v3_add(v3_scale(cam->right, across * xd), v3_scale(cam->true_up, -across * yd)),
			v3_scale(cam->back, (float)c));
	return v3_norm(d);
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
	float along = -v3_dot(pinhole, cam->back);
	if (!(along > 1e-6f)) { /* a fisheye's ray at 90 degrees or more meets no plane of focus */
		*origin = cam->position, *dir = pinhole;
		return;
	}
	vec3 focus = v3_add(cam->position, v3_scale(pinhole, cam->focus_distance / along));
	float lx, ly;
	concentric_disc(u1, u2, &lx, &ly);
	*origin = v3_add(cam->position, v3_add(v3_scale(cam->right, lx * cam->aperture_radius),
					       v3_scale(cam->true_up, ly * cam->aperture_radius)));
	*dir = v3_norm(v3_sub(focus, *origin));
}

/* Where the fisheye sees OpenCV camera-frame point (x, y, z): at its
 * angle from the axis, even behind the camera. */
static void fisheye_project(const float k[4], float x, float y, float z, float *xd, float *yd)
{
	double rho = sqrt((double)x * x + (double)y * y);
	if (rho == 0.0) {
		*xd = *yd = 0.0f;
		return;
	}
	double scale = fisheye_theta_d(k, angle_from_axis(rho, z)) / rho;
	*xd = (float)(scale * x), *yd = (float)(scale * y);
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
	if (cam->fisheye)
		fisheye_project(cam->distortion, v3_dot(d, cam->right), -v3_dot(d, cam->true_up), *depth, &xd, &yd);
	else
		camera_distort(cam->distortion, v3_dot(d, cam->right) / *depth, -v3_dot(d, cam->true_up) / *depth,
			       &xd, &yd);
	*u = cam->cx + cam->fx * xd;
	*v = cam->cy + cam->fy * yd;
}
