/* test_mesh_maps.c: the normal and metallic-roughness maps a glTF file
 * names (glTF's normalTexture and metallicRoughnessTexture, which assimp
 * delivers with the mesh) shade the mesh as the same maps named in the
 * scene do.
 *
 * The test writes its own glTF: a 2 m square facing +Y (positions,
 * normals and texture coordinates in a small .bin beside it), its
 * material a grey base colour and, as each case needs, a normal map and
 * a metallic-roughness map, PNGs made from formulas. A camera looks
 * straight down at it under a sun 40 degrees from the zenith and a dim
 * dome. The claims, each by the bytes of the linear image:
 *   - a flat map (0.5, 0.5, 1, in a float file) in the file leaves
 *     every byte of the file without it; 8 bits cannot hold 0.5, and
 *     their nearest, (128, 128, 255), stays within half a percent;
 *   - a bumpy map in the file changes the picture, and gives the bytes
 *     of the file without it under a material naming that map;
 *   - the scene's own map takes precedence: a material's flat map on the
 *     bumpy file gives the bytes of the plain file;
 *   - a metallic-roughness map (metallic 1 on one half, 0 on the other)
 *     in the file, for the asset's own look, gives the bytes of the
 *     map-less file under a material of the file's colour naming that
 *     map; under a material of its own, the file's map multiplies that
 *     material's roughness and metallic;
 *   - the reference integrator gives the waves' bytes for the mapped
 *     file;
 * and a file whose map is missing, or whose mesh has no texture
 * coordinates to look a map up by, is an error that names the file. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "dsl/capture.h"
#include "image_io.h"
#include "render_harness.h"

enum { MAP_SIZE = 8 };

/* What the test's glTF holds besides the square. */
struct gltf_look {
	const char *normal_map;         /* an image in the test's folder, or NULL */
	const char *metallic_roughness; /* the same */
	bool uvs;                       /* TEXCOORD_0 is given */
};

static void folder_path(char *out, size_t size, const char *name)
{
	snprintf(out, size, "%s/%s", harness_folder, name);
}

/* square.bin: positions, normals, texture coordinates (each 4 corners)
 * and 16-bit indices, counter-clockwise seen from +Y. */
static void write_square_buffer(void)
{
	static const float positions[12] = {-1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1};
	static const float normals[12] = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
	static const float uvs[8] = {0, 0, 1, 0, 1, 1, 0, 1};
	static const uint16_t indices[6] = {0, 2, 1, 0, 3, 2};
	char path[256];
	folder_path(path, sizeof path, "square.bin");
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	assert_int_equal(fwrite(positions, sizeof positions, 1, f), 1);
	assert_int_equal(fwrite(normals, sizeof normals, 1, f), 1);
	assert_int_equal(fwrite(uvs, sizeof uvs, 1, f), 1);
	assert_int_equal(fwrite(indices, sizeof indices, 1, f), 1);
	assert_int_equal(fclose(f), 0);
}

/* `name` (a .gltf in the test's folder): the square with `look`. */
static void write_gltf(const char *name, const struct gltf_look *look)
{
	char path[256], normal[128] = "", mr[128] = "", images[256] = "";
	write_square_buffer();
	if (look->normal_map)
		snprintf(normal, sizeof normal, ", \"normalTexture\": {\"index\": 0}");
	if (look->metallic_roughness)
		snprintf(mr, sizeof mr, ", \"metallicRoughnessTexture\": {\"index\": 1}");
	snprintf(images, sizeof images, "[{\"uri\": \"%s\"}, {\"uri\": \"%s\"}]",
		 look->normal_map ? look->normal_map : "unused.png",
		 look->metallic_roughness ? look->metallic_roughness : "unused.png");
	folder_path(path, sizeof path, name);
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fprintf(f,
		"{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}],\n"
		" \"nodes\": [{\"mesh\": 0}],\n"
		" \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0, \"NORMAL\": 1%s},\n"
		"                                 \"indices\": 3, \"material\": 0}]}],\n"
		" \"materials\": [{\"name\": \"look\", \"pbrMetallicRoughness\": {\"baseColorFactor\": "
		"[0.5, 0.5, 0.5, 1]%s}%s}],\n"
		" \"textures\": [{\"source\": 0}, {\"source\": 1}], \"images\": %s,\n"
		" \"buffers\": [{\"byteLength\": 140, \"uri\": \"square.bin\"}],\n"
		" \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 48},\n"
		"                 {\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 48},\n"
		"                 {\"buffer\": 0, \"byteOffset\": 96, \"byteLength\": 32},\n"
		"                 {\"buffer\": 0, \"byteOffset\": 128, \"byteLength\": 12}],\n"
		" \"accessors\": [{\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\",\n"
		"                \"min\": [-1, 0, -1], \"max\": [1, 0, 1]},\n"
		"               {\"bufferView\": 1, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"},\n"
		"               {\"bufferView\": 2, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC2\"},\n"
		"               {\"bufferView\": 3, \"componentType\": 5123, \"count\": 6, \"type\": \"SCALAR\"}]}\n",
		look->uvs ? ", \"TEXCOORD_0\": 2" : "", mr, normal, images);
	assert_int_equal(fclose(f), 0);
}

