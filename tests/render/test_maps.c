/* test_maps.c: a material's normal and metallic-roughness maps do what
 * glTF says they do.
 *
 * A floor (a box's top face: its texture's u runs along +X, v along +Z)
 * is seen from straight above, lit only by a sun 40 degrees from the
 * zenith, towards +X (or +Z), with no bounces: each pixel is albedo / pi times
 * the irradiance times the cosine between the shading normal and the
 * sun. A normal map of one texel value tilts that normal by a known
 * angle, so the picture's brightness over a flat map's is a cosine
 * ratio:
 *   - tilted 20 degrees towards +u (red above one half), towards the
 *     sun: cos(20) / cos(40); towards -u: cos(60) / cos(40);
 *   - tilted 20 degrees towards +v (green), across the sun: cos(20),
 *     and with the sun towards +Z instead: cos(20) / cos(40);
 *   - read as numbers: the same tilt in an 8-bit PNG, which would be
 *     sRGB-decoded as a colour texture, gives the same picture within the
 *     8-bit rounding.
 * A metallic-roughness map of (g, b) with its material's factors left at
 * 1 is the material of roughness g and metallic b: the same picture
 * within rounding, and unlike the one of another roughness. The labels
 * do not see the maps: the normal image is the geometric one, unless the
 * scene asks for the shading normals, which are then the tilted ones. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "image_io.h"
#include "render_harness.h"

#define DEG (M_PI / 180.0)

static const char floor_scene[] =
	"render: {resolution: [16, 16], subframes: 4, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255, floor: 1}\n"
	"materials: {ground: {diffuse: [0.5, 0.5, 0.5]%s}}\n"
	"assets: {floor: {box: [20, 1, 20], class: floor}}\n"
	"objects: [{name: floor, asset: floor, material: ground, position: [0, -0.5, 0]}]\n"
	"lights: [{distant: {direction: [%.9f, %.9f, %.9f], irradiance: 3}}]\n"
	"camera: {position: [0, 2, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov_y: 30}\n";

/* A 2 x 2 image of one texel value, written as `name` in the test's folder. */
static void write_map(const char *name, enum image_format format, double r, double g, double b)
{
	char path[256], err[256];
	snprintf(path, sizeof path, "%s/%s", harness_folder, name);
	float f[12];
	uint8_t u8[12];
	for (int i = 0; i < 4; i++) {
		f[3 * i] = (float)r, f[3 * i + 1] = (float)g, f[3 * i + 2] = (float)b;
		for (int c = 0; c < 3; c++)
			u8[3 * i + c] = (uint8_t)lround(f[3 * i + c] * 255.0);
	}
	bool png = format == IMAGE_PNG;
	assert_true(image_write(path, format, 2, 2, 3, png ? IMAGE_U8 : IMAGE_F32, png ? (void *)u8 : (void *)f,
				err, sizeof err));
}

/* A normal map's texel for the normal tilted by `degrees` from +Z
 * towards +X (axis 0) or +Y (axis 1) of tangent space. */
static void write_tilt(const char *name, enum image_format format, int axis, double degrees)
{
	double s = sin(degrees * DEG), c = cos(degrees * DEG);
	write_map(name, format, 0.5 + 0.5 * (axis == 0 ? s : 0), 0.5 + 0.5 * (axis == 1 ? s : 0),
		  0.5 + 0.5 * c);
}

/* Where the sun is: 40 degrees from the zenith, towards +X or +Z. */
enum sun { SUN_TOWARDS_X, SUN_TOWARDS_Z };

/* Render the floor with `material_keys` appended to its material. */
static void render_floor(const char *material_keys, enum sun sun, struct plan **plan,
			 struct slot *slot)
{
	char text[2048];
	double across = sin(40 * DEG);
	snprintf(text, sizeof text, floor_scene, material_keys, sun == SUN_TOWARDS_X ? across : 0.0,
		 cos(40 * DEG), sun == SUN_TOWARDS_Z ? across : 0.0);
	harness_render("maps.yaml", text, plan, slot);
}

