/* sdgc-report: one self-contained HTML page that answers "did my
 * randomisation do what I meant?" at a glance.
 *
 * Everything is read from the manifest, never guessed from the images:
 * each class's share of all pixels (from the instances' pixel counts; what
 * no instance covers is unlabeled), how many objects each frame shows, where
 * the cameras stood and looked (seen from above, +x right, +z down), the
 * lights' power and colour temperature, and how many scatter placements
 * found no free spot, and what domain randomization drew: each material,
 * texture and sky by how often it was drawn, the materials' roughness and
 * metallic, the sky's radiance, the camera's field of view and how many
 * draws the visibility rules took. A few sample frames (RGB beside the
 * semantic mask in the class colours) are embedded as base64 PNG.
 *
 * The page has no scripts and loads nothing: charts are inline SVG drawn
 * here, so it opens the same from a laptop, a CI artefact or an e-mail. */
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image_io.h"
#include "toolkit.h"

static const char usage[] =
	"usage: sdgc-report [options] -o REPORT.html DATASET\n"
	"Summarise DATASET as one self-contained HTML page with charts.\n"
	"\n"
	"  -o, --output FILE  the HTML file to write\n"
	"  --samples N        sample frames to embed (default 4, 0 for none)\n"
	"      --version      print the version and exit\n"
	"  -h, --help         print this help and exit\n";

enum { CHART_W = 560, BAR_H = 22, HIST_H = 200, PAD = 40, MAX_BINS = 24, TALLY_BARS = 16 };

/* ---- What the manifest says, gathered in one pass ------------------------ */

struct values {
	double *v;
	size_t count, capacity;
};

static bool push(struct values *s, double x)
{
	if (s->count == s->capacity) {
		size_t capacity = s->capacity ? 2 * s->capacity : 256;
		double *grown = realloc(s->v, capacity * sizeof *grown);
		if (!grown)
			return false;
		s->v = grown;
		s->capacity = capacity;
	}
	s->v[s->count++] = x;
	return true;
}

/* How often each name was drawn (a material, an image). A scene draws
 * from few names -- a folder's images at most -- so a list searched in
 * order is enough. */
struct tally {
	struct tally_entry {
		char *name;
		size_t count;
	} *items;
	size_t count, capacity;
};

static bool tally_add(struct tally *t, const char *name)
{
	for (size_t i = 0; i < t->count; i++)
		if (strcmp(t->items[i].name, name) == 0)
			return ++t->items[i].count, true;
	if (t->count == t->capacity) {
		size_t capacity = t->capacity ? 2 * t->capacity : 16;
		struct tally_entry *grown = realloc(t->items, capacity * sizeof *grown);
		if (!grown)
			return false;
		t->items = grown;
		t->capacity = capacity;
	}
	char *copy = strdup(name);
	if (!copy)
		return false;
	t->items[t->count++] = (struct tally_entry){copy, 1};
	return true;
}

static void tally_free(struct tally *t)
{
	for (size_t i = 0; i < t->count; i++)
		free(t->items[i].name);
	free(t->items);
}

struct stats {
	uint64_t *class_pixels; /* [65536], by class id */
	uint64_t total_pixels;
	struct values objects, power, temperature, dropped;
	struct values cam_x, cam_z, look_x, look_z, light_x, light_z;
	struct values roughness, metallic, dome_radiance, fov_y, draws;
	struct tally materials, images, skies;
	long dropped_total, unmet;
	int width, height; /* of the first frame */
};

static bool vec3(const json_t *a, double out[3])
{
	for (size_t i = 0; i < 3; i++) {
		const json_t *x = json_array_get(a, i);
		if (!json_is_number(x))
			return false;
		out[i] = json_number_value(x);
	}
	return true;
}

