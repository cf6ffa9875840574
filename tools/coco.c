/* sdgc-coco: a dataset as one COCO "instances" JSON file, the format that
 * Detectron2, MMDetection and pycocotools read.
 *
 * images come from the manifest (id = the frame index, or with named views
 * index * views + the view's place, so the views of a frame are different
 * images; file_name = the RGB file relative to the dataset), categories from the class table with the
 * table's own ids, and one annotation per visible object instance: its
 * segmentation as COCO run-length encoding of the instance mask, its area
 * (the mask's pixel count), its bbox [x, y, width, height] and iscrowd 0.
 * A class classes.json marks "distractor" (clutter the scene keeps in its
 * masks but does not ask a detector to find) is neither a category nor
 * annotated, unless --distractors asks for it.
 *
 * COCO's RLE runs over the mask in column-major order (down each column,
 * left to right), starting with a run of zeros, and its compressed form
 * packs each count -- after the first two, as the difference from the
 * count two before -- into 5-bit groups, each stored as a character from
 * '0' (48) on with 0x20 meaning "more groups follow". That is pycocotools'
 * rleToString in maskApi.c, reproduced here so no Python is needed. */
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "toolkit.h"

static const char usage[] =
	"usage: sdgc-coco [options] DATASET\n"
	"Write the dataset's object instances as COCO JSON.\n"
	"\n"
	"  -o, --output FILE   write FILE (default: standard output)\n"
	"  -s, --split NAME    only the frames of split NAME (train, val or test)\n"
	"  --train F, --val F, --test F   the split's fractions (default 0.8 0.1 0.1),\n"
	"                      as for sdgc-split\n"
	"  -b, --background    annotate background objects too (category 'background')\n"
	"  -d, --distractors   annotate distractor classes too (as classes.json marks them)\n"
	"      --version       print the version and exit\n"
	"  -h, --help          print this help and exit\n";

struct options {
	const char *dataset, *output;
	enum tool_split split; /* TOOL_SPLITS: every frame */
	struct tool_splitter splitter;
	bool background, distractors;
};

/* ---- Run-length encoding ------------------------------------------------- */

/* Runs of (mask == id) in column-major order, starting with zeros. */
static size_t runs_of(const uint16_t *mask, int width, int height, int id, uint32_t *counts)
{
	size_t n = 0;
	uint32_t run = 0;
	bool inside = false;
	for (int x = 0; x < width; x++) {
		for (int y = 0; y < height; y++) {
			bool is = mask[(size_t)y * (size_t)width + (size_t)x] == id;
			if (is != inside) {
				counts[n++] = run;
				run = 0;
				inside = is;
			}
			run++;
		}
	}
	counts[n++] = run;
	return n;
}

/* pycocotools' rleToString: a count as 5-bit groups, delta-coded from the
 * second count back, sign-extended on decoding through bit 0x10. */
static char *rle_string(const uint32_t *counts, size_t n)
{
	char *s = malloc(n * 7 + 1); /* 7 groups hold any 32-bit count */
	if (!s)
		return NULL;
	size_t p = 0;
	for (size_t i = 0; i < n; i++) {
		long long x = counts[i];
		if (i > 2)
			x -= counts[i - 2];
		bool more = true;
		while (more) {
			char c = (char)(x & 0x1f);
			x >>= 5; /* arithmetic: a negative delta stays negative */
			more = (c & 0x10) ? x != -1 : x != 0;
			if (more)
				c |= 0x20;
			s[p++] = (char)(c + 48);
		}
	}
	s[p] = '\0';
	return s;
}

/* ---- The JSON ---------------------------------------------------------------- */

/* Is class `id` a category of the file these options ask for? */
static bool category_wanted(const struct options *o, const struct tool_classes *classes, int id)
{
	if (id == classes->unlabeled || (!o->background && id == classes->background))
		return false;
	return o->distractors || !tool_class_is_distractor(classes, id);
}

static json_t *categories(const struct tool_classes *classes, const struct options *o)
{
	json_t *list = json_array();
	for (size_t i = 0; i < classes->count; i++) {
		int id = classes->items[i].id;
		if (!category_wanted(o, classes, id))
			continue;
		json_array_append_new(list, json_pack("{s:i,s:s,s:s}", "id", id, "name",
						      classes->items[i].name, "supercategory", "sdgc"));
	}
	return list;
}

static json_t *annotation(const uint16_t *mask, int width, int height, const struct tool_instance *in,
			  long image_id, long annotation_id, uint32_t *counts)
{
	size_t n = runs_of(mask, width, height, in->id, counts);
	long area = 0;
	for (size_t i = 1; i < n; i += 2)
		area += counts[i];
	char *string = rle_string(counts, n);
	if (!string)
		return NULL;
	/* The manifest's box is inclusive pixel indices; COCO's is the
	 * rectangle of pixel edges: x, y of the top-left corner, then size. */
	json_t *a = json_pack("{s:I,s:I,s:i,s:{s:[i,i],s:s},s:I,s:[i,i,i,i],s:i}", "id",
			      (json_int_t)annotation_id, "image_id", (json_int_t)image_id, "category_id",
			      in->class_id, "segmentation", "size", height, width, "counts", string, "area",
			      (json_int_t)area, "bbox", in->bbox[0], in->bbox[1], in->bbox[2] - in->bbox[0] + 1,
			      in->bbox[3] - in->bbox[1] + 1, "iscrowd", 0);
	free(string);
	return a;
}

static bool wanted(const struct options *o, const struct tool_classes *classes,
		   const struct tool_instance *in)
{
	return in->pixels > 0 && in->has_bbox && category_wanted(o, classes, in->class_id);
}

/* One frame: its image entry and the annotations of its instances. */
static bool add_frame(const struct tool_dataset *ds, const json_t *frame, long image_id,
		      const struct options *o, json_t *images, json_t *annotations)
{
	char path[4200];
	int w, h;
	uint16_t *mask;
	long index = tool_frame_index(frame);
	const char *rgb = json_string_value(json_object_get(json_object_get(frame, "files"), "rgb"));
	if (!rgb)
		return tool_error(TOOL_DATAERR, ds->dir, "frame %ld names no \"rgb\" file", index);
	if (!tool_frame_path(ds, frame, "instance", path, sizeof path) || !tool_read_mask(path, &w, &h, &mask))
		return false;
	if (w != tool_frame_width(frame) || h != tool_frame_height(frame)) {
		free(mask);
		return tool_error(TOOL_DATAERR, path, "is %dx%d, the manifest says %dx%d", w, h,
				  tool_frame_width(frame), tool_frame_height(frame));
	}
	json_array_append_new(images, json_pack("{s:I,s:s,s:i,s:i}", "id", (json_int_t)image_id, "file_name",
						rgb, "width", w, "height", h));
	uint32_t *counts = malloc(((size_t)w * (size_t)h + 1) * sizeof *counts);
	bool ok = counts != NULL;
	size_t i;
	const json_t *item;
	json_array_foreach(json_object_get(frame, "instances"), i, item) {
		struct tool_instance in;
		tool_instance_get(item, &in);
		if (!ok || !wanted(o, &ds->classes, &in))
			continue;
		json_t *a = annotation(mask, w, h, &in, image_id, (long)json_array_size(annotations) + 1, counts);
		ok = a && json_array_append_new(annotations, a) == 0;
	}
	free(counts);
	free(mask);
	return ok || tool_error(TOOL_INTERNAL, NULL, "out of memory");
}

static json_t *build(const struct tool_dataset *ds, const struct options *o)
{
	json_t *images = json_array(), *annotations = json_array();
	bool ok = images && annotations;
	for (size_t i = 0; ok && i < ds->count; i++) {
		if (o->split != TOOL_SPLITS && tool_split_of(&o->splitter, ds->indices[i]) != o->split)
			continue;
		json_t *frame = tool_dataset_frame(ds, i);
		ok = frame && add_frame(ds, frame, tool_dataset_image_id(ds, i), o, images, annotations);
		json_decref(frame);
	}
	if (!ok) {
		json_decref(images);
		json_decref(annotations);
		return NULL;
	}
	return json_pack("{s:{s:s,s:s},s:[],s:o,s:o,s:o}", "info", "description",
			 "sdgc synthetic dataset", "version", SDGC_VERSION, "licenses", "images", images,
			 "annotations", annotations, "categories", categories(&ds->classes, o));
}

/* ---- Main ---------------------------------------------------------------------- */

static int parse_options(int argc, char **argv, struct options *o)
{
	static const struct option longs[] = {
		{"output", required_argument, NULL, 'o'},
		{"split", required_argument, NULL, 's'},
		TOOL_SPLIT_OPTIONS,
		{"background", no_argument, NULL, 'b'},
		{"distractors", no_argument, NULL, 'd'},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0}};
	o->split = TOOL_SPLITS;
	tool_splitter_init(&o->splitter);
	int c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:s:bdh", longs, NULL)) != -1) {
		switch (c) {
		case 'o': o->output = optarg; break;
		case 's':
			o->split = tool_split_named(optarg);
			if (o->split == TOOL_SPLITS)
				return tool_usage_error("--split: '%s' is not train, val or test", optarg);
			break;
		case TOOL_OPT_TRAIN: case TOOL_OPT_VAL: case TOOL_OPT_TEST:
			if (!tool_splitter_option(&o->splitter, c - TOOL_OPT_TRAIN, optarg)) return TOOL_USAGE;
			break;
		case 'b': o->background = true; break;
		case 'd': o->distractors = true; break;
		case 'h': return tool_help(usage);
		case CLI_OPT_VERSION: return tool_version();
		default: return tool_bad_option(c, argv);
		}
	}
	if (optind != argc - 1)
		return tool_usage_error("expected one DATASET folder");
	o->dataset = argv[optind];
	return tool_splitter_check(&o->splitter) ? TOOL_OK : TOOL_USAGE;
}

static bool write_json(const json_t *root, const char *output)
{
	char *text = json_dumps(root, JSON_COMPACT);
	if (!text)
		return tool_error(TOOL_INTERNAL, NULL, "out of memory");
	bool ok;
	if (output) {
		ok = tool_write_file(output, text, strlen(text));
	} else {
		ok = fputs(text, stdout) >= 0 && putchar('\n') != EOF && fflush(stdout) == 0;
		if (!ok)
			tool_error(TOOL_IOERR, "standard output", "write failed");
	}
	free(text);
	return ok;
}

int main(int argc, char **argv)
{
	tool_init("sdgc-coco");
	struct options o = {0};
	int status = parse_options(argc, argv, &o);
	struct tool_dataset ds;
	if (!tool_begin(&status, o.dataset, &ds))
		return status;
	json_t *root = build(&ds, &o);
	if (root)
		write_json(root, o.output);
	else if (tool_status == TOOL_OK)
		tool_error(TOOL_INTERNAL, NULL, "out of memory");
	json_decref(root);
	tool_dataset_finish(&ds);
	return tool_status;
}