/* The linear image's mean green. */
static double mean_green(const struct slot *slot)
{
	double sum = 0;
	size_t n = (size_t)slot->width * (size_t)slot->height;
	for (size_t i = 0; i < n; i++)
		sum += slot->rgb_linear[3 * i + 1];
	return sum / (double)n;
}

static double floor_brightness_under(const char *material_keys, enum sun sun)
{
	struct plan *plan;
	struct slot slot;
	render_floor(material_keys, sun, &plan, &slot);
	double mean = mean_green(&slot);
	slot_finish(&slot);
	plan_destroy(plan);
	return mean;
}

static double floor_brightness(const char *material_keys)
{
	return floor_brightness_under(material_keys, SUN_TOWARDS_X);
}

static double brightness_with_map_under(const char *file, enum sun sun)
{
	char keys[512];
	snprintf(keys, sizeof keys, ", normal_map: %s/%s", harness_folder, file);
	return floor_brightness_under(keys, sun);
}

static double brightness_with_map(const char *file)
{
	return brightness_with_map_under(file, SUN_TOWARDS_X);
}

static void expect_ratio(const char *what, double got, double want)
{
	printf("%s: %.5f, want %.5f\n", what, got, want);
	if (fabs(got - want) > 0.002 * want)
		fail_msg("%s: brightness ratio %.5f, the cosine law gives %.5f", what, got, want);
}

static void normal_map_tilts_the_shading_normal_in_tangent_space(void **state)
{
	(void)state;
	write_tilt("flat.exr", IMAGE_EXR, 0, 0);
	write_tilt("towards_u.exr", IMAGE_EXR, 0, 20);
	write_tilt("away_from_u.exr", IMAGE_EXR, 0, -20);
	write_tilt("towards_v.exr", IMAGE_EXR, 1, 20);
	double plain = floor_brightness("");
	double flat = brightness_with_map("flat.exr");
	expect_ratio("flat map", flat / plain, 1.0);
	expect_ratio("tilted towards +u", brightness_with_map("towards_u.exr") / flat,
		     cos(20 * DEG) / cos(40 * DEG));
	expect_ratio("tilted towards -u", brightness_with_map("away_from_u.exr") / flat,
		     cos(60 * DEG) / cos(40 * DEG));
	expect_ratio("tilted towards +v", brightness_with_map("towards_v.exr") / flat, cos(20 * DEG));
	expect_ratio("tilted towards +v, the sun towards +Z",
		     brightness_with_map_under("towards_v.exr", SUN_TOWARDS_Z) /
			     brightness_with_map_under("flat.exr", SUN_TOWARDS_Z),
		     cos(20 * DEG) / cos(40 * DEG));
}

static void normal_map_texels_are_numbers_not_srgb(void **state)
{
	(void)state;
	write_tilt("towards_u.exr", IMAGE_EXR, 0, 20);
	write_tilt("towards_u.png", IMAGE_PNG, 0, 20);
	double exact = brightness_with_map("towards_u.exr");
	double png = brightness_with_map("towards_u.png");
	printf("8-bit map %.5f, float map %.5f\n", png, exact);
	assert_true(fabs(png - exact) < 0.01 * exact);
}

static void metallic_roughness_map_multiplies_roughness_and_metallic(void **state)
{
	(void)state;
	char keys[512];
	write_map("mr.exr", IMAGE_EXR, 0.0, 0.6, 0.3);
	snprintf(keys, sizeof keys, ", metallic_roughness: %s/mr.exr", harness_folder);
	double mapped = floor_brightness(keys);
	double same = floor_brightness(", roughness: 0.6, metallic: 0.3");
	double smoother = floor_brightness(", roughness: 0.3, metallic: 0.3");
	printf("mapped %.6f, roughness 0.6 %.6f, roughness 0.3 %.6f\n", mapped, same, smoother);
	assert_true(fabs(mapped - same) < 1e-4 * same);
	assert_true(fabs(smoother - same) > 0.01 * same);
	/* The factors multiply the map: roughness 0.5 times 0.6 is 0.3. */
	snprintf(keys, sizeof keys, ", roughness: 0.5, metallic: 1, metallic_roughness: %s/mr.exr", harness_folder);
	assert_true(fabs(floor_brightness(keys) - smoother) < 1e-4 * smoother);
}

static void maps_leave_the_ground_truth_normals_geometric(void **state)
{
	(void)state;
	write_tilt("towards_u.exr", IMAGE_EXR, 0, 20);
	char keys[512];
	snprintf(keys, sizeof keys, ", normal_map: %s/towards_u.exr", harness_folder);
	struct plan *plain_plan, *mapped_plan;
	struct slot plain, mapped;
	render_floor("", SUN_TOWARDS_X, &plain_plan, &plain);
	render_floor(keys, SUN_TOWARDS_X, &mapped_plan, &mapped);
	size_t n = (size_t)plain.width * (size_t)plain.height;
	assert_memory_equal(plain.normal, mapped.normal, 3 * n * sizeof *plain.normal);
	assert_memory_equal(plain.instance, mapped.instance, n * sizeof *plain.instance);
	assert_memory_not_equal(plain.rgb, mapped.rgb, 3 * n);
	slot_finish(&plain);
	slot_finish(&mapped);
	plan_destroy(plain_plan);
	plan_destroy(mapped_plan);
}

/* The floor's truth normals with `output` (an output section) and
 * material keys `keys`, into normals[3 n]. */
static void floor_truth_normals(const char *output, const char *keys, float *normals, size_t n)
{
	char text[2048];
	double across = sin(40 * DEG);
	int len = snprintf(text, sizeof text, floor_scene, keys, across, cos(40 * DEG), 0.0);
	snprintf(text + len, sizeof text - (size_t)len, "%s", output);
	struct plan *plan;
	struct slot slot;
	harness_render("maps.yaml", text, &plan, &slot);
	assert_int_equal((size_t)slot.width * (size_t)slot.height, n);
	memcpy(normals, slot.normal, 3 * n * sizeof *normals);
	slot_finish(&slot);
	plan_destroy(plan);
}

static void shading_normals_are_the_mapped_ones_only_when_asked(void **state)
{
	(void)state;
	enum { N = 16 * 16 };
	static float plain[3 * N], asked[3 * N], geometric[3 * N], plain_asked[3 * N];
	write_tilt("towards_u.exr", IMAGE_EXR, 0, 20);
	char keys[512];
	snprintf(keys, sizeof keys, ", normal_map: %s/towards_u.exr", harness_folder);
	floor_truth_normals("", "", plain, N);
	floor_truth_normals("output: {normal: {surface: geometric}}\n", keys, geometric, N);
	floor_truth_normals("output: {normal: {surface: shading}}\n", keys, asked, N);
	floor_truth_normals("output: {normal: {surface: shading}}\n", "", plain_asked, N);
	assert_memory_equal(plain, geometric, sizeof plain);
	assert_memory_equal(plain, plain_asked, sizeof plain);
	/* Tilted 20 degrees towards +u, world +X: the camera looks down with
	 * +X to its right, so in camera space (sin 20, 0, cos 20). */
	for (int i = 0; i < N; i++) {
		const float *n = asked + 3 * i;
		if (fabs(n[0] - sin(20 * DEG)) > 1e-5 || fabs(n[1]) > 1e-5 || fabs(n[2] - cos(20 * DEG)) > 1e-5)
			fail_msg("pixel %d: shading normal (%.6f, %.6f, %.6f), want (%.6f, 0, %.6f)", i, n[0], n[1],
				 n[2], sin(20 * DEG), cos(20 * DEG));
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(normal_map_tilts_the_shading_normal_in_tangent_space),
		cmocka_unit_test(normal_map_texels_are_numbers_not_srgb),
		cmocka_unit_test(metallic_roughness_map_multiplies_roughness_and_metallic),
		cmocka_unit_test(maps_leave_the_ground_truth_normals_geometric),
		cmocka_unit_test(shading_normals_are_the_mapped_ones_only_when_asked),
	};
	return cmocka_run_group_tests(tests, harness_make_folder, harness_remove_folder);
}