static bool gather_lights(struct stats *s, const json_t *frame)
{
	bool ok = true;
	size_t i;
	const json_t *light;
	json_array_foreach(json_object_get(frame, "lights"), i, light) {
		const json_t *power = json_object_get(light, "power");
		const json_t *kelvin = json_object_get(light, "temperature");
		double p[3];
		if (json_is_number(power))
			ok = ok && push(&s->power, json_number_value(power));
		if (json_is_number(kelvin))
			ok = ok && push(&s->temperature, json_number_value(kelvin));
		if (vec3(json_object_get(light, "position"), p))
			ok = ok && push(&s->light_x, p[0]) && push(&s->light_z, p[2]);
		const char *type = json_string_value(json_object_get(light, "type"));
		if (!type || strcmp(type, "dome") != 0)
			continue;
		const json_t *radiance = json_object_get(light, "radiance");
		const char *image = json_string_value(json_object_get(light, "image"));
		if (json_is_number(radiance))
			ok = ok && push(&s->dome_radiance, json_number_value(radiance));
		ok = ok && tally_add(&s->skies, image ? image : "(no image)");
	}
	return ok;
}

/* What an instance's material drew: its name (a library's member's), its
 * roughness and metallic, and the images it looks up. */
static bool gather_material(struct stats *s, const json_t *material)
{
	static const char *const images[] = {"texture", "normal_map", "metallic_roughness"};
	const char *name = json_string_value(json_object_get(material, "name"));
	const json_t *roughness = json_object_get(material, "roughness");
	const json_t *metallic = json_object_get(material, "metallic");
	bool ok = !name || tally_add(&s->materials, name);
	if (json_is_number(roughness))
		ok = ok && push(&s->roughness, json_number_value(roughness));
	if (json_is_number(metallic))
		ok = ok && push(&s->metallic, json_number_value(metallic));
	for (size_t i = 0; i < sizeof images / sizeof *images; i++) {
		const char *image = json_string_value(json_object_get(material, images[i]));
		if (image)
			ok = ok && tally_add(&s->images, image);
	}
	return ok;
}

/* The camera's field of view and how many draws the visibility rules took
 * (draw is the kept draw's number, from 0). */
static bool gather_view(struct stats *s, const json_t *frame)
{
	const json_t *fov_y = json_object_get(json_object_get(frame, "camera"), "fov_y");
	const json_t *visibility = json_object_get(frame, "visibility");
	const json_t *draw = json_object_get(visibility, "draw");
	bool ok = !json_is_number(fov_y) || push(&s->fov_y, json_number_value(fov_y));
	if (json_is_integer(draw))
		ok = ok && push(&s->draws, (double)json_integer_value(draw) + 1);
	if (json_is_false(json_object_get(visibility, "met")))
		s->unmet++;
	return ok;
}

static bool gather_frame(struct stats *s, const struct tool_classes *classes, const json_t *frame)
{
	uint64_t covered = 0, objects = 0;
	bool ok = true;
	size_t i;
	const json_t *item;
	json_array_foreach(json_object_get(frame, "instances"), i, item) {
		struct tool_instance in;
		tool_instance_get(item, &in);
		ok = ok && gather_material(s, json_object_get(item, "material"));
		if (in.pixels <= 0 || in.class_id < 0 || in.class_id > 65535)
			continue;
		s->class_pixels[in.class_id] += (uint64_t)in.pixels;
		covered += (uint64_t)in.pixels;
		objects += tool_class_is_object(classes, in.class_id);
	}
	uint64_t all = (uint64_t)tool_frame_width(frame) * (uint64_t)tool_frame_height(frame);
	if (classes->unlabeled >= 0 && all > covered)
		s->class_pixels[classes->unlabeled] += all - covered;
	s->total_pixels += all;
	const json_t *camera = json_object_get(frame, "camera");
	double position[3], look_at[3];
	ok = ok && push(&s->objects, (double)objects);
	if (vec3(json_object_get(camera, "position"), position) && vec3(json_object_get(camera, "look_at"), look_at))
		ok = ok && push(&s->cam_x, position[0]) && push(&s->cam_z, position[2]) &&
		     push(&s->look_x, look_at[0]) && push(&s->look_z, look_at[2]);
	const json_t *dropped = json_object_get(frame, "dropped_placements");
	if (json_is_integer(dropped)) {
		s->dropped_total += (long)json_integer_value(dropped);
		ok = ok && push(&s->dropped, (double)json_integer_value(dropped));
	}
	return ok && gather_lights(s, frame) && gather_view(s, frame);
}

