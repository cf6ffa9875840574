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
 * after `max_tries` failures it is dropped and counted. A group stacked
 * on another stands on the top faces of that group's items, which are
 * placed first, as groups are placed in their listed order. */
#include "sample.h"

#include <math.h>

#include "color.h"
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

/* Where the camera stands and which way it faces: position, look_at, up
 * and the three axes. A camera that follows another is mounted on it:
 * the other's pose, moved by `offset` along that camera's own right, up
 * and back axes, facing the same way. It draws nothing of its own, so the
 * two move together, as the two halves of a stereo rig do. */
static void place_camera(const struct plan *plan, const struct plan_camera *pc, uint64_t seed,
			 int64_t index, struct frame_camera *cam)
{
	if (pc->follows >= 0) {
		place_camera(plan, &plan->cameras[pc->follows], seed, index, cam);
		vec3 d = v3_add(v3_add(v3_scale(cam->right, pc->offset.x), v3_scale(cam->true_up, pc->offset.y)),
				v3_scale(cam->back, pc->offset.z));
		cam->position = v3_add(cam->position, d);
		cam->look_at = v3_add(cam->look_at, d);
		return; /* the rig turns about its leader: pivot stays there */
	}
	cam->velocity = sample_dist(&pc->motion.velocity, seed, index, 0);
	cam->angular_velocity = sample_dist(&pc->motion.angular_velocity, seed, index, 0);
	if (pc->orbit) {
		vec3 target = sample_dist(&pc->target, seed, index, 0);
		cam->position = orbit_position(pc, target, seed, index);
		cam->look_at = pc->look_at_set ? sample_dist(&pc->look_at, seed, index, 0) : target;
	} else {
		cam->position = sample_dist(&pc->position, seed, index, 0);
		cam->look_at = sample_dist(&pc->look_at, seed, index, 0);
	}
	cam->up = pc->up;
	cam->back = v3_norm(v3_sub(cam->position, cam->look_at));
	cam->right = v3_cross(cam->up, cam->back);
	if (v3_len(cam->right) < 1e-6f) /* looking straight along `up` */
		cam->right = v3(1, 0, 0);
	cam->right = v3_norm(cam->right);
	cam->true_up = v3_cross(cam->back, cam->right);
	if (pc->roll.kind != PLAN_DIST_CONST || pc->roll.lo.x != 0)
		roll_camera(cam, sample_dist(&pc->roll, seed, index, 0).x);
	cam->pivot = cam->position;
}

/* The thin lens's aperture radius and focus distance (0 and the look_at
 * point's distance for a pinhole). An f-number N is of the focal length
 * that gives the field of view on the sensor: radius f / 2N. */
static void sample_aperture(const struct plan_camera *pc, uint64_t seed, int64_t index,
			    struct frame_camera *cam)
{
	float look = -v3_dot(v3_sub(cam->look_at, cam->position), cam->back);
	cam->aperture_radius = 0.0f;
	cam->focus_distance = pc->focus_set ? sample_dist(&pc->focus_distance, seed, index, 0).x : look;
	if (pc->aperture == PLAN_PINHOLE)
		return;
	float value = sample_dist(&pc->aperture_value, seed, index, 0).x;
	if (pc->aperture == PLAN_APERTURE_RADIUS) {
		cam->aperture_radius = value;
		return;
	}
	float half_fov = 0.5f * cam->fov_y_deg * (float)M_PI / 180.0f;
	float focal_m = 0.5f * pc->sensor_mm / tanf(half_fov) / 1000.0f;
	cam->aperture_radius = focal_m / (2.0f * value);
}

/* The pose, then the lens (each camera its own, a follower's too) and the
 * intrinsics it gives at the image's size. */
static void sample_camera(const struct plan *plan, const struct plan_camera *pc, uint64_t seed,
			  int64_t index, struct frame_camera *cam)
{
	place_camera(plan, pc, seed, index, cam);
	cam->fov_y_deg = pc->fov_y_deg;
	if (pc->use_focal) /* a pinhole's fov: 2 atan(sensor / 2f) */
		cam->fov_y_deg = 2.0f * atanf(0.5f * pc->sensor_mm / sample_dist(&pc->focal_mm, seed, index, 0).x) *
				 180.0f / (float)M_PI;
	cam->width = plan->render.width;
	cam->height = plan->render.height;
	float half_fov = 0.5f * cam->fov_y_deg * (float)M_PI / 180.0f;
	cam->fy = 0.5f * (float)cam->height / tanf(half_fov);
	cam->fx = cam->fy; /* square pixels */
	cam->cx = 0.5f * (float)cam->width;
	cam->cy = 0.5f * (float)cam->height;
	if (pc->principal_offset) {
		cam->cx += sample_dist(&pc->principal_x, seed, index, 0).x;
		cam->cy += sample_dist(&pc->principal_y, seed, index, 0).x;
	}
	sample_aperture(pc, seed, index, cam);
	cam->fisheye = pc->fisheye;
	cam->distorted = pc->fisheye;
	cam->shutter = sample_dist(&pc->shutter, seed, index, 0).x;
	for (int i = 0; i < 5; i++) {
		cam->distortion[i] = pc->distorted ? sample_dist(&pc->distortion[i], seed, index, 0).x : 0.0f;
		cam->distorted = cam->distorted || cam->distortion[i] != 0.0f;
	}
}

