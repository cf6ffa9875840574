/* test_cut_out.c: a texture's alpha cuts the surface for every ray.
 *
 * A thin square panel 1 m wide hangs 0.5 m above a floor, under a sun
 * straight overhead, seen from straight above. Its texture is opaque in
 * its right half (u >= 0.5, +X) and transparent in its left half, with
 * alpha_cutoff 0.5. So:
 *   - the labels: no pixel left of the panel's centre line shows the
 *     panel, and the floor shows there instead; every pixel of the right
 *     half's inside shows the panel;
 *   - the light: the floor seen through the holes is lit by the sun
 *     through them, as bright as the floor beside the panel (shadow rays
 *     pass the holes too), while the floor beneath the opaque half, never
 *     seen, would be dark;
 *   - a material without alpha_cutoff keeps its whole panel. */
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

enum { SIZE = 64 };

static const char panel_scene[] =
	"render: {resolution: [64, 64], subframes: 4, max_bounces: 0}\n"
	"classes: {background: 0, unlabeled: 255, floor: 1, panel: 2}\n"
	"materials:\n"
	"  ground: {diffuse: [0.5, 0.5, 0.5]}\n"
	"  leaf: {diffuse: [0.8, 0.8, 0.8], texture: %s/half.png%s}\n"
	"assets:\n"
	"  floor: {box: [20, 1, 20], class: floor}\n"
	"  panel: {box: [1, 0.01, 1], class: panel}\n"
	"objects:\n"
	"  - {name: floor, asset: floor, material: ground, position: [0, -0.5, 0]}\n"
	"  - {name: panel, asset: panel, material: leaf, position: [0, 0.5, 0]}\n"
	"lights: [{distant: {direction: [0, 1, 0], irradiance: 3}}]\n"
	"camera: {position: [0, 3, 0], look_at: [0, 0, 0], up: [0, 0, -1], fov_y: 30}\n";

/* An 8 x 1 white texture, transparent in its left four texels. */
static void write_half_texture(void)
{
	char path[256], err[256];
	uint8_t rgba[8 * 4];
	for (int i = 0; i < 8; i++) {
		rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = 255;
		rgba[4 * i + 3] = i < 4 ? 0 : 255;
	}
	snprintf(path, sizeof path, "%s/half.png", harness_folder);
	assert_true(image_write(path, IMAGE_PNG, 8, 1, 4, IMAGE_U8, rgba, err, sizeof err));
}

static void render_panel(const char *cut, struct plan **plan, struct slot *slot)
{
	char text[2048];
	write_half_texture();
	snprintf(text, sizeof text, panel_scene, harness_folder, cut);
	harness_render("cut_out.yaml", text, plan, slot);
}

/* The panel's edges in pixels: it is 1 m wide at 2.495 m (its top face),
 * fx = 32 / tan(15 degrees) pixels per unit of x / depth. */
static double panel_half_width_px(void)
{
	return 0.5 / 2.495 * (SIZE / 2.0) / tan(15.0 * M_PI / 180.0);
}

static uint16_t instance_at(const struct slot *slot, int x, int y)
{
	return slot->instance[(size_t)y * SIZE + (size_t)x];
}

static double green_at(const struct slot *slot, int x, int y)
{
	return slot->rgb_linear[3 * ((size_t)y * SIZE + (size_t)x) + 1];
}

static void alpha_cuts_the_panel_for_labels(void **state)
{
	(void)state;
	struct plan *plan;
	struct slot slot;
	render_panel(", alpha_cutoff: 0.5", &plan, &slot);
	const uint16_t floor_id = 1, panel_id = 2;
	int inner = (int)floor(panel_half_width_px()) - 1, c = SIZE / 2;
	for (int y = c - inner; y < c + inner; y++) {
		for (int x = 0; x < c - 1; x++)
			assert_int_equal(instance_at(&slot, x, y), floor_id);
		for (int x = c + 1; x < c + inner; x++)
			assert_int_equal(instance_at(&slot, x, y), panel_id);
	}
	slot_finish(&slot);
	plan_destroy(plan);
}

static void light_passes_the_holes(void **state)
{
	(void)state;
	struct plan *plan;
	struct slot slot;
	render_panel(", alpha_cutoff: 0.5", &plan, &slot);
	int inner = (int)floor(panel_half_width_px()) - 1, c = SIZE / 2;
	double beside = green_at(&slot, 1, c), through = 0;
	int n = 0;
	for (int y = c - inner; y < c + inner; y++)
		for (int x = c - inner; x < c - 1; x++)
			through += green_at(&slot, x, y), n++;
	through /= n;
	printf("floor through the holes %.5f, beside the panel %.5f\n", through, beside);
	assert_true(beside > 0.1);
	assert_true(fabs(through - beside) < 0.01 * beside);
	slot_finish(&slot);
	plan_destroy(plan);
}

static void without_alpha_cutoff_the_panel_is_whole(void **state)
{
	(void)state;
	struct plan *plan;
	struct slot slot;
	render_panel("", &plan, &slot);
	int inner = (int)floor(panel_half_width_px()) - 1, c = SIZE / 2;
	for (int y = c - inner; y < c + inner; y++)
		for (int x = c - inner; x < c + inner; x++)
			assert_int_equal(instance_at(&slot, x, y), 2);
	slot_finish(&slot);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(alpha_cuts_the_panel_for_labels),
		cmocka_unit_test(light_passes_the_holes),
		cmocka_unit_test(without_alpha_cutoff_the_panel_is_whole),
	};
	return cmocka_run_group_tests(tests, harness_make_folder, harness_remove_folder);
}
