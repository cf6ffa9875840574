/* camera.h: the camera model, shared by every stage that turns pixels
 * into rays or points into pixels.
 *
 * A frame's camera (struct frame_camera) is a pinhole with OpenCV's lens
 * distortion: a point at (X, Y, Z) in OpenCV's camera frame (x right,
 * y down, z forward; sdgc's camera looks down its -back axis, so
 * X = right.d, Y = -up.d, Z = -back.d) has normalised coordinates
 * (x, y) = (X / Z, Y / Z), which the lens moves to
 *     r^2 = x^2 + y^2,  radial = 1 + k1 r^2 + k2 r^4 + k3 r^6,
 *     x' = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),
 *     y' = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y,
 * seen at pixel (cx + fx x', cy + fy y'), with pixel (i, j)'s centre at
 * (i + 0.5, j + 0.5). The renderer traces each pixel's rays back through
 * the lens (camera_ray), so the colour, the masks, depth, normals, boxes
 * and visible fractions all come from the same distorted rays; the
 * manifest gives the coefficients in OpenCV's order and its K, whose
 * principal point is cx - 0.5, cy - 0.5 in OpenCV's pixel-centre
 * convention, so cv2.undistort with them gives the pinhole image.
 * A fisheye camera takes OpenCV's fisheye model instead (cv2.fisheye,
 * equidistant): the ray at angle theta from the axis, towards (X, Y),
 * is seen at
 *     theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
 *     (x', y') = theta_d (X, Y) / sqrt(X^2 + Y^2),
 * with the same K, so cv2.fisheye.undistortImage gives the pinhole image.
 * A camera with an aperture is a thin lens (camera_lens_ray): its colour
 * rays leave the aperture, its ground truth stays the pinhole's. */
#ifndef SDGC_CAMERA_H
#define SDGC_CAMERA_H

#include <stdbool.h>

#include "frame.h"
#include "vecmath.h"

/* OpenCV's distortion of normalised point (x, y), coefficients k = (k1,
 * k2, p1, p2, k3). */
void camera_distort(const float k[5], float x, float y, float *xd, float *yd);

/* The point (x, y) that camera_distort moves to (xd, yd), by Newton's
 * method from (xd, yd). False where it does not converge (beyond the
 * field a strongly distorting lens can map back); *x, *y are then its
 * last estimate. */
bool camera_undistort(const float k[5], float xd, float yd, float *x, float *y);

/* The fisheye ray seen at normalised point (xd, yd): theta from theta_d
 * by Newton's method, as camera_undistort does. */
vec3 camera_fisheye_ray(const struct frame_camera *cam, float xd, float yd);

/* The unit direction, in the world, of the ray through normalised
 * undistorted point (x, y). */
static inline vec3 camera_ray_through(const struct frame_camera *cam, float x, float y)
{
	vec3 d = v3_sub(v3_add(v3_scale(cam->right, x), v3_scale(cam->true_up, -y)), cam->back);
	return v3_norm(d);
}

/* The ray through image point (px, py), in pixels from the top-left
 * corner, traced back through the lens. */
static inline vec3 camera_ray(const struct frame_camera *cam, float px, float py)
{
	float x = (px - cam->cx) / cam->fx, y = (py - cam->cy) / cam->fy;
	if (cam->fisheye)
		return camera_fisheye_ray(cam, x, y);
	if (cam->distorted)
		camera_undistort(cam->distortion, x, y, &x, &y);
	return camera_ray_through(cam, x, y);
}

/* A thin lens's ray through image point (px, py), from the point of the
 * aperture (a disc of radius cam->aperture_radius about the camera's
 * centre, in its image plane) that (u1, u2) pick, uniformly by area:
 * towards where the pinhole's ray meets the plane of focus, at
 * cam->focus_distance along the optical axis, so that plane is sharp and
 * a point at depth d is spread over a disc of radius
 * fx aperture_radius |1/d - 1/focus_distance| pixels. */
void camera_lens_ray(const struct frame_camera *cam, float px, float py, float u1, float u2,
		     vec3 *origin, vec3 *dir);

/* Where world point p is seen: pixel (u, v) and depth along the optical
 * axis (negative behind the camera, where u and v mean nothing). */
void camera_project(const struct frame_camera *cam, vec3 p, float *u, float *v, float *depth);

#endif
