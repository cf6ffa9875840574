/* sample.c: draw one frame from the plan (see sample.h).
 *
 * In the order a frame is built: the camera, the lights, the static
 * objects, then the scatter groups. Every value comes from sample_dist()
 * or from a scatter group's own stream, keyed by (seed, index, stream), so
 * no draw depends on how many values were drawn before it.
 *
 * Scatter placement is rejection sampling: a placement draws an asset, a
 * point on the rectangle and a rotation; if its footprint overlaps one
 * already placed it is redrawn (a new try, with its own random numbers), and
 * after `max_tries` failures it is dropped and counted. */
#include "sample.h"

#include <math.h>

#include "render/render.h"
#include "rng.h"

int sample_pick(const float *cumulative, int count, float u)
{
	int lo = 0, hi = count - 1;
	while (lo < hi) { /* the first entry whose running sum is above u */
		int mid = (lo + hi) / 2;
		if (cumulative[mid] > u)
			hi = mid;
		else
			lo = mid + 1;
	}
	return lo;
}

/* A standard normal from two uniforms (Box and Muller, 1958): exact, and
 * one pair per component keeps every component its own counter. */
static float standard_normal(uint64_t key, uint32_t c)
{
	float u1 = 1.0f - rng_float(key, 2 * c), u2 = rng_float(key, 2 * c + 1);
	return sqrtf(-2.0f * logf(u1)) * cosf(2.0f * (float)M_PI * u2);
}

static float component(vec3 v, int c)
{
	return c == 0 ? v.x : c == 1 ? v.y : v.z;
}

