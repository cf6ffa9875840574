/* toolkit_image.c: the companion tools' images (see toolkit.h): id masks
 * of either bit depth widened to uint16, RGB, depth, and the colours that
 * stand for classes and instances. Reading goes through image_io.h. */
#include "toolkit.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "image_io.h"

/* ---- Images ------------------------------------------------------------------ */

/* The bit depth of a PNG, from its IHDR chunk, which the PNG standard puts
 * first: 8-byte signature, 4-byte length, "IHDR", width, height, depth.
 * image_read converts to the type asked for by scaling (an 8-bit 2 becomes
 * 16-bit 514), so ids must be read in the file's own depth. */
static int png_bit_depth(const char *path)
{
	static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
	unsigned char head[26];
	FILE *f = fopen(path, "rb");
	if (!f)
		return -1;
	size_t n = fread(head, 1, sizeof head, f);
	fclose(f);
	if (n != sizeof head || memcmp(head, signature, 8) != 0 || memcmp(head + 12, "IHDR", 4) != 0)
		return 0;
	return head[24];
}

static bool read_image(const char *path, int *width, int *height, int *channels,
		       enum image_type type, void **pixels)
{
	char err[512];
	if (!tool_regular_file(path))
		return false;
	if (access(path, R_OK) != 0)
		return tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	if (!image_read(path, width, height, channels, type, pixels, err, sizeof err))
		return tool_error(TOOL_DATAERR, path, "%s", err);
	return true;
}

bool tool_read_mask(const char *path, int *width, int *height, uint16_t **ids)
{
	if (!tool_regular_file(path)) /* before png_bit_depth opens it */
		return false;
	if (access(path, R_OK) != 0)
		return tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	int depth = png_bit_depth(path);
	if (depth != 8 && depth != 16)
		return tool_error(TOOL_DATAERR, path, "not an 8- or 16-bit PNG mask");
	int channels;
	void *pixels;
	if (!read_image(path, width, height, &channels, depth == 8 ? IMAGE_U8 : IMAGE_U16, &pixels))
		return false;
	if (channels != 1) {
		free(pixels);
		return tool_error(TOOL_DATAERR, path, "a mask has one channel, this has %d", channels);
	}
	size_t n = (size_t)*width * (size_t)*height;
	if (depth == 8) {
		uint16_t *wide = malloc(n * sizeof *wide);
		if (!wide) {
			free(pixels);
			return tool_error(TOOL_INTERNAL, path, "out of memory");
		}
		for (size_t i = 0; i < n; i++)
			wide[i] = ((const uint8_t *)pixels)[i];
		free(pixels);
		pixels = wide;
	}
	*ids = pixels;
	return true;
}

bool tool_read_rgb(const char *path, int *width, int *height, uint8_t **rgb)
{
	int channels;
	void *pixels;
	if (!read_image(path, width, height, &channels, IMAGE_U8, &pixels))
		return false;
	size_t n = (size_t)*width * (size_t)*height;
	uint8_t *out = malloc(n * 3);
	if (!out) {
		free(pixels);
		return tool_error(TOOL_INTERNAL, path, "out of memory");
	}
	const uint8_t *in = pixels;
	for (size_t i = 0; i < n; i++)
		for (int c = 0; c < 3; c++)
			out[3 * i + c] = in[(size_t)channels * i + (channels >= 3 ? c : 0)];
	free(pixels);
	*rgb = out;
	return true;
}

bool tool_read_depth(const char *path, int *width, int *height, float **depth)
{
	int channels;
	void *pixels;
	if (!read_image(path, width, height, &channels, IMAGE_F32, &pixels))
		return false;
	if (channels != 1) {
		free(pixels);
		return tool_error(TOOL_DATAERR, path, "depth has one channel, this has %d", channels);
	}
	*depth = pixels;
	return true;
}

/* ---- Colours ---------------------------------------------------------------- */

static void hsv_to_rgb(double h, double s, double v, uint8_t rgb[3])
{
	double c = v * s, hp = fmod(h, 1.0) * 6.0, x = c * (1.0 - fabs(fmod(hp, 2.0) - 1.0));
	double r = 0, g = 0, b = 0;
	int sector = (int)hp;
	if (sector == 0) r = c, g = x;
	else if (sector == 1) r = x, g = c;
	else if (sector == 2) g = c, b = x;
	else if (sector == 3) g = x, b = c;
	else if (sector == 4) r = x, b = c;
	else r = c, b = x;
	double m = v - c;
	rgb[0] = (uint8_t)lround(255.0 * (r + m));
	rgb[1] = (uint8_t)lround(255.0 * (g + m));
	rgb[2] = (uint8_t)lround(255.0 * (b + m));
}

void tool_class_colour(const struct tool_classes *classes, int id, uint8_t rgb[3])
{
	for (size_t i = 0; i < classes->count; i++) {
		if (classes->items[i].id == id && classes->items[i].has_color) {
			memcpy(rgb, classes->items[i].color, 3);
			return;
		}
	}
	if (id == classes->unlabeled) {
		rgb[0] = rgb[1] = rgb[2] = 0;
		return;
	}
	if (id == classes->background) {
		rgb[0] = rgb[1] = rgb[2] = 70;
		return;
	}
	hsv_to_rgb(0.1 + 0.618033988749895 * id, 0.75, 0.95, rgb);
}

void tool_instance_colour(int id, uint8_t rgb[3])
{
	if (id == 0) {
		rgb[0] = rgb[1] = rgb[2] = 0;
		return;
	}
	/* Alternate brightness as well as hue: a frame has many instances. */
	hsv_to_rgb(0.618033988749895 * id, 0.65, id % 2 ? 0.95 : 0.7, rgb);
}
