/* formats.c: how each output becomes an image file.
 *
 * The scene's output section picks a file format per output (plan.h);
 * this file turns that into what the encoder needs -- format, channels,
 * channel type, extension -- and into the pixels it encodes. Most outputs
 * are encoded straight from the slot's buffers. Five are converted first,
 * into a writer thread's scratch buffer:
 *   - the semantic and instance masks are rendered as 16-bit ids, and
 *     written as 8-bit PNG when every id the scene can produce fits in a
 *     byte (every declared class id; as many instances as a frame can
 *     hold): the usual case, half the bytes and what most loaders expect.
 *     The bit depth is a property of the scene, the same in every frame;
 *   - depth as PNG is millimetres in 16 bits, rounded: 0 where the ray
 *     escaped, and at most 65535 (65.535 m);
 *   - rgb as EXR is the linear radiance the renderer kept (slot.h).
 *   - normals as PNG are 8-bit (n + 1) / 2 per component, 0 0 0 where the
 *     ray escaped; as EXR (the default) they are the slot's floats.
 * Depth as EXR, TIFF or .npy is the slot's floats, bit for bit, in each:
 * the three differ only in which libraries read them (sdgc(1)). */
#include "write_internal.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Whether some class id needs 16 bits. */
static bool wide_semantic(const struct plan *plan)
{
	for (int c = 0; c < plan->class_count; c++)
		if (plan->classes[c].id > 255)
			return true;
	return plan->background_id > 255 || plan->unlabeled_id > 255;
}

struct write_format write_format_of(const struct plan *plan, enum plan_output_kind kind)
{
	enum plan_file_format file = plan->output.format[kind];
	switch (kind) {
	case PLAN_OUT_RGB:
		if (file == PLAN_FILE_JPEG)
			return (struct write_format){IMAGE_JPEG, 3, IMAGE_U8, "jpg"};
		if (file == PLAN_FILE_EXR)
			return (struct write_format){IMAGE_EXR, 3, IMAGE_F32, "exr"};
		return (struct write_format){IMAGE_PNG, 3, IMAGE_U8, "png"};
	case PLAN_OUT_SEMANTIC:
		return (struct write_format){IMAGE_PNG, 1, wide_semantic(plan) ? IMAGE_U16 : IMAGE_U8, "png"};
	case PLAN_OUT_INSTANCE: /* 8-bit when every instance id of the scene fits */
		return (struct write_format){IMAGE_PNG, 1, plan_max_instances(plan) > 255 ? IMAGE_U16 : IMAGE_U8,
					     "png"};
	case PLAN_OUT_DEPTH:
		if (file == PLAN_FILE_PNG)
			return (struct write_format){IMAGE_PNG, 1, IMAGE_U16, "png"};
		if (file == PLAN_FILE_TIFF)
			return (struct write_format){IMAGE_TIFF, 1, IMAGE_F32, "tiff"};
		if (file == PLAN_FILE_NPY)
			return (struct write_format){IMAGE_NPY, 1, IMAGE_F32, "npy"};
		return (struct write_format){IMAGE_EXR, 1, IMAGE_F32, "exr"};
	case PLAN_OUT_NORMAL:
		if (file == PLAN_FILE_PNG)
			return (struct write_format){IMAGE_PNG, 3, IMAGE_U8, "png"};
		return (struct write_format){IMAGE_EXR, 3, IMAGE_F32, "exr"};
	case PLAN_OUT_SUBFRAMES:
		return (struct write_format){IMAGE_PNG, 1, IMAGE_U16, "png"};
	case PLAN_OUT_COUNT:
		break;
	}
	return (struct write_format){IMAGE_PNG, 1, IMAGE_U8, "png"};
}

struct image_settings write_settings_of(const struct plan *plan, const struct frame *frame)
{
	return (struct image_settings){plan->output.png_compression, frame->jpeg_quality,
				       plan->output.exr_half};
}

/* At least `size` bytes of scratch; NULL when memory runs out. */
static void *scratch_of(struct write_scratch *scratch, size_t size)
{
	if (scratch->size < size) {
		void *grown = realloc(scratch->data, size);
		if (!grown)
			return NULL;
		scratch->data = grown;
		scratch->size = size;
	}
	return scratch->data;
}

static uint16_t millimetres(float metres)
{
	if (!(metres >= 0.0f) || isinf(metres))
		return 0; /* escaped (+inf), or NaN */
	float mm = metres * 1000.0f + 0.5f;
	return mm >= 65535.0f ? 65535 : (uint16_t)mm;
}

/* A unit normal as 8-bit (n + 1) / 2 per component; the zero vector of an
 * escaped ray stays 0 0 0, which no unit normal encodes. */
static void encode_normal(const float n[3], uint8_t out[3])
{
	bool escaped = n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f;
	for (int c = 0; c < 3; c++) {
		float v = (n[c] + 1.0f) * 127.5f + 0.5f;
		out[c] = escaped || !(v > 0.0f) ? 0 : v >= 255.0f ? 255 : (uint8_t)v;
	}
}

const void *write_pixels(const struct plan *plan, const struct slot *slot,
			 enum plan_output_kind kind, struct write_scratch *scratch)
{
	size_t n = (size_t)slot->width * (size_t)slot->height;
	struct write_format f = write_format_of(plan, kind);
	if ((kind == PLAN_OUT_SEMANTIC || kind == PLAN_OUT_INSTANCE) && f.type == IMAGE_U8) {
		const uint16_t *ids = kind == PLAN_OUT_SEMANTIC ? slot->semantic : slot->instance;
		uint8_t *narrow = scratch_of(scratch, n);
		for (size_t i = 0; narrow && i < n; i++)
			narrow[i] = (uint8_t)ids[i];
		return narrow;
	}
	if (kind == PLAN_OUT_NORMAL && f.format == IMAGE_PNG) {
		uint8_t *rgb = scratch_of(scratch, 3 * n);
		for (size_t i = 0; rgb && i < n; i++)
			encode_normal(&slot->normal[3 * i], &rgb[3 * i]);
		return rgb;
	}
	if (kind == PLAN_OUT_DEPTH && f.format == IMAGE_PNG) {
		uint16_t *mm = scratch_of(scratch, n * sizeof(uint16_t));
		for (size_t i = 0; mm && i < n; i++)
			mm[i] = millimetres(slot->depth[i]);
		return mm;
	}
	switch (kind) {
	case PLAN_OUT_RGB: return f.format == IMAGE_EXR ? (const void *)slot->rgb_linear : slot->rgb;
	case PLAN_OUT_SEMANTIC: return slot->semantic;
	case PLAN_OUT_INSTANCE: return slot->instance;
	case PLAN_OUT_DEPTH: return slot->depth;
	case PLAN_OUT_NORMAL: return slot->normal;
	case PLAN_OUT_SUBFRAMES: return slot->subframes;
	case PLAN_OUT_COUNT: break;
	}
	return NULL;
}

/* With named views the view's name goes before the extension, so the views
 * of a frame sort together in each output's folder and a file's name alone
 * says which frame and which view it is. */
void write_file_name(const struct plan *plan, const struct frame *frame, enum plan_output_kind kind,
		     char *buf, size_t size)
{
	const char *extension = write_format_of(plan, kind).extension;
	if (plan_has_views(plan))
		snprintf(buf, size, "%08" PRId64 ".%s.%s", frame->index, plan->cameras[frame->view].name,
			 extension);
	else
		snprintf(buf, size, "%08" PRId64 ".%s", frame->index, extension);
}
