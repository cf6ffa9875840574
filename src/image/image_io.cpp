/* image_io.cpp: OpenImageIO behind the C header image_io.h.
 *
 * This is sdgc's one C++ file. Its job is to keep C++ on this side of the
 * header: every entry point wraps its body in try/catch and turns failure
 * into `false` plus a message, because an exception unwinding through C
 * frames is undefined behaviour.
 *
 * Two choices are measured rather than defaulted:
 *   - PNG at zlib level 1 ("png:compressionLevel"): about twice as fast as
 *     the default 6 on a 512x512 RGB render (five times on a synthetic
 *     gradient), for files about half as large again. Writers run beside
 *     the renderer, and their time is what limits throughput once rendering
 *     is fast; disk is cheaper than cores.
 *   - EXR with ZIP compression. On a 512x512 float depth map it costs about
 *     5 ms more than no compression (16 ms against 11) and saves about 40%
 *     (0.66 MB against 1.06 MB a frame, which is 4 GB per 10 000 frames). It
 *     is lossless, and the one compression every EXR reader (OpenCV,
 *     imageio, Blender, Nuke) supports; PIZ is a little smaller but less
 *     widely implemented.
 *     Float TIFF depth uses the same deflate ("zip"), with the
 *     floating-point predictor OpenImageIO adds for float pixels; libtiff,
 *     which PIL and OpenCV read TIFF through, decodes both.
 * To measure either again: sdgc-bench's line for the writers' encoding,
 * with --set 'output.rgb={format: png, compression: 6}' for the PNG level,
 * and for EXR the size of a run's depth/ folder with the compression set
 * here changed.
 * ImageOutput is created by format name ("png", "openexr"), so the writer's
 * temporary names (".00000012.png.tmp") need not end in a known extension,
 * and the encoder writes into memory through OIIO's IOVecOutput proxy.
 * numpy's .npy is no OIIO format: npy.c writes and reads it. */
#include "image_io.h"
#include "input_file.h"
#include "npy.h"
#include "png_check.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iterator>
#include <memory>
#include <new>
#include <string>
#include <vector>

struct image_encoder {
	std::vector<unsigned char> bytes;
};

extern "C" const struct image_settings image_default_settings = {1, 95, false};

