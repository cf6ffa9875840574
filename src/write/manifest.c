/* manifest.c: the JSON the writer emits: classes.json and one line of
 * frames.jsonl per frame.
 *
 * A manifest line is the frame as a training pipeline needs it: where its
 * files are, the camera (intrinsics and the camera-to-world matrix), its
 * sensor and JPEG quality when the scene has them, the lights as drawn, and every instance with its class, pose, the values
 * its material drew, pixel count and tight box.
 * Everything in it comes from the slot, never from the thread that wrote
 * it or from the clock, so a run's manifest is byte-identical whatever the
 * number of writer threads.
 *
 * jansson builds the text: keys in insertion order, compact, and reals
 * printed with 7 significant digits (JSON_REAL_PRECISION(7)), which is
 * what a float holds, so 0.1f prints as 0.1 and not 0.10000000149011612.
 * JSON has no infinity or NaN: such values print as null. */
#include "write_internal.h"

#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "identity.h"
#include "rng.h"

/* ---- Building blocks ---------------------------------------------------- */

/* Add `value` under `key`, remembering any failure (a NULL value from a
 * failed allocation included) in *ok, so a builder checks once at the end. */
static void put(json_t *object, const char *key, json_t *value, bool *ok)
{
	if (json_object_set_new(object, key, value) != 0)
		*ok = false;
}

static void append(json_t *array, json_t *value, bool *ok)
{
	if (json_array_append_new(array, value) != 0)
		*ok = false;
}

static json_t *real(double x)
{
	return isfinite(x) ? json_real(x) : json_null();
}

static json_t *vec(vec3 v)
{
	json_t *a = json_array();
	bool ok = a != NULL;
	if (a) {
		append(a, real(v.x), &ok);
		append(a, real(v.y), &ok);
		append(a, real(v.z), &ok);
	}
	if (!ok) {
		json_decref(a);
		return NULL;
	}
	return a;
}

/* n numbers as a JSON array, NULL when out of memory. */
static json_t *reals(const double *x, int n)
{
	json_t *r = json_array();
	bool ok = r != NULL;
	for (int i = 0; r && i < n; i++)
		append(r, real(x[i]), &ok);
	if (!ok) {
		json_decref(r);
		return NULL;
	}
	return r;
}

/* The intrinsics and distortion as OpenCV takes them: K with the
 * principal point in OpenCV's convention, where pixel (i, j)'s centre is
 * at (i, j) rather than (i + 0.5, j + 0.5), the model, and (k1, k2, p1,
 * p2, k3), so cv2.undistort(image, K, distortion) gives the pinhole
 * image; or for the fisheye model (k1, k2, k3, k4), for
 * cv2.fisheye.undistortImage. */
static void put_opencv(json_t *cam, const struct frame_camera *c, bool *ok)
{
	json_t *k = json_array();
	if (!k) {
		*ok = false;
		return;
	}
	const double rows[3][3] = {{c->fx, 0, c->cx - 0.5}, {0, c->fy, c->cy - 0.5}, {0, 0, 1}};
	for (int i = 0; i < 3; i++)
		append(k, reals(rows[i], 3), ok);
	put(cam, "K", k, ok);
	put(cam, "distortion_model", json_string(c->fisheye ? "fisheye" : "pinhole"), ok);
	double d[5];
	for (int i = 0; i < 5; i++)
		d[i] = c->distortion[i];
	put(cam, "distortion", reals(d, c->fisheye ? 4 : 5), ok);
}

static json_t *row4(double a, double b, double c, double d)
{
	json_t *r = json_array();
	bool ok = r != NULL;
	if (r) {
		append(r, real(a), &ok);
		append(r, real(b), &ok);
		append(r, real(c), &ok);
		append(r, real(d), &ok);
	}
	if (!ok) {
		json_decref(r);
		return NULL;
	}
	return r;
}

static json_t *string_or_null(const char *s)
{
	return s ? json_string(s) : json_null();
}

