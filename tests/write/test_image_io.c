/* test_image_io.c: every image sdgc writes reads back bit for bit.
 *
 * Masks and depth are ground truth: a PNG that rounded an instance id or an
 * EXR that turned +inf into a large number would silently corrupt a data
 * set. So each format is written and read back and compared with memcmp,
 * through both ways of writing (to a path, and encoded into memory then
 * saved under a name with no image extension, as the writer does). Float
 * depth goes through EXR, TIFF and .npy alike, so a dataset's depth is the
 * same floats whichever a scene chooses. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "image_io.h"
#include "rng.h"

struct image {
	enum image_format format;
	enum image_type type;
	int width, height, channels;
	size_t bytes;
	void *pixels;
};

static size_t type_size(enum image_type type)
{
	return type == IMAGE_U8 ? 1 : type == IMAGE_U16 ? 2 : 4;
}

/* Random pixels, with the extremes of each type in the first pixels. */
static struct image make_image(enum image_format format, enum image_type type, int channels)
{
	struct image im = {format, type, 13, 7, channels, 0, NULL};
	size_t n = (size_t)im.width * (size_t)im.height * (size_t)channels;
	im.bytes = n * type_size(type);
	im.pixels = malloc(im.bytes);
	assert_non_null(im.pixels);
	uint64_t key = rng_key(1, (uint64_t)type, (uint64_t)channels);
	for (size_t i = 0; i < n; i++) {
		uint32_t r = rng_u32(key, (uint32_t)i);
		if (type == IMAGE_U8)
			((uint8_t *)im.pixels)[i] = (uint8_t)r;
		else if (type == IMAGE_U16)
			((uint16_t *)im.pixels)[i] = (uint16_t)r;
		else
			((float *)im.pixels)[i] = (float)(r >> 8) * 0x1p-12f - 100.0f;
	}
	if (type == IMAGE_U16) {
		((uint16_t *)im.pixels)[0] = 0;
		((uint16_t *)im.pixels)[1] = 65535;
		((uint16_t *)im.pixels)[2] = 256; /* a byte-order mistake shows here */
	} else if (type == IMAGE_F32) {
		float *f = im.pixels;
		f[0] = INFINITY; /* a ray that escaped */
		f[1] = 0.0f;
		f[2] = 1e-40f;   /* subnormal */
		f[3] = 3.4e38f;
		f[4] = 0.1f;
	}
	return im;
}

static char *temp_path(const char *suffix)
{
	char *path = malloc(256);
	assert_non_null(path);
	snprintf(path, 256, "%s/sdgc-image-XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	close(fd);
	unlink(path);
	strcat(path, suffix);
	return path;
}

static void assert_reads_back(const char *path, const struct image *im)
{
	int w = 0, h = 0, c = 0;
	void *pixels = NULL;
	char err[256] = "";
	bool ok = image_read(path, &w, &h, &c, im->type, &pixels, err, sizeof(err));
	if (!ok)
		fail_msg("%s", err);
	assert_int_equal(w, im->width);
	assert_int_equal(h, im->height);
	assert_int_equal(c, im->channels);
	assert_memory_equal(pixels, im->pixels, im->bytes);
	free(pixels);
}

static void round_trip(enum image_format format, enum image_type type, int channels)
{
	struct image im = make_image(format, type, channels);
	char err[256] = "";

	/* To a path. */
	static const char *const suffixes[] = {[IMAGE_PNG] = ".png", [IMAGE_EXR] = ".exr",
					       [IMAGE_JPEG] = ".jpg", [IMAGE_TIFF] = ".tiff",
					       [IMAGE_NPY] = ".npy"};
	char *path = temp_path(suffixes[format]);
	if (!image_write(path, format, im.width, im.height, channels, type, im.pixels, err, sizeof(err)))
		fail_msg("%s", err);
	assert_reads_back(path, &im);
	unlink(path);
	free(path);

	/* Into memory, saved under a temporary-style name. */
	struct image_encoder *enc = image_encoder_create();
	assert_non_null(enc);
	const void *data;
	size_t size;
	for (int again = 0; again < 2; again++) { /* the reused buffer too */
		if (!image_encode(enc, format, im.width, im.height, channels, type, im.pixels, &data,
				  &size, err, sizeof(err)))
			fail_msg("%s", err);
		path = temp_path(".tmp");
		FILE *f = fopen(path, "wb");
		assert_non_null(f);
		assert_int_equal(fwrite(data, 1, size, f), size);
		assert_int_equal(fclose(f), 0);
		assert_reads_back(path, &im);
		unlink(path);
		free(path);
	}
	image_encoder_destroy(enc);
	free(im.pixels);
}

static void png_u8_rgb_reads_back_bit_for_bit(void **state)
{
	(void)state;
	round_trip(IMAGE_PNG, IMAGE_U8, 3);
}

static void png_u8_gray_reads_back_bit_for_bit(void **state)
{
	(void)state;
	round_trip(IMAGE_PNG, IMAGE_U8, 1);
}

static void png_u16_gray_reads_back_bit_for_bit(void **state)
{
	(void)state;
	round_trip(IMAGE_PNG, IMAGE_U16, 1);
}

static void exr_f32_gray_reads_back_bit_for_bit(void **state)
{
	(void)state;
	round_trip(IMAGE_EXR, IMAGE_F32, 1);
}

static void tiff_f32_gray_reads_back_bit_for_bit(void **state)
{
	(void)state;
	round_trip(IMAGE_TIFF, IMAGE_F32, 1);
}

static void npy_f32_gray_reads_back_bit_for_bit(void **state)
{
	(void)state;
	round_trip(IMAGE_NPY, IMAGE_F32, 1);
}

/* Does the text of a TIFF date, "YYYY:MM:DD HH:MM:SS", appear anywhere? */
static bool has_date_text(const unsigned char *data, size_t size)
{
	static const char shape[] = "dddd:dd:dd dd:dd:dd";
	for (size_t at = 0; at + sizeof shape - 1 <= size; at++) {
		size_t i = 0;
		while (shape[i] && (shape[i] == 'd' ? data[at + i] >= '0' && data[at + i] <= '9'
						     : data[at + i] == (unsigned char)shape[i]))
			i++;
		if (!shape[i])
			return true;
	}
	return false;
}

/* Whether an encoded file carries a time stamp: PNG's tIME chunk, an EXR
 * capDate attribute that is not empty (name, type, then a 4-byte
 * little-endian size), or a TIFF DateTime. */
static bool has_time_stamp(const void *data, size_t size, enum image_format format)
{
	if (format == IMAGE_PNG)
		return memmem(data, size, "tIME", 4) != NULL;
	if (format != IMAGE_EXR)
		return has_date_text(data, size);
	static const char empty_date[] = "capDate\0string\0\0\0\0";
	return memmem(data, size, "capDate", 7) != NULL &&
	       memmem(data, size, empty_date, sizeof(empty_date)) == NULL;
}

/* The same pixels give the same bytes, so runs can be compared with cmp:
 * no time stamp in the files, which two encodes within the same second
 * would not catch by comparison alone. */
static void deterministic(enum image_format format, enum image_type type, int channels)
{
	struct image im = make_image(format, type, channels);
	struct image_encoder *a = image_encoder_create(), *b = image_encoder_create();
	const void *da, *db;
	size_t na, nb;
	char err[256];
	assert_true(image_encode(a, format, im.width, im.height, channels, type, im.pixels, &da, &na,
				 err, sizeof(err)));
	assert_true(image_encode(b, format, im.width, im.height, channels, type, im.pixels, &db, &nb,
				 err, sizeof(err)));
	assert_int_equal(na, nb);
	assert_memory_equal(da, db, na);
	assert_false(has_time_stamp(da, na, format));
	image_encoder_destroy(a);
	image_encoder_destroy(b);
	free(im.pixels);
}

static void encoding_is_deterministic(void **state)
{
	(void)state;
	deterministic(IMAGE_EXR, IMAGE_F32, 1);
	deterministic(IMAGE_TIFF, IMAGE_F32, 1);
	deterministic(IMAGE_NPY, IMAGE_F32, 1);
	deterministic(IMAGE_PNG, IMAGE_U8, 3);
	deterministic(IMAGE_PNG, IMAGE_U16, 1);
	image_encoder_destroy(NULL);
}

static void errors_are_messages(void **state)
{
	(void)state;
	float pixel[4] = {0};
	char err[256] = "";
	/* PNG cannot hold floats: refused, not quietly rounded to bytes. */
	assert_false(image_write("/tmp/never.png", IMAGE_PNG, 2, 2, 1, IMAGE_F32, pixel, err, sizeof(err)));
	assert_non_null(strstr(err, "PNG"));
	err[0] = '\0';
	assert_false(image_write("/nonexistent-dir/x.png", IMAGE_PNG, 2, 2, 1, IMAGE_U8, pixel, err, sizeof(err)));
	assert_non_null(strstr(err, "/nonexistent-dir/x.png"));
	err[0] = '\0';
	int w, h, c;
	void *pixels = NULL;
	assert_false(image_read("/nonexistent-dir/x.png", &w, &h, &c, IMAGE_U8, &pixels, err, sizeof(err)));
	assert_true(err[0] != '\0');
	assert_null(pixels);
	/* Depth files hold floats only; a .npy cut short is no image. */
	assert_false(image_write("/tmp/never.npy", IMAGE_NPY, 2, 2, 1, IMAGE_U8, pixel, err, sizeof(err)));
	assert_non_null(strstr(err, "npy is written only from 32-bit float"));
	assert_false(image_write("/tmp/never.tiff", IMAGE_TIFF, 2, 2, 1, IMAGE_U16, pixel, err, sizeof(err)));
	assert_non_null(strstr(err, "tiff is written only from 32-bit float"));
	char *path = temp_path(".npy");
	assert_true(image_write(path, IMAGE_NPY, 2, 2, 1, IMAGE_F32, pixel, err, sizeof(err)));
	assert_false(image_read(path, &w, &h, &c, IMAGE_U8, &pixels, err, sizeof(err)));
	assert_non_null(strstr(err, "read only as floats"));
	assert_int_equal(truncate(path, 128 + 12), 0);
	assert_false(image_read(path, &w, &h, &c, IMAGE_F32, &pixels, err, sizeof(err)));
	assert_non_null(strstr(err, "not the 144 its shape needs"));
	assert_null(pixels);
	unlink(path);
	free(path);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(png_u8_rgb_reads_back_bit_for_bit),
		cmocka_unit_test(png_u8_gray_reads_back_bit_for_bit),
		cmocka_unit_test(png_u16_gray_reads_back_bit_for_bit),
		cmocka_unit_test(exr_f32_gray_reads_back_bit_for_bit),
		cmocka_unit_test(tiff_f32_gray_reads_back_bit_for_bit),
		cmocka_unit_test(npy_f32_gray_reads_back_bit_for_bit),
		cmocka_unit_test(encoding_is_deterministic),
		cmocka_unit_test(errors_are_messages),
	};
	return cmocka_run_group_tests_name("image_io", tests, NULL, NULL);
}