namespace {

/* OpenImageIO's own thread pool is off: sdgc's writer threads already
 * encode one frame each, so a pool inside each would only oversubscribe
 * the cores, and its threads (in a library built without
 * ThreadSanitizer) hand TIFF strips back in ways the sanitizer cannot
 * see and reports as races. Set once, before the first image is read or
 * written, when the library is loaded. */
[[maybe_unused]] const bool oiio_single_threaded = OIIO::attribute("threads", 1);

/* OpenImageIO may give several lines (one per error it met): they become
 * one, so a message is one line of sdgc's output. */
void set_error(char *err, size_t err_size, std::string message)
{
	for (size_t at; (at = message.find('\n')) != std::string::npos;)
		message.replace(at, 1, at + 1 < message.size() ? "; " : "");
	if (err && err_size > 0)
		std::snprintf(err, err_size, "%s", message.c_str());
}

OIIO::TypeDesc type_desc(image_type type)
{
	switch (type) {
	case IMAGE_U8: return OIIO::TypeDesc::UINT8;
	case IMAGE_U16: return OIIO::TypeDesc::UINT16;
	case IMAGE_F32: return OIIO::TypeDesc::FLOAT;
	}
	return OIIO::TypeDesc::UNKNOWN;
}

const char *format_name(image_format format)
{
	switch (format) {
	case IMAGE_PNG: return "png";
	case IMAGE_EXR: return "openexr";
	case IMAGE_JPEG: return "jpeg";
	case IMAGE_TIFF: return "tiff";
	case IMAGE_NPY: return "npy";
	}
	return "unknown";
}

/* Only the combinations sdgc writes, so OIIO never converts silently (it
 * would turn floats into 8-bit PNG without a word). */
bool check_image(image_format format, int width, int height, int channels, image_type type,
		 const void *pixels, std::string &error)
{
	if (width <= 0 || height <= 0 || channels <= 0 || channels > 4 || !pixels) {
		error = "invalid image size, channel count or pixels";
		return false;
	}
	if (format == IMAGE_PNG && type != IMAGE_U8 && type != IMAGE_U16) {
		error = "PNG holds only 8- or 16-bit channels";
		return false;
	}
	if ((format == IMAGE_EXR || format == IMAGE_TIFF || format == IMAGE_NPY) && type != IMAGE_F32) {
		error = std::string(format_name(format)) + " is written only from 32-bit float";
		return false;
	}
	if (format == IMAGE_JPEG && (type != IMAGE_U8 || (channels != 1 && channels != 3))) {
		error = "JPEG holds only 8-bit grey or RGB";
		return false;
	}
	if (format != IMAGE_PNG && format != IMAGE_EXR && format != IMAGE_JPEG && format != IMAGE_TIFF &&
	    format != IMAGE_NPY) {
		error = "unknown image format";
		return false;
	}
	return true;
}

/* The .npy file of the pixels (npy.c), to `name` or through `proxy`. */
bool encode_npy(int width, int height, int channels, const void *pixels, const std::string &name,
		OIIO::Filesystem::IOProxy *proxy, std::string &error)
{
	std::vector<unsigned char> bytes(npy_encoded_size(width, height, channels));
	npy_encode(width, height, channels, static_cast<const float *>(pixels), bytes.data());
	if (proxy) {
		if (proxy->write(bytes.data(), bytes.size()) == bytes.size())
			return true;
		error = "cannot write the .npy bytes to memory";
		return false;
	}
	std::ofstream file(name, std::ios::binary | std::ios::trunc);
	file.write(reinterpret_cast<const char *>(bytes.data()), (std::streamsize)bytes.size());
	file.close();
	if (file)
		return true;
	error = "cannot write the file";
	return false;
}

/* Encode to `name`, or through `proxy` when it is non-null (then `name` is
 * only a label for messages). */
bool encode(image_format format, const image_settings &settings, int width, int height,
	    int channels, image_type type, const void *pixels, const std::string &name,
	    OIIO::Filesystem::IOProxy *proxy, std::string &error)
{
	if (!check_image(format, width, height, channels, type, pixels, error))
		return false;
	if (format == IMAGE_NPY)
		return encode_npy(width, height, channels, pixels, name, proxy, error);
	auto out = OIIO::ImageOutput::create(format_name(format));
	if (!out) {
		error = std::string("no ") + format_name(format) + " writer: " + OIIO::geterror();
		return false;
	}
	bool half = format == IMAGE_EXR && settings.exr_half;
	OIIO::ImageSpec spec(width, height, channels, half ? OIIO::TypeDesc::HALF : type_desc(type));
	if (format == IMAGE_PNG) {
		spec.attribute("png:compressionLevel", settings.png_compression);
	} else if (format == IMAGE_JPEG) {
		/* "CompressionQuality" is OIIO's name for the JPEG quality. */
		spec.attribute("CompressionQuality", settings.jpeg_quality);
	} else { /* EXR and TIFF */
		spec.attribute("compression", "zip");
	}
	/* Without a DateTime, OIIO stamps every EXR with the current time
	 * (capDate), and the same frame would give different bytes in two
	 * runs. An empty one stops the stamp: the file says "no date", and
	 * test_image_io checks that it holds no time. */
	spec.attribute("DateTime", "");
	if (proxy && !out->set_ioproxy(proxy)) {
		error = std::string("the ") + format_name(format) + " writer cannot write to memory";
		return false;
	}
	if (!out->open(name, spec)) {
		error = out->geterror();
		return false;
	}
	bool ok = out->write_image(type_desc(type), pixels);
	ok = out->close() && ok;
	if (!ok)
		error = out->geterror();
	return ok;
}

/* What every read checks before OpenImageIO opens the file: that it is a
 * regular file (a FIFO would block the read for ever, input_file.h), and
 * that a PNG is one libpng accepts, so OpenImageIO's reader never lets
 * libpng print its own line on stderr (png_check.c). */
bool readable(const char *path, int64_t max_pixels, std::string &error)
{
	if (const char *kind = input_file_not_regular(path)) {
		error = std::string("it is ") + kind + ", not a file";
		return false;
	}
	char reason[256];
	if (!png_check_signature(path) || png_check(path, max_pixels, reason, sizeof reason))
		return true;
	error = std::string("not a readable PNG file: ") + reason;
	return false;
}

/* A file that passes readable(), opened by OpenImageIO; null, with the
 * reason in `error`, if it is not. */
OIIO::ImageInput::unique_ptr open_image(const char *path, int64_t max_pixels, std::string &error)
{
	if (!readable(path, max_pixels, error))
		return nullptr;
	auto in = OIIO::ImageInput::open(path);
	if (!in)
		error = OIIO::geterror();
	return in;
}

/* A .npy file (npy.c), whole; floats only. */
bool read_npy(const char *path, int *width, int *height, int *channels, image_type type,
	      void **pixels, std::string &error)
{
	std::ifstream file(path, std::ios::binary);
	std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
	if (file.bad()) {
		error = "cannot read the file";
		return false;
	}
	if (type != IMAGE_F32) {
		error = "a .npy file holds floats, and is read only as floats";
		return false;
	}
	char why[256];
	float *floats = nullptr;
	if (!npy_decode(bytes.data(), bytes.size(), width, height, channels, &floats, why, sizeof why)) {
		error = why;
		return false;
	}
	*pixels = floats;
	return true;
}

/* Does the file begin with the .npy magic? */
bool starts_as_npy(const char *path)
{
	char head[6] = {0};
	std::ifstream file(path, std::ios::binary);
	file.read(head, sizeof head);
	return file.gcount() == (std::streamsize)sizeof head && npy_is_npy(head, sizeof head);
}

bool read(const char *path, int *width, int *height, int *channels, image_type type,
	  void **pixels, std::string &error)
{
	if (!input_file_not_regular(path) && starts_as_npy(path))
		return read_npy(path, width, height, channels, type, pixels, error);
	auto in = open_image(path, INT64_MAX, error);
	if (!in)
		return false;
	const OIIO::ImageSpec &spec = in->spec();
	size_t bytes = spec.image_pixels() * (size_t)spec.nchannels * type_desc(type).size();
	void *data = std::malloc(bytes > 0 ? bytes : 1);
	if (!data) {
		error = "out of memory";
		return false;
	}
	if (!in->read_image(0, 0, 0, spec.nchannels, type_desc(type), data)) {
		error = in->geterror();
		std::free(data);
		return false;
	}
	in->close();
	*width = spec.width;
	*height = spec.height;
	*channels = spec.nchannels;
	*pixels = data;
	return true;
}

/* The sRGB transfer function, inverted (IEC 61966-2-1). */
float srgb_to_linear(float s)
{
	return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}

/* Any image as 3 channels of float and, if it has one, its alpha:
 * grey is repeated; integer colour files are taken as sRGB-encoded
 * unless they say they are linear (enum image_texels). */
bool read_texture(const char *path, int64_t max_pixels, enum image_texels texels,
		  struct image_texture *out, std::string &error)
{
	auto in = open_image(path, max_pixels, error);
	if (!in)
		return false;
	const OIIO::ImageSpec &spec = in->spec();
	int channels = spec.nchannels;
	size_t pixels = spec.image_pixels();
	if (channels < 1 || pixels == 0) {
		error = "the image is empty";
		return false;
	}
	if ((int64_t)pixels > max_pixels) {
		error = std::to_string(spec.width) + " x " + std::to_string(spec.height) +
			" texels is above the limit of " + std::to_string(max_pixels) +
			" (raise it with --limit texture_pixels=N)";
		return false;
	}
	std::vector<float> data(pixels * (size_t)channels);
	if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data())) {
		error = in->geterror();
		return false;
	}
	bool is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT ||
			spec.format.basetype == OIIO::TypeDesc::HALF;
	std::string space = spec.get_string_attribute("oiio:ColorSpace");
	bool linear = texels == IMAGE_TEXELS_DATA || is_float || space == "Linear" || space == "linear";
	/* Grey and grey + alpha repeat channel 0; the alpha channel is the
	 * one OpenImageIO names, else the last of 2 or 4. */
	int alpha_channel = spec.alpha_channel >= 0 ? spec.alpha_channel
			    : (channels == 2 || channels == 4) ? channels - 1 : -1;
	bool grey = channels < 3;
	float *rgb = static_cast<float *>(std::malloc(pixels * 3 * sizeof(float)));
	float *alpha = alpha_channel >= 0 ? static_cast<float *>(std::malloc(pixels * sizeof(float))) : nullptr;
	if (!rgb || (alpha_channel >= 0 && !alpha)) {
		std::free(rgb);
		std::free(alpha);
		error = "out of memory";
		return false;
	}
	for (size_t i = 0; i < pixels; i++) {
		const float *texel = &data[i * (size_t)channels];
		for (int c = 0; c < 3; c++) {
			float v = texel[grey ? 0 : c];
			rgb[3 * i + (size_t)c] = linear ? v : srgb_to_linear(v);
		}
		if (alpha)
			alpha[i] = texel[alpha_channel];
	}
	out->width = spec.width;
	out->height = spec.height;
	out->rgb = rgb;
	out->alpha = alpha;
	return true;
}