/* Dump `root` (consumed) and end the text with a newline. */
static char *dump_line(json_t *root, size_t flags)
{
	char *text = json_dumps(root, flags);
	json_decref(root);
	if (!text)
		return NULL;
	size_t n = strlen(text);
	char *line = realloc(text, n + 2);
	if (!line) {
		free(text);
		return NULL;
	}
	line[n] = '\n';
	line[n + 1] = '\0';
	return line;
}

/* ---- classes.json ------------------------------------------------------- */

/* A class's preview colour as the 8-bit sRGB triple [r, g, b] (0..255). */
static json_t *color_json(vec3 c)
{
	json_t *a = json_array();
	bool ok = a != NULL;
	const float v[3] = {c.x, c.y, c.z};
	for (int i = 0; ok && i < 3; i++)
		append(a, json_integer(lrintf(255.0f * v[i])), &ok);
	if (!ok) {
		json_decref(a);
		return NULL;
	}
	return a;
}

/* {"classes":[{"name":"background","id":0},...],"background":0,"unlabeled":255}
 * A class that declares a preview colour carries it, "color": [r, g, b]
 * in 8-bit sRGB, for the viewers and tools that colour masks; the others
 * have none, and each tool keeps its own default for them, so a scene
 * without colours gives the classes.json it always gave. A distractor
 * class says so, "distractor": true, and a class whose glass the
 * labels look through, "see_through": true; the others say nothing. */
char *write_classes_json(const struct plan *plan)
{
	json_t *root = json_object(), *classes = json_array();
	bool ok = root && classes;
	for (int c = 0; ok && c < plan->class_count; c++) {
		json_t *entry = json_object();
		if (!entry) {
			ok = false;
			break;
		}
		put(entry, "name", json_string(plan->classes[c].name), &ok);
		put(entry, "id", json_integer(plan->classes[c].id), &ok);
		if (plan->classes[c].has_color)
			put(entry, "color", color_json(plan->classes[c].color), &ok);
		if (plan->classes[c].distractor)
			put(entry, "distractor", json_true(), &ok);
		if (plan->classes[c].see_through)
			put(entry, "see_through", json_true(), &ok);
		append(classes, entry, &ok);
	}
	if (!ok) {
		json_decref(root);
		json_decref(classes);
		return NULL;
	}
	put(root, "classes", classes, &ok);
	put(root, "background", json_integer(plan->background_id), &ok);
	put(root, "unlabeled", json_integer(plan->unlabeled_id), &ok);
	if (!ok) {
		json_decref(root);
		return NULL;
	}
	return dump_line(root, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
}

/* ---- One manifest line -------------------------------------------------- */

static json_t *files_json(const struct plan *plan, const struct slot *slot,
			  const bool enabled[PLAN_OUT_COUNT])
{
	json_t *files = json_object();
	bool ok = files != NULL;
	for (int k = 0; ok && k < PLAN_OUT_COUNT; k++) {
		if (!enabled[k])
			continue;
		char name[WRITE_NAME_MAX], path[WRITE_NAME_MAX + 16];
		write_file_name(plan, &slot->frame, (enum plan_output_kind)k, name, sizeof(name));
		snprintf(path, sizeof(path), "%s/%s", plan_output_name((enum plan_output_kind)k), name);
		put(files, plan_output_name((enum plan_output_kind)k), json_string(path), &ok);
	}
	if (!ok) {
		json_decref(files);
		return NULL;
	}
	return files;
}

/* Intrinsics, pose, and the 4x4 camera-to-world matrix whose columns are
 * the camera's right, up and back axes and its position (camera looks down
 * its -Z, OpenGL style). */
static json_t *camera_json(const struct plan *plan, const struct frame_camera *c)
{
	json_t *cam = json_object(), *m = json_array();
	bool ok = cam && m;
	if (!ok) {
		json_decref(cam);
		json_decref(m);
		return NULL;
	}
	put(cam, "width", json_integer(c->width), &ok);
	put(cam, "height", json_integer(c->height), &ok);
	put(cam, "fov_y", real(c->fov_y_deg), &ok);
	put(cam, "fx", real(c->fx), &ok);
	put(cam, "fy", real(c->fy), &ok);
	put(cam, "cx", real(c->cx), &ok);
	put(cam, "cy", real(c->cy), &ok);
	put_opencv(cam, c, &ok);
	put(cam, "aperture_radius", real(c->aperture_radius), &ok);
	put(cam, "focus_distance", real(c->focus_distance), &ok);
	put(cam, "position", vec(c->position), &ok);
	put(cam, "look_at", vec(c->look_at), &ok);
	append(m, row4(c->right.x, c->true_up.x, c->back.x, c->position.x), &ok);
	append(m, row4(c->right.y, c->true_up.y, c->back.y, c->position.y), &ok);
	append(m, row4(c->right.z, c->true_up.z, c->back.z, c->position.z), &ok);
	append(m, row4(0, 0, 0, 1), &ok);
	put(cam, "cam_to_world", m, &ok);
	if (plan->motion) { /* the pose above is the shutter's centre's */
		put(cam, "shutter", real(c->shutter), &ok);
		put(cam, "velocity", vec(c->velocity), &ok);
		put(cam, "angular_velocity", vec(c->angular_velocity), &ok);
	}
	if (!ok) {
		json_decref(cam);
		return NULL;
	}
	return cam;
}

/* The sensor's values as the frame drew them (sensor.c in src/render). */
static json_t *sensor_json(const struct frame_sensor *s)
{
	json_t *o = json_object();
	bool ok = o != NULL;
	put(o, "iso", real(s->iso), &ok);
	put(o, "electrons", real(s->electrons), &ok);
	put(o, "read_noise", real(s->read_noise), &ok);
	put(o, "vignetting", real(s->vignetting), &ok);
	put(o, "white_balance", vec(s->white_balance), &ok);
	if (!ok) {
		json_decref(o);
		return NULL;
	}
	return o;
}

/* A light's JSON object, its "type" first; *ok false when out of memory. */
static json_t *light_object(const char *type, bool *ok)
{
	json_t *o = json_object();
	*ok = o != NULL;
	if (o)
		put(o, "type", json_string(type), ok);
	return o;
}

/* The object when every field went in, else NULL (and the object freed). */
static json_t *finished(json_t *o, bool ok)
{
	if (ok)
		return o;
	json_decref(o);
	return NULL;
}

static json_t *sphere_light_json(const struct frame_sphere_light *l)
{
	bool ok = true;
	json_t *o = light_object("sphere", &ok);
	put(o, "position", vec(l->position), &ok);
	put(o, "radius", real(l->radius), &ok);
	put(o, "power", real(l->power), &ok);
	put(o, "temperature", real(l->temperature), &ok);
	put(o, "rgb", vec(l->rgb), &ok);
	return finished(o, ok);
}

static json_t *dome_light_json(const struct frame *f)
{
	bool ok = true;
	json_t *o = light_object("dome", &ok);
	put(o, "radiance", real(f->dome_scale), &ok);
	put(o, "rgb", vec(f->dome_radiance), &ok);
	put(o, "rotation_y", real(f->dome_rotation_y), &ok);
	put(o, "image", f->dome_image ? json_string(f->dome_image->name) : json_null(), &ok);
	return finished(o, ok);
}

static json_t *rect_light_json(const struct frame_rect_light *l)
{
	bool ok = true;
	json_t *o = light_object("rect", &ok);
	put(o, "position", vec(l->position), &ok);
	put(o, "half_u", vec(l->half_u), &ok);
	put(o, "half_v", vec(l->half_v), &ok);
	put(o, "normal", vec(l->normal), &ok);
	put(o, "power", real(l->power), &ok);
	put(o, "temperature", real(l->temperature), &ok);
	put(o, "rgb", vec(l->rgb), &ok);
	return finished(o, ok);
}

static json_t *distant_light_json(const struct frame_distant_light *l)
{
	bool ok = true;
	json_t *o = light_object("distant", &ok);
	put(o, "direction", vec(l->direction), &ok);
	put(o, "irradiance", real(l->irradiance), &ok);
	put(o, "temperature", real(l->temperature), &ok);
	put(o, "rgb", vec(l->rgb), &ok);
	return finished(o, ok);
}

json_t *write_lights_json(const struct frame *f)
{
	json_t *lights = json_array();
	bool ok = lights != NULL;
	for (int i = 0; ok && i < f->sphere_light_count; i++)
		append(lights, sphere_light_json(&f->sphere_lights[i]), &ok);
	for (int i = 0; ok && i < f->rect_light_count; i++)
		append(lights, rect_light_json(&f->rect_lights[i]), &ok);
	for (int i = 0; ok && i < f->distant_light_count; i++)
		append(lights, distant_light_json(&f->distant_lights[i]), &ok);
	if (ok && f->has_dome)
		append(lights, dome_light_json(f), &ok);
	if (!ok) {
		json_decref(lights);
		return NULL;
	}
	return lights;
}

/* An object-to-world transform as a 4 x 4 matrix of rows, the last
 * [0, 0, 0, 1], as cam_to_world is written: a point p of the asset goes
 * to M [p, 1] in the world. */
static json_t *to_world_json(const xform *t)
{
	json_t *m = json_array();
	bool ok = m != NULL;
	for (int r = 0; ok && r < 3; r++)
		append(m, row4(t->m[r][0], t->m[r][1], t->m[r][2], t->m[r][3]), &ok);
	if (ok)
		append(m, row4(0, 0, 0, 1), &ok);
	return finished(m, ok);
}

/* {"name":..,"albedo":[r,g,b],"roughness":..,"metallic":..,"emission":[r,g,b],"texture":..,
 *  "normal_map":..,"metallic_roughness":..}:
 * what the instance drew from its material this frame, so that a study
 * can tell which randomized value its results follow. name is null for
 * an asset's own look (the mesh file's colour); texture and the maps are
 * the images the material gave it, by the names dataset.json's inputs
 * use, or null (a mesh file's own texture belongs to its asset and is
 * not drawn). */
static json_t *material_json(const struct plan *plan, const struct frame_instance *inst)
{
	json_t *o = json_object();
	bool ok = o != NULL;
	const char *name = inst->material >= 0 && inst->material < plan->material_count
				   ? plan->materials[inst->material].name : NULL;
	put(o, "name", string_or_null(name), &ok);
	put(o, "albedo", vec(inst->albedo), &ok);
	put(o, "roughness", real(inst->roughness), &ok);
	put(o, "metallic", real(inst->metallic), &ok);
	put(o, "emission", vec(inst->emission), &ok);
	put(o, "texture", string_or_null(inst->texture ? inst->texture->name : NULL), &ok);
	put(o, "normal_map", string_or_null(inst->normal_map ? inst->normal_map->name : NULL), &ok);
	put(o, "metallic_roughness",
	    string_or_null(inst->metallic_roughness ? inst->metallic_roughness->name : NULL), &ok);
	return finished(o, ok);
}

/* The 8 corners of an instance's 3D box, as [[x, y, z], ...]. */
static json_t *corners_json(const vec3 corners[8])
{
	json_t *list = json_array();
	bool ok = list != NULL;
	for (int c = 0; ok && c < 8; c++)
		append(list, vec(corners[c]), &ok);
	if (!ok) {
		json_decref(list);
		return NULL;
	}
	return list;
}

/* {"id":1,"name":..,"class":..,"class_id":..,"asset":..,"to_world":[[..] x 4],
 *  "velocity":[..],"angular_velocity":[..] (in a scene with motion),
 *  "material":{..},"pixels":..,"bbox":[..] or null,
 *  "unoccluded_pixels":..,"visible_fraction":..,"box3d":[[u,v,depth] x 8]}
 * The world corners are left out: with the intrinsics and cam_to_world
 * they follow from (u, v, depth), and a line per frame stays short. */
static json_t *instance_json(const struct plan *plan, const struct slot *slot, int i)
{
	const struct frame_instance *inst = &slot->frame.instances[i];
	const struct slot_instance_stats *s = &slot->stats[i];
	const char *asset = inst->asset >= 0 && inst->asset < plan->asset_count
				    ? plan->assets[inst->asset].name : NULL;
	json_t *o = json_object();
	bool ok = o != NULL;
	if (!ok)
		return NULL;
	put(o, "id", json_integer(i + 1), &ok);
	put(o, "name", string_or_null(inst->name), &ok);
	put(o, "class", string_or_null(plan_class_name(plan, inst->class_id)), &ok);
	put(o, "class_id", json_integer(inst->class_id), &ok);
	put(o, "asset", string_or_null(asset), &ok);
	put(o, "to_world", to_world_json(&inst->to_world), &ok);
	if (plan->motion) {
		put(o, "velocity", vec(inst->velocity), &ok);
		put(o, "angular_velocity", vec(inst->angular_velocity), &ok);
	}
	put(o, "material", material_json(plan, inst), &ok);
	put(o, "pixels", json_integer(s->pixels), &ok);
	if (s->pixels > 0)
		put(o, "bbox", json_pack("[iiii]", s->x_min, s->y_min, s->x_max, s->y_max), &ok);
	else
		put(o, "bbox", json_null(), &ok);
	put(o, "unoccluded_pixels", json_integer(s->unoccluded_pixels), &ok);
	put(o, "visible_fraction", real(s->visible_fraction), &ok);
	put(o, "box3d", corners_json(s->box3d_image), &ok);
	if (!ok) {
		json_decref(o);
		return NULL;
	}
	return o;
}

static json_t *instances_json(const struct plan *plan, const struct slot *slot)
{
	json_t *list = json_array();
	bool ok = list != NULL;
	for (int i = 0; ok && i < slot->frame.instance_count; i++)
		append(list, instance_json(plan, slot, i), &ok);
	if (!ok) {
		json_decref(list);
		return NULL;
	}
	return list;
}

char *write_frame_line(const struct plan *plan, const struct slot *slot,
		       const bool enabled[PLAN_OUT_COUNT])
{
	const struct frame *f = &slot->frame;
	/* The key of the frame's stream 0: a short fingerprint of (seed,
	 * index) that identifies the frame's random draws. */
	char key[17];
	snprintf(key, sizeof(key), "%016" PRIx64, rng_key(f->seed, (uint64_t)f->index, 0));
	json_t *root = json_object();
	bool ok = root != NULL;
	if (!ok)
		return NULL;
	put(root, "index", json_integer(f->index), &ok);
	put(root, "seed", json_integer((json_int_t)f->seed), &ok);
	if (plan_has_views(plan)) /* one line per view, in the cameras' order */
		put(root, "view", json_string(plan->cameras[f->view].name), &ok);
	put(root, "key", json_string(key), &ok);
	put(root, "files", files_json(plan, slot, enabled), &ok);
	put(root, "camera", camera_json(plan, &f->camera), &ok);
	if (f->sensor.enabled)
		put(root, "sensor", sensor_json(&f->sensor), &ok);
	if (enabled[PLAN_OUT_RGB] && plan->output.format[PLAN_OUT_RGB] == PLAN_FILE_JPEG)
		put(root, "jpeg_quality", json_integer(f->jpeg_quality), &ok);
	put(root, "lights", write_lights_json(f), &ok);
	/* A skipped frame was not rendered: it has no pixels to count. */
	put(root, "instances", frame_skipped(plan, f) ? json_array() : instances_json(plan, slot), &ok);
	put(root, "dropped_placements", json_integer(f->dropped_placements), &ok);
	if (plan->visibility.rule_count > 0) /* a scene without rules keeps its lines */
		put(root, "visibility", json_pack("{s:i,s:b,s:b}", "draw", f->draw, "met",
						  f->visibility == FRAME_VISIBLE, "skipped",
						  frame_skipped(plan, f)), &ok);
	if (!ok) {
		json_decref(root);
		return NULL;
	}
	return dump_line(root, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(7));
}

/* ---- dataset.json ------------------------------------------------------- */

/* The command that makes the dataset again: the scene, the seed and every
 * override, in order, each one shell word. */
static char *dataset_command(const struct plan *plan, const char *scene, uint64_t seed)
{
	char *command = NULL, *word = identity_shell_word(scene);
	if (!word || asprintf(&command, "sdgc %s --seed %" PRIu64, word, seed) < 0)
		command = NULL;
	free(word);
	for (int i = 0; command && i < plan->override_count; i++) {
		char *longer = NULL;
		word = identity_shell_word(plan->overrides[i].given);
		if (!word || asprintf(&longer, "%s --set %s", command, word) < 0)
			longer = NULL;
		free(word);
		free(command);
		command = longer;
	}
	return command;
}

/* [{"given":..,"resolved":"PATH=VALUE","scene_value":..}, ...] */
static json_t *overrides_json(const struct plan *plan)
{
	json_t *list = json_array();
	bool ok = list != NULL;
	for (int i = 0; ok && i < plan->override_count; i++) {
		const struct plan_override *o = &plan->overrides[i];
		char *resolved = NULL;
		json_t *item = json_object();
		ok = item && asprintf(&resolved, "%s=%s", o->path, o->value) >= 0;
		if (ok) {
			put(item, "given", json_string(o->given), &ok);
			put(item, "resolved", json_string(resolved), &ok);
			put(item, "scene_value", string_or_null(o->scene_value), &ok);
			free(resolved);
		}
		append(list, item, &ok);
	}
	if (!ok) {
		json_decref(list);
		return NULL;
	}
	return list;
}

/* [{"path":..,"hash":..}, ...]: every file the scene reads. */
static json_t *inputs_json(const struct plan *plan)
{
	json_t *list = json_array();
	bool ok = list != NULL;
	for (int i = 0; ok && i < plan->input_count; i++) {
		char hash[17];
		snprintf(hash, sizeof(hash), "%016" PRIx64, plan->inputs[i].hash);
		json_t *item = json_object();
		put(item, "path", json_string(plan->inputs[i].path), &ok);
		put(item, "hash", json_string(hash), &ok);
		append(list, item, &ok);
	}
	if (!ok) {
		json_decref(list);
		return NULL;
	}
	return list;
}

/* {"sdgc_version":..,"scene":..,"scene_hash":..,"overrides":[..],
 *  "inputs":[..],"seed":..,"command":..,"views":[..]}
 * Everything a frame depends on and nothing a run's shape does (how many
 * frames, which range, threads, writers), so every shard of a dataset
 * writes the same bytes and resume can compare them (identity.h). */
char *write_dataset_json(const struct plan *plan, uint64_t seed)
{
	const char *scene = plan->scene_path ? plan->scene_path : "";
	char hash[17], *command = dataset_command(plan, scene, seed);
	snprintf(hash, sizeof(hash), "%016" PRIx64, plan->scene_hash);
	json_t *root = json_object();
	bool ok = root && command;
	if (ok) {
		put(root, "sdgc_version", json_string(SDGC_VERSION), &ok);
		put(root, "scene", json_string(scene), &ok);
		put(root, "scene_hash", json_string(hash), &ok);
		put(root, "overrides", overrides_json(plan), &ok);
		put(root, "inputs", inputs_json(plan), &ok);
		put(root, "seed", json_integer((json_int_t)seed), &ok);
		put(root, "command", json_string(command), &ok);
	}
	if (ok && plan_has_views(plan)) { /* the views of every frame, in line order */
		json_t *views = json_array();
		ok = views != NULL;
		for (int v = 0; ok && v < plan->camera_count; v++)
			append(views, json_string(plan->cameras[v].name), &ok);
		put(root, "views", views, &ok);
	}
	free(command);
	if (!ok) {
		json_decref(root);
		return NULL;
	}
	return dump_line(root, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
}