/* ---- Lights ------------------------------------------------------------- */

/* A light's colour of unit luminance, and its radiance at that colour. */
static vec3 light_rgb(const struct plan_dist *temperature, uint64_t seed, int64_t index, float *kelvin)
{
	*kelvin = sample_dist(temperature, seed, index, 0).x;
	return color_blackbody_rgb(*kelvin);
}

static void sample_sphere_light(const struct plan_sphere_light *pl, uint64_t seed, int64_t index,
				struct frame_sphere_light *fl)
{
	fl->position = sample_dist(&pl->position, seed, index, 0);
	fl->radius = pl->radius;
	fl->power = sample_dist(&pl->power, seed, index, 0).x;
	fl->rgb = light_rgb(&pl->temperature, seed, index, &fl->temperature);
	/* A sphere whose surface emits radiance L uniformly has flux
	 * Phi = L * pi * 4 pi r^2, so L = Phi / (4 pi^2 r^2). */
	float r = fl->radius;
	float radiance = fl->power / (4.0f * (float)M_PI * (float)M_PI * r * r);
	fl->radiance = v3_scale(fl->rgb, radiance);
}

static void sample_rect_light(const struct plan_rect_light *pl, uint64_t seed, int64_t index,
			      struct frame_rect_light *fl)
{
	vec3 rotation = sample_dist(&pl->rotation, seed, index, 0);
	xform t = xform_from_euler(rotation, sample_dist(&pl->position, seed, index, 0));
	fl->position = v3(t.m[0][3], t.m[1][3], t.m[2][3]);
	fl->half_u = xform_vector(&t, v3(0.5f * pl->width, 0, 0));
	fl->half_v = xform_vector(&t, v3(0, 0, 0.5f * pl->height));
	fl->normal = v3_norm(xform_vector(&t, v3(0, -1, 0)));
	fl->area = pl->width * pl->height;
	fl->power = sample_dist(&pl->power, seed, index, 0).x;
	fl->rgb = light_rgb(&pl->temperature, seed, index, &fl->temperature);
	/* One Lambertian side of area A emitting L has flux Phi = L * pi * A. */
	fl->radiance = v3_scale(fl->rgb, fl->power / ((float)M_PI * fl->area));
}

static void sample_distant_light(const struct plan_distant_light *pl, uint64_t seed, int64_t index,
				 struct frame_distant_light *fl)
{
	fl->direction = v3_norm(sample_dist(&pl->direction, seed, index, 0));
	float half = 0.5f * pl->angle_deg * (float)M_PI / 180.0f;
	fl->cos_max = cosf(half);
	/* 2 pi (1 - cos h) written without the cancellation of 1 - cos. */
	float sin_quarter = sinf(0.5f * half);
	fl->solid_angle = 4.0f * (float)M_PI * sin_quarter * sin_quarter;
	fl->irradiance = sample_dist(&pl->irradiance, seed, index, 0).x;
	fl->rgb = light_rgb(&pl->temperature, seed, index, &fl->temperature);
	/* A disc of uniform radiance L and angular radius h gives, on a
	 * surface facing it, E = L * pi * sin^2 h. */
	float sin_half = sinf(half);
	fl->radiance = v3_scale(fl->rgb, fl->irradiance / ((float)M_PI * sin_half * sin_half));
}

/* One image of a set: the only one without a draw, else by its weights
 * from the set's stream and sub-stream `sub`; NULL from an empty set. */
static const struct plan_texture *pick_texture(const struct plan_texture_set *set, uint64_t seed,
					       int64_t index, uint64_t sub)
{
	if (set->count <= 1)
		return set->count ? set->items[0] : NULL;
	uint64_t key = rng_subkey(rng_key(seed, (uint64_t)index, set->stream), sub);
	return set->items[sample_pick(set->cumulative, set->count, rng_float(key, 0))];
}