static void stats_finish(struct stats *s)
{
	free(s->class_pixels);
	struct values *all[] = {&s->objects,  &s->power,     &s->temperature,   &s->dropped, &s->cam_x,
				&s->cam_z,    &s->look_x,    &s->look_z,        &s->light_x, &s->light_z,
				&s->roughness, &s->metallic, &s->dome_radiance, &s->fov_y,   &s->draws};
	for (size_t i = 0; i < sizeof all / sizeof *all; i++)
		free(all[i]->v);
	tally_free(&s->materials);
	tally_free(&s->images);
	tally_free(&s->skies);
}

static bool gather(struct stats *s, const struct tool_dataset *ds)
{
	*s = (struct stats){.class_pixels = calloc(65536, sizeof(uint64_t))};
	bool ok = s->class_pixels != NULL;
	for (size_t i = 0; ok && i < ds->count; i++) {
		json_t *frame = tool_dataset_frame(ds, i);
		ok = frame && gather_frame(s, &ds->classes, frame);
		if (i == 0 && frame)
			s->width = tool_frame_width(frame), s->height = tool_frame_height(frame);
		json_decref(frame);
	}
	return ok || tool_error(TOOL_INTERNAL, NULL, "out of memory");
}

/* ---- Charts ------------------------------------------------------------------ */

static void svg_open(struct tool_text *t, int w, int h, const char *label)
{
	tool_text_printf(t, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
			    "viewBox=\"0 0 %d %d\" role=\"img\" aria-label=\"", w, h, w, h);
	tool_text_escaped(t, label);
	tool_text_printf(t, "\">\n");
}

/* One horizontal bar per class: its share of all pixels. */
static void class_share_chart(struct tool_text *t, const struct tool_dataset *ds, const struct stats *s)
{
	int h = (int)ds->classes.count * BAR_H + 10, left = 130, room = CHART_W - left - 70;
	svg_open(t, CHART_W, h, "class pixel share");
	for (size_t i = 0; i < ds->classes.count; i++) {
		const struct tool_class *c = &ds->classes.items[i];
		double share = s->total_pixels ? (double)s->class_pixels[c->id] / (double)s->total_pixels : 0.0;
		uint8_t rgb[3];
		tool_class_colour(&ds->classes, c->id, rgb);
		int y = 5 + (int)i * BAR_H;
		tool_text_printf(t, "<text x=\"%d\" y=\"%d\" text-anchor=\"end\">", left - 6, y + 15);
		tool_text_escaped(t, c->name);
		tool_text_printf(t, "</text><rect x=\"%d\" y=\"%d\" width=\"%.1f\" height=\"%d\" "
				    "fill=\"#%02x%02x%02x\" stroke=\"#888\"/>"
				    "<text x=\"%.1f\" y=\"%d\">%.2f%%</text>\n",
				 left, y + 2, room * share, BAR_H - 4, rgb[0], rgb[1], rgb[2],
				 left + room * share + 6, y + 15, 100.0 * share);
	}
	tool_text_printf(t, "</svg>\n");
}

static int by_count(const void *a, const void *b)
{
	const struct tally_entry *x = a, *y = b;
	if (x->count != y->count)
		return x->count < y->count ? 1 : -1;
	return strcmp(x->name, y->name);
}

/* One horizontal bar per name, the most drawn first, with its count; past
 * TALLY_BARS names, one line says how many more there were. */
static void tally_chart(struct tool_text *t, const char *title, struct tally *tally, const char *counted)
{
	size_t shown = tally->count < TALLY_BARS ? tally->count : TALLY_BARS, top = 1, rest = 0;
	if (tally->count) /* an empty tally has no array to sort */
		qsort(tally->items, tally->count, sizeof *tally->items, by_count);
	int h = (int)(shown + 1) * BAR_H + 10, left = 200, room = CHART_W - left - 70;
	svg_open(t, CHART_W, h, title);
	if (tally->count == 0)
		tool_text_printf(t, "<text x=\"%d\" y=\"%d\">none drawn</text>\n", PAD, 20);
	for (size_t i = 0; i < tally->count; i++)
		top = tally->items[i].count > top ? tally->items[i].count : top;
	for (size_t i = 0; i < shown; i++) {
		const struct tally_entry *e = &tally->items[i];
		int y = 5 + (int)i * BAR_H;
		double w = room * (double)e->count / (double)top;
		tool_text_printf(t, "<text x=\"%d\" y=\"%d\" text-anchor=\"end\">", left - 6, y + 15);
		tool_text_escaped(t, e->name);
		tool_text_printf(t, "</text><rect x=\"%d\" y=\"%d\" width=\"%.1f\" height=\"%d\" fill=\"#4a90d9\"/>"
				    "<text x=\"%.1f\" y=\"%d\">%zu</text>\n",
				 left, y + 2, w, BAR_H - 4, left + w + 6, y + 15, e->count);
	}
	for (size_t i = shown; i < tally->count; i++)
		rest += tally->items[i].count;
	if (tally->count > shown)
		tool_text_printf(t, "<text x=\"%d\" y=\"%d\">and %zu more names, %zu %s</text>\n", PAD,
				 5 + (int)shown * BAR_H + 15, tally->count - shown, rest, counted);
	tool_text_printf(t, "</svg>\n");
}

static void range_of(const struct values *v, double *lo, double *hi)
{
	*lo = INFINITY, *hi = -INFINITY;
	for (size_t i = 0; i < v->count; i++)
		*lo = fmin(*lo, v->v[i]), *hi = fmax(*hi, v->v[i]);
}

/* A histogram; integer-valued data gets one bin per value when that fits. */
/* `counted` names what the bars count ("frames", "lights"). */
static void histogram(struct tool_text *t, const char *title, const struct values *v, bool integers,
		      const char *counted)
{
	svg_open(t, CHART_W, HIST_H + 2 * PAD, title);
	if (v->count == 0) {
		tool_text_printf(t, "<text x=\"%d\" y=\"%d\">no data</text></svg>\n", PAD, PAD + 20);
		return;
	}
	double lo, hi;
	range_of(v, &lo, &hi);
	int bins = integers && hi - lo + 1 <= MAX_BINS ? (int)(hi - lo) + 1 : MAX_BINS;
	if (!integers && hi == lo)
		bins = 1;
	double width = integers && bins == (int)(hi - lo) + 1 ? 1.0 : (hi - lo) / bins;
	if (width <= 0)
		width = 1.0;
	size_t counts[MAX_BINS] = {0}, top = 1;
	for (size_t i = 0; i < v->count; i++) {
		int b = (int)((v->v[i] - lo) / width);
		b = b < 0 ? 0 : b >= bins ? bins - 1 : b;
		counts[b]++;
	}
	for (int b = 0; b < bins; b++)
		top = counts[b] > top ? counts[b] : top;
	double bar_w = (double)(CHART_W - 2 * PAD) / bins;
	for (int b = 0; b < bins; b++) {
		double bh = (double)HIST_H * (double)counts[b] / (double)top;
		tool_text_printf(t, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#4a90d9\">"
				    "<title>%zu</title></rect>\n",
				 PAD + b * bar_w + 1, PAD + HIST_H - bh, bar_w - 2, bh, counts[b]);
	}
	tool_text_printf(t, "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"#444\"/>\n", PAD,
			 PAD + HIST_H, CHART_W - PAD, PAD + HIST_H);
	tool_text_printf(t, "<text x=\"%d\" y=\"%d\">%g</text><text x=\"%d\" y=\"%d\" text-anchor=\"end\">%g</text>\n",
			 PAD, PAD + HIST_H + 18, lo, CHART_W - PAD, PAD + HIST_H + 18, integers ? hi : lo + width * bins);
	tool_text_printf(t, "<text x=\"%d\" y=\"%d\">tallest bar: %zu %s</text></svg>\n", PAD, PAD - 12, top,
			 counted);
}

/* Camera positions from above, each with a stroke towards where it looks;
 * positioned lights as small squares. */
static void camera_chart(struct tool_text *t, const struct stats *s)
{
	int size = CHART_W - 2 * PAD;
	svg_open(t, CHART_W, CHART_W, "camera positions seen from above");
	double x0, x1, z0, z1, a, b;
	range_of(&s->cam_x, &x0, &x1), range_of(&s->look_x, &a, &b), x0 = fmin(x0, a), x1 = fmax(x1, b);
	range_of(&s->cam_z, &z0, &z1), range_of(&s->look_z, &a, &b), z0 = fmin(z0, a), z1 = fmax(z1, b);
	double span = fmax(fmax(x1 - x0, z1 - z0), 1e-6), cx = (x0 + x1) / 2, cz = (z0 + z1) / 2;
	/* One scale for both axes, so angles and distances are true. */
#define SX(x) (PAD + ((x) - cx + span / 2) / span * size)
#define SZ(z) (PAD + ((z) - cz + span / 2) / span * size)
	tool_text_printf(t, "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#ccc\"/>\n",
			 PAD, PAD, size, size);
	for (size_t i = 0; i < s->cam_x.count; i++) {
		double dx = s->look_x.v[i] - s->cam_x.v[i], dz = s->look_z.v[i] - s->cam_z.v[i];
		double length = hypot(dx, dz), stroke = span * 0.06;
		double ex = length > 0 ? s->cam_x.v[i] + dx / length * stroke : s->cam_x.v[i];
		double ez = length > 0 ? s->cam_z.v[i] + dz / length * stroke : s->cam_z.v[i];
		tool_text_printf(t, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#d9534f\"/>"
				    "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2.5\" fill=\"#333\"/>\n",
				 SX(s->cam_x.v[i]), SZ(s->cam_z.v[i]), SX(ex), SZ(ez), SX(s->cam_x.v[i]),
				 SZ(s->cam_z.v[i]));
	}
	for (size_t i = 0; i < s->light_x.count; i++)
		tool_text_printf(t, "<rect x=\"%.1f\" y=\"%.1f\" width=\"5\" height=\"5\" fill=\"#f0ad4e\"/>\n",
				 SX(s->light_x.v[i]) - 2.5, SZ(s->light_z.v[i]) - 2.5);
	tool_text_printf(t, "<text x=\"%d\" y=\"%d\">x %.2f .. %.2f m, z %.2f .. %.2f m (+x right, +z down)</text></svg>\n",
			 PAD, PAD - 12, cx - span / 2, cx + span / 2, cz - span / 2, cz + span / 2);
#undef SX
#undef SZ
}

/* ---- Sample frames ------------------------------------------------------------- */

static void base64(struct tool_text *t, const uint8_t *data, size_t n)
{
	static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
	for (size_t i = 0; i < n; i += 3) {
		uint32_t v = (uint32_t)data[i] << 16;
		if (i + 1 < n) v |= (uint32_t)data[i + 1] << 8;
		if (i + 2 < n) v |= data[i + 2];
		tool_text_printf(t, "%c%c%c%c", digits[v >> 18], digits[(v >> 12) & 63],
				 i + 1 < n ? digits[(v >> 6) & 63] : '=', i + 2 < n ? digits[v & 63] : '=');
	}
}

static bool embed_png(struct tool_text *t, struct image_encoder *encoder, const uint8_t *rgb, int w, int h,
		      const char *alt)
{
	char err[512];
	const void *data;
	size_t size;
	if (!image_encode(encoder, IMAGE_PNG, w, h, 3, IMAGE_U8, rgb, &data, &size, err, sizeof err))
		return tool_error(TOOL_INTERNAL, NULL, "encoding a sample: %s", err);
	tool_text_printf(t, "<img alt=\"%s\" width=\"%d\" height=\"%d\" src=\"data:image/png;base64,", alt, w, h);
	base64(t, data, size);
	tool_text_printf(t, "\">");
	return true;
}