/* Encode one tiny image of every kind sdgc writes, on the thread that
 * creates the encoder (the writer's start, before its threads exist). This
 * loads OIIO's plugins and fills its global string table (ustring) with
 * every name an encode uses, so the writer threads later only read that
 * shared state. Failures are ignored: the real encode will report them. */
void warm_up(image_encoder &encoder)
{
	static const float pixel[3] = {0, 0, 0};
	std::string ignored;
	const struct {
		image_format format;
		int channels;
		image_type type;
	} kinds[] = {
		{IMAGE_PNG, 3, IMAGE_U8}, {IMAGE_PNG, 1, IMAGE_U8},
		{IMAGE_PNG, 1, IMAGE_U16}, {IMAGE_EXR, 1, IMAGE_F32},
		{IMAGE_EXR, 3, IMAGE_F32}, {IMAGE_JPEG, 3, IMAGE_U8},
		{IMAGE_TIFF, 1, IMAGE_F32},
	};
	for (const auto &k : kinds) {
		encoder.bytes.clear();
		OIIO::Filesystem::IOVecOutput proxy(encoder.bytes);
		encode(k.format, image_default_settings, 1, 1, k.channels, k.type, pixel, "memory",
		       &proxy, ignored);
	}
}

/* Where C calls in: `body` does the work and says why it failed in its
 * argument; a failure, returned or thrown, becomes "PATH: reason" in err,
 * and no exception gets past this function. */
