/* test_light.c: the light is right -- known answers in closed form.
 *
 * Each test compiles a small scene with the real compiler, renders it with
 * the real renderer, and compares the linear radiance (slot->rgb_linear)
 * with a number worked out by hand:
 *   - furnace: inside a closed box whose walls have albedo a and emit L,
 *     every pixel is L + a L/(1-a) with unlimited bounces (the reflected
 *     part a L/(1-a)), and L + a L with one;
 *   - a diffuse sphere of albedo a under a uniform dome of radiance L is
 *     a L, with one bounce or many (light sampled from the dome and from
 *     the BSDF, weighed by MIS);
 *   - an image dome: an upward plane under a sky whose two halves have
 *     radiance 3 and 1 receives the mean, 2: importance sampling by the
 *     image is unbiased, and each frame of a dome that draws one of two
 *     skies shows its own;
 *   - a sphere lamp over a diffuse plane: radiance a Le R^2 h / D^3 along a
 *     row of pixels (irradiance of a sphere source, exact while the whole
 *     sphere is above the horizon);
 *   - a rectangle lamp and a distant light give their stated irradiance;
 *   - a textured face shows its texels' linear (sRGB-decoded) colours;
 *   - a mesh is shaded by its vertex normals, its masks by its triangles;
 *   - GGX white furnace: for every roughness, metallic and angle, the
 *     reflected energy is at most 1 (and near 1 for a smooth metal);
 *   - colour temperature against the CIE 1931 Planckian locus;
 *   - visible fraction: 1 for an object in full view, 0.5 for one half
 *     hidden behind a wall; and camera-space normals of a face and a ball. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "dsl.h"
#include "plan_fixture.h"
#include "image_io.h"
#include "bsdf.h"
#include "color.h"
#include "paths.h"
#include "render.h"
#include "render_internal.h"
#include "rng.h"
#include "sample.h"
#include "slot.h"

/* ---- Helpers ------------------------------------------------------------ */

static struct plan *compile(const char *text)
{
	struct diag diag;
	diag_init_stderr(&diag);
	struct plan *plan = dsl_compile_string("test.yaml", text, strlen(text), &diag);
	assert_non_null(plan);
	return plan;
}

/* Render frame 0 of the plan into a fresh slot; the caller finishes it. */
static void render(struct plan *plan, struct slot *slot)
{
	char err[256] = "";
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	assert_non_null(scene);
	assert_true(slot_init(slot, plan));
	sample_frame(plan, 0, 0, &slot->frame);
	assert_true(render_slot(scene, plan, slot, err, sizeof err));
	render_scene_destroy(scene);
}

/* Mean of channel c of the linear radiance over all pixels. */
static double mean_radiance(const struct slot *slot, int c)
{
	double sum = 0;
	size_t n = (size_t)slot->width * (size_t)slot->height;
	for (size_t i = 0; i < n; i++)
		sum += slot->rgb_linear[3 * i + (size_t)c];
	return sum / (double)n;
}

static void assert_within(double got, double want, double relative)
{
	if (fabs(got - want) > relative * fabs(want))
		fail_msg("got %.6f, want %.6f (within %.2f%%)", got, want, 100 * relative);
}

/* ---- Furnace ------------------------------------------------------------ */

static const char *furnace_box =
	"render: {resolution: [16, 16], subframes: 256, max_bounces: %d}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {glow: {diffuse: [%g, %g, %g], emission: [1, 1, 1]}}\n"
	"assets: {room: {box: [2, 2, 2]}}\n"
	"objects: [{name: room, asset: room, material: glow}]\n"
	"camera: {position: [0.2, -0.1, 0.3], look_at: [0, 0, -1], fov_y: 90}\n";

static void furnace_closed_box(double a, int bounces, double want)
{
	char text[1024];
	snprintf(text, sizeof text, furnace_box, bounces, a, a, a);
	struct plan *plan = compile(text);
	struct slot slot;
	render(plan, &slot);
	for (int c = 0; c < 3; c++)
		assert_within(mean_radiance(&slot, c), want, 0.01);
	slot_finish(&slot);
	plan_destroy(plan);
}

static void closed_furnace_with_many_bounces_gives_l_over_1_minus_a(void **state)
{
	(void)state;
	/* L + a L/(1-a) = L/(1-a); 64 bounces leave 0.5^64 of it out. */
	furnace_closed_box(0.5, 64, 1.0 + 0.5 / (1 - 0.5));
	furnace_closed_box(0.8, 64, 1.0 + 0.8 / (1 - 0.8));
}

/* With max_bounces N, a glowing surface's light is reflected up to N + 1
 * times, as a lamp's is (its light sample at vertex N is the N + 1st
 * reflection): inside a closed box of albedo a glowing with L, the
 * camera sees L (1 + a + ... + a^(N+1)). */
static void closed_furnace_reflects_emission_max_bounces_plus_one_times(void **state)
{
	(void)state;
	const int bounces[3] = {0, 1, 4};
	for (int k = 0; k < 3; k++) {
		double want = 0, term = 1;
		for (int r = 0; r <= bounces[k] + 1; r++, term *= 0.5)
			want += term;
		furnace_closed_box(0.5, bounces[k], want);
	}
}

static const char *dome_sphere =
	"render: {resolution: [32, 32], subframes: 128, max_bounces: %d}\n"
	"classes: {background: 0, unlabeled: 255}\n"
	"materials: {m: {diffuse: [0.6, 0.6, 0.6]%s}}\n"
	"assets: {ball: {sphere: {radius: 1}}}\n"
	"objects: [{name: ball, asset: ball, material: m}]\n"
	"lights: [{dome: {radiance: 2}}]\n"
	"camera: {position: [0, 0, 3], look_at: [0, 0, 0], fov_y: 30}\n";

/* The mean radiance of the pixels that see the object. */
static double mean_on_object(const struct slot *slot, int c)
{
	double sum = 0;
	int n = 0;
	for (int i = 0; i < slot->width * slot->height; i++)
		if (slot->instance[i]) {
			sum += slot->rgb_linear[3 * i + c];
			n++;
		}
	assert_true(n > 0);
	return sum / n;
}

static void diffuse_sphere_in_dome_shows_albedo_times_radiance(void **state)
{
	(void)state;
	for (int bounces = 0; bounces <= 4; bounces += 4) {
		char text[1024];
		snprintf(text, sizeof text, dome_sphere, bounces, "");
		struct plan *plan = compile(text);
		struct slot slot;
		render(plan, &slot);
		assert_within(mean_on_object(&slot, 1), 0.6 * 2.0, 0.01);
		slot_finish(&slot);
		plan_destroy(plan);
	}
}

static void glossy_sphere_in_dome_never_gains_energy(void **state)
{
	(void)state;
	const char *looks[] = {", roughness: 0.05, metallic: 1", ", roughness: 0.5, metallic: 1",
			       ", roughness: 1, metallic: 1", ", roughness: 0.3, metallic: 0"};
	for (int k = 0; k < 4; k++) {
		char text[1024];
		snprintf(text, sizeof text, dome_sphere, 4, looks[k]);
		/* A white metal: base colour 1. */
		char *base = strstr(text, "0.6, 0.6, 0.6");
		memcpy(base, "1.0, 1.0, 1.0", 13);
		struct plan *plan = compile(text);
		struct slot slot;
		render(plan, &slot);
		double got = mean_on_object(&slot, 1);
		if (getenv("SDGC_DEBUG"))
			fprintf(stderr, "%s: %.4f\n", looks[k], got / 2.0);
		if (got > 2.0 * 1.01 || got < 2.0 * 0.3)
			fail_msg("%s: %.4f of a dome of 2", looks[k], got);
		slot_finish(&slot);
		plan_destroy(plan);
	}
}

/* ---- Image dome --------------------------------------------------------- */

/* An upward plane of albedo 0.5 seen from above under a dome of
 * radiance 1 whose image is `image` (as the scene writes it), turned 37
 * degrees: the scene's text, in `text`. */
static const char *sky_over_plane(char *text, size_t size, const char *image)
{
	snprintf(text, size,
		 "render: {resolution: [16, 16], subframes: 256, max_bounces: 1}\n"
		 "classes: {background: 0, unlabeled: 255}\n"
		 "materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		 "assets: {slab: {box: [200, 0.01, 200]}}\n"
		 "objects: [{name: floor, asset: slab, material: m, position: [0, -0.005, 0]}]\n"
		 "lights: [{dome: {radiance: 1, image: %s, rotation_y: 37}}]\n"
		 "camera: {position: [0, 1, 0], look_at: [0, 0, 0.001], fov_y: 20}\n", image);
	return text;
}

static void image_dome_is_importance_sampled_without_bias(void **state)
{
	(void)state;
	/* A sky whose columns are 3 on one half of the azimuth and 1 on the
	 * other, with a small very bright spot near the horizon (where
	 * importance sampling matters) below the plane, where it must not
	 * count. An upward plane of albedo a sees the upper hemisphere:
	 * radiance a * mean = a * 2, whether the sky is found by light samples
	 * or by bounces (one bounce: both, weighed by MIS). */
	enum { W = 64, H = 32 };
	static float texels[W * H * 3];
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++)
			for (int c = 0; c < 3; c++)
				texels[3 * (y * W + x) + c] = x < W / 2 ? 3.0f : 1.0f;
	for (int c = 0; c < 3; c++)
		texels[3 * ((H - 6) * W + 5) + c] = 5000.0f;
	char path[] = "/tmp/sdgc-dome-XXXXXX.exr", err[256];
	int fd = mkstemps(path, 4);
	assert_true(fd >= 0);
	close(fd);
	assert_true(image_write(path, IMAGE_EXR, W, H, 3, IMAGE_F32, texels, err, sizeof err));
	char image[64], text[1024];
	snprintf(image, sizeof image, "'%s'", path);
	struct plan *plan = compile(sky_over_plane(text, sizeof text, image));
	unlink(path);
	struct slot slot;
	render(plan, &slot);
	assert_within(mean_radiance(&slot, 0), 0.5 * 2.0, 0.01);
	slot_finish(&slot);
	plan_destroy(plan);
}

/* An equirectangular sky of w x h texels, `upper` over the upper
 * hemisphere and a spot of 5000 below it, as a float EXR in `path`
 * (a mkstemps template ending in .exr). */
static void write_sky(char *path, int w, int h, float upper)
{
	float *texels = malloc((size_t)w * (size_t)h * 3 * sizeof(float));
	char err[256];
	assert_non_null(texels);
	for (int i = 0; i < w * h * 3; i++)
		texels[i] = upper;
	for (int c = 0; c < 3; c++)
		texels[3 * ((h - 2) * w + 1) + c] = 5000.0f;
	int fd = mkstemps(path, 4);
	assert_true(fd >= 0);
	close(fd);
	assert_true(image_write(path, IMAGE_EXR, w, h, 3, IMAGE_F32, texels, err, sizeof err));
	free(texels);
}

/* A dome that draws its sky per frame from two of different sizes and
 * brightness: each frame's upward plane of albedo 0.5 shows half of its
 * own sky's radiance, frame after frame through one render scene, so
 * each image is sampled by its own tables (another's would weigh its
 * texels by the wrong totals and sizes), built when the scene is. */
static void dome_image_set_samples_each_frame_by_its_own_image(void **state)
{
	(void)state;
	char sky[2][32] = {"/tmp/sdgc-sky-a-XXXXXX.exr", "/tmp/sdgc-sky-b-XXXXXX.exr"};
	const float upper[2] = {2.0f, 6.0f};
	write_sky(sky[0], 64, 32, upper[0]);
	write_sky(sky[1], 16, 8, upper[1]);
	char image[96], text[1024], err[256] = "";
	snprintf(image, sizeof image, "{choice: ['%s', '%s']}", sky[0], sky[1]);
	struct plan *plan = compile(sky_over_plane(text, sizeof text, image));
	unlink(sky[0]), unlink(sky[1]);
	struct render_scene *scene = render_scene_create(plan, 2, err, sizeof err);
	struct slot slot;
	assert_non_null(scene);
	assert_int_equal(scene->dome_count, 2);
	assert_true(slot_init(&slot, plan));
	int seen[2] = {0, 0};
	for (int f = 0; f < 12 && !(seen[0] >= 2 && seen[1] >= 2); f++) {
		sample_frame(plan, 0, f, &slot.frame);
		int k = slot.frame.dome_image == plan->dome.image.items[1];
		assert_true(render_slot(scene, plan, &slot, err, sizeof err));
		assert_within(mean_radiance(&slot, 0), 0.5 * upper[k], 0.01);
		seen[k]++;
	}
	assert_true(seen[0] >= 1 && seen[1] >= 1);
	slot_finish(&slot);
	render_scene_destroy(scene);
	plan_destroy(plan);
}

/* ---- Textures ----------------------------------------------------------- */

static void textured_box_shows_its_texture(void **state)
{
	(void)state;
	/* An 8 x 1 sRGB PNG, the left half (255, 128, 0) and the right half
	 * (0, 64, 255), on a white box face seen head-on under a dome of 1:
	 * a convex face sees the whole dome, so it shows its texel's linear
	 * colour: 128 decodes to 0.2158605, 64 to 0.0512695. */
	uint8_t texels[8 * 3];
	for (int x = 0; x < 8; x++) {
		const uint8_t a[3] = {255, 128, 0}, b[3] = {0, 64, 255};
		memcpy(texels + 3 * x, x < 4 ? a : b, 3);
	}
	char path[] = "/tmp/sdgc-texture-XXXXXX.png", err[256], text[1024];
	int fd = mkstemps(path, 4);
	assert_true(fd >= 0);
	close(fd);
	assert_true(image_write(path, IMAGE_PNG, 8, 1, 3, IMAGE_U8, texels, err, sizeof err));
	snprintf(text, sizeof text,
		 "render: {resolution: [40, 40], subframes: 64, max_bounces: 0}\n"
		 "classes: {background: 0, unlabeled: 255}\n"
		 "materials: {m: {diffuse: [1, 1, 1], texture: '%s'}}\n"
		 "assets: {cube: {box: [1, 1, 1]}}\n"
		 "objects: [{name: cube, asset: cube, material: m}]\n"
		 "lights: [{dome: {radiance: 1}}]\n"
		 "camera: {position: [0, 0, 3], look_at: [0, 0, 0], fov_y: 15}\n", path);
	struct plan *plan = compile(text);
	unlink(path);
	struct slot slot;
	render(plan, &slot);
	const struct frame_camera *cam = &slot.frame.camera;
	int checked = 0;
	for (int x = 0; x < slot.width; x++) {
		/* u across the face at this pixel's centre (the face is 2.5 m away). */
		double u = ((x + 0.5 - cam->cx) / cam->fx) * 2.5 + 0.5;
		bool left = u > 0.15 && u < 0.35, right = u > 0.65 && u < 0.85;
		if (!left && !right)
			continue;
		const float *c = slot.rgb_linear + 3 * ((size_t)(slot.height / 2) * (size_t)slot.width + (size_t)x);
		const double want[2][3] = {{1, 0.2158605, 0}, {0, 0.0512695, 1}};
		for (int k = 0; k < 3; k++)
			if (fabs(c[k] - want[right][k]) > 0.01)
				fail_msg("pixel %d channel %d: %.4f, the texel is %.4f", x, k, c[k], want[right][k]);
		checked++;
	}
	assert_true(checked >= 8);
	slot_finish(&slot);
	plan_destroy(plan);
}

/* ---- Vertex normals ------------------------------------------------------ */

/* A flat square mesh facing +Y under a sun at the zenith: with vertex
 * normals straight up it shows a/pi E; with all of them tilted 60 degrees
 * it is shaded as if turned, a/pi E cos 60. The mask and depth do not
 * change: they keep the geometric surface. */
static double lit_square(float tilt_deg)
{
	struct plan *plan = fixture_plan(16, 16, v3(1, 1, 1));
	static float positions[] = {-1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1};
	static uint32_t indices[] = {0, 2, 1, 0, 3, 2};
	static float normals[12];
	float t = tilt_deg * (float)M_PI / 180.0f;
	for (int v = 0; v < 4; v++)
		normals[3 * v] = sinf(t), normals[3 * v + 1] = cosf(t), normals[3 * v + 2] = 0;
	static struct plan_mesh mesh;
	mesh = (struct plan_mesh){.vertex_count = 4, .positions = positions, .normals = normals,
				  .triangle_count = 2, .indices = indices};
	plan->assets[0].parts[0] = (struct plan_part){.shape = PLAN_SHAPE_MESH, .mesh = &mesh};
	plan->assets[0].bounds_min = v3(-1, 0, -1), plan->assets[0].bounds_max = v3(1, 0, 1);
	fixture_add_object(plan, "square", v3(0, 0, 0), v3(0, 0, 0));
	plan->render.subframes = 16;
	plan->distant_light_count = 1;
	plan->distant_lights[0] = (struct plan_distant_light){
		.direction = fixture_const3(v3(0, 1, 0)), .angle_deg = 0.53f,
		.irradiance = {.kind = PLAN_DIST_CONST, .dim = 1, .lo = {100, 0, 0}},
		.temperature = {.kind = PLAN_DIST_CONST, .dim = 1, .lo = {6500, 0, 0}}};
	plan->cameras[0].position = fixture_const3(v3(0, 2, 0));
	plan->cameras[0].look_at = fixture_const3(v3(0, 0, 0));
	plan->cameras[0].up = v3(0, 0, -1);
	plan->cameras[0].fov_y_deg = 20;
	struct slot slot;
	render(plan, &slot);
	for (int i = 0; i < 16 * 16; i++) {
		assert_int_equal(slot.instance[i], 1);
		assert_float_equal(slot.normal[3 * i + 2], 1, 1e-5); /* geometric, facing the camera */
	}
	double got = mean_radiance(&slot, 1) / slot.frame.distant_lights[0].rgb.y;
	slot_finish(&slot);
	plan_destroy(plan);
	return got;
}

static void mesh_is_shaded_by_its_vertex_normals(void **state)
{
	(void)state;
	assert_within(lit_square(0), 0.5 / M_PI * 100, 0.01);
	assert_within(lit_square(60), 0.5 / M_PI * 100 * 0.5, 0.01);
}

/* ---- A sphere lamp over a plane ----------------------------------------- */

static void sphere_light_over_plane_matches_closed_form(void **state)
{
	(void)state;
	const double a = 0.5, R = 0.2, h = 1.0, power = 100.0;
	const double Le = power / (4 * M_PI * M_PI * R * R);
	struct plan *plan = compile(
		"render: {resolution: [64, 8], subframes: 256, max_bounces: 1}\n"
		"classes: {background: 0, unlabeled: 255}\n"
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {slab: {box: [40, 0.01, 40]}}\n"
		"objects: [{name: floor, asset: slab, material: m, position: [0, -0.005, 0]}]\n"
		"lights: [{sphere: {position: [0.3, 1, 0], radius: 0.2, power: 100, temperature: 6500}}]\n"
		"camera: {position: [0, 3, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov_y: 20}\n");
	struct slot slot;
	render(plan, &slot);
	const struct frame_camera *cam = &slot.frame.camera;
	const vec3 rgb = slot.frame.sphere_lights[0].rgb;
	int checked = 0;
	for (int x = 0; x < slot.width; x++) {
		/* The ratio to the closed form, averaged down the column's rows
		 * to beat the noise of 256 samples a pixel. */
		double ratio = 0;
		bool sees_lamp = false;
		for (int y = 0; y < slot.height; y++) {
			/* The closed form, averaged over the pixel as the jitter is. */
			double want = 0;
			for (int j = 0; j < 8; j++)
				for (int i = 0; i < 8; i++) {
					double px = x + (i + 0.5) / 8, py = y + (j + 0.5) / 8;
					double dx = (px - cam->cx) / cam->fx, dy = (cam->cy - py) / cam->fy;
					/* The camera looks down -Y with +X right and -Z up. */
					double X = 3.0 * dx, Z = -3.0 * dy;
					double d2 = (X - 0.3) * (X - 0.3) + Z * Z, D = sqrt(d2 + h * h);
					want += a * Le * R * R * h / (D * D * D) / 64;
					/* Where the ray passes the lamp's height, 2 m down. */
					sees_lamp |= d2 * 4.0 / 9.0 < 0.3 * 0.3;
				}
			size_t p = (size_t)y * (size_t)slot.width + (size_t)x;
			ratio += slot.rgb_linear[3 * p + 1] / rgb.y / want / slot.height;
		}
		if (sees_lamp)
			continue;
		assert_within(ratio, 1.0, 0.01);
		checked++;
	}
	assert_true(checked > 40);
	slot_finish(&slot);
	plan_destroy(plan);
}

/* A rectangle lamp facing down, seen from straight below at distance h:
 * irradiance Le * (solid-angle integral), compared with the closed form
 * for a point under the centre of a rectangle (the view factor of a
 * rectangle parallel to a point's plane). */
static void rect_light_gives_its_closed_form_irradiance(void **state)
{
	(void)state;
	const double w = 1.0, l = 0.5, h = 2.0, power = 50.0, a = 0.5;
	const double Le = power / (M_PI * w * l);
	/* View factor from a point to a parallel rectangle centred above it,
	 * four corner quadrants of (w/2, l/2) each. */
	double X = w / 2 / h, Y = l / 2 / h;
	double F = 4.0 / (2 * M_PI) * (X / sqrt(1 + X * X) * atan(Y / sqrt(1 + X * X)) +
				       Y / sqrt(1 + Y * Y) * atan(X / sqrt(1 + Y * Y)));
	double want = a * Le * F; /* a/pi * E, E = pi Le F */
	struct plan *plan = compile(
		"render: {resolution: [8, 8], subframes: 512, max_bounces: 1}\n"
		"classes: {background: 0, unlabeled: 255}\n"
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {slab: {box: [40, 0.01, 40]}}\n"
		"objects: [{name: floor, asset: slab, material: m, position: [0, -0.005, 0]}]\n"
		"lights: [{rect: {position: [0, 2, 0], size: [1, 0.5], power: 50}}]\n"
		"camera: {position: [0, 1, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov_y: 0.5}\n");
	struct slot slot;
	render(plan, &slot);
	assert_within(mean_radiance(&slot, 1) / slot.frame.rect_lights[0].rgb.y, want, 0.01);
	slot_finish(&slot);
	plan_destroy(plan);
}

static void distant_light_gives_its_stated_irradiance(void **state)
{
	(void)state;
	/* Sun 60 degrees from the zenith, 1000 W m^-2: a plane of albedo a
	 * shows a/pi * 1000 * cos 60. */
	struct plan *plan = compile(
		"render: {resolution: [8, 8], subframes: 256, max_bounces: 2}\n"
		"classes: {background: 0, unlabeled: 255}\n"
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {slab: {box: [40, 0.01, 40]}}\n"
		"objects: [{name: floor, asset: slab, material: m, position: [0, -0.005, 0]}]\n"
		"lights: [{distant: {direction: [0.8660254, 0.5, 0], angle: 2, irradiance: 1000}}]\n"
		"camera: {position: [0, 1, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov_y: 10}\n");
	struct slot slot;
	render(plan, &slot);
	double want = 0.5 / M_PI * 1000 * 0.5;
	assert_within(mean_radiance(&slot, 1) / slot.frame.distant_lights[0].rgb.y, want, 0.01);
	slot_finish(&slot);
	plan_destroy(plan);
}

/* ---- GGX white furnace -------------------------------------------------- */

/* Reflected energy for light arriving from wo: the integral of f cos over
 * the hemisphere, once by the BSDF's own samples and once by an estimator
 * of the test's own that does not trust them: half the samples cosine-
 * distributed, half from GGX's normal distribution D(h) cos(h) (not the
 * visible normals the BSDF uses), weighed by the mixture of both pdfs. */
static void bsdf_energy(const struct render_bsdf *b, vec3 wo, double *sampled, double *integrated)
{
	const vec3 n = v3(0, 0, 1);
	enum { N = 256 };
	double s = 0, g = 0, a2 = (double)b->alpha * b->alpha;
	for (int j = 0; j < N; j++)
		for (int i = 0; i < N; i++) {
			float u1 = ((float)i + 0.5f) / N, u2 = ((float)j + 0.5f) / N;
			vec3 wi, weight;
			float pdf;
			float u0 = rng_float(12345, (uint32_t)(j * N + i));
			if (render_bsdf_sample(b, n, wo, u0, u1, u2, &wi, &weight, &pdf))
				s += weight.y;
			double phi = 2 * M_PI * u2;
			vec3 w;
			if ((i + j) % 2 == 0) {
				double r = sqrt(u1);
				w = v3((float)(r * cos(phi)), (float)(r * sin(phi)), (float)sqrt(1 - u1));
			} else {
				double c2 = (1 - u1) / (1 + (a2 - 1) * u1), c = sqrt(c2), st = sqrt(1 - c2);
				vec3 h = v3((float)(st * cos(phi)), (float)(st * sin(phi)), (float)c);
				w = v3_sub(v3_scale(h, 2.0f * v3_dot(wo, h)), wo);
			}
			if (w.z <= 0.0f)
				continue;
			vec3 h = v3_norm(v3_add(wo, w));
			double d = a2 / (M_PI * pow(h.z * h.z * (a2 - 1) + 1, 2));
			double p_mix = 0.5 * w.z / M_PI + 0.5 * d * h.z / (4 * fabs(v3_dot(wo, h)));
			vec3 f = render_bsdf_eval(b, n, wo, v3_norm(w), &pdf);
			g += f.y / p_mix;
		}
	*sampled = s / (N * N);
	*integrated = g / (N * N);
}

/* A gold metal's directional albedo, its Fresnel colour taken at each
 * microfacet (F_schlick(base, h . wo)), integrated by the test over the
 * hemisphere on a fine grid of its own, against the mean of the BSDF's
 * own samples, per channel and at three viewing angles. Taken at the
 * normal instead (n . wo), grazing rims come out several per cent whiter
 * in blue. */
static double gold_albedo(float alpha, vec3 wo, int channel, const float f0[3])
{
	enum { THETA = 600, PHI = 600 };
	double a2 = (double)alpha * alpha, sum = 0;
	double lambda_o = 0.5 * (-1 + sqrt(1 + a2 * (1 - wo.z * wo.z) / (wo.z * wo.z)));
	for (int t = 0; t < THETA; t++)
		for (int p = 0; p < PHI; p++) {
			double theta = (t + 0.5) * (M_PI / 2) / THETA, phi = (p + 0.5) * 2 * M_PI / PHI;
			double wi[3] = {sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta)};
			double h[3] = {wi[0] + wo.x, wi[1] + wo.y, wi[2] + wo.z};
			double len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
			for (int k = 0; k < 3; k++)
				h[k] /= len;
			double cos_ho = h[0] * wo.x + h[1] * wo.y + h[2] * wo.z;
			double d = a2 / (M_PI * pow(h[2] * h[2] * (a2 - 1) + 1, 2));
			double lambda_i = 0.5 * (-1 + sqrt(1 + a2 * (1 - wi[2] * wi[2]) / (wi[2] * wi[2])));
			double fresnel = f0[channel] + (1 - f0[channel]) * pow(1 - cos_ho, 5);
			double f_cos = fresnel * d / (1 + lambda_o + lambda_i) / (4 * wo.z);
			sum += f_cos * sin(theta) * (M_PI / 2 / THETA) * (2 * M_PI / PHI);
		}
	return sum;
}

static void metal_fresnel_is_taken_at_the_microfacet(void **state)
{
	(void)state;
	const float gold[3] = {1.0f, 0.71f, 0.29f};
	struct render_bsdf b = render_bsdf_make(v3(gold[0], gold[1], gold[2]), 0.5f, 1.0f, true);
	const float cos_o[3] = {0.9f, 0.5f, 0.15f};
	for (int a = 0; a < 3; a++) {
		vec3 wo = v3(sqrtf(1 - cos_o[a] * cos_o[a]), 0, cos_o[a]);
		enum { N = 512 };
		double sampled[3] = {0, 0, 0};
		for (int j = 0; j < N; j++)
			for (int i = 0; i < N; i++) {
				vec3 wi, weight;
				float pdf;
				if (render_bsdf_sample(&b, v3(0, 0, 1), wo, 0.0f, ((float)i + 0.5f) / N,
						       ((float)j + 0.5f) / N, &wi, &weight, &pdf))
					sampled[0] += weight.x, sampled[1] += weight.y, sampled[2] += weight.z;
			}
		for (int c = 0; c < 3; c++) {
			double want = gold_albedo(b.alpha, wo, c, gold), got = sampled[c] / (N * N);
			if (fabs(got - want) > 0.005 * want)
				fail_msg("cos_o %.2f channel %d: albedo %.5f sampled, %.5f integrated", (double)cos_o[a],
					 c, got, want);
		}
	}
}

