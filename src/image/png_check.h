/* png_check.h: read a PNG file through libpng, silently, to learn whether
 * libpng accepts it.
 *
 * image_io.cpp calls this before OpenImageIO opens a PNG, so a damaged
 * file is refused with libpng's own reason and nothing is printed on
 * stderr (see png_check.c for why OpenImageIO alone would print). */
#ifndef SDGC_PNG_CHECK_H
#define SDGC_PNG_CHECK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Whether the file at `path` opens and begins with the PNG signature. */
bool png_check_signature(const char *path);

/* Read the whole PNG at `path` (header, every row, up to IEND) into one
 * row's worth of memory. True when libpng accepts all of it; else false,
 * with libpng's reason in `err`. An image of more than `max_pixels` pixels
 * has only its header read: the caller refuses it for its size. */
bool png_check(const char *path, int64_t max_pixels, char *err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif
