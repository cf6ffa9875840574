/* npy.c: float images as numpy .npy files (the format is in npy.h).
 *
 * Written by hand rather than through a library: the format is a short
 * text header and raw floats, and writing it here keeps its bytes fixed
 * (numpy's own writer is Python, and OpenImageIO has no .npy). The reader
 * is for sdgc's own tools and tests: it rebuilds the header npy_encode
 * would write for the shape it finds and accepts the file only if the two
 * are the same, so it never guesses at a file written otherwise. */
#include "npy.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char magic[] = "\x93NUMPY\x01\x00"; /* and version 1.0 */
enum { PREAMBLE = 10, ALIGN = 64, HEADER_MAX = 192 };

bool npy_is_npy(const void *data, size_t size)
{
	return size >= 6 && memcmp(data, magic, 6) == 0;
}

/* The preamble and the header, padded and ended by a newline, into
 * `out`; its length, a multiple of ALIGN. */
static size_t header(int width, int height, int channels, char out[HEADER_MAX])
{
	char dict[128];
	if (channels == 1)
		snprintf(dict, sizeof dict, "{'descr': '<f4', 'fortran_order': False, 'shape': (%d, %d), }",
			 height, width);
	else
		snprintf(dict, sizeof dict, "{'descr': '<f4', 'fortran_order': False, 'shape': (%d, %d, %d), }",
			 height, width, channels);
	size_t used = PREAMBLE + strlen(dict) + 1; /* the newline */
	size_t total = (used + ALIGN - 1) / ALIGN * ALIGN;
	memcpy(out, magic, 8);
	out[8] = (char)((total - PREAMBLE) & 0xff);
	out[9] = (char)((total - PREAMBLE) >> 8);
	memset(out + PREAMBLE, ' ', total - PREAMBLE);
	memcpy(out + PREAMBLE, dict, strlen(dict));
	out[total - 1] = '\n';
	return total;
}

size_t npy_encoded_size(int width, int height, int channels)
{
	char text[HEADER_MAX];
	return header(width, height, channels, text) +
	       (size_t)width * (size_t)height * (size_t)channels * 4;
}

void npy_encode(int width, int height, int channels, const float *pixels, unsigned char *out)
{
	char text[HEADER_MAX];
	size_t at = header(width, height, channels, text);
	memcpy(out, text, at);
	size_t n = (size_t)width * (size_t)height * (size_t)channels;
	for (size_t i = 0; i < n; i++, at += 4) { /* little-endian on every machine */
		uint32_t bits;
		memcpy(&bits, &pixels[i], 4);
		for (int b = 0; b < 4; b++)
			out[at + (size_t)b] = (unsigned char)(bits >> (8 * b));
	}
}

/* The shape in the header's text, (height, width) or (height, width,
 * channels); false if there is none. */
static bool shape_of(const char *text, size_t size, int *width, int *height, int *channels)
{
	char copy[HEADER_MAX];
	size_t n = size < sizeof copy - 1 ? size : sizeof copy - 1;
	memcpy(copy, text, n);
	copy[n] = '\0';
	const char *shape = strstr(copy, "'shape': (");
	*channels = 1;
	return shape && sscanf(shape, "'shape': (%d, %d, %d", height, width, channels) >= 2 &&
	       *width > 0 && *height > 0 && *channels > 0 && *channels <= 4;
}

bool npy_decode(const void *data, size_t size, int *width, int *height, int *channels,
		float **pixels, char *err, size_t err_size)
{
	const unsigned char *bytes = data;
	char expected[HEADER_MAX];
	int w, h, c;
	size_t length = 0;
	if (!npy_is_npy(data, size) || size < PREAMBLE ||
	    !shape_of((const char *)bytes + PREAMBLE, size - PREAMBLE, &w, &h, &c) ||
	    (length = header(w, h, c, expected)) > size || memcmp(bytes, expected, length) != 0) {
		snprintf(err, err_size, "not a .npy file of little-endian float32 pixels as sdgc writes them");
		return false;
	}
	size_t n = (size_t)w * (size_t)h * (size_t)c;
	if (size - length != n * 4) {
		snprintf(err, err_size, ".npy file of %zu bytes, not the %zu its shape needs", size, length + n * 4);
		return false;
	}
	float *out = malloc(n * sizeof(float));
	if (!out) {
		snprintf(err, err_size, "out of memory");
		return false;
	}
	for (size_t i = 0; i < n; i++) {
		const unsigned char *p = bytes + length + 4 * i;
		uint32_t bits = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
		memcpy(&out[i], &bits, 4);
	}
	*width = w, *height = h, *channels = c;
	*pixels = out;
	return true;
}