static void ggx_white_furnace_energy_is_at_most_one(void **state)
{
	(void)state;
	const float roughness[] = {0.05f, 0.1f, 0.2f, 0.35f, 0.5f, 0.7f, 1.0f};
	const float metallic[] = {0.0f, 0.5f, 1.0f};
	const float view_deg[] = {0.0f, 30.0f, 60.0f, 80.0f, 88.0f};
	for (int r = 0; r < 7; r++)
		for (int m = 0; m < 3; m++)
			for (int v = 0; v < 5; v++) {
				struct render_bsdf b = render_bsdf_make(v3(1, 1, 1), roughness[r], metallic[m], true);
				float t = view_deg[v] * (float)M_PI / 180.0f;
				double sampled, integrated;
				bsdf_energy(&b, v3(sinf(t), 0, cosf(t)), &sampled, &integrated);
				if (sampled > 1.0 + 1e-3 || integrated > 1.0 + 0.01)
					fail_msg("roughness %g metallic %g at %g deg: energy %.4f (sampled) %.4f "
						 "(integrated)", roughness[r], metallic[m], view_deg[v], sampled,
						 integrated);
				if (getenv("SDGC_DEBUG"))
					fprintf(stderr, "r %.2f m %.1f v %2.0f: %.4f %.4f\n", roughness[r],
						metallic[m], view_deg[v], sampled, integrated);
				/* The samples and their pdf agree with the BSDF they sample
				 * (a smooth lobe is too narrow for the uniform grid). */
				if (view_deg[v] <= 80.0f && fabs(sampled - integrated) > 0.02)
					fail_msg("roughness %g metallic %g at %g deg: sampled %.4f, integrated %.4f",
						 roughness[r], metallic[m], view_deg[v], sampled, integrated);
			}
	/* Not vacuous: a smooth white metal seen head-on reflects nearly all. */
	struct render_bsdf mirror = render_bsdf_make(v3(1, 1, 1), 0.1f, 1.0f, true);
	double sampled, integrated;
	bsdf_energy(&mirror, v3(0, 0, 1), &sampled, &integrated);
	assert_true(sampled > 0.97);
	/* And white Lambertian reflects exactly all. */
	struct render_bsdf white = render_bsdf_make(v3(1, 1, 1), 1.0f, 0.0f, false);
	bsdf_energy(&white, v3(0.6f, 0, 0.8f), &sampled, &integrated);
	assert_within(sampled, 1.0, 1e-4);
	assert_within(integrated, 1.0, 1e-3);
}

/* ---- Azimuths ------------------------------------------------------------ */

/* render_sincos_turns against libm's double sin and cos at every float
 * u = k / 2^24 of [0, 1]: within 1e-7 everywhere, which includes the
 * quarter turns where a reduction would slip first. */
static void sincos_turns_matches_libm(void **state)
{
	(void)state;
	double worst = 0;
	float worst_u = 0;
	for (uint32_t k = 0; k <= 1u << 24; k++) {
		float u = (float)k * 0x1p-24f, s, c;
		render_sincos_turns(u, &s, &c);
		double e = fmax(fabs(s - sin(2 * M_PI * u)), fabs(c - cos(2 * M_PI * u)));
		if (e > worst)
			worst = e, worst_u = u;
	}
	print_message("worst error %.3g at u = %.8f\n", worst, worst_u);
	assert_true(worst < 1e-7);
	/* Not vacuous: the quarter turns land exactly. */
	float s, c;
	render_sincos_turns(0.25f, &s, &c);
	assert_true(s == 1.0f && c == 0.0f);
}

/* ---- A lamp's samples, sixteen at a time --------------------------------- */

/* The packet form of a sphere light's samples (lights.c sphere_sample16,
 * vectorised) gives the very bits of the single form, lane by lane, at
 * random points around, near and inside the lamp. */
static void sphere_samples_in_packets_equal_single_ones(void **state)
{
	(void)state;
	struct frame frame = {.sphere_light_count = 1};
	frame.sphere_lights[0] = (struct frame_sphere_light){
		.position = v3(0.3f, 2.5f, -0.7f), .radius = 0.15f, .radiance = v3(7, 6, 5)};
	struct render_ctx ctx = {.frame = &frame, .light_count = 1, .constant_dome = -1, .emitter_light = -1};
	int sampled = 0, refused = 0;
	for (uint32_t packet = 0; packet < 4096; packet++) {
		vec3 p[16], n[16];
		float u1[16], u2[16];
		for (uint32_t k = 0; k < 16; k++) {
			uint64_t key = rng_key(99, packet, k);
			/* Distances from the centre from 0 (inside) to about 4 m,
			 * some just outside the surface. */
			float r = 4.0f * rng_float(key, 0) * rng_float(key, 0);
			if (k == 15)
				r = 0.15f * (1.0f + 1e-4f * rng_float(key, 1));
			vec3 d = v3_norm(v3(rng_float(key, 2) - 0.5f, rng_float(key, 3) - 0.5f,
					    rng_float(key, 4) - 0.5f));
			p[k] = v3_add(frame.sphere_lights[0].position, v3_scale(d, r));
			n[k] = v3(0, 1, 0);
			u1[k] = rng_float(key, 5), u2[k] = rng_float(key, 6);
		}
		u1[14] = 1.0f - 0x1p-24f, u2[14] = 0.25f; /* the rim, a quarter turn */
		uint32_t lanes = (uint32_t)rng_u32(packet, 7) | 0x8001u;
		float px[16], py[16], pz[16], nx[16], ny[16], nz[16];
		for (int k = 0; k < 16; k++)
			px[k] = p[k].x, py[k] = p[k].y, pz[k] = p[k].z, nx[k] = n[k].x, ny[k] = n[k].y, nz[k] = n[k].z;
		const float *const ps[3] = {px, py, pz}, *const ns[3] = {nx, ny, nz};
		struct render_light_samples16 lanes16;
		uint32_t got = render_light_sample16(&ctx, 0, lanes, ps, ns, u1, u2, &lanes16);
		for (uint32_t k = 0; k < 16; k++) {
			if (!(lanes >> k & 1u)) {
				assert_false(got >> k & 1u);
				continue;
			}
			struct render_light_sample one, many = render_light_sample_lane(&lanes16, (int)k);
			bool single = render_light_sample(&ctx, 0, p[k], n[k], u1[k], u2[k], &one);
			assert_int_equal(single, got >> k & 1u);
			if (!single) {
				refused++;
				continue;
			}
			sampled++;
			assert_memory_equal(&one.dir, &many.dir, sizeof one.dir);
			assert_memory_equal(&one.dist, &many.dist, sizeof one.dist);
			assert_memory_equal(&one.pdf, &many.pdf, sizeof one.pdf);
			assert_memory_equal(&one.radiance, &many.radiance, sizeof one.radiance);
		}
	}
	print_message("%d samples equal, %d refused by both (inside the lamp)\n", sampled, refused);
	assert_true(sampled > 10000 && refused > 100);
}

/* Sixteen rays' hits on a sphere lamp (render_sphere_hit16, vectorised)
 * give the bits of render_light_hit's, lane by lane: rays from around,
 * near and inside the lamp, aimed near it or anywhere, some stopped short
 * of it by t_max. */
