/* image_io.h: encode and decode PNG and OpenEXR images, from C.
 *
 * The only C++ in sdgc is behind this header (image_io.cpp wraps
 * OpenImageIO). No C++ exception crosses it: every function catches
 * everything and returns false with a message in `err`.
 *
 * What is supported is what sdgc writes: PNG with 8- or 16-bit channels
 * (colour images, id masks, millimetre depth), JPEG with 8-bit channels
 * (colour images), OpenEXR from 32-bit float pixels, stored as float or
 * half (linear colour, depth), and for float depth that PIL, OpenCV and
 * numpy open as they are, float32 TIFF and numpy's .npy (npy.h). Pixels
 * are tightly packed, row by row from the top, channels interleaved, in
 * native byte order.
 *
 * The writer threads encode into memory (image_encode) and write the bytes
 * themselves, so they control how the file is created and renamed and see
 * the real errno of a failed write; image_write and image_read are for
 * tests and tools. Each encoder belongs to one thread at a time. */
#ifndef SDGC_IMAGE_IO_H
#define SDGC_IMAGE_IO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum image_format { IMAGE_PNG, IMAGE_EXR, IMAGE_JPEG, IMAGE_TIFF, IMAGE_NPY };
enum image_type { IMAGE_U8, IMAGE_U16, IMAGE_F32 };

/* Encoder settings; image_encode uses the defaults (zlib level 1, quality
 * 95, float EXR). */
struct image_settings {
	int png_compression; /* zlib level 0..9 */
	int jpeg_quality;    /* 1..100 */
	bool exr_half;       /* store EXR channels as 16-bit half floats */
};
extern const struct image_settings image_default_settings;

/* Write a whole image to `path` (created or truncated). The format is
 * chosen by `format`, never by the name's extension. */
bool image_write(const char *path, enum image_format format, int width, int height, int channels,
		 enum image_type type, const void *pixels, char *err, size_t err_size);

/* Read a whole image, converted to `type`; *pixels is malloc'd and the
 * caller frees it. The format is recognised from the file's contents. */
bool image_read(const char *path, int *width, int *height, int *channels, enum image_type type,
		void **pixels, char *err, size_t err_size);

/* How a texture's integer texels (PNG, JPEG, 8- or 16-bit TIFF) are
 * read. Colour is sRGB-encoded, as images made to be looked at are,
 * unless the file is tagged linear; data -- a normal map, a
 * metallic-roughness map -- holds numbers, not light, and is taken as
 * it is (glTF stores such maps so). Float files (EXR, HDR) are linear
 * either way. */
enum image_texels {
	IMAGE_TEXELS_COLOR,
	IMAGE_TEXELS_DATA,
};

/* A texture as read: `rgb` holds 3 floats per texel, rows from the top;
 * grey is repeated. `alpha` holds 1 per texel (never sRGB-encoded), or is
 * NULL when the file has no alpha channel. Both are malloc'd; the caller
 * frees them. */
struct image_texture {
	int width, height;
	float *rgb;
	float *alpha;
};

/* Read an image to use as a texture, a map or an environment. An image
 * of more than `max_pixels` texels is refused before any of it is read. */
bool image_read_texture(const char *path, int64_t max_pixels, enum image_texels texels,
			struct image_texture *out, char *err, size_t err_size);

/* An encoder keeps its output buffer from one image to the next, so a
 * writer thread does not reallocate a megabyte per frame. Create encoders
 * before starting the threads that use them: creating one encodes a tiny
 * image of each kind, which sets up OpenImageIO's shared plugin and string
 * tables on one thread instead of several at once. */
struct image_encoder;
struct image_encoder *image_encoder_create(void);
void image_encoder_destroy(struct image_encoder *encoder);

/* Encode into the encoder's buffer; *data and *size describe the encoded
 * file and stay valid until the encoder's next use or destruction. */
bool image_encode(struct image_encoder *encoder, enum image_format format, int width, int height,
		  int channels, enum image_type type, const void *pixels, const void **data,
		  size_t *size, char *err, size_t err_size);
/* The same, with explicit settings. */
bool image_encode_with(struct image_encoder *encoder, enum image_format format,
		       const struct image_settings *settings, int width, int height, int channels,
		       enum image_type type, const void *pixels, const void **data, size_t *size,
		       char *err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif
