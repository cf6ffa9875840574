/* plan.h: the compiled scene, the one data model every stage shares.
 *
 * dsl/ turns a scene file into a `struct plan`; after that the plan is
 * immutable. sample.c reads it to draw one frame, render/ reads its assets
 * and render settings, write/ its classes and outputs.
 *
 * Ownership: a plan owns everything it points to; all of it lives in the
 * plan's arena and is freed at once by plan_destroy(). Indices, not
 * pointers, connect its tables (an object names its asset by index), so a
 * plan can be printed, compared and hashed without chasing pointers.
 *
 * Randomness: every value that may vary per frame is a `plan_dist`. Each
 * carries its own stream number, a hash of its path in the scene file
 * ("camera.position"), so the value it draws depends only on (seed, frame,
 * stream) -- see rng.h. */
#ifndef SDGC_PLAN_H
#define SDGC_PLAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "vecmath.h"

/* ---- Distributions ------------------------------------------------------ */

enum plan_dist_kind {
	PLAN_DIST_CONST,       /* value = lo                                   */
	PLAN_DIST_UNIFORM,     /* each component uniform in [lo, hi)           */
	PLAN_DIST_UNIFORM_INT, /* integer uniform in [lo, hi], both included   */
	PLAN_DIST_NORMAL,      /* mean lo, standard deviation hi, per component,
	                          then clamped to [clamp_lo, clamp_hi]          */
	PLAN_DIST_LOG_UNIFORM, /* log uniform in [lo, hi), 0 < lo: power, scale */
	PLAN_DIST_CHOICE,      /* one of `choices`, by `cumulative` weights     */
};

/* A scalar (dim 1) or vector (dim 3) distribution. Scalars use x only.
 * A choice keeps its values and the running sum of its weights, scaled so
 * the last is 1: a draw u in [0, 1) picks the first entry whose sum is
 * above u (sample_pick). */
struct plan_dist {
	enum plan_dist_kind kind;
	int dim;
	vec3 lo, hi;
	uint64_t stream;
	vec3 clamp_lo, clamp_hi;  /* NORMAL only */
	int choice_count;         /* CHOICE only */
	const vec3 *choices;
	const float *cumulative;
};

/* The largest value a scalar distribution can draw (for sizing). */
float plan_dist_max(const struct plan_dist *dist);

/* A choice among table entries (materials), drawn per instance: `count`
 * indices with running weights ending in 1. count 0: no choice. */
struct plan_choice {
	int count;
	const int *items;
	const float *cumulative;
	uint64_t stream;
};

/* ---- Classes ------------------------------------------------------------ */

/* Semantic classes are declared in the scene with fixed ids (docs/design.md,
 * decision 3). Geometry without a class is `background`; rays that escape
 * are `unlabeled`. */
struct plan_class {
	const char *name;
	uint16_t id;
	bool annotated;   /* listed by `annotate` (or no filter): others are
	                     folded into background when the scene is compiled */
	bool distractor;  /* in the masks under its own id, but not an object
	                     to find: classes.json says so, and the tools that
	                     list objects (sdgc-coco) leave it out */
	bool has_color;   /* a preview colour for masks, sRGB 0..1 */
	vec3 color;
	/* The labels look through this class's transmitting surfaces to the
	 * first opaque one behind (true), or show the glass itself. */
	bool see_through;
};

/* ---- Materials ---------------------------------------------------------- */

/* A texture: texels in linear RGB, loaded once by dsl/ through
 * image_io.h (8- and 16-bit colour files are sRGB-decoded, float files
 * and maps of numbers kept as they are). */
struct plan_texture {
	const char *path;
	const char *name; /* as dataset.json's inputs name it (relative to the
	                     scene's folder when inside it): the manifest's */
	int width, height;
	float *rgb;   /* 3 per texel, rows from the top */
	float *alpha; /* 1 per texel, or NULL: the file has no alpha */
};

/* Images to draw from: `count` textures with running weights ending in 1,
 * drawn from stream `stream` (a material's per instance, with the
 * instance's sub-stream). count 0: none; count 1: always that one, with
 * no draw. */
struct plan_texture_set {
	int count;
	const struct plan_texture **items;
	const float *cumulative;
	uint64_t stream;
};

/* Lambertian diffuse, optionally with a GGX glossy lobe, and emission.
 * Every distribution is drawn per object instance, so ten props sharing
 * one material get ten colours. A material that names neither roughness
 * nor metallic is purely diffuse (`glossy` false): a matte surface, with
 * no lobe to choose between, so the renderer draws the bounces of such
 * surfaces sixteen at a time. */