static void sample_lights(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame)
{
	frame->sphere_light_count = plan->sphere_light_count;
	for (int l = 0; l < plan->sphere_light_count; l++)
		sample_sphere_light(&plan->sphere_lights[l], seed, index, &frame->sphere_lights[l]);
	frame->rect_light_count = plan->rect_light_count;
	for (int l = 0; l < plan->rect_light_count; l++)
		sample_rect_light(&plan->rect_lights[l], seed, index, &frame->rect_lights[l]);
	frame->distant_light_count = plan->distant_light_count;
	for (int l = 0; l < plan->distant_light_count; l++)
		sample_distant_light(&plan->distant_lights[l], seed, index, &frame->distant_lights[l]);
	frame->has_dome = plan->has_dome;
	if (plan->has_dome) {
		frame->dome_scale = sample_dist(&plan->dome.radiance, seed, index, 0).x;
		frame->dome_radiance = v3_scale(plan->dome.color, frame->dome_scale);
		frame->dome_rotation_y = sample_dist(&plan->dome.rotation_y, seed, index, 0).x;
		frame->dome_image = pick_texture(&plan->dome.image, seed, index, 0);
	}
}

/* An asset's own look: matte (roughness 1, metallic 0), unless its mesh
 * file gives a metallic-roughness map; then the file's roughness and
 * metallic factors, which that map multiplies (surface.c). */
static void sample_own_look(const struct plan *plan, struct frame_instance *fi)
{
	fi->roughness = 1.0f, fi->metallic = 0.0f, fi->emission = v3(0, 0, 0);
	fi->texture = fi->normal_map = fi->metallic_roughness = NULL;
	const struct plan_asset *a = &plan->assets[fi->asset];
	for (int p = 0; p < a->part_count; p++)
		if (a->parts[p].metallic_roughness) {
			fi->roughness = a->parts[p].roughness, fi->metallic = a->parts[p].metallic;
			return;
		}
}

/* An instance's draws from its material besides the colour (albedo_of):
 * roughness, metallic, emission, texture and maps, each from the material's
 * distribution with the instance's sub-stream `sub`. */
static void sample_material(const struct plan *plan, int material, uint64_t seed, int64_t index,
			    uint64_t sub, struct frame_instance *fi)
{
	if (material == PLAN_OWN_LOOK) {
		sample_own_look(plan, fi);
		return;
	}
	const struct plan_material *m = &plan->materials[material];
	fi->texture = pick_texture(&m->texture, seed, index, sub);
	fi->normal_map = pick_texture(&m->normal_map, seed, index, sub);
	fi->metallic_roughness = pick_texture(&m->metallic_roughness, seed, index, sub);
	fi->roughness = m->glossy || m->transmission > 0.0f ? sample_dist(&m->roughness, seed, index, sub).x : 1.0f;
	fi->metallic = m->glossy ? sample_dist(&m->metallic, seed, index, sub).x : 0.0f;
	fi->emission = sample_dist(&m->emission, seed, index, sub);
}

/* ---- Objects ------------------------------------------------------------ */

static bool present(float probability, uint64_t seed, int64_t index, uint64_t stream)
{
	if (probability >= 1.0f)
		return true;
	return rng_float(rng_key(seed, (uint64_t)index, stream), 0) < probability;
}

/* The material of one instance: the fixed one, or drawn from the choice. */
static int material_of(const struct plan_choice *choice, int material, uint64_t seed, int64_t index,
		       uint64_t sub)
{
	if (choice->count == 0)
		return material;
	uint64_t key = rng_subkey(rng_key(seed, (uint64_t)index, choice->stream), sub);
	return choice->items[sample_pick(choice->cumulative, choice->count, rng_float(key, 0))];
}

/* The albedo of one instance: its material's (drawn per instance), or,
 * with PLAN_OWN_LOOK, the colour its asset's file gives, else grey. */
static vec3 albedo_of(const struct plan *plan, int material, int asset, uint64_t seed, int64_t index,
		      uint64_t stream)
{
	if (material != PLAN_OWN_LOOK)
		return sample_dist(&plan->materials[material].diffuse, seed, index, stream);
	const struct plan_asset *a = &plan->assets[asset];
	for (int p = 0; p < a->part_count; p++)
		if (a->parts[p].has_color)
			return a->parts[p].color;
	return v3(0.5f, 0.5f, 0.5f);
}

/* An object's or group's class, else its asset's (docs/design.md,
 * decision 3). */