template <typename Body>
bool at_the_boundary(const char *path, char *err, size_t err_size, Body body)
{
	try {
		std::string error;
		if (body(error))
			return true;
		set_error(err, err_size, std::string(path) + ": " + error);
	} catch (const std::exception &e) {
		set_error(err, err_size, std::string(path) + ": " + e.what());
	} catch (...) {
		set_error(err, err_size, std::string(path) + ": unknown error in OpenImageIO");
	}
	return false;
}

} // namespace

extern "C" bool image_write(const char *path, image_format format, int width, int height,
			    int channels, image_type type, const void *pixels, char *err,
			    size_t err_size)
{
	return at_the_boundary(path, err, err_size, [&](std::string &error) {
		return encode(format, image_default_settings, width, height, channels, type, pixels,
			      path, nullptr, error);
	});
}

extern "C" bool image_read(const char *path, int *width, int *height, int *channels,
			   image_type type, void **pixels, char *err, size_t err_size)
{
	return at_the_boundary(path, err, err_size, [&](std::string &error) {
		return read(path, width, height, channels, type, pixels, error);
	});
}

extern "C" bool image_read_texture(const char *path, int64_t max_pixels, enum image_texels texels,
				   struct image_texture *out, char *err, size_t err_size)
{
	return at_the_boundary(path, err, err_size, [&](std::string &error) {
		return read_texture(path, max_pixels, texels, out, error);
	});
}

extern "C" struct image_encoder *image_encoder_create(void)
{
	try {
		auto encoder = std::make_unique<image_encoder>();
		warm_up(*encoder);
		return encoder.release();
	} catch (...) {
		return nullptr;
	}
}

extern "C" void image_encoder_destroy(struct image_encoder *encoder)
{
	delete encoder;
}

extern "C" bool image_encode(struct image_encoder *encoder, image_format format, int width,
			     int height, int channels, image_type type, const void *pixels,
			     const void **data, size_t *size, char *err, size_t err_size)
{
	return image_encode_with(encoder, format, &image_default_settings, width, height, channels,
				 type, pixels, data, size, err, err_size);
}

extern "C" bool image_encode_with(struct image_encoder *encoder, image_format format,
				  const struct image_settings *settings, int width, int height,
				  int channels, image_type type, const void *pixels, const void **data,
				  size_t *size, char *err, size_t err_size)
{
	try {
		/* clear() keeps the capacity: after the first frame, encoding
		 * allocates nothing for the output. */
		encoder->bytes.clear();
		OIIO::Filesystem::IOVecOutput proxy(encoder->bytes);
		std::string error;
		if (encode(format, *settings, width, height, channels, type, pixels, "memory", &proxy,
			   error)) {
			*data = encoder->bytes.data();
			*size = encoder->bytes.size();
			return true;
		}
		set_error(err, err_size, "cannot encode " + std::string(format_name(format)) + ": " + error);
	} catch (const std::exception &e) {
		set_error(err, err_size, std::string("cannot encode: ") + e.what());
	} catch (...) {
		set_error(err, err_size, "cannot encode: unknown error in OpenImageIO");
	}
	return false;
}