struct plan_material {
	const char *name;
	struct plan_dist diffuse;   /* dim 3, linear RGB base colour in [0, 1] */
	bool glossy;                /* has the GGX lobe                        */
	struct plan_dist roughness; /* dim 1, [0, 1]; GGX alpha = roughness^2  */
	struct plan_dist metallic;  /* dim 1, [0, 1]                           */
	struct plan_dist emission;  /* dim 3, radiance W sr^-1 m^-2, >= 0      */
	struct plan_texture_set texture; /* one multiplies diffuse; count 0: none */
	/* Maps of numbers, glTF's: a tangent-space normal map (+X along u, +Y
	 * along v, each 2 t - 1), and a metallic-roughness map whose green
	 * channel multiplies roughness and blue metallic. count 0: none. */
	struct plan_texture_set normal_map;
	struct plan_texture_set metallic_roughness;
	/* glTF's mask: where the texture's alpha is below this, there is no
	 * surface, for any ray; 0: the texture's alpha is not used. */
	float alpha_cutoff;
	/* A dielectric boundary (glass) over the rest, with this share of the
	 * light, 0 (opaque) to 1; its index of refraction, and whether it is
	 * thin-walled (a window's sheet: straight through). The boundary is
	 * smooth where roughness is 0, its default here. */
	float transmission, ior;
	bool thin_walled;
};

/* ---- Assets ------------------------------------------------------------- */

enum plan_shape {
	PLAN_SHAPE_BOX,      /* size = full extents (x, y, z), centred        */
	PLAN_SHAPE_CYLINDER, /* size.x = radius, size.y = height, axis Y      */
	PLAN_SHAPE_SPHERE,   /* size.x = radius                               */
	PLAN_SHAPE_MESH,     /* triangles from a mesh file, in `mesh`         */
};

/* Triangles imported from a mesh file, already converted to metres and
 * Y up. normals and uvs are per vertex and may be NULL. */
struct plan_mesh {
	int vertex_count;
	float *positions; /* 3 per vertex */
	float *normals;   /* 3 per vertex, or NULL */
	float *uvs;       /* 2 per vertex, or NULL */
	int triangle_count;
	uint32_t *indices; /* 3 per triangle */
};

/* One primitive of an asset, centred at `offset` in the asset's frame. */
struct plan_part {
	enum plan_shape shape;
	vec3 size;
	vec3 offset;
	const struct plan_mesh *mesh; /* PLAN_SHAPE_MESH only; shared by every
	                                 part that uses the same file */
	/* A mesh file's own look, kept unless the scene's material overrides
	 * it: a base colour and/or the texture the file names (loaded by dsl/
	 * with the materials' textures, or NULL), and its normal and
	 * metallic-roughness maps (read as numbers, or NULL), each used where
	 * the instance's material has none of its own. `roughness` and
	 * `metallic` are the file's factors, which its metallic-roughness map
	 * multiplies when the asset keeps its own look. */
	bool has_color;
	vec3 color;
	const struct plan_texture *texture;
	const struct plan_texture *normal_map, *metallic_roughness;
	float roughness, metallic;
};

/* An asset is a rigid shape made of parts; it becomes one bottom-level
 * Embree scene, built once per run. `bounds_*` is its axis-aligned box in
 * its own frame (filled by dsl from the parts), used for placement. */
/* One face of an asset's convex hull, for resting poses (dsl/rest.c).
 * `down` turns the asset so that the face lies flat, facing -Y, and
 * `lowest` is the asset's lowest height after that turn (the face's plane
 * for hull vertices, the exact support of curved parts). A stable face is
 * one the asset can lie on: the centre of mass is over it. An unstable one
 * tips onto `rolls_to`, the stable face it ends on, which takes its share
 * of the drop probability. */
struct plan_rest_face {
	vec3 normal;       /* outward, unit, in the asset's frame */
	xform down;        /* rotation only */
	float lowest;
	float solid_angle; /* seen from the centre of mass, steradians */
	float probability; /* of coming to rest on it: 0 for an unstable face */
	bool stable;
	int rolls_to;      /* itself when stable */
	/* The face's corners in the asset's frame, counter-clockwise about
	 * `normal`: where a prop stacked on this one may stand. */
	int vertex_count;
	const vec3 *vertices;
};