/* An image of MAP_SIZE^2 texels, texel (x, y) = texel(x, y): an 8-bit
 * PNG, or a float EXR, which holds 0.5 exactly. */
static void write_image(const char *name, enum image_format format,
			void (*texel)(int x, int y, double rgb[3]))
{
	char path[256], err[256];
	uint8_t u8[MAP_SIZE * MAP_SIZE * 3];
	float f32[MAP_SIZE * MAP_SIZE * 3];
	for (int y = 0; y < MAP_SIZE; y++)
		for (int x = 0; x < MAP_SIZE; x++) {
			double rgb[3];
			texel(x, y, rgb);
			for (int c = 0; c < 3; c++) {
				u8[3 * (y * MAP_SIZE + x) + c] = (uint8_t)lround(rgb[c] * 255.0);
				f32[3 * (y * MAP_SIZE + x) + c] = (float)rgb[c];
			}
		}
	folder_path(path, sizeof path, name);
	bool png = format == IMAGE_PNG;
	assert_true(image_write(path, format, MAP_SIZE, MAP_SIZE, 3, png ? IMAGE_U8 : IMAGE_F32,
				png ? (void *)u8 : (void *)f32, err, sizeof err));
}

static void write_png(const char *name, void (*texel)(int x, int y, double rgb[3]))
{
	write_image(name, IMAGE_PNG, texel);
}

/* The flat normal (0, 0, 1): glTF's 2 t - 1 of (0.5, 0.5, 1). */
static void flat_texel(int x, int y, double rgb[3])
{
	(void)x, (void)y;
	rgb[0] = rgb[1] = 0.5, rgb[2] = 1.0;
}

/* The 8-bit file's nearest to flat: (128, 128, 255), 2 t - 1 = 1/255. */
static void flat_8_bit_texel(int x, int y, double rgb[3])
{
	(void)x, (void)y;
	rgb[0] = rgb[1] = 128.0 / 255.0, rgb[2] = 1.0;
}

/* Ripples: the normal (0.4 sin, 0.4 cos, 1), normalized, across the map. */
static void bumpy_texel(int x, int y, double rgb[3])
{
	double nx = 0.4 * sin(2 * M_PI * x / MAP_SIZE), ny = 0.4 * cos(2 * M_PI * y / MAP_SIZE);
	double length = sqrt(nx * nx + ny * ny + 1.0);
	rgb[0] = 0.5 + 0.5 * nx / length, rgb[1] = 0.5 + 0.5 * ny / length, rgb[2] = 0.5 + 0.5 / length;
}

/* Roughness 0.4 (green); metallic 1 on the left half, 0 on the right (blue). */
static void halves_texel(int x, int y, double rgb[3])
{
	(void)y;
	rgb[0] = 0.0, rgb[1] = 0.4, rgb[2] = x < MAP_SIZE / 2 ? 1.0 : 0.0;
}

static void write_maps(void)
{
	write_image("flat.exr", IMAGE_EXR, flat_texel);
	write_png("flat.png", flat_8_bit_texel);
	write_png("bumpy.png", bumpy_texel);
	write_png("halves.png", halves_texel);
	write_png("unused.png", flat_texel);
}

/* The scene: the square from `gltf` under `material` (a material's keys
 * in braces, or NULL for the asset's own look). */
static void scene_text(char *text, size_t size, const char *gltf, const char *material)
{
	snprintf(text, size,
		 "render: {resolution: [32, 32], subframes: 4, max_bounces: 2}\n"
		 "classes: {background: 0, unlabeled: 255}\n"
		 "materials: {probe: %s}\n"
		 "assets: {square: {mesh: %s/%s}}\n"
		 "objects: [{name: square, asset: square%s}]\n"
		 "lights: [{distant: {direction: [0.642788, 0.766044, 0], irradiance: 3}},\n"
		 "         {dome: {radiance: 0.2}}]\n"
		 "camera: {position: [0, 2, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov_y: 45}\n",
		 material ? material : "{diffuse: [1, 1, 1]}", harness_folder, gltf,
		 material ? ", material: probe" : "");
}

/* The linear image of the scene, by the reference integrator or the
 * waves, malloc'ed: 3 floats a pixel. */