static void sphere_hits_in_packets_equal_single_ones(void **state)
{
	(void)state;
	struct frame frame = {.sphere_light_count = 1};
	frame.sphere_lights[0] = (struct frame_sphere_light){
		.position = v3(0.3f, 2.5f, -0.7f), .radius = 0.15f, .radiance = v3(7, 6, 5)};
	struct render_ctx ctx = {.frame = &frame, .light_count = 1, .constant_dome = -1, .emitter_light = -1};
	int met = 0, missed = 0;
	for (uint32_t packet = 0; packet < 4096; packet++) {
		float o[3][16], d[3][16], t_max[16], pdf[16];
		for (int k = 0; k < 16; k++) {
			uint64_t key = rng_key(98, packet, (uint64_t)k);
			float r = 4.0f * rng_float(key, 0) * rng_float(key, 0);
			vec3 off = v3_norm(v3(rng_float(key, 1) - 0.5f, rng_float(key, 2) - 0.5f, rng_float(key, 3) - 0.5f));
			vec3 from = v3_add(frame.sphere_lights[0].position, v3_scale(off, r));
			vec3 aim = v3_add(frame.sphere_lights[0].position,
					  v3_scale(v3(rng_float(key, 4) - 0.5f, rng_float(key, 5) - 0.5f, rng_float(key, 6) - 0.5f),
						   k < 12 ? 0.5f : 8.0f));
			vec3 dir = v3_norm(v3_sub(aim, from));
			o[0][k] = from.x, o[1][k] = from.y, o[2][k] = from.z;
			d[0][k] = dir.x, d[1][k] = dir.y, d[2][k] = dir.z;
			t_max[k] = k % 3 ? INFINITY : r * rng_float(key, 7);
		}
		const float *const os[3] = {o[0], o[1], o[2]}, *const ds[3] = {d[0], d[1], d[2]};
		uint32_t got = render_sphere_hit16(&ctx, 0, os, ds, t_max, pdf);
		for (int k = 0; k < 16; k++) {
			vec3 radiance;
			float one_pdf;
			bool single = render_light_hit(&ctx, 0, v3(o[0][k], o[1][k], o[2][k]),
						       v3(d[0][k], d[1][k], d[2][k]), t_max[k], &radiance, &one_pdf);
			assert_int_equal(single, got >> k & 1u);
			if (single)
				assert_memory_equal(&one_pdf, &pdf[k], sizeof one_pdf), met++;
			else
				missed++;
		}
	}
	print_message("%d hits equal, %d missed by both\n", met, missed);
	assert_true(met > 10000 && missed > 10000);
}

/* Light samples weighed at sixteen Lambertian vertices at once
 * (path_light_lanes, vectorised) give the bits path_light_contribution
 * gives each vertex alone: the contribution, whole or by MIS, and the
 * shadow ray, for lamp samples and for points on glowing surfaces, from
 * vertices facing the light, away from it and grazing. */
static void light_contributions_in_lanes_equal_single_ones(void **state)
{
	(void)state;
	static struct vertex_block b;
	int lit = 0, dark = 0;
	for (uint32_t packet = 0; packet < 2048; packet++) {
		struct render_light_samples16 s;
		struct vertex v[16];
		struct render_light_sample one[16];
		for (int k = 0; k < 16; k++) {
			uint64_t key = rng_key(97, packet, (uint64_t)k);
			vec3 n = v3_norm(v3(rng_float(key, 0) - 0.5f, rng_float(key, 1) - 0.5f, rng_float(key, 2) - 0.5f));
			vec3 ns = v3_norm(v3_add(n, v3_scale(v3(rng_float(key, 3), rng_float(key, 4), 0.2f), 0.3f)));
			vec3 wo = v3_norm(v3(rng_float(key, 5) - 0.5f, rng_float(key, 6) - 0.5f, rng_float(key, 7) - 0.5f));
			v[k] = (struct vertex){.p = v3(rng_float(key, 8), rng_float(key, 9), 1.0f), .n = n, .ns = ns, .wo = wo,
					       .bsdf = render_bsdf_make(v3(0.7f, 0.5f * rng_float(key, 10), 0.2f), 1.0f, 0.0f, false)};
			bool on_surface = k % 4 == 1;
			vec3 dir = v3_norm(v3(rng_float(key, 11) - 0.5f, rng_float(key, 12) - 0.5f, rng_float(key, 13) - 0.5f));
			one[k] = (struct render_light_sample){
				.dir = dir, .dist = k % 5 ? 3.0f * rng_float(key, 14) : INFINITY,
				.radiance = v3(5, 4, 3 * rng_float(key, 15)), .pdf = 0.1f + 4.0f * rng_float(key, 16),
				.on_surface = on_surface,
				.point = on_surface ? v3_add(v[k].p, v3_scale(dir, 2.0f)) : v3(0, 0, 0)};
			s.dx[k] = dir.x, s.dy[k] = dir.y, s.dz[k] = dir.z, s.dist[k] = one[k].dist;
			s.rx[k] = one[k].radiance.x, s.ry[k] = one[k].radiance.y, s.rz[k] = one[k].radiance.z;
			s.pdf[k] = one[k].pdf, s.on_surface[k] = on_surface;
			s.qx[k] = one[k].point.x, s.qy[k] = one[k].point.y, s.qz[k] = one[k].point.z;
			b.px[k] = v[k].p.x, b.py[k] = v[k].p.y, b.pz[k] = v[k].p.z;
			b.nx[k] = n.x, b.ny[k] = n.y, b.nz[k] = n.z;
			b.sx[k] = ns.x, b.sy[k] = ns.y, b.sz[k] = ns.z;
			b.wox[k] = wo.x, b.woy[k] = wo.y, b.woz[k] = wo.z;
			b.bx[k] = v[k].bsdf.base.x, b.by[k] = v[k].bsdf.base.y, b.bz[k] = v[k].bsdf.base.z;
		}
		bool whole = packet % 2;
		struct shadow_lanes out;
		uint32_t got = path_light_lanes(&b, 0xffffu, &s, whole, &out);
		for (int k = 0; k < 16; k++) {
			vec3 c, o, d;
			float t;
			bool single = path_light_contribution(&v[k], &one[k], whole, &c, &o, &d, &t);
			assert_int_equal(single, got >> k & 1u);
			if (!single) {
				dark++;
				continue;
			}
			lit++;
			vec3 lc = v3(out.cx[k], out.cy[k], out.cz[k]), lo = v3(out.ox[k], out.oy[k], out.oz[k]);
			vec3 ld = v3(out.dx[k], out.dy[k], out.dz[k]);
			assert_memory_equal(&c, &lc, sizeof c);
			assert_memory_equal(&o, &lo, sizeof o);
			assert_memory_equal(&d, &ld, sizeof d);
			assert_memory_equal(&t, &out.t_max[k], sizeof t);
		}
	}
	print_message("%d contributions equal, %d samples dark in both\n", lit, dark);
	assert_true(lit > 5000 && dark > 5000);
}

/* Sixteen Lambertian vertices' bounces leaving the surface at once
 * (path_lambert_leave16, vectorised) give the bits of path_gather and
 * path_go_on for each path alone, before Russian roulette: the radiance
 * gathered, the throughput and the next ray's origin, for directions
 * above and below the surface and grazing it. */
static void lambert_leaving_in_lanes_equals_single_paths(void **state)
{
	(void)state;
	static struct vertex_block b;
	struct render_ctx ctx = {.light_count = 0, .constant_dome = -1, .emitter_light = -1};
	int left = 0, refused = 0;
	for (uint32_t packet = 0; packet < 2048; packet++) {
		struct render_lambert16 drawn;
		struct path_lanes lanes;
		struct path paths[16];
		struct vertex v[16];
		bool gather = packet % 2;
		for (int k = 0; k < 16; k++) {
			uint64_t key = rng_key(96, packet, (uint64_t)k);
			vec3 n = v3_norm(v3(rng_float(key, 0) - 0.5f, rng_float(key, 1) - 0.5f, rng_float(key, 2) - 0.5f));
			vec3 dir = v3_norm(v3(rng_float(key, 3) - 0.5f, rng_float(key, 4) - 0.5f, rng_float(key, 5) - 0.5f));
			if (k == 15)
				dir = v3_norm(v3(n.y, -n.x, 0)); /* grazing */
			v[k] = (struct vertex){.p = v3(rng_float(key, 6), 2.0f, rng_float(key, 7)), .n = n, .ns = n,
					       .wo = n, .bsdf = render_bsdf_make(v3(0.8f, rng_float(key, 8), 0.1f), 1.0f, 0.0f, false)};
			paths[k] = (struct path){.throughput = v3(rng_float(key, 9), 0.5f, 0.25f),
						 .radiance = v3(rng_float(key, 10), 0.0f, 1.0f), .dir = dir};
			b.px[k] = v[k].p.x, b.py[k] = v[k].p.y, b.pz[k] = v[k].p.z;
			b.nx[k] = b.sx[k] = n.x, b.ny[k] = b.sy[k] = n.y, b.nz[k] = b.sz[k] = n.z;
			b.bx[k] = v[k].bsdf.base.x, b.by[k] = v[k].bsdf.base.y, b.bz[k] = v[k].bsdf.base.z;
			b.direct[k] = v3(rng_float(key, 11), 2.0f, 0.5f);
			drawn.wix[k] = dir.x, drawn.wiy[k] = dir.y, drawn.wiz[k] = dir.z;
			lanes.tx[k] = paths[k].throughput.x, lanes.ty[k] = paths[k].throughput.y, lanes.tz[k] = paths[k].throughput.z;
			lanes.rx[k] = paths[k].radiance.x, lanes.ry[k] = paths[k].radiance.y, lanes.rz[k] = paths[k].radiance.z;
		}
		uint32_t got = path_lambert_leave16(&b, &drawn, gather, &lanes);
		for (int k = 0; k < 16; k++) {
			if (gather)
				path_gather(&paths[k], b.direct[k]);
			vec3 r = v3(lanes.rx[k], lanes.ry[k], lanes.rz[k]);
			assert_memory_equal(&paths[k].radiance, &r, sizeof r);
			bool single = path_go_on(&ctx, &paths[k], &v[k], 0, NULL, v[k].bsdf.base);
			assert_int_equal(single, got >> k & 1u);
			if (!single) {
				refused++;
				continue;
			}
			left++;
			vec3 t = v3(lanes.tx[k], lanes.ty[k], lanes.tz[k]), o = v3(lanes.ox[k], lanes.oy[k], lanes.oz[k]);
			assert_memory_equal(&paths[k].throughput, &t, sizeof t);
			assert_memory_equal(&paths[k].origin, &o, sizeof o);
		}
	}
	print_message("%d paths left alike, %d refused by both (below the surface)\n", left, refused);
	assert_true(left > 10000 && refused > 10000);
}

/* ---- Lambertian bounces, sixteen at a time ------------------------------- */

/* The sixteen-lane Lambertian sample (bsdf.c render_lambert_sample16,
 * vectorised, AVX2 where the CPU has it) gives the very bits of
 * render_bsdf_sample's, lane by lane: random normals of either sign of
 * z (the basis's two branches), eyes on either side of the surface and
 * grazing it, and numbers up to the edges of [0, 1). */
static void lambert_samples_in_lanes_equal_single_ones(void **state)
{
	(void)state;
	struct render_bsdf b = render_bsdf_make(v3(0.6f, 0.5f, 0.4f), 1.0f, 0.0f, false);
	int drawn = 0, refused = 0;
	for (uint32_t packet = 0; packet < 4096; packet++) {
		struct render_lambert16 lanes;
		vec3 n[16], wo[16];
		for (uint32_t k = 0; k < 16; k++) {
			uint64_t key = rng_key(7, packet, k);
			n[k] = v3_norm(v3(rng_float(key, 0) - 0.5f, rng_float(key, 1) - 0.5f,
					  rng_float(key, 2) - 0.5f));
			wo[k] = v3_norm(v3(rng_float(key, 3) - 0.5f, rng_float(key, 4) - 0.5f,
					   rng_float(key, 5) - 0.5f));
			lanes.u1[k] = rng_float(key, 6), lanes.u2[k] = rng_float(key, 7);
		}
		n[13] = v3(0, 0, -1), n[14] = v3(0, 0, 1);      /* the basis's edge cases */
		wo[12] = v3_norm(v3(n[12].y, -n[12].x, 0));     /* grazing: cos 0 */
		lanes.u1[15] = 1.0f - 0x1p-24f, lanes.u2[15] = 1.0f - 0x1p-24f;
		lanes.u1[11] = 0.0f, lanes.u2[11] = 0.0f;
		for (int k = 0; k < 16; k++) {
			lanes.nx[k] = n[k].x, lanes.ny[k] = n[k].y, lanes.nz[k] = n[k].z;
			lanes.wox[k] = wo[k].x, lanes.woy[k] = wo[k].y, lanes.woz[k] = wo[k].z;
		}
		uint32_t got = render_lambert_sample16(&lanes);
		for (int k = 0; k < 16; k++) {
			vec3 wi, weight;
			float pdf;
			bool single = render_bsdf_sample(&b, n[k], wo[k], 0.5f, lanes.u1[k], lanes.u2[k], &wi,
							  &weight, &pdf);
			assert_int_equal(single, got >> k & 1u);
			if (!single) {
				refused++;
				continue;
			}
			drawn++;
			vec3 many = v3(lanes.wix[k], lanes.wiy[k], lanes.wiz[k]);
			assert_memory_equal(&wi, &many, sizeof wi);
			assert_memory_equal(&pdf, &lanes.pdf[k], sizeof pdf);
		}
	}
	print_message("%d directions equal, %d refused by both (the eye below the surface)\n", drawn,
		      refused);
	assert_true(drawn > 20000 && refused > 20000);
}

/* ---- Colour temperature ------------------------------------------------- */

/* The CIE 1931 Planckian locus by the cubic splines of Kim et al.,
 * "Design of Advanced Color Temperature Control System for HDTV
 * Applications", J. Korean Physical Society 41(6), 2002 (valid 1667 K to
 * 25000 K): an independent published fit to check against. */
static void planckian_xy(double T, double *x, double *y)
{
	double t = 1e3 / T, t2 = t * t, t3 = t2 * t;
	*x = T <= 4000 ? -0.2661239 * t3 - 0.2343589 * t2 + 0.8776956 * t + 0.179910
		       : -3.0258469 * t3 + 2.1070379 * t2 + 0.2226347 * t + 0.240390;
	double a = *x, a2 = a * a, a3 = a2 * a;
	if (T <= 2222)
		*y = -1.1063814 * a3 - 1.34811020 * a2 + 2.18555832 * a - 0.20219683;
	else if (T <= 4000)
		*y = -0.9549476 * a3 - 1.37418593 * a2 + 2.09137015 * a - 0.16748867;
	else
		*y = 3.0817580 * a3 - 5.87338670 * a2 + 3.75112997 * a - 0.37001483;
}

static void temperature_matches_the_planckian_locus(void **state)
{
	(void)state;
	const float kelvin[] = {2700, 3000, 4000, 5000, 6500, 10000};
	for (int k = 0; k < 6; k++) {
		vec3 c = color_blackbody_rgb(kelvin[k]);
		/* Linear sRGB back to XYZ (IEC 61966-2-1). */
		double X = 0.4124564 * c.x + 0.3575761 * c.y + 0.1804375 * c.z;
		double Y = 0.2126729 * c.x + 0.7151522 * c.y + 0.0721750 * c.z;
		double Z = 0.0193339 * c.x + 0.1191920 * c.y + 0.9503041 * c.z;
		double x, y;
		planckian_xy(kelvin[k], &x, &y);
		double gx = X / (X + Y + Z), gy = Y / (X + Y + Z);
		if (fabs(gx - x) > 0.003 || fabs(gy - y) > 0.003)
			fail_msg("%g K: xy (%.4f, %.4f), the locus has (%.4f, %.4f)", kelvin[k], gx, gy, x, y);
		assert_within(Y, 1.0, 1e-3); /* unit luminance */
	}
	/* 6500 K is near white (D65 is 6504 K, a little off the locus)... */
	vec3 d65 = color_blackbody_rgb(6500);
	assert_true(fabsf(d65.x - 1) < 0.1f && fabsf(d65.y - 1) < 0.1f && fabsf(d65.z - 1) < 0.1f);
	/* ...and 2700 K, an incandescent bulb, is warm: red over green over blue. */
	vec3 warm = color_blackbody_rgb(2700);
	assert_true(warm.x > warm.y && warm.y > warm.z && warm.z < 0.5f * warm.x);
}

/* ---- Visible fraction --------------------------------------------------- */

static void visible_fraction_normals_and_box_corners_match_by_hand(void **state)
{
	(void)state;
	/* A cube seen head-on, and a wall in front whose top edge is on the
	 * optical axis, hiding the lower half of the cube's face. */
	struct plan *plan = compile(
		"render: {resolution: [64, 64], subframes: 1, max_bounces: 0}\n"
		"classes: {background: 0, thing: 1, unlabeled: 255}\n"
		"materials: {m: {diffuse: [0.5, 0.5, 0.5]}}\n"
		"assets: {cube: {box: [1, 1, 1]}, wall: {box: [4, 2, 0.01]}, ball: {sphere: {radius: 0.2}}}\n"
		"objects:\n"
		"  - {name: cube, asset: cube, material: m, class: thing}\n"
		"  - {name: wall, asset: wall, material: m, position: [0, -1, 1.5]}\n"
		"  - {name: ball, asset: ball, material: m, class: thing, position: [1.2, 0.6, 0]}\n"
		"camera: {position: [0, 0, 5], look_at: [0, 0, 0], fov_y: 40}\n");
	plan->output.enabled[PLAN_OUT_RGB] = false;
	struct slot slot;
	render(plan, &slot);
	const struct slot_instance_stats *cube = &slot.stats[0], *ball = &slot.stats[2];
	assert_true(cube->unoccluded_pixels > 200);
	/* Half, within one row of the cube's projected width. */
	double row = (double)(cube->x_max - cube->x_min + 1) / cube->unoccluded_pixels;
	if (fabs(cube->visible_fraction - 0.5) > row)
		fail_msg("cube: visible fraction %.4f", cube->visible_fraction);
	assert_true(ball->pixels > 20);
	assert_true(ball->visible_fraction == 1.0f);
	/* Normals in camera space: the cube's face looks at the camera (+Z);
	 * the ball's upper-right pixels lean right and up; escaped rays are 0. */
	size_t centre = (size_t)(cube->y_min + 2) * (size_t)slot.width + (size_t)(slot.width / 2);
	assert_int_equal(slot.instance[centre], 1);
	assert_float_equal(slot.normal[3 * centre + 0], 0, 1e-5);
	assert_float_equal(slot.normal[3 * centre + 1], 0, 1e-5);
	assert_float_equal(slot.normal[3 * centre + 2], 1, 1e-5);
	int mid_x = (ball->x_min + ball->x_max) / 2, mid_y = (ball->y_min + ball->y_max) / 2;
	for (size_t i = 0; i < (size_t)slot.width * (size_t)slot.height; i++) {
		const float *n = slot.normal + 3 * i;
		int x = (int)(i % (size_t)slot.width), y = (int)(i / (size_t)slot.width);
		if (slot.instance[i] == 0)
			assert_true(n[0] == 0 && n[1] == 0 && n[2] == 0);
		else
			assert_float_equal(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1, 1e-4);
		if (slot.instance[i] == 3 && abs(x - mid_x) > 2 && abs(y - mid_y) > 2)
			assert_true((n[0] > 0) == (x > mid_x) && (n[1] > 0) == (y < mid_y) && n[2] > 0);
	}
	/* The projected box's corners: the cube's front face (z max) spans
	 * +-0.5 m at 4.5 m. */
	const struct frame_camera *cam = &slot.frame.camera;
	vec3 c7 = cube->box3d_image[7]; /* x, y, z max */
	assert_float_equal(c7.z, 4.5, 1e-4);
	assert_float_equal(c7.x, cam->cx + cam->fx * 0.5 / 4.5, 1e-3);
	assert_float_equal(c7.y, cam->cy - cam->fy * 0.5 / 4.5, 1e-3);
	slot_finish(&slot);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(closed_furnace_with_many_bounces_gives_l_over_1_minus_a),
		cmocka_unit_test(closed_furnace_reflects_emission_max_bounces_plus_one_times),
		cmocka_unit_test(diffuse_sphere_in_dome_shows_albedo_times_radiance),
		cmocka_unit_test(glossy_sphere_in_dome_never_gains_energy),
		cmocka_unit_test(image_dome_is_importance_sampled_without_bias),
		cmocka_unit_test(dome_image_set_samples_each_frame_by_its_own_image),
		cmocka_unit_test(textured_box_shows_its_texture),
		cmocka_unit_test(mesh_is_shaded_by_its_vertex_normals),
		cmocka_unit_test(sphere_light_over_plane_matches_closed_form),
		cmocka_unit_test(rect_light_gives_its_closed_form_irradiance),
		cmocka_unit_test(distant_light_gives_its_stated_irradiance),
		cmocka_unit_test(ggx_white_furnace_energy_is_at_most_one),
		cmocka_unit_test(metal_fresnel_is_taken_at_the_microfacet),
		cmocka_unit_test(sincos_turns_matches_libm),
		cmocka_unit_test(sphere_samples_in_packets_equal_single_ones),
		cmocka_unit_test(lambert_samples_in_lanes_equal_single_ones),
		cmocka_unit_test(sphere_hits_in_packets_equal_single_ones),
		cmocka_unit_test(light_contributions_in_lanes_equal_single_ones),
		cmocka_unit_test(lambert_leaving_in_lanes_equals_single_paths),
		cmocka_unit_test(temperature_matches_the_planckian_locus),
		cmocka_unit_test(visible_fraction_normals_and_box_corners_match_by_hand),
	};
	return cmocka_run_group_tests_name("render_light", tests, NULL, NULL);
}