static uint16_t class_of(const struct plan *plan, bool class_set, uint16_t class_id, int asset)
{
	if (class_set || !plan->assets[asset].has_class)
		return class_id;
	return plan->assets[asset].class_id;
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
		int material = material_of(&po->material_choice, po->material, seed, index, 0);
		struct frame_instance *fi = add_instance(frame, asset, material,
							 class_of(plan, po->class_set, po->class_id, asset), po->name);
		if (!fi)
			return;
		vec3 position = sample_dist(&po->position, seed, index, 0);
		vec3 rotation = sample_dist(&po->rotation, seed, index, 0);
		fi->to_world = xform_from_euler(rotation, position);
		fi->velocity = sample_dist(&po->motion.velocity, seed, index, 0);
		fi->angular_velocity = sample_dist(&po->motion.angular_velocity, seed, index, 0);
		/* Each object draws its own colour, even when it shares a material. */
		fi->albedo = albedo_of(plan, material, asset, seed, index, rng_stream_of(po->name));
		sample_material(plan, material, seed, index, rng_stream_of(po->name), fi);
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

/* The world box around an asset's bounds moved by t. */
static void world_box(const struct plan_asset *asset, const xform *t, vec3 *lo, vec3 *hi)
{
	for (int c = 0; c < 8; c++) {
		vec3 corner = v3(c & 1 ? asset->bounds_max.x : asset->bounds_min.x,
				 c & 2 ? asset->bounds_max.y : asset->bounds_min.y,
				 c & 4 ? asset->bounds_max.z : asset->bounds_min.z);
		vec3 w = xform_point(t, corner);
		*lo = c ? v3(fminf(lo->x, w.x), fminf(lo->y, w.y), fminf(lo->z, w.z)) : w;
		*hi = c ? v3(fmaxf(hi->x, w.x), fmaxf(hi->y, w.y), fmaxf(hi->z, w.z)) : w;
	}
}

/* Turned only about Y (and scaled): the footprint keeps its orientation. */
static bool upright(const xform *t)
{
	return fabsf(t->m[1][0]) < 1e-6f && fabsf(t->m[1][2]) < 1e-6f && fabsf(t->m[0][1]) < 1e-6f &&
	       fabsf(t->m[2][1]) < 1e-6f;
}

/* An upright instance's footprint is its bounds' rectangle, turned with it
 * (axes scaled with it: the separating-axis test below is linear in them);
 * any other's is the rectangle under its world box. */
static struct footprint footprint_of(const struct plan_asset *asset, const xform *t)
{
	if (!upright(t)) {
		vec3 lo, hi;
		world_box(asset, t, &lo, &hi);
		return (struct footprint){.cx = 0.5f * (lo.x + hi.x), .cz = 0.5f * (lo.z + hi.z),
					  .hx = 0.5f * (hi.x - lo.x), .hz = 0.5f * (hi.z - lo.z),
					  .ax = 1, .az = 0, .bx = 0, .bz = 1};
	}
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

/* Does instance `other` count as an obstacle for group g? Those placed by
 * no_overlap groups do, and the static objects g names in `avoid`. */
static bool is_obstacle(const struct plan *plan, const struct plan_scatter *g,
			const struct frame_instance *other)
{
	if (other->keeps_clear)
		return true;
	for (int k = 0; k < g->avoid_count; k++)
		if (other->name == plan->objects[g->avoid[k]].name)
			return true;
	return false;
}

/* Do the heights of two world boxes overlap? Touching, within rounding
 * of the heights a stacked prop is set at, is not overlapping. */
static bool heights_overlap(const struct plan_asset *a, const xform *ta, const struct plan_asset *b,
			    const xform *tb)
{
	vec3 alo, ahi, blo, bhi;
	world_box(a, ta, &alo, &ahi);
	world_box(b, tb, &blo, &bhi);
	float slack = 1e-5f * (1.0f + fmaxf(fabsf(alo.y), fabsf(blo.y)));
	return alo.y < bhi.y - slack && blo.y < ahi.y - slack;
}

/* Does the candidate overlap an obstacle placed before it? On the floor
 * plane, as every group on a surface shares its level; a stacked one
 * also by height, as it stands above the items beside its support, and
 * not with the item it stands on (`support`), whose top it touches. */
static bool overlaps_placed(const struct plan *plan, const struct plan_scatter *g, const struct frame *frame,
			    int asset, const xform *to_world, int support)
{
	struct footprint candidate = footprint_of(&plan->assets[asset], to_world);
	for (int i = 0; i < frame->instance_count; i++) {
		const struct frame_instance *other = &frame->instances[i];
		if (i == support || !is_obstacle(plan, g, other))
			continue;
		struct footprint f = footprint_of(&plan->assets[other->asset], &other->to_world);
		if (footprints_overlap(&candidate, &f) &&
		    (g->surface != PLAN_ON_GROUP ||
		     heights_overlap(&plan->assets[asset], to_world, &plan->assets[other->asset], &other->to_world)))
			return true;
	}
	return false;
}

/* A rotation uniform over all orientations, from three uniforms
 * (Shoemake, "Uniform random rotations", Graphics Gems III, 1992). */
static xform random_rotation(uint64_t key)
{
	float u1 = rng_float(key, 3), u2 = 2 * (float)M_PI * rng_float(key, 4),
	      u3 = 2 * (float)M_PI * rng_float(key, 5);
	float a = sqrtf(1 - u1), b = sqrtf(u1);
	float w = a * sinf(u2), x = a * cosf(u2), y = b * sinf(u3), z = b * cosf(u3);
	return (xform){{
		{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 0},
		{2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), 0},
		{2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), 0},
	}};
}