/* The hull's face table of an asset placed with `rotation: resting`, or
 * that other props are stacked on, computed once by the compiler. `stable` lists the stable faces and
 * `cumulative` their running probabilities, ending in 1. */
struct plan_rest {
	vec3 centre_of_mass;
	bool solid;        /* volume-weighted; false: area-weighted (an open mesh) */
	int face_count;
	const struct plan_rest_face *faces;
	int stable_count;
	const int *stable;
	const float *cumulative;
};

struct plan_asset {
	const char *name;
	int part_count;
	struct plan_part *parts;
	vec3 bounds_min, bounds_max;
	const struct plan_rest *rest; /* NULL unless a group rests or stacks on it */
	bool has_class;   /* the asset's own class, for objects that give none */
	uint16_t class_id;
};

/* ---- Objects and scatter groups ---------------------------------------- */

/* How a thing moves while the shutter is open: a velocity in metres per
 * second and an angular velocity in degrees per second about the world's
 * axes through its own origin, each a dim-3 distribution drawn per frame
 * (per instance for a scatter group), the constant 0 when absent. The
 * drawn pose is the one at the shutter's centre (docs/design.md,
 * decision 23). */
struct plan_motion {
	struct plan_dist velocity, angular_velocity;
};

/* The material index of an object or group that names none: it keeps its
 * asset's own look, the base colour (and texture) its mesh file gives
 * (plan_part.has_color), or a neutral grey. A frame instance then carries
 * this index too, and its albedo is that colour. */
#define PLAN_OWN_LOOK (-1)

/* A static object: one asset placed by a position and Euler rotation
 * (degrees, X then Y then Z). `probability` < 1 makes it present in only
 * that share of the frames. */
struct plan_object {
	const char *name;
	int asset;
	int material;              /* PLAN_OWN_LOOK: the asset's own (see below) */
	uint16_t class_id;
	struct plan_dist position; /* dim 3 */
	struct plan_dist rotation; /* dim 3, degrees */
	struct plan_motion motion;
	float probability;
	uint64_t presence_stream;
	/* asset: {choice: [...]}: one of these per frame (stream
	 * "objects.NAME.asset"), else `asset` always. */
	int asset_choice_count;
	const int *asset_choices;
	const float *asset_cumulative;
	uint64_t asset_stream;
	bool class_set;   /* the object names its class; else its asset's, else background */
	struct plan_choice material_choice; /* material: {choice: [...]}, else `material` */
};

/* A scatter group: `count` assets drawn with equal weight from `assets`,
 * their centres uniform on the rectangle x in [x0,x1], z in [z0,z1] with the
 * asset's lowest point resting on height y, rotated about Y by `rotation_y`.
 * With `no_overlap`, a placement whose footprint (the rotated XZ rectangle
 * of the asset's bounds) overlaps one already placed in this frame, by any
 * scatter group, is redrawn up to `max_tries` times and then dropped. */
struct plan_scatter {
	const char *name;
	int asset_count;
	int *assets;
	const float *asset_cumulative; /* running weights ending in 1; NULL: equal */
	int material;                  /* or PLAN_OWN_LOOK */
	uint16_t class_id;
	struct plan_dist count;      /* dim 1, integer */
	float x0, x1, z0, z1, y;
	struct plan_dist rotation_y; /* dim 1, degrees */
	bool no_overlap;
	int max_tries;
	float probability;
	uint64_t stream;             /* positions, choices, presence */

	/* Where else a group may place (the rectangle above is the default):
	 * on the top face of static object `on_object` (its asset's bounds,
	 * moved with the object each frame, inset by `margin`), stacked on
	 * the upward hull face of one of the items group `on_group` (listed
	 * earlier, so placed first) placed this frame, inset by `margin`, or
	 * with centres anywhere in the box [box_min, box_max], not resting on
	 * anything. */
	enum plan_surface { PLAN_ON_RECTANGLE, PLAN_ON_OBJECT, PLAN_ON_GROUP, PLAN_IN_BOX } surface;
	int on_object, on_group;
	float margin;
	vec3 box_min, box_max;
	/* Orientation: about Y by rotation_y (the default), uniformly random in
	 * 3D (`random_rotation`), by Euler angles `rotation` (degrees), or
	 * lying on a face (`resting`, below). */
	bool random_rotation, euler_rotation;
	struct plan_dist rotation;   /* dim 3 */
	/* `rotation: resting`: each asset lies on a stable face of its hull
	 * (plan_asset.rest), drawn from `rest_stream`, then turns about Y by
	 * rotation_y. */
	bool resting;
	uint64_t rest_stream;
	struct plan_dist scale;      /* dim 1, uniform scale factor */
	struct plan_motion motion;   /* drawn for each placed item */
	/* Static objects this group's placements must not overlap. */
	int avoid_count;
	const int *avoid;
	bool class_set;   /* as for objects */
	struct plan_choice material_choice; /* drawn for each placed item */
};