static float clampf(float v, float lo, float hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* One component c of a draw; `key` is the draw's own key. */
static float draw_component(const struct plan_dist *dist, uint64_t key, int c)
{
	const float lo = component(dist->lo, c), hi = component(dist->hi, c);
	float u = rng_float(key, (uint32_t)c);
	switch (dist->kind) {
	case PLAN_DIST_UNIFORM: return lo + (hi - lo) * u;
	case PLAN_DIST_UNIFORM_INT: { /* lo..hi, both included */
		float v = floorf(lo + u * (hi - lo + 1.0f));
		return v > hi ? hi : v;
	}
	case PLAN_DIST_NORMAL:
		return clampf(lo + hi * standard_normal(key, (uint32_t)c), component(dist->clamp_lo, c),
			      component(dist->clamp_hi, c));
	case PLAN_DIST_LOG_UNIFORM: return expf(logf(lo) + (logf(hi) - logf(lo)) * u);
	default: return lo;
	}
}

vec3 sample_dist(const struct plan_dist *dist, uint64_t seed, int64_t index, uint64_t sub)
{
	if (dist->kind == PLAN_DIST_CONST)
		return dist->lo;
	uint64_t key = rng_subkey(rng_key(seed, (uint64_t)index, dist->stream), sub);
	if (dist->kind == PLAN_DIST_CHOICE) /* a whole value, all components together */
		return dist->choices[sample_pick(dist->cumulative, dist->choice_count, rng_float(key, 0))];
	vec3 out = dist->lo;
	out.x = draw_component(dist, key, 0);
	if (dist->dim == 3)
		out.y = draw_component(dist, key, 1), out.z = draw_component(dist, key, 2);
	return out;
}

/* ---- Camera ------------------------------------------------------------- */

/* Where an orbit puts the camera: `distance` from the target, at
 * `azimuth` about +Y (0 on +Z) and `elevation` above the XZ plane. */
static vec3 orbit_position(const struct plan_camera *pc, vec3 target, uint64_t seed, int64_t index)
{
	const float rad = (float)M_PI / 180.0f;
	float az = sample_dist(&pc->azimuth, seed, index, 0).x * rad;
	float el = sample_dist(&pc->elevation, seed, index, 0).x * rad;
	float d = sample_dist(&pc->distance, seed, index, 0).x;
	return v3_add(target, v3_scale(v3(cosf(el) * sinf(az), sinf(el), cosf(el) * cosf(az)), d));
}

/* Turn the image by `roll` degrees about the view axis. */
static void roll_camera(struct frame_camera *cam, float degrees)
{
	float a = degrees * (float)M_PI / 180.0f, c = cosf(a), s = sinf(a);
	vec3 right = v3_add(v3_scale(cam->right, c), v3_scale(cam->true_up, s));
	vec3 up = v3_sub(v3_scale(cam->true_up, c), v3_scale(cam->right, s));
	cam->right = right, cam->true_up = up;
}

static void sample_camera(const struct plan *plan, uint64_t seed, int64_t index,
			  struct frame_camera *cam)
{
	const struct plan_camera *pc = &plan->camera;
	if (pc->orbit) {
		vec3 target = sample_dist(&pc->target, seed, index, 0);
		cam->position = orbit_position(pc, target, seed, index);
		cam->look_at = pc->look_at_set ? sample_dist(&pc->look_at, seed, index, 0) : target;
	} else {
		cam->position = sample_dist(&pc->position, seed, index, 0);
		cam->look_at = sample_dist(&pc->look_at, seed, index, 0);
	}
	cam->up = pc->up;
	cam->fov_y_deg = pc->fov_y_deg;
	if (pc->use_focal) /* a pinhole's fov: 2 atan(sensor / 2f) */
		cam->fov_y_deg = 2.0f * atanf(0.5f * pc->sensor_mm / sample_dist(&pc->focal_mm, seed, index, 0).x) *
				 180.0f / (float)M_PI;
	cam->back = v3_norm(v3_sub(cam->position, cam->look_at));
	cam->right = v3_cross(cam->up, cam->back);
	if (v3_len(cam->right) < 1e-6f) /* looking straight along `up` */
		cam->right = v3(1, 0, 0);
	cam->right = v3_norm(cam->right);
	cam->true_up = v3_cross(cam->back, cam->right);
	if (pc->roll.kind != PLAN_DIST_CONST || pc->roll.lo.x != 0)
		roll_camera(cam, sample_dist(&pc->roll, seed, index, 0).x);
	cam->width = plan->render.width;
	cam->height = plan->render.height;
	float half_fov = 0.5f * cam->fov_y_deg * (float)M_PI / 180.0f;
	cam->fy = 0.5f * (float)cam->height / tanf(half_fov);
	cam->fx = cam->fy; /* square pixels */
	cam->cx = 0.5f * (float)cam->width;
	cam->cy = 0.5f * (float)cam->height;
}

/* ---- Lights ------------------------------------------------------------- */

static void sample_lights(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame)
{
	frame->sphere_light_count = plan->sphere_light_count;
	for (int l = 0; l < plan->sphere_light_count; l++) {
		const struct plan_sphere_light *pl = &plan->sphere_lights[l];
		struct frame_sphere_light *fl = &frame->sphere_lights[l];
		fl->position = sample_dist(&pl->position, seed, index, 0);
		fl->radius = pl->radius;
		fl->power = sample_dist(&pl->power, seed, index, 0).x;
		fl->temperature = sample_dist(&pl->temperature, seed, index, 0).x;
		fl->rgb = render_blackbody_rgb(fl->temperature);
		/* A sphere whose surface emits radiance L uniformly has flux
		 * Phi = L * pi * 4 pi r^2, so L = Phi / (4 pi^2 r^2). */
		float r = fl->radius;
		float radiance = fl->power / (4.0f * (float)M_PI * (float)M_PI * r * r);
		fl->radiance = v3_scale(fl->rgb, radiance);
	}
	frame->has_dome = plan->has_dome;
	if (plan->has_dome) {
		frame->dome_scale = sample_dist(&plan->dome.radiance, seed, index, 0).x;
		frame->dome_radiance = v3_scale(plan->dome.color, frame->dome_scale);
	}
}

/* ---- Objects ------------------------------------------------------------ */

static bool present(float probability, uint64_t seed, int64_t index, uint64_t stream)
{
	if (probability >= 1.0f)
		return true;
	return rng_float(rng_key(seed, (uint64_t)index, stream), 0) < probability;
}

static struct frame_instance *add_instance(struct frame *frame, int asset, int material,
					   uint16_t class_id, const char *name)
{
	if (frame->instance_count >= frame->instance_capacity)
		return NULL;
	struct frame_instance *fi = &frame->instances[frame->instance_count++];
	*fi = (struct frame_instance){.asset = asset, .material = material, .class_id = class_id,
				      .name = name, .to_world = xform_identity()};
	return fi;
}

static void sample_objects(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame)
{
	for (int o = 0; o < plan->object_count; o++) {
		const struct plan_object *po = &plan->objects[o];
		if (!present(po->probability, seed, index, po->presence_stream))
			continue;
		int asset = po->asset;
		if (po->asset_choice_count > 0)
			asset = po->asset_choices[sample_pick(po->asset_cumulative, po->asset_choice_count,
				rng_float(rng_key(seed, (uint64_t)index, po->asset_stream), 0))];
		struct frame_instance *fi = add_instance(frame, asset, po->material, po->class_id, po->name);
		if (!fi)
			return;
		vec3 position = sample_dist(&po->position, seed, index, 0);
		vec3 rotation = sample_dist(&po->rotation, seed, index, 0);
		fi->to_world = xform_from_euler(rotation, position);
		/* Each object draws its own colour, even when it shares a material. */
		fi->albedo = sample_dist(&plan->materials[po->material].diffuse, seed, index,
					 rng_stream_of(po->name));
	}
}

/* ---- Scatter groups ----------------------------------------------------- */

/* The footprint of a placed instance: its asset's bounds projected on the
 * floor plane, a rectangle with centre c, half sizes h, and unit axes. */
struct footprint {
	float cx, cz, hx, hz;
	float ax, az; /* the asset's +X axis in world XZ; +Z is (-az, ax) rotated */
	float bx, bz; /* the asset's +Z axis in world XZ */
};

static struct footprint footprint_of(const struct plan_asset *asset, const xform *t)
{
	vec3 centre = v3_scale(v3_add(asset->bounds_min, asset->bounds_max), 0.5f);
	vec3 c = xform_point(t, centre);
	return (struct footprint){
		.cx = c.x, .cz = c.z,
		.hx = 0.5f * (asset->bounds_max.x - asset->bounds_min.x),
		.hz = 0.5f * (asset->bounds_max.z - asset->bounds_min.z),
		.ax = t->m[0][0], .az = t->m[2][0],
		.bx = t->m[0][2], .bz = t->m[2][2],
	};
}

/* Half the extent of footprint f along unit axis (ux, uz). */
static float extent_along(const struct footprint *f, float ux, float uz)
{
	return f->hx * fabsf(f->ax * ux + f->az * uz) + f->hz * fabsf(f->bx * ux + f->bz * uz);
}

/* Separating-axis test of two rectangles: they overlap unless one of the
 * four edge directions separates them. Touching is not overlapping. */
static bool footprints_overlap(const struct footprint *a, const struct footprint *b)
{
	const float axes[4][2] = {{a->ax, a->az}, {a->bx, a->bz}, {b->ax, b->az}, {b->bx, b->bz}};
	float dx = b->cx - a->cx, dz = b->cz - a->cz;
	for (int i = 0; i < 4; i++) {
		float ux = axes[i][0], uz = axes[i][1];
		float distance = fabsf(dx * ux + dz * uz);
		if (distance >= extent_along(a, ux, uz) + extent_along(b, ux, uz))
			return false;
	}
	return true;
}

static bool overlaps_placed(const struct plan *plan, const struct frame *frame,
			    const struct footprint *candidate)
{
	for (int i = 0; i < frame->instance_count; i++) {
		const struct frame_instance *other = &frame->instances[i];
		if (!other->keeps_clear)
			continue;
		struct footprint f = footprint_of(&plan->assets[other->asset], &other->to_world);
		if (footprints_overlap(candidate, &f))
			return true;
	}
	return false;
}

/* One try at placing: asset, point, rotation, all from the try's key. */
static void draw_placement(const struct plan_scatter *g, const struct plan *plan, uint64_t seed,
			   int64_t index, uint64_t try_key, uint64_t try_sub, int *asset, xform *t)
{
	int choice = (int)(rng_float(try_key, 0) * (float)g->asset_count);
	if (g->asset_cumulative)
		choice = sample_pick(g->asset_cumulative, g->asset_count, rng_float(try_key, 0));
	*asset = g->assets[choice < g->asset_count ? choice : g->asset_count - 1];
	float x = g->x0 + (g->x1 - g->x0) * rng_float(try_key, 1);
	float z = g->z0 + (g->z1 - g->z0) * rng_float(try_key, 2);
	float angle = sample_dist(&g->rotation_y, seed, index, try_sub).x;
	/* The asset's footprint centre goes to (x, z), its lowest point to y. */
	const struct plan_asset *a = &plan->assets[*asset];
	xform rot = xform_from_euler(v3(0, angle, 0), v3(0, 0, 0));
	vec3 anchor = xform_vector(&rot, v3(0.5f * (a->bounds_min.x + a->bounds_max.x), a->bounds_min.y,
					    0.5f * (a->bounds_min.z + a->bounds_max.z)));
	*t = xform_from_euler(v3(0, angle, 0), v3(x - anchor.x, g->y - anchor.y, z - anchor.z));
}

static void sample_scatter(const struct plan *plan, const struct plan_scatter *g, uint64_t seed,
			   int64_t index, struct frame *frame)
{
	uint64_t group_key = rng_key(seed, (uint64_t)index, g->stream);
	if (g->probability < 1.0f && !(rng_float(group_key, 0) < g->probability))
		return;
	int count = (int)sample_dist(&g->count, seed, index, 0).x;
	for (int i = 0; i < count; i++) {
		uint64_t placement_key = rng_subkey(group_key, (uint64_t)i + 1);
		int tries = g->no_overlap ? (g->max_tries > 0 ? g->max_tries : 1) : 1;
		bool placed = false;
		for (int t = 0; t < tries && !placed; t++) {
			uint64_t try_sub = ((uint64_t)(i + 1) << 32) | (uint64_t)t;
			int asset;
			xform to_world;
			draw_placement(g, plan, seed, index, rng_subkey(placement_key, (uint64_t)t), try_sub,
				       &asset, &to_world);
			if (g->no_overlap) {
				struct footprint f = footprint_of(&plan->assets[asset], &to_world);
				if (overlaps_placed(plan, frame, &f))
					continue;
			}
			struct frame_instance *fi = add_instance(frame, asset, g->material, g->class_id, g->name);
			if (!fi)
				return;
			fi->to_world = to_world;
			fi->keeps_clear = g->no_overlap;
			fi->albedo = sample_dist(&plan->materials[g->material].diffuse, seed, index,
						 rng_subkey(g->stream, (uint64_t)i));
			placed = true;
		}
		if (!placed)
			frame->dropped_placements++;
	}
}

void sample_frame(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame)
{
	frame->seed = seed;
	frame->index = index;
	frame->instance_count = 0;
	frame->dropped_placements = 0;
	sample_camera(plan, seed, index, &frame->camera);
	sample_lights(plan, seed, index, frame);
	sample_objects(plan, seed, index, frame);
	for (int g = 0; g < plan->scatter_count; g++)
		sample_scatter(plan, &plan->scatters[g], seed, index, frame);
}