static bool sample_frame(struct tool_text *t, struct image_encoder *encoder, const struct tool_dataset *ds,
			 const json_t *frame)
{
	char path[4200];
	int w, h, mw, mh;
	uint8_t *rgb = NULL, *colours = NULL;
	uint16_t *ids = NULL;
	bool ok = tool_frame_path(ds, frame, "rgb", path, sizeof path) && tool_read_rgb(path, &w, &h, &rgb) &&
		  tool_frame_path(ds, frame, "semantic", path, sizeof path) && tool_read_mask(path, &mw, &mh, &ids);
	if (ok && (mw != w || mh != h))
		ok = tool_error(TOOL_DATAERR, path, "is %dx%d, its RGB image %dx%d", mw, mh, w, h);
	size_t n = ok ? (size_t)w * (size_t)h : 0;
	ok = ok && ((colours = malloc(3 * n)) || tool_error(TOOL_INTERNAL, NULL, "out of memory"));
	for (size_t i = 0; ok && i < n; i++)
		tool_class_colour(&ds->classes, ids[i], colours + 3 * i);
	if (ok) {
		tool_text_printf(t, "<figure>");
		ok = embed_png(t, encoder, rgb, w, h, "rgb") && embed_png(t, encoder, colours, w, h, "semantic");
		tool_text_printf(t, "<figcaption>frame %ld", tool_frame_index(frame));
		if (tool_frame_view(frame)) {
			tool_text_printf(t, ", ");
			tool_text_escaped(t, tool_frame_view(frame));
		}
		tool_text_printf(t, "</figcaption></figure>\n");
	}
	free(rgb);
	free(ids);
	free(colours);
	return ok;
}

static bool samples(struct tool_text *t, const struct tool_dataset *ds, long count)
{
	struct image_encoder *encoder = image_encoder_create();
	if (!encoder)
		return tool_error(TOOL_INTERNAL, NULL, "out of memory");
	bool ok = true;
	for (size_t i = 0; ok && i < ds->count && (long)i < count; i++) {
		json_t *frame = tool_dataset_frame(ds, i);
		ok = frame && sample_frame(t, encoder, ds, frame);
		json_decref(frame);
	}
	image_encoder_destroy(encoder);
	return ok;
}

/* ---- The page ------------------------------------------------------------------ */

static const char style[] =
	"body{font-family:sans-serif;margin:2em;color:#222;max-width:1200px}"
	"section{display:inline-block;vertical-align:top;margin:0 2em 2em 0}"
	"svg{background:#fafafa;border:1px solid #ddd;font-size:12px}"
	"figure{display:inline-block;margin:0 1em 1em 0}img{image-rendering:pixelated;width:256px;height:auto;"
	"margin-right:4px}table{border-collapse:collapse}td,th{padding:2px 8px;text-align:left}";

static void summary(struct tool_text *t, const struct tool_dataset *ds, const struct stats *s)
{
	tool_text_printf(t, "<h1>sdgc dataset: ");
	tool_text_escaped(t, ds->dir);
	tool_text_printf(t, "</h1>\n<table><tr><th>frames</th><td>%zu</td></tr>", ds->count);
	if (ds->count)
		tool_text_printf(t, "<tr><th>resolution</th><td>%d x %d</td></tr>", s->width, s->height);
	tool_text_printf(t, "<tr><th>classes</th><td>%zu</td></tr><tr><th>dropped placements</th>"
			    "<td>%ld in all</td></tr><tr><th>frames that missed the visibility rules</th>"
			    "<td>%ld</td></tr></table>\n", ds->classes.count, s->dropped_total, s->unmet);
}

static void section(struct tool_text *t, const char *title)
{
	tool_text_printf(t, "</section>\n<section><h2>%s</h2>\n", title);
}

static bool page(struct tool_text *t, const struct tool_dataset *ds, struct stats *s, long sample_count)
{
	tool_text_printf(t, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
			    "<title>sdgc report</title><style>%s</style></head><body>\n", style);
	summary(t, ds, s);
	tool_text_printf(t, "<section><h2>Class pixel share</h2>\n");
	class_share_chart(t, ds, s);
	section(t, "Objects per frame");
	histogram(t, "objects per frame", &s->objects, true, "frames");
	section(t, "Cameras from above");
	camera_chart(t, s);
	/* The charts after the cameras, in the page's order: each a
	 * histogram of values or a tally of names. */
	const struct {
		const char *title, *label, *counted;
		const struct values *values;
		struct tally *tally;
		bool integers;
	} charts[] = {
		{"Light power (W)", "light power", "lights", &s->power, NULL, false},
		{"Light temperature (K)", "light temperature", "lights", &s->temperature, NULL, false},
		{"Dropped placements per frame", "dropped placements per frame", "frames", &s->dropped, NULL, true},
		{"Materials drawn", "materials drawn", "instances", NULL, &s->materials, false},
		{"Roughness", "roughness", "instances", &s->roughness, NULL, false},
		{"Metallic", "metallic", "instances", &s->metallic, NULL, false},
		{"Textures and maps drawn", "textures and maps drawn", "instances", NULL, &s->images, false},
		{"Skies drawn", "skies drawn", "frames", NULL, &s->skies, false},
		{"Sky radiance", "sky radiance", "frames", &s->dome_radiance, NULL, false},
		{"Camera vertical field of view (degrees)", "camera field of view", "views", &s->fov_y, NULL, false},
		{"Draws per frame to meet the visibility rules", "draws per frame", "frames", &s->draws, NULL, true},
	};
	for (size_t i = 0; i < sizeof charts / sizeof *charts; i++) {
		section(t, charts[i].title);
		if (charts[i].tally)
			tally_chart(t, charts[i].label, charts[i].tally, charts[i].counted);
		else
			histogram(t, charts[i].label, charts[i].values, charts[i].integers, charts[i].counted);
	}
	tool_text_printf(t, "</section>\n<h2>Sample frames</h2>\n<div>\n");
	bool ok = samples(t, ds, sample_count);
	tool_text_printf(t, "</div>\n</body></html>\n");
	return ok;
}

/* ---- Main ------------------------------------------------------------------------ */

struct options {
	const char *dataset, *output;
	long samples;
};

static int parse_options(int argc, char **argv, struct options *o)
{
	enum { OPT_SAMPLES = 256 };
	static const struct option longs[] = {
		{"output", required_argument, NULL, 'o'},
		{"samples", required_argument, NULL, OPT_SAMPLES},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0}};
	*o = (struct options){.samples = 4};
	int c;
	char *end;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:h", longs, NULL)) != -1) {
		switch (c) {
		case 'o': o->output = optarg; break;
		case OPT_SAMPLES:
			o->samples = strtol(optarg, &end, 10);
			if (end == optarg || *end || o->samples < 0 || o->samples > 1000)
				return tool_usage_error("--samples: '%s' is not a number in 0..1000", optarg);
			break;
		case 'h': return tool_help(usage);
		case CLI_OPT_VERSION: return tool_version();
		default: return tool_bad_option(c, argv);
		}
	}
	if (optind != argc - 1)
		return tool_usage_error("expected one DATASET folder");
	if (!o->output)
		return tool_usage_error("-o REPORT.html is required");
	o->dataset = argv[optind];
	return TOOL_OK;
}

int main(int argc, char **argv)
{
	tool_init("sdgc-report");
	struct options o;
	int status = parse_options(argc, argv, &o);
	struct tool_dataset ds;
	if (!tool_begin(&status, o.dataset, &ds))
		return status;
	struct stats s;
	struct tool_text t = {0};
	bool ok = gather(&s, &ds) && page(&t, &ds, &s, o.samples);
	if (ok && t.failed)
		ok = tool_error(TOOL_INTERNAL, NULL, "out of memory");
	if (ok && tool_write_file(o.output, t.data, t.length))
		tool_note("%s: %zu %s, %zu %s", o.output, ds.count, cli_plural((int64_t)ds.count, "frame", "frames"),
			  t.length, cli_plural((int64_t)t.length, "byte", "bytes"));
	free(t.data);
	stats_finish(&s);
	tool_dataset_finish(&ds);
	return tool_status;
}