/* ---- Lights ------------------------------------------------------------- */

/* A spherical lamp of radius `radius`, radiant flux `power` in watts,
 * colour from its blackbody temperature in kelvin. */
struct plan_sphere_light {
	struct plan_dist position;    /* dim 3 */
	float radius;
	struct plan_dist power;       /* dim 1, W */
	struct plan_dist temperature; /* dim 1, K */
};

/* A rectangular panel of full size width x height in its own XZ plane,
 * emitting from its -Y side (a ceiling panel faces down unrotated), placed
 * by position and Euler rotation (degrees, as objects). */
struct plan_rect_light {
	struct plan_dist position;    /* dim 3 */
	struct plan_dist rotation;    /* dim 3, degrees */
	float width, height;
	struct plan_dist power;       /* dim 1, W, radiant flux of the one side */
	struct plan_dist temperature; /* dim 1, K */
};

/* A far light such as the sun: a disc of angular diameter `angle` seen in
 * `direction` (towards the light), giving `irradiance` on a surface facing
 * it. */
struct plan_distant_light {
	struct plan_dist direction;   /* dim 3, need not be unit */
	float angle_deg;              /* (0, 90] */
	struct plan_dist irradiance;  /* dim 1, W m^-2 */
	struct plan_dist temperature; /* dim 1, K */
};

/* An environment: the same radiance from every direction, or an
 * equirectangular image (u along azimuth, v from +Y down to -Y) scaled by
 * it, turned about Y by `rotation_y` degrees. The image is one of a set,
 * drawn per frame with sub-stream 0. */
struct plan_dome_light {
	struct plan_dist radiance; /* dim 1, W sr^-1 m^-2 */
	vec3 color;                /* linear RGB, multiplies radiance */
	struct plan_texture_set image; /* count 0: constant */
	struct plan_dist rotation_y;      /* dim 1, degrees */
};

/* ---- Camera, render and output settings -------------------------------- */

/* The camera stands at `position`, or, with `orbit`, at `distance` from
 * `target` in the direction given by `azimuth` (degrees about +Y, 0 = +Z)
 * and `elevation` (degrees above the XZ plane); it looks at `look_at`
 * (with an orbit, the target unless look_at is given), turned by `roll`
 * degrees about its view axis. Its field of view is fov_y_deg, or, with
 * `use_focal`, the one a `focal_mm` lens gives on a sensor `sensor_mm`
 * high. With `follow`, a view rides on another camera instead (below). */
struct plan_camera {
	const char *name;          /* a view's name under `cameras:`; NULL for `camera:` */
	float fov_y_deg;           /* vertical field of view */
	struct plan_dist position; /* dim 3 */
	struct plan_dist look_at;  /* dim 3 */
	vec3 up;
	bool use_focal;
	struct plan_dist focal_mm; /* dim 1 */
	float sensor_mm;           /* sensor height */
	bool orbit, look_at_set;
	struct plan_dist target, azimuth, elevation, distance; /* dim 3, 1, 1, 1 */
	struct plan_dist roll;     /* dim 1, degrees */
	/* A view mounted on camera `follows` (an earlier one; -1: none) takes
	 * that camera's pose moved by `offset`, metres along its right, up
	 * and back axes; it keeps its own lens. */
	int follows;
	vec3 offset;
	/* The lens's distortion in OpenCV's model, k1, k2, p1, p2, k3 (all
	 * zero unless `distorted`), and the principal point's offset from the
	 * image centre in pixels, x right and y down (zero unless
	 * `principal_offset`). Each a dim-1 distribution. With `fisheye`
	 * (and `distorted`), OpenCV's fisheye model instead: k1, k2, k3, k4
	 * and a constant 0. */
	bool distorted, principal_offset, fisheye;
	/* A thin lens: the aperture as an f-number (of the focal length the
	 * field of view and sensor_mm give) or as a radius in metres, and the
	 * distance in focus, metres along the optical axis (unless
	 * `focus_set`, the look_at point's). Each a dim-1 distribution.
	 * With focus_object >= 0 (plan->objects' index; -1: none) the focus
	 * is that object's centre instead, each frame (src/sample/sample.c). */
	enum { PLAN_PINHOLE, PLAN_APERTURE_F_NUMBER, PLAN_APERTURE_RADIUS } aperture;
	struct plan_dist aperture_value, focus_distance;
	bool focus_set;
	int focus_object;
	struct plan_dist distortion[5];
	struct plan_dist principal_x, principal_y;
	/* How long the shutter is open, in seconds (dim 1, >= 0; 0: an
	 * instant, no motion blur), and how the camera moves meanwhile (a
	 * view that follows another moves with it, turning about it). */
	struct plan_dist shutter;
	struct plan_motion motion;
};

