/* frame.h: one sampled frame, the output of sample.c and input of render/.
 *
 * A frame is everything that is random about image `index`, drawn once:
 * where the camera stands, how the lights shine, which objects exist, where
 * they are and what colour they have. It is a pure function of (plan, seed,
 * index) -- see sample.h -- and holds no pointers into the renderer, so it
 * can also be printed as the frame's manifest line.
 *
 * Ownership: frame_init() allocates the instance array for the plan's upper
 * bound once; frame_finish() frees it. sample_frame() refills it per frame
 * without allocating. */
#ifndef SDGC_FRAME_H
#define SDGC_FRAME_H

#include <stdbool.h>
#include <stdint.h>

#include "plan.h"
#include "vecmath.h"

/* The camera of one frame: a pinhole looking down its local -Z. */
struct frame_camera {
	vec3 position, look_at, up;
	/* Camera-to-world rotation columns: right (+X), up (+Y), back (+Z). */
	vec3 right, true_up, back;
	float fov_y_deg;
	/* Intrinsics in pixels (the principal point at the image centre
	 * unless the scene moves it); pixel (i, j) has its centre at
	 * (i + 0.5, j + 0.5). */
	float fx, fy, cx, cy;
	int width, height;
	/* OpenCV's lens distortion (k1, k2, p1, p2, k3; camera.h), or with
	 * `fisheye` its fisheye model's k1, k2, k3, k4 and a 0; `distorted`
	 * when the lens bends rays (a fisheye always does), else the camera
	 * is an ideal pinhole. */
	float distortion[5];
	bool distorted, fisheye;
	/* A thin lens (camera.h): the aperture's radius in metres (0: a
	 * pinhole, everything sharp) and the distance, along the optical
	 * axis, of the plane in focus. */
	float aperture_radius, focus_distance;
	/* The shutter (seconds open; 0: an instant) and the camera's motion
	 * meanwhile: a velocity (m/s) and an angular velocity (degrees/s
	 * about the world's axes) turning it about `pivot`, its own centre,
	 * or for a view that follows another that camera's. The pose above
	 * is the one at the shutter's centre (camera.h, camera_at). */
	float shutter;
	vec3 velocity, angular_velocity, pivot;
};

/* The sensor of one frame, as drawn from plan->sensor (src/render/sensor.c
 * says what each value does to the image); `enabled` false: the ideal
 * sensor, which records the linear image as it is. */
struct frame_sensor {
	bool enabled;
	float iso;
	float electrons;  /* per linear 1 at ISO 100 */
	float read_noise; /* electrons */
	float vignetting; /* 0..1 */
	vec3 white_balance;
};

struct frame_sphere_light {
	vec3 position;
	float radius;
	float power;       /* W */
	float temperature; /* K */
	vec3 rgb;          /* linear colour of unit luminance */
	vec3 radiance;     /* emitted radiance, W sr^-1 m^-2 per channel */
};

/* A rectangle light: centre, the half-extent axes (world), the unit
 * normal it emits along, its area. */
struct frame_rect_light {
	vec3 position, half_u, half_v, normal;
	float area;
	float power;       /* W */
	float temperature; /* K */
	vec3 rgb, radiance;
};

struct frame_distant_light {
	vec3 direction;    /* unit, towards the light */
	float cos_max;     /* cosine of the disc's angular radius */
	float solid_angle; /* sr, of the disc */
	float irradiance;  /* W m^-2 */
	float temperature; /* K */
	vec3 rgb, radiance;
};

/* One object present in this frame. Its instance id is its index + 1, so
 * instance id 0 in the mask means "no object". */
struct frame_instance {
	int asset;
	int material;
	uint16_t class_id;
	const char *name;   /* the object's or scatter group's name, from the plan */
	xform to_world;
	vec3 albedo;        /* base colour (multiplies the texture, if any) */
	float roughness, metallic;
	vec3 emission;
	const struct plan_texture *texture; /* the material's, or NULL (a mesh
	                                       file's own is its part's) */
	const struct plan_texture *normal_map;         /* the material's, or NULL */
	const struct plan_texture *metallic_roughness; /* the material's, or NULL */
	bool keeps_clear;   /* placed by a no_overlap scatter group: others avoid it */
	/* Its motion while the shutter is open: m/s, and degrees/s about the
	 * world's axes through its origin; to_world is its pose at the
	 * shutter's centre (camera.h, xform_at). */
	vec3 velocity, angular_velocity;
};

struct frame {
	uint64_t seed;
	int64_t index;
	/* The view this frame is seen from: plan->cameras[view]. Every view
	 * of one index shares everything below but the camera. */
	int view;
	struct frame_camera camera;
	/* Shared by every view, as one camera body's settings are; each view's
	 * noise is its own (sensor.c). */
	struct frame_sensor sensor;
	int jpeg_quality; /* of the rgb output, when it is JPEG */

	int sphere_light_count;
	struct frame_sphere_light sphere_lights[PLAN_MAX_SPHERE_LIGHTS];
	int rect_light_count;
	struct frame_rect_light rect_lights[PLAN_MAX_RECT_LIGHTS];
	int distant_light_count;
	struct frame_distant_light distant_lights[PLAN_MAX_DISTANT_LIGHTS];
	bool has_dome;
	vec3 dome_radiance;
	float dome_scale; /* the sampled scalar radiance */
	float dome_rotation_y; /* degrees */
	const struct plan_texture *dome_image; /* the environment, or NULL */

	int instance_count, instance_capacity;
	struct frame_instance *instances;
	int dropped_placements; /* scatter placements that found no free spot */

	/* Which draw of the index this is (0: the first; sample.h) and, in a
	 * scene with visibility rules, how it stood against them. */
	int draw;
	enum frame_visibility {
		FRAME_UNCHECKED,   /* the scene has no rules */
		FRAME_VISIBLE,     /* every view meets every rule */
		FRAME_NOT_VISIBLE, /* no draw did: this is the last one */
	} visibility;
};

/* A frame no draw of which met the scene's visibility rules, in a scene
 * that skips such frames: it is not rendered, and its manifest line says
 * so and names no files. */
static inline bool frame_skipped(const struct plan *plan, const struct frame *frame)
{
	return frame->visibility == FRAME_NOT_VISIBLE && plan->visibility.skip_unmet;
}

static inline bool frame_vec_moves(vec3 v)
{
	return v.x != 0.0f || v.y != 0.0f || v.z != 0.0f;
}

/* Whether instance fi moves while the shutter is open. */
static inline bool frame_instance_moves(const struct frame_instance *fi)
{
	return frame_vec_moves(fi->velocity) || frame_vec_moves(fi->angular_velocity);
}

/* Whether anything this view sees moves while its shutter is open: only
 * then is the frame rendered over the shutter, its paths spread in time
 * (docs/design.md, decision 23). */
static inline bool frame_moves(const struct frame *frame)
{
	const struct frame_camera *cam = &frame->camera;
	if (!(cam->shutter > 0.0f))
		return false;
	if (frame_vec_moves(cam->velocity) || frame_vec_moves(cam->angular_velocity))
		return true;
	for (int i = 0; i < frame->instance_count; i++)
		if (frame_instance_moves(&frame->instances[i]))
			return true;
	return false;
}

bool frame_init(struct frame *frame, const struct plan *plan);
void frame_finish(struct frame *frame);
/* Copy `src` into `dst`, both set up by frame_init for the same plan:
 * the instances are copied into dst's own array, never shared. */
void frame_copy(struct frame *dst, const struct frame *src);

#endif
