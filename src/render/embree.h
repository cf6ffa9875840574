/* embree.h: the renderer's view of Embree -- the only interface through
 * which sdgc builds acceleration structures and traces rays.
 *
 * Two levels (docs/design.md, decision 2):
 *   - one bottom-level scene per asset, built and committed once per run;
 *   - one top-level scene of instances, re-committed per frame with the new
 *     transforms (RTC_SCENE_FLAG_DYNAMIC, RTC_BUILD_QUALITY_LOW: a few dozen
 *     instances rebuild in tens of microseconds).
 * Both levels exist twice, as two trees over the same geometry (enum
 * embree_tree): an exact one for the labels, a fast one for the light
 * (docs/design.md, decision 8). Only the fast one moves over the
 * shutter: the labels are the instant at its centre (decision 23).
 * Every Embree call of the project is in embree.c, so the 3-to-4 API
 * differences (RTCIntersectContext vs RTCIntersectArguments) stay there. */
#ifndef SDGC_RENDER_EMBREE_H
#define SDGC_RENDER_EMBREE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "frame.h"
#include "plan.h"
#include "vecmath.h"

struct embree_scene;

/* Which of the two trees a query runs in.
 *   - EMBREE_EXACT is watertight (RTC_SCENE_FLAG_ROBUST): no ray slips
 *     through the edge two triangles share. The ground truth and the
 *     visible fractions use it, so masks have no pinholes.
 *   - EMBREE_FAST uses Embree's faster traversal and triangle tests. The
 *     colour's rays (camera, bounce, shadow) use it: office's closest-hit
 *     queries take a third less time there. Its slips through an edge are
 *     rare: office's masks rendered in it (6 frames at 512x512) differ in
 *     one pixel in 1.5 million, and in a colour path such a slip is one
 *     sample of 25, deep in the noise. (To measure either again, make
 *     tree_for in rays.c return one tree for every kind of ray.)
 * The trees share their geometry's vertex buffers; only the BVHs are
 * built twice. */
enum embree_tree { EMBREE_EXACT, EMBREE_FAST, EMBREE_TREES };

/* The result of a closest-hit query. `instance` is the frame's instance
 * index (its id minus one); `normal` is the unit geometric normal in world
 * space, not yet flipped towards the ray. */
struct embree_hit {
	bool hit;
	float t;
	int instance;
	vec3 normal;
	/* Where on the asset: its part (the bottom-level geometry id, which is
	 * the part's index), the triangle, Embree's barycentrics (p = (1-u-v)
	 * p0 + u p1 + v p2) and the geometric normal in the asset's frame. */
	int part, prim;
	float u, v;
	vec3 local_normal;
	float time; /* the ray's, in the shutter (0..1; 0.5 the centre, and
	               every hit in the exact tree, which stands still there) */
};

/* Build the device and every asset's bottom-level scene. `threads` is the
 * same -j that OpenMP uses. Returns NULL with a message on failure. */
struct embree_scene *embree_scene_create(const struct plan *plan, int instance_capacity,
					 int threads, char *err, size_t err_size);
void embree_scene_destroy(struct embree_scene *scene);

/* Re-commit the top-level scene with this frame's instances: those that
 * move while the frame's shutter is open as two poses, at the shutter's
 * opening and closing, between which Embree places each ray's (its
 * time), turning by the shortest way (docs/design.md, decision 23). */
bool embree_scene_update(struct embree_scene *scene, const struct frame *frame,
			 char *err, size_t err_size);

/* Closest hit along origin + t*dir, t in [0, t_max], at shutter time
 * `time`. */
struct embree_hit embree_intersect(const struct embree_scene *scene, enum embree_tree tree,
				   vec3 origin, vec3 dir, float t_max, float time);

/* Up to 16 rays traced together as one Embree packet, its widest: lane i
 * is in use when bit i of `active` is set. `coherent` tells Embree the
 * rays are neighbours (camera rays), which lets it traverse them as a
 * group; paths' bounces and shadow rays are not. The lanes are kept as
 * Embree keeps them, a structure of arrays, so handing a packet over is
 * a straight copy; embree_packet_set fills one. */