struct plan_render {
	int width, height;
	int subframes;   /* jittered samples per pixel, accumulated; adaptive: the most */
	/* Adaptive subframes (render.subframes: {min, max, error}): a pixel
	 * stops once the standard error of its mean is at most
	 * subframes_error, after at least subframes_min (src/render/tally.c).
	 * subframes_error 0: every pixel takes `subframes`. */
	int subframes_min;
	float subframes_error;
	int max_bounces; /* reflections after the first hit; 0 = direct */
	float exposure;  /* stops: radiance is scaled by 2^exposure */
};

enum plan_output_kind {
	PLAN_OUT_RGB,      /* 8-bit sRGB PNG                                 */
	PLAN_OUT_SEMANTIC, /* 8-bit PNG of class ids                         */
	PLAN_OUT_INSTANCE, /* PNG of instance ids, 0 = nothing; 8 or 16 bit  */
	PLAN_OUT_DEPTH,    /* float32 metres along the optical axis (EXR ...) */
	PLAN_OUT_NORMAL,   /* float32 RGB EXR, camera-space unit normal       */
	PLAN_OUT_SUBFRAMES, /* 16-bit PNG, the subframes each pixel took      */
	PLAN_OUT_COUNT,
};

/* How an output is stored: rgb as PNG (8-bit sRGB, the default), JPEG
 * (8-bit sRGB) or EXR (linear); depth as EXR (float32 metres, the default),
 * float32 TIFF or numpy .npy (the same floats, for readers without EXR), or
 * PNG (16-bit millimetres). The masks are PNG, 8-bit when every id fits in
 * a byte and 16-bit otherwise. */
enum plan_file_format { PLAN_FILE_PNG, PLAN_FILE_JPEG, PLAN_FILE_EXR, PLAN_FILE_TIFF, PLAN_FILE_NPY };

/* A camera's sensor and its processing, applied to the linear image
 * after the subframes are averaged and before it is encoded
 * (src/render/sensor.c; docs/design.md, decision 21). Off unless the
 * scene has a `sensor` section. Each a distribution drawn per frame. */
struct plan_sensor {
	bool enabled;
	struct plan_dist iso;           /* dim 1: the ISO-like gain, 100 the base    */
	struct plan_dist electrons;     /* dim 1: electrons per linear 1 at ISO 100  */
	struct plan_dist read_noise;    /* dim 1: electrons, standard deviation      */
	struct plan_dist vignetting;    /* dim 1: share of light lost at the corners */
	struct plan_dist white_balance; /* dim 3: gains on red, green and blue       */
};

struct plan_output {
	const char *folder;                /* relative to the working directory */
	bool enabled[PLAN_OUT_COUNT];
	enum plan_file_format format[PLAN_OUT_COUNT];
	int png_compression; /* zlib level 0..9 of the rgb PNGs; default 1 */
	/* dim 1, an integer in 1..100, drawn per frame from its stream
	 * "output.rgb.quality"; default 95 */
	struct plan_dist jpeg_quality;
	bool exr_half;       /* rgb EXR as half floats; default float */
	/* The normal output holds the shading normal (interpolated from a
	 * mesh's vertex normals, bent by a normal map), not the geometric
	 * one, the default (docs/design.md, decision 19). */
	bool shading_normals;
};

/* ---- Visibility ---------------------------------------------------------- */

/* One requirement a frame's views must meet: how much of the image an
 * object or scatter group (all its instances together), or a class,
 * covers. Pixels are the image's own, estimated from a coarse grid of
 * pixel-centre rays; fractions are of the whole image. */