static float *render_by(const char *gltf, const char *material, bool reference)
{
	char text[2048];
	scene_text(text, sizeof text, gltf, material);
	struct plan *plan;
	struct slot slot;
	harness_render_by("mesh_maps.yaml", text, reference, &plan, &slot);
	size_t bytes = 3 * (size_t)slot.width * (size_t)slot.height * sizeof(float);
	float *rgb = malloc(bytes);
	assert_non_null(rgb);
	memcpy(rgb, slot.rgb_linear, bytes);
	slot_finish(&slot);
	plan_destroy(plan);
	return rgb;
}

static float *render(const char *gltf, const char *material)
{
	return render_by(gltf, material, false);
}

enum { IMAGE_BYTES = 3 * 32 * 32 * sizeof(float) };

static void expect_same_bytes(const char *what, float *a, float *b)
{
	printf("%s: %s\n", what, memcmp(a, b, IMAGE_BYTES) ? "differ" : "equal");
	assert_memory_equal(a, b, IMAGE_BYTES);
	free(a);
	free(b);
}

static void expect_other_bytes(const char *what, float *a, float *b)
{
	printf("%s: %s\n", what, memcmp(a, b, IMAGE_BYTES) ? "differ" : "equal");
	assert_memory_not_equal(a, b, IMAGE_BYTES);
	free(a);
	free(b);
}

static const char grey[] = "{diffuse: [0.5, 0.5, 0.5]}";

/* The grey material with `key` naming `image` of the test's folder. */
static const char *grey_with(char *out, size_t size, const char *key, const char *image)
{
	snprintf(out, size, "{diffuse: [0.5, 0.5, 0.5], %s: %s/%s}", key, harness_folder, image);
	return out;
}

/* The maps, plain.gltf (the square with no maps) and `name` with `look`. */
static void write_files(const char *name, const struct gltf_look *look)
{
	write_maps();
	write_gltf("plain.gltf", &(struct gltf_look){.uvs = true});
	write_gltf(name, look);
}

static void flat_normal_map_in_the_file_leaves_every_byte(void **state)
{
	(void)state;
	write_files("flat.gltf", &(struct gltf_look){.normal_map = "flat.exr", .uvs = true});
	expect_same_bytes("own look, flat map", render("flat.gltf", NULL), render("plain.gltf", NULL));
	expect_same_bytes("grey material, flat map", render("flat.gltf", grey), render("plain.gltf", grey));
}

/* An 8-bit map cannot hold glTF's flat 0.5: (128, 128, 255) is the
 * normal (1, 1, 255) / 255 unnormalized, tilted 0.32 degrees, which
 * changes a pixel by about tan(40) times that tilt's share towards the
 * sun, 1/255: under half a percent, and never more. */
static void flat_8_bit_normal_map_is_within_its_step_of_flat(void **state)
{
	(void)state;
	write_files("flat8.gltf", &(struct gltf_look){.normal_map = "flat.png", .uvs = true});
	float *mapped = render("flat8.gltf", grey), *plain = render("plain.gltf", grey);
	double worst = 0;
	for (size_t i = 0; i < 3 * 32 * 32; i++)
		if (plain[i] > 0)
			worst = fmax(worst, fabs(mapped[i] / plain[i] - 1.0));
	printf("8-bit flat map: the largest change of a pixel is %.5f\n", worst);
	assert_true(worst < 0.005);
	free(mapped);
	free(plain);
}

static void normal_map_in_the_file_is_the_scene_given_one(void **state)
{
	(void)state;
	char material[512];
	write_files("bumpy.gltf", &(struct gltf_look){.normal_map = "bumpy.png", .uvs = true});
	expect_other_bytes("bumpy map against none", render("bumpy.gltf", grey), render("plain.gltf", grey));
	expect_same_bytes("the file's bumpy map against the scene's", render("bumpy.gltf", grey),
			  render("plain.gltf", grey_with(material, sizeof material, "normal_map", "bumpy.png")));
}

static void scene_normal_map_takes_precedence_over_the_file(void **state)
{
	(void)state;
	char material[512];
	write_files("bumpy.gltf", &(struct gltf_look){.normal_map = "bumpy.png", .uvs = true});
	expect_same_bytes("the scene's flat map over the file's bumpy one",
			  render("bumpy.gltf", grey_with(material, sizeof material, "normal_map", "flat.exr")),
			  render("plain.gltf", grey));
}

