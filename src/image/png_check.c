/* png_check.c: read a PNG through libpng with handlers that never print.
 *
 * Why this exists: on a damaged PNG, OpenImageIO's reader (2.4) prints
 * "libpng error: ..." on stderr before sdgc can say anything. Its error
 * handler records the message and *returns*; libpng requires an error
 * handler not to return, and when one does it calls its own default
 * handler, which prints the line and unwinds. No open-time hint of the
 * PNG reader changes that, and redirecting file descriptor 2 around each
 * read would also swallow what other threads print. So image_io.cpp
 * first reads the file here, where the error handler keeps the message
 * and longjmps out itself, and the warning handler drops warnings (as
 * OpenImageIO's does). Every row is decoded, into one row of memory, and
 * the file is read up to IEND: whatever libpng would object to while
 * OpenImageIO reads is found here first, and OpenImageIO only reads files
 * libpng accepts. The price is decoding a PNG twice, once per run for a
 * texture.
 *
 * It is C, apart from image_io.cpp, because longjmp across C++ frames
 * that own objects with destructors is undefined behaviour. */
#include "png_check.h"

#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct png_reader {
	jmp_buf jump;
	FILE *file;
	unsigned char *row; /* one row, for png_read_row */
	char message[256];
};

/* libpng's error callback: keep the reason, unwind to png_check. */
static void on_error(png_structp png, png_const_charp message)
{
	struct png_reader *r = png_get_error_ptr(png);
	snprintf(r->message, sizeof r->message, "%s", message ? message : "unknown error");
	longjmp(r->jump, 1);
}

static void on_warning(png_structp png, png_const_charp message)
{
	(void)png;
	(void)message;
}

/* libpng's read callback, so a short file says so (libpng's own says
 * "Read Error" for both a cut file and a failing disk). */
static void on_read(png_structp png, png_bytep data, size_t length)
{
	struct png_reader *r = png_get_io_ptr(png);
	if (fread(data, 1, length, r->file) == length)
		return;
	png_error(png, ferror(r->file) ? strerror(errno) : "the file ends early");
}

bool png_check_signature(const char *path)
{
	unsigned char signature[8];
	FILE *f = fopen(path, "rb");
	if (!f)
		return false;
	bool png = fread(signature, 1, sizeof signature, f) == sizeof signature &&
		   png_sig_cmp(signature, 0, sizeof signature) == 0;
	fclose(f);
	return png;
}

/* The header, then every row of every pass, then the chunks after them.
 * libpng's errors longjmp to read_checked. */
static void read_all(png_structp png, png_infop info, struct png_reader *r, int64_t max_pixels)
{
	png_set_read_fn(png, r, on_read);
	png_read_info(png, info);
	png_uint_32 height = png_get_image_height(png, info);
	if ((int64_t)png_get_image_width(png, info) * height > max_pixels)
		return; /* too large: the caller says so, without reading it */
	int passes = png_set_interlace_handling(png);
	png_read_update_info(png, info);
	if (!(r->row = malloc(png_get_rowbytes(png, info) + 1)))
		png_error(png, "out of memory");
	for (int p = 0; p < passes; p++)
		for (png_uint_32 y = 0; y < height; y++)
			png_read_row(png, r->row, NULL);
	png_read_end(png, NULL);
}

/* read_all under setjmp. This function holds no local that changes after
 * setjmp, so nothing is left indeterminate by the longjmp; what read_all
 * allocates is in *r, which belongs to png_check. */
static bool read_checked(png_structp png, png_infop info, struct png_reader *r, int64_t max_pixels)
{
	if (setjmp(r->jump))
		return false;
	read_all(png, info, r, max_pixels);
	return true;
}

bool png_check(const char *path, int64_t max_pixels, char *err, size_t err_size)
{
	struct png_reader r = {.row = NULL, .message = "out of memory"};
	if (!(r.file = fopen(path, "rb"))) {
		snprintf(err, err_size, "%s", strerror(errno));
		return false;
	}
	png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, on_error, on_warning);
	png_infop info = png ? png_create_info_struct(png) : NULL;
	bool ok = info && read_checked(png, info, &r, max_pixels);
	if (!ok)
		snprintf(err, err_size, "%s", r.message);
	png_destroy_read_struct(png ? &png : NULL, info ? &info : NULL, NULL);
	free(r.row);
	fclose(r.file);
	return ok;
}
