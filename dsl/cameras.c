/* cameras.c: the camera section, or the named views of `cameras`.
 *
 * A camera stands at a position (or on an orbit around a target), looks at
 * a point and has a lens (field of view); a named view may follow another
 * view, so a stereo pair moves as one rig. */
#include "lower.h"

#include "rng.h"

/* Every camera function takes `at`, the camera's path in the scene:
 * "camera", or "cameras.NAME" for a named view. It names the camera in
 * messages and keys its random streams ("cameras.left.position"), so a
 * view draws the same values whatever other cameras the scene declares. */

/* A fixed camera must have somewhere to look and a way to stand up. */
static bool check_view(struct dsl_ctx *ctx, const struct node *node, const struct plan_camera *cam,
		       const char *at)
{
	if (cam->position.kind != PLAN_DIST_CONST || cam->look_at.kind != PLAN_DIST_CONST)
		return true;
	vec3 view = v3_sub(cam->look_at.lo, cam->position.lo);
	if (v3_len(view) == 0.0f) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s.look_at is the camera's own position", at);
		return false;
	}
	if (v3_len(v3_cross(view, cam->up)) == 0.0f) {
		diag_error(ctx->diag, dsl_at(ctx, node), "%s.up is parallel to the view direction", at);
		return false;
	}
	return true;
}

/* up -> vec3, not zero */
static bool lower_up(struct dsl_ctx *ctx, const struct node *node, vec3 *up, const char *at)
{
	char path[DSL_PATH_MAX];
	if (!dsl_vec3(ctx, node, dsl_path(path, "%s.up", at), RANGE_ANY, up))
		return false;
	if (v3_len(*up) > 0.0f)
		return true;
	diag_error(ctx->diag, dsl_at(ctx, node), "%s.up must not be zero", at);
	return false;
}

/* orbit -> { target: dist3, azimuth: dist, elevation: dist, distance: dist }
 *          (degrees; azimuth about +Y from +Z, elevation -90..90; distance > 0) */
static bool lower_orbit(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			const char *at)
{
	static const char *const keys[] = {"target", "azimuth", "elevation", "distance", NULL};
	char path[DSL_PATH_MAX], orbit[DSL_PATH_MAX];
	const struct node *v;
	dsl_path(orbit, "%s.orbit", at);
	if (!dsl_want_map(ctx, node, orbit))
		return false;
	bool ok = dsl_check_keys(ctx, node, orbit, keys);
	cam->orbit = true;
	if ((v = dsl_lookup(node, "target")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.target", orbit), 3, RANGE_ANY, &cam->target) && ok;
	if ((v = dsl_lookup(node, "azimuth")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.azimuth", orbit), 1, RANGE_ANY, &cam->azimuth) && ok;
	if ((v = dsl_lookup(node, "elevation")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.elevation", orbit), 1, RANGE_CLOSED(-90, 90),
			      &cam->elevation) && ok;
	if ((v = dsl_lookup(node, "distance")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.distance", orbit), 1, RANGE_ABOVE(0),
			      &cam->distance) && ok;
	return ok;
}

/* A camera that follows another takes that camera's pose: none of its
 * own, and `offset` only with `follow`. */
static bool check_follower(struct dsl_ctx *ctx, const struct node *node, const char *at)
{
	static const char *const pose[] = {"position", "orbit",    "look_at",          "up",
					   "roll",     "velocity", "angular_velocity", NULL};
	const struct node *follow = dsl_lookup(node, "follow"), *offset = dsl_lookup(node, "offset");
	if (!follow) {
		if (!offset)
			return true;
		diag_error(ctx->diag, dsl_at(ctx, offset->key), "%s has 'offset' but no 'follow': an offset "
			   "is taken from the camera it follows", at);
		return false;
	}
	for (int i = 0; pose[i]; i++) {
		const struct node *v = dsl_lookup(node, pose[i]);
		if (v) {
			diag_error(ctx->diag, dsl_at(ctx, v->key), "%s follows another camera and takes its pose: "
				   "remove '%s'", at, pose[i]);
			return false;
		}
	}
	return true;
}

/* Exactly one of `position` and `orbit`; at most one of `fov_y` and
 * `focal_length`, and of `distortion` and `fisheye`; `look_at` is
 * required without an orbit. A follower
 * has none of these but its lens. */
static bool check_camera_choices(struct dsl_ctx *ctx, const struct node *node, const char *at)
{
	const struct node *position = dsl_lookup(node, "position"), *orbit = dsl_lookup(node, "orbit");
	const struct node *fov = dsl_lookup(node, "fov_y"), *focal = dsl_lookup(node, "focal_length");
	const struct node *fisheye = dsl_lookup(node, "fisheye");
	if (fov && focal) {
		diag_error(ctx->diag, dsl_at(ctx, focal->key),
			   "%s has both 'fov_y' and 'focal_length': give one", at);
		return false;
	}
	if (fisheye && dsl_lookup(node, "distortion")) {
		diag_error(ctx->diag, dsl_at(ctx, fisheye->key), "%s has both 'distortion' and 'fisheye': "
			   "give one lens model", at);
		return false;
	}
	if (dsl_lookup(node, "follow") || dsl_lookup(node, "offset"))
		return check_follower(ctx, node, at);
	if (position && orbit) {
		diag_error(ctx->diag, dsl_at(ctx, orbit->key), "%s has both 'position' and 'orbit': give one", at);
		return false;
	}
	if (!position && !orbit) {
		diag_error(ctx->diag, dsl_at(ctx, node), "missing required key 'position' (or 'orbit') in %s", at);
		return false;
	}
	if (!orbit && !dsl_lookup(node, "look_at")) {
		diag_error(ctx->diag, dsl_at(ctx, node), "missing required key 'look_at' in %s", at);
		return false;
	}
	return true;
}

/* A dim-1 distribution of `at` that is 0 unless the scene gives it. */
static struct plan_dist zero_dist(const char *at, const char *what)
{
	char path[DSL_PATH_MAX];
	return (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1,
				  .stream = rng_stream_of(dsl_path(path, "%s.%s", at, what))};
}

/* The coefficients of lens model `model` into cam->distortion, in the
 * order of `names` (five, NULL past the model's last), each 0 unless
 * given; `keys` are the model's keys, all optional. */
static bool lower_coefficients(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			       const char *at, const char *model, const char *const *names,
			       const char *const *keys)
{
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	dsl_path(where, "%s.%s", at, model);
	if (!dsl_want_map(ctx, node, where))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	cam->distorted = true;
	for (int i = 0; i < 5; i++) {
		const struct node *v = names[i] ? dsl_lookup(node, names[i]) : NULL;
		cam->distortion[i] = zero_dist(where, names[i] ? names[i] : "unused");
		if (v)
			ok = dsl_dist(ctx, v, dsl_path(path, "%s.%s", where, names[i]), 1, RANGE_ANY,
				      &cam->distortion[i]) && ok;
	}
	return ok;
}

/* distortion -> { k1?: dist, k2?: dist, p1?: dist, p2?: dist, k3?: dist }
 *               (OpenCV's coefficients, each 0 unless given) */
static bool lower_distortion(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			     const char *at)
{
	static const char *const names[] = {"k1", "k2", "p1", "p2", "k3"};
	static const char *const keys[] = {"k1?", "k2?", "p1?", "p2?", "k3?", NULL};
	return lower_coefficients(ctx, node, cam, at, "distortion", names, keys);
}

/* fisheye -> { k1?: dist, k2?: dist, k3?: dist, k4?: dist }
 *            (cv2.fisheye's coefficients, each 0 unless given; never
 *            with distortion) */
static bool lower_fisheye(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			  const char *at)
{
	static const char *const names[] = {"k1", "k2", "k3", "k4", NULL};
	static const char *const keys[] = {"k1?", "k2?", "k3?", "k4?", NULL};
	cam->fisheye = true;
	return lower_coefficients(ctx, node, cam, at, "fisheye", names, keys);
}

/* principal_point -> { dx?: dist, dy?: dist } (pixels from the image
 *                     centre, dx right, dy down; each 0 unless given).
 * Not x and y: y is a boolean word to YAML 1.1 readers such as PyYAML. */
static bool lower_principal_point(struct dsl_ctx *ctx, const struct node *node,
				  struct plan_camera *cam, const char *at)
{
	static const char *const keys[] = {"dx?", "dy?", NULL};
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	dsl_path(where, "%s.principal_point", at);
	if (!dsl_want_map(ctx, node, where))
		return false;
	bool ok = dsl_check_keys(ctx, node, where, keys);
	const struct node *v;
	cam->principal_offset = true;
	cam->principal_x = zero_dist(where, "dx");
	cam->principal_y = zero_dist(where, "dy");
	if ((v = dsl_lookup(node, "dx")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.dx", where), 1, RANGE_ANY, &cam->principal_x) && ok;
	if ((v = dsl_lookup(node, "dy")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.dy", where), 1, RANGE_ANY, &cam->principal_y) && ok;
	return ok;
}

/* aperture -> { f_number: dist } | { radius: dist } (each > 0; metres for
 * the radius) */
static bool lower_aperture(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			   const char *at)
{
	static const char *const keys[] = {"f_number?", "radius?", NULL};
	char path[DSL_PATH_MAX], where[DSL_PATH_MAX];
	dsl_path(where, "%s.aperture", at);
	if (!dsl_want_map(ctx, node, where) || !dsl_check_keys(ctx, node, where, keys))
		return false;
	const struct node *f = dsl_lookup(node, "f_number"), *r = dsl_lookup(node, "radius");
	if (!f == !r) {
		diag_error(ctx->diag, dsl_at(ctx, node), f ? "%s has both 'f_number' and 'radius': give one"
							   : "%s needs 'f_number' or 'radius'", where);
		return false;
	}
	cam->aperture = f ? PLAN_APERTURE_F_NUMBER : PLAN_APERTURE_RADIUS;
	return dsl_dist(ctx, f ? f : r, dsl_path(path, "%s.%s", where, f ? "f_number" : "radius"), 1,
			RANGE_ABOVE(0), &cam->aperture_value);
}

/* shutter?: dist (seconds the shutter is open, >= 0; default 0, an
 * instant): the subframes are spread over it, and whatever has a velocity
 * blurs (docs/design.md, decision 23). */
static bool lower_shutter(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			  const char *at)
{
	char path[DSL_PATH_MAX];
	const struct node *v = dsl_lookup(node, "shutter");
	cam->shutter = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1,
					  .stream = rng_stream_of(dsl_path(path, "%s.shutter", at))};
	if (!v)
		return true;
	ctx->plan->motion = true;
	return dsl_dist(ctx, v, path, 1, RANGE_AT_LEAST(0), &cam->shutter);
}

/* focus_distance -> dist (metres, > 0) | { object: name } (a static
 * object: the distance along the optical axis to its centre, each frame;
 * src/sample/sample.c) */
static bool lower_focus(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			const char *at)
{
	static const char *const keys[] = {"object", NULL};
	char path[DSL_PATH_MAX];
	dsl_path(path, "%s.focus_distance", at);
	if (node->kind != NODE_MAP || !dsl_lookup(node, "object")) {
		cam->focus_set = true;
		return dsl_dist(ctx, node, path, 1, RANGE_ABOVE(0), &cam->focus_distance);
	}
	if (!dsl_check_keys(ctx, node, path, keys))
		return false;
	dsl_path(path, "%s.focus_distance.object", at);
	return dsl_ref_object(ctx, dsl_lookup(node, "object"), path, &cam->focus_object);
}

/* The lens: focal_length: dist (mm, > 0), sensor_height?: number (mm,
 * default 24), distortion? | fisheye?, principal_point?, aperture?,
 * focus_distance?, shutter?. */
static bool lower_lens(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
		       const char *at)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = true;
	cam->sensor_mm = 24.0f;
	if ((v = dsl_lookup(node, "sensor_height")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.sensor_height", at), RANGE_ABOVE(0), &cam->sensor_mm) && ok;
	if ((v = dsl_lookup(node, "focal_length"))) {
		cam->use_focal = true;
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.focal_length", at), 1, RANGE_ABOVE(0), &cam->focal_mm) && ok;
	}
	if ((v = dsl_lookup(node, "distortion")))
		ok = lower_distortion(ctx, v, cam, at) && ok;
	if ((v = dsl_lookup(node, "fisheye")))
		ok = lower_fisheye(ctx, v, cam, at) && ok;
	if ((v = dsl_lookup(node, "principal_point")))
		ok = lower_principal_point(ctx, v, cam, at) && ok;
	if ((v = dsl_lookup(node, "aperture")))
		ok = lower_aperture(ctx, v, cam, at) && ok;
	if ((v = dsl_lookup(node, "focus_distance")))
		ok = lower_focus(ctx, v, cam, at) && ok;
	return lower_shutter(ctx, node, cam, at) && ok;
}

/* One camera's keys, into `cam` (which holds the defaults); `keys` is
 * the list to check, which for a named view also allows `name`. */
static bool lower_one_camera(struct dsl_ctx *ctx, const struct node *node, struct plan_camera *cam,
			     const char *at, const char *const *keys)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = dsl_check_keys(ctx, node, at, keys);
	ok = ok && check_camera_choices(ctx, node, at);
	if ((v = dsl_lookup(node, "fov_y")))
		ok = dsl_float(ctx, v, dsl_path(path, "%s.fov_y", at), RANGE_OPEN(0, 180), &cam->fov_y_deg) && ok;
	ok = lower_lens(ctx, node, cam, at) && ok;
	if ((v = dsl_lookup(node, "position")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.position", at), 3, RANGE_ANY, &cam->position) && ok;
	if ((v = dsl_lookup(node, "orbit")))
		ok = lower_orbit(ctx, v, cam, at) && ok;
	if ((v = dsl_lookup(node, "look_at")))
		ok = dsl_dist(ctx, v, dsl_path(path, "%s.look_at", at), 3, RANGE_ANY, &cam->look_at) && ok;
	cam->look_at_set = v != NULL;
	if ((v = dsl_lookup(node, "up")))
		ok = lower_up(ctx, v, &cam->up, at) && ok;
	ok = dsl_lower_motion(ctx, node, at, &cam->motion) && ok;
	cam->roll = (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = 1,
				       .stream = rng_stream_of(dsl_path(path, "%s.roll", at))};
	if ((v = dsl_lookup(node, "roll")))
		ok = dsl_dist(ctx, v, path, 1, RANGE_ANY, &cam->roll) && ok;
	return ok && (cam->orbit || cam->follows >= 0 || check_view(ctx, node, cam, at));
}

/* camera -> { fov_y?: number | focal_length?: dist, sensor_height?: number,
 *             distortion?: distortion | fisheye?: fisheye, principal_point?: principal_point,
 *             aperture?: aperture, focus_distance?: focus_distance, shutter?: dist,
 *             position: dist3 | orbit: orbit, look_at: dist3, up?: vec3, roll?: dist,
 *             velocity?: dist3, angular_velocity?: dist3 }
 *           (fov_y in degrees, between 0 and 180 exclusive; roll in degrees) */
bool dsl_lower_camera(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"fov_y?", "focal_length?", "sensor_height?", "distortion?",
					   "fisheye?", "principal_point?", "aperture?", "focus_distance?",
					   "shutter?", "position?", "orbit?", "look_at?", "up?", "roll?",
					   "velocity?", "angular_velocity?", NULL};
	if (!dsl_want_map(ctx, node, "camera"))
		return false;
	return lower_one_camera(ctx, node, &ctx->plan->cameras[0], "camera", keys);
}

/* follow?: name (a camera listed before this one), offset?: vec3 (metres
 * along that camera's right, up and back; default 0). The names table
 * holds only the cameras before this one, so a view can only follow an
 * earlier one, and a rig can never be a loop. */
static bool lower_follow(struct dsl_ctx *ctx, const struct node *node, const struct names *names,
			 struct plan_camera *cam, const char *at)
{
	char path[DSL_PATH_MAX];
	const struct node *v;
	bool ok = true;
	cam->follows = -1;
	cam->offset = v3(0, 0, 0);
	const char *followed;
	if ((v = dsl_lookup(node, "follow")) && !dsl_name(ctx, v, dsl_path(path, "%s.follow", at), "camera",
							   &followed)) {
		ok = false;
	} else if (v) {
		const struct name_slot *leader = dsl_names_find(names, v->text);
		const char *hint = leader || !dsl_reporting(ctx) ? NULL : dsl_names_suggest(names, v->text);
		if (leader)
			cam->follows = leader->index;
		else if (hint)
			diag_error(ctx->diag, dsl_at(ctx, v), "unknown camera '%s' to follow (did you mean '%s'?)",
				   v->text, hint);
		else
			diag_error(ctx->diag, dsl_at(ctx, v), "unknown camera '%s' to follow: a view follows one "
				   "listed before it", v->text);
		ok = leader != NULL && ok;
	}
	if ((v = dsl_lookup(node, "offset")))
		ok = dsl_vec3(ctx, v, dsl_path(path, "%s.offset", at), RANGE_ANY, &cam->offset) && ok;
	return ok;
}

/* cameras -> [ { name: name, <the keys of camera> | follow: name, offset?: vec3,
 *                <the lens keys of camera> }, ... ]
 *            (1 to PLAN_MAX_CAMERAS views, names unique)
 * Each view starts from the same defaults as `camera:`; the first is the
 * one --plan and the single-view tools see first. */
bool dsl_lower_cameras(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"name", "fov_y?", "focal_length?", "sensor_height?",
					   "distortion?", "fisheye?", "principal_point?", "aperture?",
					   "focus_distance?", "shutter?", "position?", "orbit?", "look_at?",
					   "up?", "roll?", "velocity?", "angular_velocity?", "follow?",
					   "offset?", NULL};
	struct plan *plan = ctx->plan;
	struct names names;
	if (!dsl_want_seq(ctx, node, "cameras"))
		return false;
	if (node->count < 1 || node->count > PLAN_MAX_CAMERAS) {
		diag_error(ctx->diag, dsl_at(ctx, node), "cameras has %d entries: give 1 to %d", node->count,
			   PLAN_MAX_CAMERAS);
		return false;
	}
	if (!dsl_names_init(&names, ctx->scratch, (size_t)node->count))
		return false;
	struct plan_camera defaults = plan->cameras[0];
	bool ok = true;
	int index = 0;
	node_each(item, node) {
		char at[DSL_PATH_MAX];
		struct plan_camera *cam = &plan->cameras[index];
		*cam = defaults;
		dsl_path(at, "cameras[%d]", index);
		if (!dsl_want_map(ctx, item, at)) {
			ok = false, index++;
			continue;
		}
		/* The view's path is its name; it follows only the cameras
		 * before it, so its own name enters the table last. */
		const struct node *name = dsl_lookup(item, "name");
		if (name && name->kind == NODE_SCALAR)
			dsl_path(at, "cameras.%.*s", (int)name->len, name->text);
		ok = lower_follow(ctx, item, &names, cam, at) && ok;
		if (name && !dsl_define(ctx, &names, name, at, "camera", index, &cam->name))
			ok = false;
		ok = lower_one_camera(ctx, item, cam, at, keys) && ok;
		index++;
	}
	plan->camera_count = index;
	return ok;
}

/* The scene has one `camera` or a list of `cameras`, never both. */
bool dsl_check_cameras(struct dsl_ctx *ctx, const struct node *root)
{
	const struct node *one = dsl_lookup(root, "camera"), *many = dsl_lookup(root, "cameras");
	if (one && many) {
		diag_error(ctx->diag, dsl_at(ctx, many->key),
			   "the scene has both 'camera' and 'cameras': give one");
		return false;
	}
	if (!one && !many) {
		diag_error(ctx->diag, dsl_at(ctx, root), "missing required key 'camera' (or 'cameras') in the scene");
		return false;
	}
	return true;
}