static void metallic_roughness_map_in_the_file_is_the_scene_given_one(void **state)
{
	(void)state;
	char material[512];
	write_files("halves.gltf", &(struct gltf_look){.metallic_roughness = "halves.png", .uvs = true});
	expect_other_bytes("own look, the map against none", render("halves.gltf", NULL),
			   render("plain.gltf", NULL));
	expect_same_bytes("own look with the file's map against the scene's map", render("halves.gltf", NULL),
			  render("plain.gltf", grey_with(material, sizeof material, "metallic_roughness",
							 "halves.png")));
	/* A material of its own keeps its values, which the file's map
	 * multiplies: roughness 0.5 and metallic 1 times the halves is the
	 * scene's map under roughness 0.5. */
	snprintf(material, sizeof material,
		 "{diffuse: [0.5, 0.5, 0.5], roughness: 0.5, metallic: 1, metallic_roughness: %s/halves.png}",
		 harness_folder);
	expect_same_bytes("a material's values times the file's map",
			  render("halves.gltf", "{diffuse: [0.5, 0.5, 0.5], roughness: 0.5, metallic: 1}"),
			  render("plain.gltf", material));
}

/* The metallic half and the dielectric half differ as metal and plastic
 * do: a grey metal's base colour tints its whole reflection, so under
 * the sun, off the mirror direction, the metal half is the darker one. */
static void metallic_half_is_darker_than_the_dielectric_half(void **state)
{
	(void)state;
	write_maps();
	write_gltf("halves.gltf", &(struct gltf_look){.metallic_roughness = "halves.png", .uvs = true});
	float *rgb = render("halves.gltf", NULL);
	double left = 0, right = 0;
	for (int y = 8; y < 24; y++)
		for (int x = 0; x < 8; x++) {
			left += rgb[3 * (y * 32 + 8 + x) + 1];
			right += rgb[3 * (y * 32 + 16 + x) + 1];
		}
	printf("metal half %.5f, dielectric half %.5f\n", left / 128, right / 128);
	assert_true(left < 0.9 * right);
	free(rgb);
}

static void reference_integrator_agrees_on_the_files_maps(void **state)
{
	(void)state;
	write_maps();
	write_gltf("both.gltf",
		   &(struct gltf_look){.normal_map = "bumpy.png", .metallic_roughness = "halves.png", .uvs = true});
	expect_same_bytes("own look: waves against the reference", render_by("both.gltf", NULL, false),
			  render_by("both.gltf", NULL, true));
	expect_same_bytes("grey material: waves against the reference", render_by("both.gltf", grey, false),
			  render_by("both.gltf", grey, true));
}

/* The first line compiling the scene of `gltf` says. */
static void expect_error(const char *gltf, const char *want)
{
	char text[2048], line[1024];
	scene_text(text, sizeof text, gltf, NULL);
	struct capture capture;
	struct diag diag;
	capture_init(&capture, &diag);
	struct plan *plan = dsl_compile_string("mesh_maps.yaml", text, strlen(text), &diag);
	printf("%s\n", capture_first_line(&capture, line, sizeof line));
	assert_null(plan);
	assert_non_null(strstr(capture.text, want));
}

static void missing_map_is_an_error_naming_the_file(void **state)
{
	(void)state;
	char want[512];
	write_maps();
	write_gltf("missing.gltf", &(struct gltf_look){.normal_map = "no-such.png", .uvs = true});
	snprintf(want, sizeof want, "cannot read the normal map that mesh file '%s/missing.gltf' names: "
		 "%s/no-such.png", harness_folder, harness_folder);
	expect_error("missing.gltf", want);
}

static void map_without_texture_coordinates_is_an_error(void **state)
{
	(void)state;
	char want[512];
	write_maps();
	write_gltf("no-uvs.gltf", &(struct gltf_look){.metallic_roughness = "halves.png"});
	snprintf(want, sizeof want, "mesh file '%s/no-uvs.gltf' names the map '%s/halves.png' but gives no "
		 "texture coordinates", harness_folder, harness_folder);
	expect_error("no-uvs.gltf", want);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(flat_normal_map_in_the_file_leaves_every_byte),
		cmocka_unit_test(flat_8_bit_normal_map_is_within_its_step_of_flat),
		cmocka_unit_test(normal_map_in_the_file_is_the_scene_given_one),
		cmocka_unit_test(scene_normal_map_takes_precedence_over_the_file),
		cmocka_unit_test(metallic_roughness_map_in_the_file_is_the_scene_given_one),
		cmocka_unit_test(metallic_half_is_darker_than_the_dielectric_half),
		cmocka_unit_test(reference_integrator_agrees_on_the_files_maps),
		cmocka_unit_test(missing_map_is_an_error_naming_the_file),
		cmocka_unit_test(map_without_texture_coordinates_is_an_error),
	};
	return cmocka_run_group_tests(tests, harness_make_folder, harness_remove_folder);
}
