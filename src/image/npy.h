/* npy.h: float images in numpy's .npy format.
 *
 * A depth map a training script can open with nothing but numpy
 * (np.load), and that WebDataset decodes by its extension alone. The
 * format is numpy's own (numpy.lib.format, version 1.0): the magic
 * "\x93NUMPY", the version bytes 1 and 0, the header's length as a
 * little-endian uint16, then the header, a Python dict literal such as
 *
 *     {'descr': '<f4', 'fortran_order': False, 'shape': (480, 640), }
 *
 * padded with spaces and ended by a newline so that the elements begin at
 * a multiple of 64 bytes, then the elements row by row. sdgc writes
 * little-endian float32 whatever the machine, shape (height, width) for
 * one channel and (height, width, channels) for more, so the bytes of a
 * frame are the same everywhere. The reader takes back exactly that. */
#ifndef SDGC_NPY_H
#define SDGC_NPY_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Does `data` begin with the .npy magic? */
bool npy_is_npy(const void *data, size_t size);

/* The size of the .npy file of a width x height x channels float image. */
size_t npy_encoded_size(int width, int height, int channels);

/* Write that file into `out`, which holds npy_encoded_size bytes. */
void npy_encode(int width, int height, int channels, const float *pixels, unsigned char *out);

/* Read a file npy_encode wrote: *pixels is malloc'd, native floats. False
 * with the reason in `err` for anything else (another element type,
 * Fortran order, a shape that is not an image, a short file). */
bool npy_decode(const void *data, size_t size, int *width, int *height, int *channels,
		float **pixels, char *err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif
