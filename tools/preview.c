/* sdgc-preview: a contact sheet of a dataset, one PNG to look at.
 *
 * Each row is one frame: its RGB image, the semantic mask in class colours,
 * the instance mask in instance colours and the depth (near is bright,
 * escaped rays black), each scaled (nearest neighbour, so labels stay
 * crisp) to the tile height. A header names the columns and gives the
 * legend: each class's colour and name. The colours are toolkit.c's, the
 * same as sdgc-report's.
 *
 * There is no font library: the text is drawn from a small 5x7 bitmap font
 * below, upper case only, which is enough for class names and numbers. */
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"
#include "toolkit.h"

static const char usage[] =
	"usage: sdgc-preview [options] -o SHEET.png DATASET\n"
	"Draw N frames of DATASET as a contact sheet: RGB, semantic, instance, depth.\n"
	"\n"
	"  -o, --output FILE  the PNG to write\n"
	"  -n, --frames N     frames to show, from the start of the manifest (default 8)\n"
	"  --first K          start at the manifest's frame with index K\n"
	"  --tile H           tile height in pixels (default 128)\n"
	"      --version      print the version and exit\n"
	"  -h, --help         print this help and exit\n";

enum { MARGIN = 8, SCALE = 2, GLYPH_W = 5, GLYPH_H = 7, ADVANCE = (GLYPH_W + 1) * SCALE,
       LINE = (GLYPH_H + 4) * SCALE, LABEL_W = 9 * ADVANCE, COLUMNS = 4 };

/* ---- The font -------------------------------------------------------------- */

struct glyph {
	char c;
	const char *rows[GLYPH_H];
};

static const struct glyph font[] = {
	{'A', {" ### ", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"}},
	{'B', {"#### ", "#   #", "#   #", "#### ", "#   #", "#   #", "#### "}},
	{'C', {" ### ", "#   #", "#    ", "#    ", "#    ", "#   #", " ### "}},
	{'D', {"#### ", "#   #", "#   #", "#   #", "#   #", "#   #", "#### "}},
	{'E', {"#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#####"}},
	{'F', {"#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#    "}},
	{'G', {" ### ", "#   #", "#    ", "# ###", "#   #", "#   #", " ####"}},
	{'H', {"#   #", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"}},
	{'I', {" ### ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
	{'J', {"  ###", "   # ", "   # ", "   # ", "   # ", "#  # ", " ##  "}},
	{'K', {"#   #", "#  # ", "# #  ", "##   ", "# #  ", "#  # ", "#   #"}},
	{'L', {"#    ", "#    ", "#    ", "#    ", "#    ", "#    ", "#####"}},
	{'M', {"#   #", "## ##", "# # #", "# # #", "#   #", "#   #", "#   #"}},
	{'N', {"#   #", "#   #", "##  #", "# # #", "#  ##", "#   #", "#   #"}},
	{'O', {" ### ", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "}},
	{'P', {"#### ", "#   #", "#   #", "#### ", "#    ", "#    ", "#    "}},
	{'Q', {" ### ", "#   #", "#   #", "#   #", "# # #", "#  # ", " ## #"}},
	{'R', {"#### ", "#   #", "#   #", "#### ", "# #  ", "#  # ", "#   #"}},
	{'S', {" ####", "#    ", "#    ", " ### ", "    #", "    #", "#### "}},
	{'T', {"#####", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  "}},
	{'U', {"#   #", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "}},
	{'V', {"#   #", "#   #", "#   #", "#   #", "#   #", " # # ", "  #  "}},
	{'W', {"#   #", "#   #", "#   #", "# # #", "# # #", "# # #", " # # "}},
	{'X', {"#   #", "#   #", " # # ", "  #  ", " # # ", "#   #", "#   #"}},
	{'Y', {"#   #", "#   #", " # # ", "  #  ", "  #  ", "  #  ", "  #  "}},
	{'Z', {"#####", "    #", "   # ", "  #  ", " #   ", "#    ", "#####"}},
	{'0', {" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "}},
	{'1', {"  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
	{'2', {" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"}},
	{'3', {"#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "}},
	{'4', {"   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "}},
	{'5', {"#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "}},
	{'6', {"  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "}},
	{'7', {"#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "}},
	{'8', {" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "}},
	{'9', {" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "}},
	{'_', {"     ", "     ", "     ", "     ", "     ", "     ", "#####"}},
	{'-', {"     ", "     ", "     ", "#####", "     ", "     ", "     "}},
	{'.', {"     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "}},
	{':', {"     ", " ##  ", " ##  ", "     ", " ##  ", " ##  ", "     "}},
	{'#', {" # # ", " # # ", "#####", " # # ", "#####", " # # ", " # # "}},
	{'?', {" ### ", "#   #", "    #", "   # ", "  #  ", "     ", "  #  "}},
};

static const struct glyph *glyph_of(char c)
{
	if (c >= 'a' && c <= 'z')
		c = (char)(c - 'a' + 'A');
	for (size_t i = 0; i < sizeof font / sizeof *font; i++)
		if (font[i].c == c)
			return &font[i];
	return c == ' ' ? NULL : glyph_of('?');
}

/* ---- The canvas ---------------------------------------------------------- */

struct canvas {
	int width, height;
	uint8_t *rgb;
};

static void fill(struct canvas *c, int x0, int y0, int w, int h, const uint8_t colour[3])
{
	for (int y = y0; y < y0 + h; y++)
		for (int x = x0; x < x0 + w; x++)
			if (x >= 0 && y >= 0 && x < c->width && y < c->height)
				memcpy(c->rgb + 3 * ((size_t)y * (size_t)c->width + (size_t)x), colour, 3);
}

/* Draw `text` with its top-left corner at (x, y); returns the x after it. */
static int draw_text(struct canvas *c, int x, int y, const char *text)
{
	static const uint8_t ink[3] = {235, 235, 235};
	for (; *text; text++, x += ADVANCE) {
		const struct glyph *g = glyph_of(*text);
		for (int row = 0; g && row < GLYPH_H; row++)
			for (int col = 0; col < GLYPH_W; col++)
				if (g->rows[row][col] == '#')
					fill(c, x + col * SCALE, y + row * SCALE, SCALE, SCALE, ink);
	}
	return x;
}

/* Nearest-neighbour copy of a w x h RGB image into a tile at (x0, y0). */
static void blit(struct canvas *c, int x0, int y0, int tile_w, int tile_h, const uint8_t *rgb, int w, int h)
{
	for (int y = 0; y < tile_h; y++) {
		int sy = (int)((long)y * h / tile_h);
		for (int x = 0; x < tile_w; x++) {
			int sx = (int)((long)x * w / tile_w);
			memcpy(c->rgb + 3 * ((size_t)(y0 + y) * (size_t)c->width + (size_t)(x0 + x)),
			       rgb + 3 * ((size_t)sy * (size_t)w + (size_t)sx), 3);
		}
	}
}

/* ---- Colourising ----------------------------------------------------------- */

static void colour_semantic(const struct tool_classes *classes, const uint16_t *ids, size_t n, uint8_t *rgb)
{
	uint8_t table[256][3];
	for (int id = 0; id < 256; id++)
		tool_class_colour(classes, id, table[id]);
	for (size_t i = 0; i < n; i++) {
		if (ids[i] < 256)
			memcpy(rgb + 3 * i, table[ids[i]], 3);
		else
			tool_class_colour(classes, ids[i], rgb + 3 * i);
	}
}

static void colour_instances(const uint16_t *ids, size_t n, uint8_t *rgb)
{
	for (size_t i = 0; i < n; i++)
		tool_instance_colour(ids[i], rgb + 3 * i);
}

/* A depth that some surface has: escaped rays are +inf in an EXR and 0 in
 * a PNG of millimetres, and a hit is always in front of the camera. */
static bool has_depth(float d)
{
	return isfinite(d) && d > 0.0f;
}

/* Near bright, far dark, over the frame's own range; no depth black. */
static void colour_depth(const float *depth, size_t n, uint8_t *rgb)
{
	float lo = INFINITY, hi = -INFINITY;
	for (size_t i = 0; i < n; i++)
		if (has_depth(depth[i]))
			lo = fminf(lo, depth[i]), hi = fmaxf(hi, depth[i]);
	float span = hi > lo ? hi - lo : 1.0f;
	for (size_t i = 0; i < n; i++) {
		uint8_t v = 0;
		if (has_depth(depth[i]))
			v = (uint8_t)lrintf(40.0f + 215.0f * (1.0f - (depth[i] - lo) / span));
		rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = v;
	}
}

/* ---- Layout ---------------------------------------------------------------- */

struct layout {
	int tile_w, tile_h, legend_lines, header_h, row_h;
};

/* The legend wraps onto as many lines as the sheet's width needs. */
static int legend_lines(const struct tool_classes *classes, int width)
{
	int lines = 1, x = MARGIN;
	for (size_t i = 0; i < classes->count; i++) {
		int item = LINE + (int)strlen(classes->items[i].name) * ADVANCE + 2 * ADVANCE;
		if (x + item > width - MARGIN && x > MARGIN)
			lines++, x = MARGIN;
		x += item;
	}
	return lines;
}

static void draw_header(struct canvas *c, const struct tool_classes *classes, const struct layout *l)
{
	static const char *const titles[COLUMNS] = {"rgb", "semantic", "instance", "depth"};
	int x = MARGIN, y = MARGIN;
	for (size_t i = 0; i < classes->count; i++) {
		int item = LINE + (int)strlen(classes->items[i].name) * ADVANCE + 2 * ADVANCE;
		if (x + item > c->width - MARGIN && x > MARGIN)
			x = MARGIN, y += LINE;
		uint8_t colour[3];
		tool_class_colour(classes, classes->items[i].id, colour);
		static const uint8_t edge[3] = {150, 150, 150}; /* so black (unlabeled) shows */
		fill(c, x - 1, y - 1, GLYPH_H * SCALE + 2, GLYPH_H * SCALE + 2, edge);
		fill(c, x, y, GLYPH_H * SCALE, GLYPH_H * SCALE, colour);
		draw_text(c, x + LINE, y, classes->items[i].name);
		x += item;
	}
	y = MARGIN + l->legend_lines * LINE + MARGIN;
	for (int k = 0; k < COLUMNS; k++)
		draw_text(c, MARGIN + LABEL_W + k * (l->tile_w + MARGIN), y, titles[k]);
}

/* ---- One row ------------------------------------------------------------------ */

static bool draw_row(struct canvas *c, const struct tool_dataset *ds, const json_t *frame,
		     const struct layout *l, int y)
{
	char path[4200], label[32], view[10];
	int w, h, mw, mh;
	uint8_t *rgb = NULL, *colours = NULL;
	uint16_t *ids = NULL;
	float *depth = NULL;
	snprintf(label, sizeof label, "#%ld", tool_frame_index(frame));
	draw_text(c, MARGIN, y, label);
	if (tool_frame_view(frame)) { /* under the number, as much as the label column holds */
		snprintf(view, sizeof view, "%s", tool_frame_view(frame));
		draw_text(c, MARGIN, y + LINE, view);
	}
	int x = MARGIN + LABEL_W;
	bool ok = tool_frame_path(ds, frame, "rgb", path, sizeof path) && tool_read_rgb(path, &w, &h, &rgb);
	if (ok)
		blit(c, x, y, l->tile_w, l->tile_h, rgb, w, h);
	size_t n = ok ? (size_t)w * (size_t)h : 0;
	ok = ok && (colours = malloc(3 * n)) != NULL;
	const char *kinds[2] = {"semantic", "instance"};
	for (int k = 0; ok && k < 2; k++) {
		ok = tool_frame_path(ds, frame, kinds[k], path, sizeof path) && tool_read_mask(path, &mw, &mh, &ids);
		if (ok && (mw != w || mh != h))
			ok = tool_error(TOOL_DATAERR, path, "is %dx%d, its RGB image %dx%d", mw, mh, w, h);
		if (ok && k == 0)
			colour_semantic(&ds->classes, ids, n, colours);
		else if (ok)
			colour_instances(ids, n, colours);
		if (ok)
			blit(c, x + (k + 1) * (l->tile_w + MARGIN), y, l->tile_w, l->tile_h, colours, w, h);
		free(ids);
		ids = NULL;
	}
	ok = ok && tool_frame_path(ds, frame, "depth", path, sizeof path) && tool_read_depth(path, &mw, &mh, &depth);
	if (ok && (mw != w || mh != h))
		ok = tool_error(TOOL_DATAERR, path, "is %dx%d, its RGB image %dx%d", mw, mh, w, h);
	if (ok) {
		colour_depth(depth, n, colours);
		blit(c, x + 3 * (l->tile_w + MARGIN), y, l->tile_w, l->tile_h, colours, w, h);
	}
	free(rgb);
	free(colours);
	free(depth);
	return ok;
}

/* ---- Main ------------------------------------------------------------------------ */

struct options {
	const char *dataset, *output;
	long frames, first, tile;
};

static bool parse_long(const char *option, const char *value, long min, long *out)
{
	char *end;
	*out = strtol(value, &end, 10);
	if (end == value || *end || *out < min || *out > 100000) {
		tool_usage_error("%s: '%s' is not a whole number from %ld", option, value, min);
		return false;
	}
	return true;
}

static int parse_options(int argc, char **argv, struct options *o)
{
	enum { OPT_FIRST = 256, OPT_TILE };
	static const struct option longs[] = {
		{"output", required_argument, NULL, 'o'},
		{"frames", required_argument, NULL, 'n'},
		{"first", required_argument, NULL, OPT_FIRST},
		{"tile", required_argument, NULL, OPT_TILE},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0}};
	*o = (struct options){.frames = 8, .first = -1, .tile = 128};
	int c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:n:h", longs, NULL)) != -1) {
		switch (c) {
		case 'o': o->output = optarg; break;
		case 'n': if (!parse_long("--frames", optarg, 1, &o->frames)) return TOOL_USAGE; break;
		case OPT_FIRST: if (!parse_long("--first", optarg, 0, &o->first)) return TOOL_USAGE; break;
		case OPT_TILE: if (!parse_long("--tile", optarg, 8, &o->tile)) return TOOL_USAGE; break;
		case 'h': return tool_help(usage);
		case CLI_OPT_VERSION: return tool_version();
		default: return tool_bad_option(c, argv);
		}
	}
	if (optind != argc - 1)
		return tool_usage_error("expected one DATASET folder");
	if (!o->output)
		return tool_usage_error("-o SHEET.png is required");
	o->dataset = argv[optind];
	return TOOL_OK;
}

/* The manifest positions of the frames to show. */
static bool choose_frames(const struct tool_dataset *ds, const struct options *o, size_t *start, size_t *count)
{
	*start = 0;
	if (o->first >= 0) {
		while (*start < ds->count && ds->indices[*start] != o->first)
			(*start)++;
		if (*start == ds->count)
			return tool_error(TOOL_DATAERR, ds->dir, "the manifest has no frame %ld", o->first);
	}
	if (*start >= ds->count)
		return tool_error(TOOL_DATAERR, ds->dir, "the manifest has no frames");
	*count = ds->count - *start < (size_t)o->frames ? ds->count - *start : (size_t)o->frames;
	return true;
}

/* Encoded in memory, then written under a temporary name and renamed. */
static bool write_png(const char *path, const struct canvas *c)
{
	char err[512];
	const void *data;
	size_t size;
	struct image_encoder *encoder = image_encoder_create();
	bool ok = encoder && image_encode(encoder, IMAGE_PNG, c->width, c->height, 3, IMAGE_U8, c->rgb,
					  &data, &size, err, sizeof err);
	if (!ok)
		tool_error(TOOL_INTERNAL, path, "%s", encoder ? err : "out of memory");
	ok = ok && tool_write_file(path, data, size);
	image_encoder_destroy(encoder);
	return ok;
}

static bool draw_sheet(const struct tool_dataset *ds, const struct options *o)
{
	size_t start = 0, count = 0;
	if (!choose_frames(ds, o, &start, &count))
		return false;
	json_t *first = tool_dataset_frame(ds, start);
	if (!first)
		return false;
	struct layout l = {.tile_h = (int)o->tile};
	l.tile_w = (int)((long)tool_frame_width(first) * o->tile / tool_frame_height(first));
	json_decref(first);
	struct canvas c = {.width = MARGIN + LABEL_W + COLUMNS * (l.tile_w + MARGIN)};
	l.legend_lines = legend_lines(&ds->classes, c.width);
	l.header_h = MARGIN + l.legend_lines * LINE + MARGIN + LINE;
	l.row_h = l.tile_h + MARGIN;
	c.height = l.header_h + (int)count * l.row_h + MARGIN;
	c.rgb = calloc((size_t)c.width * (size_t)c.height, 3);
	if (!c.rgb)
		return tool_error(TOOL_INTERNAL, NULL, "out of memory");
	static const uint8_t paper[3] = {24, 24, 28};
	fill(&c, 0, 0, c.width, c.height, paper);
	draw_header(&c, &ds->classes, &l);
	bool ok = true;
	for (size_t i = 0; ok && i < count; i++) {
		json_t *frame = tool_dataset_frame(ds, start + i);
		ok = frame && draw_row(&c, ds, frame, &l, l.header_h + (int)i * l.row_h);
		json_decref(frame);
	}
	ok = ok && write_png(o->output, &c);
	if (ok)
		tool_note("%s: %zu %s, %dx%d", o->output, count, cli_plural((int64_t)count, "frame", "frames"),
			  c.width, c.height);
	free(c.rgb);
	return ok;
}

int main(int argc, char **argv)
{
	tool_init("sdgc-preview");
	struct options o;
	int status = parse_options(argc, argv, &o);
	struct tool_dataset ds;
	if (!tool_begin(&status, o.dataset, &ds))
		return status;
	draw_sheet(&ds, &o);
	tool_dataset_finish(&ds);
	return tool_status;
}