struct plan_visibility_rule {
	const char *object;   /* the object's or group's name (the plan's pointer), or NULL */
	int class_id;         /* the class, when object is NULL */
	const char *what;     /* the name as the scene wrote it, for the manifest */
	float min_pixels;     /* 0: no minimum */
	float min_fraction;   /* 0: no minimum */
	float max_fraction;   /* 1: no maximum */
};

/* `visibility:`: the frame is drawn again, whole, up to `tries` times,
 * until every view meets every rule (docs/design.md, decision 20). */
struct plan_visibility {
	int rule_count;               /* 0: frames are not checked */
	struct plan_visibility_rule *rules;
	int tries;                    /* draws at most, the first included */
	int grid;                     /* the estimate's columns; rows keep the aspect */
	bool skip_unmet;              /* a frame that never meets them is skipped, else written and reported */
};

/* ---- The plan ----------------------------------------------------------- */

#define PLAN_MAX_SPHERE_LIGHTS 8
#define PLAN_MAX_RECT_LIGHTS 8
#define PLAN_MAX_DISTANT_LIGHTS 4
#define PLAN_MAX_CAMERAS 16

/* ---- What made the plan ------------------------------------------------- */

/* A dataset is a function of its scene text, its overrides, the files the
 * scene reads, the seed and the program's version; dataset.json records
 * them all (write/manifest.c) and a run refuses a folder made from others
 * (write/identity.c). */

/* One `--set PATH=VALUE`, as given and as it was applied. */
struct plan_override {
	const char *given;       /* the argument: "render.exposure=0.5" */
	const char *path;        /* the place it was put: "render.exposure" */
	const char *value;       /* the value as compact YAML: "0.5", "[64, 64]" */
	const char *scene_value; /* what was there before, the same way; NULL: nothing */
};

/* A file the scene reads (a mesh, a material file, an image), by the hash
 * of its contents (content_hash.h). */
struct plan_input {
	const char *path;        /* relative to the scene's folder when inside it */
	uint64_t hash;
};

struct plan {
	struct arena arena;
	const char *scene_path;
	uint64_t scene_hash; /* content_hash of the scene file's bytes */
	int override_count;
	struct plan_override *overrides; /* in the order given */
	int input_count;
	struct plan_input *inputs;       /* in the order first read */
	int texture_count;
	const struct plan_texture **textures; /* every image loaded, each once */

	struct plan_render render;
	struct plan_sensor sensor;
	struct plan_output output;
	/* The views of every frame: one unnamed camera (`camera:`), or
	 * several named ones (`cameras:`) that all see the same sampled
	 * scene, each drawing its own values from streams keyed by its name
	 * ("cameras.left.position"). camera_count >= 1; with one unnamed
	 * camera, file names and manifest lines carry no view's name
	 * (plan_has_views). */
	int camera_count;
	struct plan_camera cameras[PLAN_MAX_CAMERAS];

	int class_count;
	struct plan_class *classes;
	uint16_t background_id, unlabeled_id;

	int material_count;
	struct plan_material *materials;
	int asset_count;
	struct plan_asset *assets;
	int object_count;
	struct plan_object *objects;
	int scatter_count;
	struct plan_scatter *scatters;

	int sphere_light_count;
	struct plan_sphere_light sphere_lights[PLAN_MAX_SPHERE_LIGHTS];
	int rect_light_count;
	struct plan_rect_light rect_lights[PLAN_MAX_RECT_LIGHTS];
	int distant_light_count;
	struct plan_distant_light distant_lights[PLAN_MAX_DISTANT_LIGHTS];
	bool has_dome;
	struct plan_dome_light dome;

	struct plan_visibility visibility;
	/* Some camera has a shutter or something a velocity: the manifest
	 * then gives the shutter and every velocity (sdgc-dataset(5)). */
	bool motion;
};

/* An empty plan with its arena ready; the defaults of every setting. */
struct plan *plan_create(void);
void plan_destroy(struct plan *plan);

/* The upper bound on instances one frame of this plan can hold. */
int plan_max_instances(const struct plan *plan);

/* Name of a class id, or NULL. */
const char *plan_class_name(const struct plan *plan, uint16_t id);

/* True when the plan's frames are written as named views (`cameras:`):
 * file names and manifest lines then carry the view's name. */
bool plan_has_views(const struct plan *plan);

/* Name of an output kind as used in the scene, folders and manifest. */
const char *plan_output_name(enum plan_output_kind kind);

#endif