struct embree_packet {
	uint32_t active;
	bool coherent;
	bool timed; /* `time` holds each lane's; else every lane is at 0.5 */
	float org_x[16], org_y[16], org_z[16];
	float dir_x[16], dir_y[16], dir_z[16];
	float t_max[16];
	float time[16]; /* in the shutter, 0..1 */
};

/* A packet to fill, lanes `active` (embree_packet_set each of them),
 * every one at the shutter's centre unless embree_packet_set_time says.
 * The lanes not in use are left as they are, not zeroed: Embree never
 * sees them (embree.c gives them a harmless ray of its own), and zeroing
 * a packet's bytes for every one of a wave's packets would add about
 * 2% to office's time (sdgc-bench, with a memset added here). */
static inline void embree_packet_start(struct embree_packet *packet, uint32_t active, bool coherent)
{
	packet->active = active;
	packet->coherent = coherent;
	packet->timed = false;
}

static inline void embree_packet_set(struct embree_packet *packet, int lane, vec3 origin, vec3 dir,
				     float t_max)
{
	packet->org_x[lane] = origin.x, packet->org_y[lane] = origin.y, packet->org_z[lane] = origin.z;
	packet->dir_x[lane] = dir.x, packet->dir_y[lane] = dir.y, packet->dir_z[lane] = dir.z;
	packet->t_max[lane] = t_max;
}

/* Lane `lane`'s time in the shutter (a moving frame's paths' own). */
static inline void embree_packet_set_time(struct embree_packet *packet, int lane, float time)
{
	packet->timed = true;
	packet->time[lane] = time;
}

static inline float embree_packet_time(const struct embree_packet *packet, int lane)
{
	return packet->timed ? packet->time[lane] : 0.5f;
}

static inline vec3 embree_packet_origin(const struct embree_packet *packet, int lane)
{
	return v3(packet->org_x[lane], packet->org_y[lane], packet->org_z[lane]);
}

static inline vec3 embree_packet_dir(const struct embree_packet *packet, int lane)
{
	return v3(packet->dir_x[lane], packet->dir_y[lane], packet->dir_z[lane]);
}

/* Closest hits of a packet's active lanes (the others' hits are left
 * alone). */
void embree_intersect_packet(const struct embree_scene *scene, enum embree_tree tree,
			     const struct embree_packet *packet, struct embree_hit hits[16]);

/* The active lanes with something in the way, as a mask. */
uint32_t embree_occluded_packet(const struct embree_scene *scene, enum embree_tree tree,
				const struct embree_packet *packet);

/* Is anything in the way of origin + t*dir for t in [0, t_max], at
 * shutter time `time`? */
bool embree_occluded(const struct embree_scene *scene, enum embree_tree tree, vec3 origin, vec3 dir,
		     float t_max, float time);

/* How many of count <= 16 rays from one origin instance `instance` alone
 * blocks (in the exact tree), traced as one packet: the visible-fraction pass asks this of
 * every pixel-centre ray its projected box covers. */
int embree_occluded16_solo(const struct embree_scene *scene, int instance, vec3 origin,
			   const vec3 *dirs, int count);

/* The triangles of part `part` of asset `asset`, in the asset's frame,
 * exactly as Embree traces them: 3 floats per vertex, 3 indices per
 * triangle. False for a part Embree keeps analytic (a sphere). The
 * renderer samples glowing surfaces from these (emitters.c), so a light
 * sample lands on the very triangles a bounce can hit. */
bool embree_part_triangles(const struct embree_scene *scene, const struct plan *plan, int asset,
			   int part, const float **vertices, const unsigned **indices,
			   int *triangle_count);

/* A normal of instance `instance`'s asset, in world space, unit length,
 * as the instance stands at the shutter's centre. */
vec3 embree_normal_to_world(const struct embree_scene *scene, int instance, vec3 n);

/* World point p in the frame of the asset of instance `instance`, as it
 * stands at the shutter's centre. */
vec3 embree_to_local(const struct embree_scene *scene, int instance, vec3 p);

/* The same two at shutter time `time`, where a moving instance stands
 * then (Embree's interpolation of its poses; at 0.5 the drawn pose
 * itself): for what a ray at that time hits (embree_hit.time). */
vec3 embree_normal_to_world_at(const struct embree_scene *scene, int instance, float time, vec3 n);
vec3 embree_to_local_at(const struct embree_scene *scene, int instance, float time, vec3 p);

#endif