/* M = A B for rotations (translations left at 0). */
static xform turn_after(const xform *a, const xform *b)
{
	xform out = {{{0}}};
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			out.m[i][j] = a->m[i][0] * b->m[0][j] + a->m[i][1] * b->m[1][j] + a->m[i][2] * b->m[2][j];
	return out;
}

/* Lying on a stable face of the asset's hull, drawn by its drop
 * probability (dsl/rest.c) from the group's own rest stream, then turned
 * about Y by rotation_y; *lowest is the asset's lowest height so turned,
 * before scaling. */
static xform resting_rotation(const struct plan_scatter *g, const struct plan_rest *rest, uint64_t seed,
			      int64_t index, uint64_t try_sub, float *lowest)
{
	float u = rng_float(rng_subkey(rng_key(seed, (uint64_t)index, g->rest_stream), try_sub), 0);
	const struct plan_rest_face *face = &rest->faces[rest->stable[sample_pick(rest->cumulative,
										   rest->stable_count, u)]];
	xform yaw = xform_from_euler(v3(0, sample_dist(&g->rotation_y, seed, index, try_sub).x, 0), v3(0, 0, 0));
	*lowest = face->lowest;
	return turn_after(&yaw, &face->down);
}

/* The try's orientation and scale, without translation; a resting one
 * also gives its lowest height (scaled with it). */
static xform draw_orientation(const struct plan_scatter *g, const struct plan_asset *asset, uint64_t seed,
			      int64_t index, uint64_t try_key, uint64_t try_sub, float *lowest)
{
	xform r;
	*lowest = 0.0f;
	if (g->resting)
		r = resting_rotation(g, asset->rest, seed, index, try_sub, lowest);
	else if (g->random_rotation)
		r = random_rotation(try_key);
	else if (g->euler_rotation)
		r = xform_from_euler(sample_dist(&g->rotation, seed, index, try_sub), v3(0, 0, 0));
	else
		r = xform_from_euler(v3(0, sample_dist(&g->rotation_y, seed, index, try_sub).x, 0), v3(0, 0, 0));
	float s = g->scale.dim ? sample_dist(&g->scale, seed, index, try_sub).x : 1.0f; /* dim 0: none */
	for (int i = 0; s != 1.0f && i < 3; i++)
		for (int j = 0; j < 3; j++)
			r.m[i][j] *= s;
	*lowest *= s;
	return r;
}

/* The instance of static object `o` this frame, or NULL if it is absent. */
static const struct frame_instance *find_object(const struct plan *plan, const struct frame *frame, int o)
{
	for (int i = 0; i < frame->instance_count; i++)
		if (frame->instances[i].name == plan->objects[o].name)
			return &frame->instances[i];
	return NULL;
}

/* What a try's draw of a place came to. */
enum draw_result {
	DRAWN,        /* a placement to test for overlap */
	TRY_AGAIN,    /* no place this try: the next try draws again */
	NOTHING_UNDER /* nothing to stand on this frame */
};

/* The hull face of support `under` that faces straight up, turned with
 * it, and its height; NULL when none does (it lies so that its top is
 * slanted). Within 1e-4 of level is level: the face table's floats. */
static const struct plan_rest_face *top_face(const struct plan *plan, const struct frame_instance *under,
					     float *height)
{
	const struct plan_rest *rest = plan->assets[under->asset].rest;
	const struct plan_rest_face *best = NULL;
	float best_up = 1.0f - 1e-4f;
	for (int f = 0; f < rest->face_count; f++) {
		float up = v3_norm(xform_vector(&under->to_world, rest->faces[f].normal)).y;
		if (up > best_up)
			best = &rest->faces[f], best_up = up;
	}
	*height = -INFINITY;
	for (int k = 0; best && k < best->vertex_count; k++)
		*height = fmaxf(*height, xform_point(&under->to_world, best->vertices[k]).y);
	return best;
}

/* A point uniform on convex face `face` of `under`, seen from above, at
 * `height`: a triangle of its fan by area (counter 8), a point in it
 * (counters 1, 2); TRY_AGAIN when it is within `margin` of an edge. */
static enum draw_result point_on_face(const struct frame_instance *under, const struct plan_rest_face *face,
				      float height, float margin, uint64_t try_key, vec3 *p)
{
	enum { MOST = 256 }; /* a face has at most the hull's points, mesh faces far fewer */
	/* Zeroed, as gcc -O2 without LTO (the sanitizer builds) cannot see
	 * that a face of three or more corners sets every entry read. */
	float x[MOST] = {0}, z[MOST] = {0}, area[MOST] = {0}, total = 0;
	int n = face->vertex_count < MOST ? face->vertex_count : MOST;
	if (n < 3)
		return TRY_AGAIN; /* no area to stand on */
	for (int k = 0; k < n; k++) {
		vec3 w = xform_point(&under->to_world, face->vertices[k]);
		x[k] = w.x, z[k] = w.z;
	}
	for (int k = 1; k + 1 < n; k++) /* facing up: counter-clockwise seen from above */
		total += area[k] = 0.5f * fabsf((x[k] - x[0]) * (z[k + 1] - z[0]) - (z[k] - z[0]) * (x[k + 1] - x[0]));
	float pick = rng_float(try_key, 8) * total;
	int t = 1;
	while (t + 2 < n && pick >= area[t])
		pick -= area[t++];
	float r = sqrtf(rng_float(try_key, 1)), v = rng_float(try_key, 2);
	float a = 1.0f - r, b = r * (1.0f - v), c = r * v;
	*p = v3(a * x[0] + b * x[t] + c * x[t + 1], height, a * z[0] + b * z[t] + c * z[t + 1]);
	for (int k = 0; margin > 0 && k < n; k++) {
		int j = (k + 1) % n;
		float ex = x[j] - x[k], ez = z[j] - z[k], len = sqrtf(ex * ex + ez * ez);
		if (len > 0 && fabsf(ex * (p->z - z[k]) - ez * (p->x - x[k])) / len < margin)
			return TRY_AGAIN;
	}
	return DRAWN;
}

/* A point on the top of one of the items group g stacks on, chosen with
 * equal odds (counter 7); *support is that item's index in the frame. */
static enum draw_result draw_on_group(const struct plan_scatter *g, const struct plan *plan,
				      const struct frame *frame, uint64_t try_key, vec3 *p, int *support)
{
	const char *name = plan->scatters[g->on_group].name;
	int first = 0, count = 0;
	for (int i = 0; i < frame->instance_count; i++)
		if (frame->instances[i].name == name && count++ == 0)
			first = i;
	if (count == 0)
		return NOTHING_UNDER;
	int k = (int)(rng_float(try_key, 7) * (float)count);
	*support = first + (k < count ? k : count - 1);
	const struct frame_instance *under = &frame->instances[*support];
	float height;
	const struct plan_rest_face *face = top_face(plan, under, &height);
	return face ? point_on_face(under, face, height, g->margin, try_key, p) : TRY_AGAIN;
}

/* A point on the surface the group rests on; NOTHING_UNDER if there is
 * none this frame (the object or every item it stands on is absent). */
static enum draw_result draw_surface_point(const struct plan_scatter *g, const struct plan *plan,
					   const struct frame *frame, uint64_t try_key, vec3 *p, int *support)
{
	if (g->surface == PLAN_ON_GROUP)
		return draw_on_group(g, plan, frame, try_key, p, support);
	float u = rng_float(try_key, 1), v = rng_float(try_key, 2);
	if (g->surface == PLAN_ON_RECTANGLE) {
		*p = v3(g->x0 + (g->x1 - g->x0) * u, g->y, g->z0 + (g->z1 - g->z0) * v);
		return DRAWN;
	}
	const struct frame_instance *under = find_object(plan, frame, g->on_object);
	if (!under)
		return NOTHING_UNDER;
	/* The top face of its asset's bounds, inset by the margin, moved with it. */
	const struct plan_asset *a = &plan->assets[under->asset];
	float x0 = a->bounds_min.x + g->margin, x1 = a->bounds_max.x - g->margin;
	float z0 = a->bounds_min.z + g->margin, z1 = a->bounds_max.z - g->margin;
	vec3 local = v3(x0 + (x1 - x0) * u, a->bounds_max.y, z0 + (z1 - z0) * v);
	*p = xform_point(&under->to_world, local);
	return DRAWN;
}

/* The gap an item placed on a surface keeps above it when it or what it
 * stands on lets light through (docs/design.md, decision 24): 0.3 mm,
 * three times the offset rays leave a surface by (RENDER_RAY_EPSILON, 0.1
 * mm), so a ray leaving either face starts in the gap, short of the
 * other. Touching, the two faces would lie in one plane, and a ray inside
 * the glass would meet both at one distance, a tie that Embree breaks by
 * the order its traversal meets them, which differs between a wave's
 * packet and the reference's lone ray. Opaque on opaque touches: no ray
 * reaches the faces where they meet. */
#define TRANSMISSIVE_GAP 3e-4f

/* Whether an instance of `material` lets light through: glass of any kind. */
static bool transmits(const struct plan *plan, int material)
{
	return material != PLAN_OWN_LOOK && plan->materials[material].transmission > 0.0f;
}

/* The gap under an item of `material` placed by group g on its surface
 * (`support` the item it stands on, for a stacked group): TRANSMISSIVE_GAP
 * where it or the object or item under it transmits, else 0; a rectangle
 * is no instance, so only the item's own material counts there. */
