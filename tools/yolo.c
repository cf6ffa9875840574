/* sdgc-yolo: a dataset as YOLO labels -- one text file per image, one line
 * per object, `class cx cy w h` normalized to [0, 1] -- and the data.yaml
 * that Ultralytics and the YOLOv5 family read.
 *
 * YOLO finds an image's labels by replacing /images/ with /labels/ in its
 * path, so the output folder gets images/SPLIT/ (symbolic links to the
 * dataset's RGB files by relative paths, no copies, so the two folders
 * move together) beside labels/SPLIT/. Classes are YOLO's
 * contiguous 0..nc-1, the object classes of the table in increasing id
 * order; data.yaml's names map them back.
 *
 * Boxes: the manifest's box holds inclusive pixel indices, so the object
 * covers pixel edges x_min .. x_max + 1; the YOLO box is that rectangle of
 * edges, so converting back gives the manifest's box to rounding.
 *
 * With --segment each line is instead `class x1 y1 x2 y2 ...`: the outline
 * of the object's largest 4-connected piece of its instance mask, traced
 * along pixel edges (holes are not represented: YOLO polygons have none;
 * an object in several pieces keeps its largest, as sdgc-yolo(1) says). */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "toolkit.h"

static const char usage[] =
	"usage: sdgc-yolo [options] -o DIR DATASET\n"
	"Write YOLO labels and data.yaml for the dataset's objects.\n"
	"\n"
	"  -o, --output DIR    the YOLO folder: data.yaml, images/SPLIT, labels/SPLIT\n"
	"  --train F, --val F, --test F   split fractions (default 0.8 0.1 0.1),\n"
	"                      by the frame-index hash of sdgc-split\n"
	"      --segment       segmentation polygons instead of boxes\n"
	"      --version       print the version and exit\n"
	"  -h, --help          print this help and exit\n";

struct options {
	const char *dataset, *output;
	struct tool_splitter splitter;
	bool segment;
};

/* Class id -> YOLO index, or -1 for classes that are not objects. */
struct class_map {
	int yolo_of[65536];
	int count;
};

static void map_classes(const struct tool_classes *classes, struct class_map *map)
{
	for (int id = 0; id < 65536; id++)
		map->yolo_of[id] = -1;
	map->count = 0;
	for (int id = 0; id < 65536; id++) /* increasing id order */
		if (tool_class_name(classes, id) && tool_class_is_object(classes, id))
			map->yolo_of[id] = map->count++;
}

/* ---- Outlines -------------------------------------------------------------- */

/* Keep only the largest 4-connected piece of `inside` (1 = the object),
 * found by flood fill; returns the top-left pixel of that piece. */
static size_t largest_piece(uint8_t *inside, int w, int h, uint32_t *stack)
{
	size_t best_start = SIZE_MAX, best_size = 0, n = (size_t)w * (size_t)h;
	/* Pieces get labels 2, 3, ... cycling after 255; a piece that shares the
	 * largest one's label is not 4-connected to it, so the trace, which
	 * only ever steps between 4-connected pixels, never enters it. */
	uint8_t label = 2;
	for (size_t s = 0; s < n; s++) {
		if (inside[s] != 1)
			continue;
		size_t top = 0, size = 0;
		stack[top++] = (uint32_t)s;
		inside[s] = label;
		while (top) {
			uint32_t p = stack[--top];
			size++;
			int x = (int)(p % (uint32_t)w), y = (int)(p / (uint32_t)w);
			const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
			for (int k = 0; k < 4; k++) {
				if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h)
					continue;
				size_t q = (size_t)ny[k] * (size_t)w + (size_t)nx[k];
				if (inside[q] == 1) {
					inside[q] = label;
					stack[top++] = (uint32_t)q;
				}
			}
		}
		if (size > best_size)
			best_size = size, best_start = s;
		label = label == 255 ? 2 : (uint8_t)(label + 1);
	}
	/* Mark the largest piece 1 and everything else 0. */
	uint8_t keep = best_start == SIZE_MAX ? 0 : inside[best_start];
	for (size_t s = 0; s < n; s++)
		inside[s] = inside[s] == keep && keep;
	return best_start;
}

static bool in_piece(const uint8_t *inside, int w, int h, int x, int y)
{
	return x >= 0 && y >= 0 && x < w && y < h && inside[(size_t)y * (size_t)w + (size_t)x];
}

/* Walk the piece's outline on the grid of pixel corners, keeping the piece
 * on the right, from the top-left corner of its first pixel heading east;
 * write a vertex at every turn. At each corner the two pixels ahead decide:
 * the right one outside -> turn right; both inside -> turn left; else on. */
static void trace_outline(const uint8_t *inside, int w, int h, size_t start, struct tool_text *t)
{
	int x0 = (int)(start % (size_t)w), y0 = (int)(start / (size_t)w);
	int cx = x0, cy = y0, dx = 1, dy = 0;
	do {
		cx += dx, cy += dy;
		int rx = -dy, ry = dx; /* right of the heading, y pointing down */
		bool right = in_piece(inside, w, h, cx + (dx + rx - 1) / 2, cy + (dy + ry - 1) / 2);
		bool left = in_piece(inside, w, h, cx + (dx - rx - 1) / 2, cy + (dy - ry - 1) / 2);
		int ndx = dx, ndy = dy;
		if (!right)
			ndx = rx, ndy = ry;
		else if (left)
			ndx = -rx, ndy = -ry;
		if (ndx != dx || ndy != dy)
			tool_text_printf(t, " %.6f %.6f", (double)cx / w, (double)cy / h);
		dx = ndx, dy = ndy;
	} while (cx != x0 || cy != y0 || dx != 1 || dy != 0);
}

static bool polygon_line(const uint16_t *mask, int w, int h, int id, int yolo_class, struct tool_text *t)
{
	size_t n = (size_t)w * (size_t)h;
	uint8_t *inside = malloc(n);
	uint32_t *stack = malloc(n * sizeof *stack);
	bool ok = inside && stack;
	if (ok) {
		for (size_t i = 0; i < n; i++)
			inside[i] = mask[i] == id;
		size_t start = largest_piece(inside, w, h, stack);
		if (start != SIZE_MAX) {
			tool_text_printf(t, "%d", yolo_class);
			trace_outline(inside, w, h, start, t);
			tool_text_printf(t, "\n");
		}
	}
	free(inside);
	free(stack);
	return ok || tool_error(TOOL_INTERNAL, NULL, "out of memory");
}

/* ---- One frame -------------------------------------------------------------- */

static void box_line(const struct tool_instance *in, int w, int h, int yolo_class, struct tool_text *t)
{
	double x0 = in->bbox[0], y0 = in->bbox[1], x1 = in->bbox[2] + 1.0, y1 = in->bbox[3] + 1.0;
	tool_text_printf(t, "%d %.6f %.6f %.6f %.6f\n", yolo_class, (x0 + x1) / 2.0 / w, (y0 + y1) / 2.0 / h,
		    (x1 - x0) / w, (y1 - y0) / h);
}

static bool frame_labels(const struct tool_dataset *ds, const json_t *frame, const struct class_map *map,
			 bool segment, struct tool_text *t)
{
	int w = tool_frame_width(frame), h = tool_frame_height(frame), mw, mh;
	uint16_t *mask = NULL;
	char path[4200];
	if (segment) {
		if (!tool_frame_path(ds, frame, "instance", path, sizeof path) ||
		    !tool_read_mask(path, &mw, &mh, &mask))
			return false;
		if (mw != w || mh != h) {
			free(mask);
			return tool_error(TOOL_DATAERR, path, "is %dx%d, the manifest says %dx%d", mw, mh, w, h);
		}
	}
	bool ok = true;
	size_t i;
	const json_t *item;
	json_array_foreach(json_object_get(frame, "instances"), i, item) {
		struct tool_instance in;
		tool_instance_get(item, &in);
		int k = in.class_id >= 0 && in.class_id < 65536 ? map->yolo_of[in.class_id] : -1;
		if (k < 0 || in.pixels <= 0 || !in.has_bbox)
			continue;
		if (segment)
			ok = ok && polygon_line(mask, w, h, in.id, k, t);
		else
			box_line(&in, w, h, k, t);
	}
	free(mask);
	return ok && (!t->failed || tool_error(TOOL_INTERNAL, NULL, "out of memory"));
}

/* The path from the folder `from` to `to`, both absolute and resolved:
 * "../" for each of from's components past the ones they share, then the
 * rest of `to`. */
static void relative_path(const char *from, const char *to, char *out, size_t size)
{
	size_t i, common = 0; /* where the shared components end */
	for (i = 0; from[i] && from[i] == to[i]; i++)
		if (from[i] == '/')
			common = i;
	if (!from[i] && (to[i] == '/' || !to[i]))
		common = i;
	size_t n = 0;
	out[0] = '\0';
	for (const char *p = from + common; *p; p++)
		if (p[0] == '/' && p[1] && p[1] != '/' && n + 4 < size)
			n += (size_t)snprintf(out + n, size - n, "../");
	const char *rest = to + common;
	while (*rest == '/')
		rest++;
	snprintf(out + n, size - n, "%s", *rest || n ? rest : ".");
}

/* images/SPLIT/NAME -> the dataset's RGB file, by a relative path, so the
 * YOLO folder and the dataset can be moved or copied together. */
static bool link_image(const char *target, const char *link_path)
{
	char absolute[PATH_MAX], folder[PATH_MAX], here[PATH_MAX], relative[2 * PATH_MAX];
	if (!realpath(target, absolute))
		return tool_error(TOOL_NOINPUT, target, "%s", strerror(errno));
	if ((size_t)snprintf(folder, sizeof folder, "%s", link_path) >= sizeof folder)
		return tool_error(TOOL_IOERR, link_path, "the path is too long");
	char *slash = strrchr(folder, '/');
	if (slash)
		*slash = '\0';
	if (!realpath(slash ? folder : ".", here))
		return tool_error(TOOL_IOERR, folder, "%s", strerror(errno));
	relative_path(here, absolute, relative, sizeof relative);
	unlink(link_path);
	if (symlink(relative, link_path) != 0)
		return tool_error(TOOL_IOERR, link_path, "%s", strerror(errno));
	return true;
}

/* "rgb/00000012.png" -> base "00000012", extension ".png" */
static void split_name(const char *file, char *base, size_t size, const char **extension)
{
	const char *slash = strrchr(file, '/');
	const char *name = slash ? slash + 1 : file;
	const char *dot = strrchr(name, '.');
	*extension = dot ? dot : "";
	snprintf(base, size, "%.*s", (int)(dot ? (size_t)(dot - name) : strlen(name)), name);
}

static bool write_frame(const struct tool_dataset *ds, const json_t *frame, const struct options *o,
			const struct class_map *map)
{
	char rgb_path[4200], base[256], path[4400];
	const char *extension;
	if (!tool_frame_path(ds, frame, "rgb", rgb_path, sizeof rgb_path))
		return false;
	split_name(json_string_value(json_object_get(json_object_get(frame, "files"), "rgb")), base,
		   sizeof base, &extension);
	const char *split = tool_split_names[tool_split_of(&o->splitter, tool_frame_index(frame))];
	struct tool_text t = {0};
	bool ok = frame_labels(ds, frame, map, o->segment, &t);
	snprintf(path, sizeof path, "%s/labels/%s/%s.txt", o->output, split, base);
	ok = ok && tool_write_file(path, t.data ? t.data : "", t.length);
	snprintf(path, sizeof path, "%s/images/%s/%s%s", o->output, split, base, extension);
	ok = ok && link_image(rgb_path, path);
	free(t.data);
	return ok;
}

/* ---- data.yaml ----------------------------------------------------------------- */

/* A class name is any YAML key and a path any bytes; a JSON string is
 * valid YAML and quotes whatever it holds. */
static void yaml_string(struct tool_text *t, const char *s)
{
	json_t *string = json_string(s);
	char *quoted = string ? json_dumps(string, JSON_ENCODE_ANY) : NULL;
	if (quoted)
		tool_text_printf(t, "%s", quoted);
	else
		t->failed = true;
	free(quoted);
	json_decref(string);
}