static float gap_under(const struct plan_scatter *g, const struct plan *plan, const struct frame *frame,
		       int material, int support)
{
	if (g->surface == PLAN_IN_BOX)
		return 0.0f;
	const struct frame_instance *under = g->surface == PLAN_ON_GROUP ? &frame->instances[support]
					     : g->surface == PLAN_ON_OBJECT ? find_object(plan, frame, g->on_object)
									    : NULL;
	bool glass = transmits(plan, material) || (under && transmits(plan, under->material));
	return glass ? TRANSMISSIVE_GAP : 0.0f;
}

/* One try at placing: asset, point, orientation, all from the try's key
 * (a resting face from the group's rest stream, with the try's sub-stream).
 * On a surface the asset's footprint centre goes to the point and its
 * lowest point to the surface; in a box its centre goes to the point.
 * Stacked and resting, its centre of mass goes over the point, so it is
 * over the top it stands on as well as over the face it lies on. An item
 * of `material` that lets light through, or one on such a support, keeps
 * a gap above the surface (gap_under). */
static enum draw_result draw_placement(const struct plan_scatter *g, const struct plan *plan,
				       const struct frame *frame, uint64_t seed, int64_t index, uint64_t try_key,
				       uint64_t try_sub, int material, int *asset, xform *t, int *support)
{
	int choice = (int)(rng_float(try_key, 0) * (float)g->asset_count);
	if (g->asset_cumulative)
		choice = sample_pick(g->asset_cumulative, g->asset_count, rng_float(try_key, 0));
	*asset = g->assets[choice < g->asset_count ? choice : g->asset_count - 1];
	const struct plan_asset *a = &plan->assets[*asset];
	float lowest;
	*t = draw_orientation(g, a, seed, index, try_key, try_sub, &lowest);
	vec3 p, lo, hi;
	enum draw_result drawn = DRAWN;
	if (g->surface == PLAN_IN_BOX)
		p = v3(g->box_min.x + (g->box_max.x - g->box_min.x) * rng_float(try_key, 1),
		       g->box_min.y + (g->box_max.y - g->box_min.y) * rng_float(try_key, 6),
		       g->box_min.z + (g->box_max.z - g->box_min.z) * rng_float(try_key, 2));
	else
		drawn = draw_surface_point(g, plan, frame, try_key, &p, support);
	if (drawn != DRAWN)
		return drawn;
	world_box(a, t, &lo, &hi);
	vec3 anchor = v3(0.5f * (lo.x + hi.x), g->surface == PLAN_IN_BOX ? 0.5f * (lo.y + hi.y) : lo.y,
			 0.5f * (lo.z + hi.z));
	/* Upright on a surface, the common case: the asset's own bottom
	 * centre, turned with it. That is the world box's anchor above, up to
	 * rounding, and its bits are those of every upright placement, which
	 * datasets already rendered depend on. */
	if (upright(t) && g->surface != PLAN_IN_BOX)
		anchor = xform_vector(t, v3(0.5f * (a->bounds_min.x + a->bounds_max.x), a->bounds_min.y,
					    0.5f * (a->bounds_min.z + a->bounds_max.z)));
	/* Resting, the lowest point of the shape itself, not of its turned
	 * bounds, goes to the surface: the face it lies on touches it. */
	if (g->resting)
		anchor.y = lowest;
	if (g->resting && g->surface == PLAN_ON_GROUP) {
		vec3 com = xform_vector(t, a->rest->centre_of_mass);
		anchor.x = com.x, anchor.z = com.z;
	}
	t->m[0][3] = p.x - anchor.x, t->m[1][3] = p.y - anchor.y, t->m[2][3] = p.z - anchor.z;
	float gap = gap_under(g, plan, frame, material, *support);
	if (gap > 0.0f) /* only then: an opaque item's translation keeps its bits */
		t->m[1][3] += gap;
	return DRAWN;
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
		/* A stacked item's try may find no place (a slanted top, the
		 * margin), so it tries again as one that overlaps does. */
		bool retries = g->no_overlap || g->avoid_count || g->surface == PLAN_ON_GROUP;
		int tries = retries ? (g->max_tries > 0 ? g->max_tries : 1) : 1;
		bool placed = false;
		/* Drawn by the item's number alone, so before its tries. */
		int material = material_of(&g->material_choice, g->material, seed, index, (uint64_t)i);
		for (int t = 0; t < tries && !placed; t++) {
			uint64_t try_sub = ((uint64_t)(i + 1) << 32) | (uint64_t)t;
			int asset, support = -1;
			xform to_world;
			enum draw_result drawn = draw_placement(g, plan, frame, seed, index,
								rng_subkey(placement_key, (uint64_t)t), try_sub,
								material, &asset, &to_world, &support);
			if (drawn == NOTHING_UNDER)
				break;
			if (drawn == TRY_AGAIN ||
			    ((g->no_overlap || g->avoid_count) && overlaps_placed(plan, g, frame, asset, &to_world, support)))
				continue;
			struct frame_instance *fi = add_instance(frame, asset, material,
								 class_of(plan, g->class_set, g->class_id, asset), g->name);
			if (!fi)
				return;
			fi->to_world = to_world;
			fi->keeps_clear = g->no_overlap;
			fi->velocity = sample_dist(&g->motion.velocity, seed, index, (uint64_t)i);
			fi->angular_velocity = sample_dist(&g->motion.angular_velocity, seed, index, (uint64_t)i);
			fi->albedo = albedo_of(plan, material, asset, seed, index, rng_subkey(g->stream, (uint64_t)i));
			sample_material(plan, material, seed, index, rng_subkey(g->stream, (uint64_t)i), fi);
			placed = true;
		}
		if (!placed)
			frame->dropped_placements++;
	}
}

/* ---- Sensor and encoding ------------------------------------------------ */

/* The sensor's settings and the JPEG quality of this frame. The default
 * quality is a constant, so a scene that draws neither draws nothing. */
static void sample_sensor(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame)
{
	frame->jpeg_quality = (int)sample_dist(&plan->output.jpeg_quality, seed, index, 0).x;
	const struct plan_sensor *ps = &plan->sensor;
	struct frame_sensor *fs = &frame->sensor;
	*fs = (struct frame_sensor){.enabled = ps->enabled};
	if (!ps->enabled)
		return;
	fs->iso = sample_dist(&ps->iso, seed, index, 0).x;
	fs->electrons = sample_dist(&ps->electrons, seed, index, 0).x;
	fs->read_noise = sample_dist(&ps->read_noise, seed, index, 0).x;
	fs->vignetting = sample_dist(&ps->vignetting, seed, index, 0).x;
	fs->white_balance = sample_dist(&ps->white_balance, seed, index, 0);
}

/* ---- Focus on an object ------------------------------------------------- */

/* A lens focused on an object: the plane in focus passes through the
 * centre of the object's bounds as placed this frame, a point the frame
 * alone gives, before any ray (docs/design.md, decision 17). An absent
 * object, or one whose centre is behind the camera, leaves the default
 * focus, the look_at point's distance. */
static void focus_on_object(const struct plan *plan, const struct plan_camera *pc, struct frame *frame)
{
	if (pc->focus_object < 0)
		return;
	const struct frame_instance *fi = find_object(plan, frame, pc->focus_object);
	if (!fi)
		return;
	const struct plan_asset *asset = &plan->assets[fi->asset];
	vec3 centre = xform_point(&fi->to_world, v3_scale(v3_add(asset->bounds_min, asset->bounds_max), 0.5f));
	struct frame_camera *cam = &frame->camera;
	float depth = -v3_dot(v3_sub(centre, cam->position), cam->back);
	if (depth > 0.0f)
		cam->focus_distance = depth;
}

/* The seed every value of draw `draw` is keyed by: the run's own for
 * the first draw, so a scene's frames keep their values; for a later one
 * the run's seed hashed with the draw's number, a seed no other draw or
 * run shares but by a 64-bit collision. */
static uint64_t draw_seed(uint64_t seed, int draw)
{
	enum { STREAM_REDRAW = 2 }; /* below 2^16: not a scene path's hash */
	return draw == 0 ? seed : rng_key(seed, (uint64_t)draw, STREAM_REDRAW);
}

void sample_frame_draw(const struct plan *plan, uint64_t seed, int64_t index, int draw,
		       struct frame *frame)
{
	uint64_t values = draw_seed(seed, draw);
	frame->seed = seed;
	frame->index = index;
	frame->draw = draw;
	frame->visibility = FRAME_UNCHECKED;
	frame->instance_count = 0;
	frame->dropped_placements = 0;
	frame->view = 0;
	sample_camera(plan, &plan->cameras[0], values, index, &frame->camera);
	sample_lights(plan, values, index, frame);
	sample_sensor(plan, values, index, frame);
	sample_objects(plan, values, index, frame);
	for (int g = 0; g < plan->scatter_count; g++)
		sample_scatter(plan, &plan->scatters[g], values, index, frame);
	focus_on_object(plan, &plan->cameras[0], frame);
}

void sample_frame(const struct plan *plan, uint64_t seed, int64_t index, struct frame *frame)
{
	sample_frame_draw(plan, seed, index, 0, frame);
}

void sample_view(const struct plan *plan, int view, struct frame *frame)
{
	frame->view = view;
	sample_camera(plan, &plan->cameras[view], draw_seed(frame->seed, frame->draw), frame->index,
		      &frame->camera);
	focus_on_object(plan, &plan->cameras[view], frame);
}