static bool write_data_yaml(const struct tool_dataset *ds, const struct options *o,
			    const struct class_map *map)
{
	char path[4200];
	struct tool_text t = {0};
	/* No `path:`: without one, Ultralytics takes the splits relative to
	 * data.yaml's own folder, which moves with it, while a relative one it
	 * resolves against its settings' datasets folder. */
	tool_text_printf(&t, "# Written by sdgc-yolo; the splits are relative to this file's folder\n");
	for (int k = 0; k < TOOL_SPLITS; k++)
		tool_text_printf(&t, "%s: images/%s\n", tool_split_names[k], tool_split_names[k]);
	tool_text_printf(&t, "nc: %d\nnames:\n", map->count);
	for (int id = 0; id < 65536; id++) {
		if (map->yolo_of[id] >= 0) {
			tool_text_printf(&t, "  %d: ", map->yolo_of[id]);
			yaml_string(&t, tool_class_name(&ds->classes, id));
			tool_text_printf(&t, "\n");
		}
	}
	snprintf(path, sizeof path, "%s/data.yaml", o->output);
	bool ok = !t.failed ? tool_write_file(path, t.data, t.length)
			    : tool_error(TOOL_INTERNAL, NULL, "out of memory");
	free(t.data);
	return ok;
}

/* ---- Main ------------------------------------------------------------------------ */

static int parse_options(int argc, char **argv, struct options *o)
{
	/* --segment has no letter: -s is --split in sdgc-coco. */
	enum { OPT_SEGMENT = 256 };
	static const struct option longs[] = {
		{"output", required_argument, NULL, 'o'},
		TOOL_SPLIT_OPTIONS,
		{"segment", no_argument, NULL, OPT_SEGMENT},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0}};
	tool_splitter_init(&o->splitter);
	int c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:h", longs, NULL)) != -1) {
		switch (c) {
		case 'o': o->output = optarg; break;
		case TOOL_OPT_TRAIN: case TOOL_OPT_VAL: case TOOL_OPT_TEST:
			if (!tool_splitter_option(&o->splitter, c - TOOL_OPT_TRAIN, optarg)) return TOOL_USAGE;
			break;
		case OPT_SEGMENT: o->segment = true; break;
		case 'h': return tool_help(usage);
		case CLI_OPT_VERSION: return tool_version();
		default: return tool_bad_option(c, argv);
		}
	}
	if (optind != argc - 1)
		return tool_usage_error("expected one DATASET folder");
	if (!o->output)
		return tool_usage_error("-o DIR is required");
	o->dataset = argv[optind];
	return tool_splitter_check(&o->splitter) ? TOOL_OK : TOOL_USAGE;
}

static bool make_folders(const char *output)
{
	for (int k = 0; k < TOOL_SPLITS; k++) {
		char path[4200];
		snprintf(path, sizeof path, "%s/labels/%s", output, tool_split_names[k]);
		if (!tool_make_dirs(path))
			return false;
		snprintf(path, sizeof path, "%s/images/%s", output, tool_split_names[k]);
		if (!tool_make_dirs(path))
			return false;
	}
	return true;
}

int main(int argc, char **argv)
{
	tool_init("sdgc-yolo");
	struct options o = {0};
	int status = parse_options(argc, argv, &o);
	struct tool_dataset ds;
	if (!tool_begin(&status, o.dataset, &ds))
		return status;
	struct class_map *map = malloc(sizeof *map);
	bool ok = map != NULL || tool_error(TOOL_INTERNAL, NULL, "out of memory");
	if (ok)
		map_classes(&ds.classes, map);
	ok = ok && make_folders(o.output);
	for (size_t i = 0; ok && i < ds.count; i++) {
		json_t *frame = tool_dataset_frame(&ds, i);
		ok = frame && write_frame(&ds, frame, &o, map);
		json_decref(frame);
	}
	ok = ok && write_data_yaml(&ds, &o, map);
	if (ok)
		tool_note("%zu %s, %d %s: %s/data.yaml", ds.count, cli_plural((int64_t)ds.count, "frame", "frames"),
			  map->count, cli_plural(map->count, "class", "classes"), o.output);
	free(map);
	tool_dataset_finish(&ds);
	return tool_status;
}
