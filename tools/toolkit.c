/* toolkit.c: reading an sdgc dataset for the companion tools (see
 * toolkit.h): the error convention, classes.json, frames.jsonl with each
 * line checked, the split hash, text building and atomic output files.
 * Images are in toolkit_image.c, so a tool that reads no image (sdgc-split)
 * does not link OpenImageIO and starts in a fraction of the time. */
#include "toolkit.h"

#include <errno.h>
#include <getopt.h>
#include <glob.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>


int tool_status = TOOL_OK;
static const char *program_name = "sdgc-tool";

void tool_init(const char *program)
{
	program_name = program;
}

/* ---- Errors ------------------------------------------------------------ */

/* Print "program: path: message" (or "program: message"), built whole,
 * then written once, so lines never interleave. */
static void print_line(const char *path, const char *fmt, va_list args)
{
	char message[1024];
	vsnprintf(message, sizeof message, fmt, args);
	if (path)
		fprintf(stderr, "%s: %s: %s\n", program_name, path, message);
	else
		fprintf(stderr, "%s: %s\n", program_name, message);
}

bool tool_error(int status, const char *path, const char *fmt, ...)
{
	va_list args;
	va_start(args, fmt);
	print_line(path, fmt, args);
	va_end(args);
	if (status > tool_status || tool_status == TOOL_OK)
		tool_status = status;
	return false;
}

void tool_note(const char *fmt, ...)
{
	va_list args;
	va_start(args, fmt);
	print_line(NULL, fmt, args);
	va_end(args);
}

int tool_usage_error(const char *fmt, ...)
{
	char message[1024];
	va_list args;
	va_start(args, fmt);
	vsnprintf(message, sizeof message, fmt, args);
	va_end(args);
	return tool_status = cli_usage_error(program_name, "%s", message);
}

/* ---- --help and --version ------------------------------------------------ */

static int stop_after(int printed)
{
	if (printed == CLI_OK)
		return TOOL_HELP_SHOWN;
	tool_error(printed, "standard output", "write failed");
	return printed;
}

int tool_help(const char *usage)
{
	return stop_after(cli_print_help(usage));
}

int tool_version(void)
{
	return stop_after(cli_print_version(program_name));
}

int tool_bad_option(int c, char *const *argv)
{
	if (c == ':')
		return tool_usage_error("option '%s' needs a value", argv[optind - 1]);
	return tool_usage_error("unknown option '%s'", argv[optind - 1]);
}

/* ---- Input files -------------------------------------------------------- */

bool tool_regular_file(const char *path)
{
	struct stat st;
	if (stat(path, &st) != 0)
		return tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	if (!S_ISREG(st.st_mode))
		return tool_error(TOOL_DATAERR, path, "not a regular file (a folder, a FIFO or a device "
				  "is never opened, so never waited on)");
	return true;
}

/* ---- classes.json ------------------------------------------------------- */

static json_t *load_json(const char *path)
{
	if (!tool_regular_file(path))
		return NULL;
	json_error_t error;
	json_t *root = json_load_file(path, 0, &error);
	if (root)
		return root;
	if (access(path, R_OK) != 0)
		tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	else
		tool_error(TOOL_DATAERR, path, "line %d: %s", error.line, error.text);
	return NULL;
}

static int optional_id(const json_t *root, const char *key)
{
	const json_t *v = json_object_get(root, key);
	return json_is_integer(v) ? (int)json_integer_value(v) : -1;
}

/* An optional "color": [r, g, b], each an integer 0..255. */
static bool read_color(const json_t *color, struct tool_class *c)
{
	if (!color)
		return true;
	if (!json_is_array(color) || json_array_size(color) != 3)
		return false;
	for (size_t i = 0; i < 3; i++) {
		const json_t *v = json_array_get(color, i);
		if (!json_is_integer(v) || json_integer_value(v) < 0 || json_integer_value(v) > 255)
			return false;
		c->color[i] = (uint8_t)json_integer_value(v);
	}
	c->has_color = true;
	return true;
}

bool tool_classes_load(struct tool_classes *classes, const char *path)
{
	*classes = (struct tool_classes){.background = -1, .unlabeled = -1};
	json_t *root = load_json(path);
	if (!root)
		return false;
	json_t *list = json_object_get(root, "classes");
	if (!json_is_array(list)) {
		json_decref(root);
		return tool_error(TOOL_DATAERR, path, "no \"classes\" array");
	}
	classes->items = calloc(json_array_size(list) + 1, sizeof *classes->items);
	bool ok = classes->items != NULL;
	size_t i;
	json_t *entry;
	json_array_foreach(list, i, entry) {
		const char *name = json_string_value(json_object_get(entry, "name"));
		const json_t *id = json_object_get(entry, "id");
		if (!ok || !name || !json_is_integer(id) || json_integer_value(id) < 0 ||
		    json_integer_value(id) > 65535) {
			ok = ok && tool_error(TOOL_DATAERR, path,
					      "class %zu needs a \"name\" and an \"id\" in 0..65535", i);
			break;
		}
		struct tool_class *c = &classes->items[classes->count++];
		*c = (struct tool_class){strdup(name), (int)json_integer_value(id), false, {0, 0, 0},
					 json_is_true(json_object_get(entry, "distractor"))};
		if (!read_color(json_object_get(entry, "color"), c)) {
			ok = tool_error(TOOL_DATAERR, path, "class '%s' has a \"color\" that is not [r, g, b] in 0..255",
					name);
			break;
		}
	}
	classes->background = optional_id(root, "background");
	classes->unlabeled = optional_id(root, "unlabeled");
	json_decref(root);
	if (!ok)
		tool_classes_finish(classes);
	return ok;
}

void tool_classes_finish(struct tool_classes *classes)
{
	for (size_t i = 0; i < classes->count; i++)
		free(classes->items[i].name);
	free(classes->items);
	*classes = (struct tool_classes){.background = -1, .unlabeled = -1};
}

const char *tool_class_name(const struct tool_classes *classes, int id)
{
	for (size_t i = 0; i < classes->count; i++)
		if (classes->items[i].id == id)
			return classes->items[i].name;
	return NULL;
}

bool tool_class_is_object(const struct tool_classes *classes, int id)
{
	return id != classes->background && id != classes->unlabeled;
}

bool tool_class_is_distractor(const struct tool_classes *classes, int id)
{
	for (size_t i = 0; i < classes->count; i++)
		if (classes->items[i].id == id)
			return classes->items[i].distractor;
	return false;
}

/* ---- frames.jsonl -------------------------------------------------------- */

static bool is_int(const json_t *object, const char *key)
{
	return json_is_integer(json_object_get(object, key));
}

static json_int_t int_of(const json_t *object, const char *key)
{
	return json_integer_value(json_object_get(object, key));
}

/* A problem found in a line, for the message: what, and in which
 * instance (0: the line itself). */
struct line_problem {
	char text[200];
	long instance;
};

static bool problem(struct line_problem *p, long instance, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static bool problem(struct line_problem *p, long instance, const char *fmt, ...)
{
	va_list args;
	va_start(args, fmt);
	vsnprintf(p->text, sizeof p->text, fmt, args);
	va_end(args);
	p->instance = instance;
	return false;
}

/* Ids as sdgc writes them: a class id is 16 bits (classes.json's range),
 * an instance id 1..65535 (0 is no object), and the pixels an instance
 * covers are at most the image's. */
static bool check_ids(const json_t *instance, long n, json_int_t area, struct line_problem *p)
{
	json_int_t id = int_of(instance, "id"), class_id = int_of(instance, "class_id");
	json_int_t pixels = int_of(instance, "pixels");
	if (id < 1 || id > 65535)
		return problem(p, n, "\"id\" %" JSON_INTEGER_FORMAT " is outside 1..65535", id);
	if (class_id < 0 || class_id > 65535)
		return problem(p, n, "\"class_id\" %" JSON_INTEGER_FORMAT " is outside 0..65535",
			       class_id);
	if (pixels < 0 || pixels > area)
		return problem(p, n, "\"pixels\" %" JSON_INTEGER_FORMAT " is outside 0..%"
			       JSON_INTEGER_FORMAT ", the image's", pixels, area);
	return true;
}

/* A box as sdgc writes it: inclusive pixel columns and rows, its corners
 * in order and inside the image. */
static bool check_box(const json_t *bbox, long n, json_int_t width, json_int_t height,
		      struct line_problem *p)
{
	json_int_t b[4];
	for (size_t i = 0; i < 4; i++) {
		if (!json_is_integer(json_array_get(bbox, i)))
			return problem(p, 0, "a \"bbox\" holds a non-integer");
		b[i] = json_integer_value(json_array_get(bbox, i));
	}
	if (b[0] < 0 || b[1] < 0 || b[0] > b[2] || b[1] > b[3] || b[2] >= width || b[3] >= height)
		return problem(p, n, "\"bbox\" [%" JSON_INTEGER_FORMAT ", %" JSON_INTEGER_FORMAT ", %"
			       JSON_INTEGER_FORMAT ", %" JSON_INTEGER_FORMAT "] is not a box of the %"
			       JSON_INTEGER_FORMAT " x %" JSON_INTEGER_FORMAT " image, with x_min <= x_max "
			       "and y_min <= y_max", b[0], b[1], b[2], b[3], width, height);
	return true;
}

/* What the tools rely on in instance n (from 1) of a width x height
 * frame; true if fine, else what is wrong in *p. */
static bool check_instance(const json_t *instance, long n, json_int_t width, json_int_t height,
			   struct line_problem *p)
{
	if (!is_int(instance, "id") || !is_int(instance, "class_id") || !is_int(instance, "pixels"))
		return problem(p, 0, "an instance lacks an integer \"id\", \"class_id\" or \"pixels\"");
	if (!check_ids(instance, n, width * height, p))
		return false;
	const json_t *bbox = json_object_get(instance, "bbox");
	if (json_is_null(bbox) && int_of(instance, "pixels") == 0)
		return true;
	if (!json_is_array(bbox) || json_array_size(bbox) != 4)
		return problem(p, 0, "a visible instance has no 4-number \"bbox\"");
	return check_box(bbox, n, width, height, p);
}

/* Does the line have everything the tools use, in range? Else what is
 * wrong, in *p. The image is at most 16384 pixels a side, as sdgc's
 * render.resolution. */
static bool check_frame(const json_t *frame, struct line_problem *p)
{
	if (!json_is_object(frame))
		return problem(p, 0, "not a JSON object");
	if (!is_int(frame, "index") || int_of(frame, "index") < 0)
		return problem(p, 0, "no non-negative integer \"index\"");
	if (!json_is_object(json_object_get(frame, "files")))
		return problem(p, 0, "no \"files\" object");
	const json_t *camera = json_object_get(frame, "camera");
	if (!is_int(camera, "width") || !is_int(camera, "height") || int_of(camera, "width") <= 0 ||
	    int_of(camera, "height") <= 0)
		return problem(p, 0, "no positive \"camera\" \"width\" and \"height\"");
	json_int_t width = int_of(camera, "width"), height = int_of(camera, "height");
	if (width > 16384 || height > 16384)
		return problem(p, 0, "\"camera\" %" JSON_INTEGER_FORMAT " x %" JSON_INTEGER_FORMAT
			       " is larger than 16384 x 16384", width, height);
	const json_t *instances = json_object_get(frame, "instances");
	if (!json_is_array(instances))
		return problem(p, 0, "no \"instances\" array");
	size_t i;
	const json_t *instance;
	json_array_foreach(instances, i, instance)
		if (!check_instance(instance, (long)i + 1, width, height, p))
			return false;
	return true;
}

static bool add_frame(struct tool_dataset *ds, size_t offset, long index, size_t *capacity)
{
	if (ds->count == *capacity) {
		size_t grown = *capacity ? 2 * *capacity : 64;
		size_t *lines = realloc(ds->lines, grown * sizeof *lines);
		long *indices = lines ? realloc(ds->indices, grown * sizeof *indices) : NULL;
		int *ranks = indices ? realloc(ds->ranks, grown * sizeof *ranks) : NULL;
		if (lines)
			ds->lines = lines;
		if (indices)
			ds->indices = indices;
		if (!lines || !indices || !ranks)
			return tool_error(TOOL_INTERNAL, NULL, "out of memory");
		ds->ranks = ranks;
		*capacity = grown;
	}
	/* The views of a frame are consecutive lines of the same index. */
	size_t i = ds->count;
	ds->ranks[i] = i > 0 && ds->indices[i - 1] == index ? ds->ranks[i - 1] + 1 : 0;
	if (ds->ranks[i] + 1 > ds->views)
		ds->views = ds->ranks[i] + 1;
	ds->lines[i] = offset;
	ds->indices[i] = index;
	ds->count++;
	return true;
}

/* ---- Frames and files named twice ---------------------------------------- */

/* What a line claims, by a 128-bit key: its (index, view), and each file
 * it names. Two lines with one key are one frame listed twice, which
 * would become two images of one frame, or one file claimed by two
 * frames, which a tool writing a file per image would silently merge. */
struct claim {
	uint64_t key[2];
	long line;
	const char *what; /* "frame" or "file" */
};

struct claims {
	struct claim *items;
	size_t count, capacity;
	bool failed;
};

/* FNV-1a over a string, from `seed`. */
static uint64_t hash_text(const char *text, uint64_t seed)
{
	uint64_t h = seed;
	for (const unsigned char *c = (const unsigned char *)text; *c; c++)
		h = (h ^ *c) * 0x100000001b3u;
	return h;
}

static void claim(struct claims *c, uint64_t a, uint64_t b, long line, const char *what)
{
	if (c->count == c->capacity && !c->failed) {
		size_t grown = c->capacity ? 2 * c->capacity : 256;
		struct claim *items = realloc(c->items, grown * sizeof *items);
		c->failed = !items;
		c->items = items ? items : c->items;
		c->capacity = items ? grown : c->capacity;
	}
	if (!c->failed)
		c->items[c->count++] = (struct claim){{a, b}, line, what};
}

/* The frame's (index, view) and the path of every file it names. */
static void claim_line(struct claims *c, const json_t *frame, long line)
{
	const char *view = tool_frame_view(frame);
	claim(c, (uint64_t)tool_frame_index(frame), view ? hash_text(view, 0xcbf29ce484222325u) : 0,
	      line, "frame");
	const char *kind;
	const json_t *file;
	json_object_foreach((json_t *)json_object_get(frame, "files"), kind, file)
		if (json_is_string(file))
			claim(c, hash_text(json_string_value(file), 0xcbf29ce484222325u),
			      hash_text(json_string_value(file), 0x84222325cbf29ce4u), line, "file");
}

static int by_key(const void *a, const void *b)
{
	const struct claim *x = a, *y = b;
	int what = strcmp(y->what, x->what); /* frames first: a repeated frame repeats its files */
	if (what)
		return what;
	for (int i = 0; i < 2; i++)
		if (x->key[i] != y->key[i])
			return x->key[i] < y->key[i] ? -1 : 1;
	return x->line < y->line ? -1 : x->line > y->line;
}

/* The first key claimed by two lines, reported at the later line. */
static bool check_claims(struct claims *c, const char *path)
{
	if (c->failed)
		return tool_error(TOOL_INTERNAL, path, "out of memory");
	if (c->count > 0) /* qsort of no array is undefined, even of none */
		qsort(c->items, c->count, sizeof *c->items, by_key);
	for (size_t i = 1; i < c->count; i++) {
		const struct claim *a = &c->items[i - 1], *b = &c->items[i];
		if (strcmp(a->what, b->what) != 0 || memcmp(a->key, b->key, sizeof a->key) != 0)
			continue;
		char where[4400];
		snprintf(where, sizeof where, "%s:%ld", path, b->line);
		return tool_error(TOOL_DATAERR, where, strcmp(b->what, "frame") == 0
				  ? "the same frame (index and view) as line %ld: a frame is listed once"
				  : "names a file that line %ld names too: each frame has files of its own",
				  a->line);
	}
	return true;
}

/* Check one line (NUL-terminated in ds->text at `offset`) and note it. */
static bool check_line(struct tool_dataset *ds, const char *path, long number, size_t offset,
		       size_t *capacity, struct claims *claims)
{
	char where[4400];
	snprintf(where, sizeof where, "%s:%ld", path, number);
	json_error_t error;
	json_t *frame = json_loads(ds->text + offset, 0, &error);
	if (!frame)
		return tool_error(TOOL_DATAERR, where, "invalid JSON (a truncated line?): %s", error.text);
	struct line_problem p = {"", 0};
	bool ok = check_frame(frame, &p);
	long index = ok ? tool_frame_index(frame) : -1;
	if (ok)
		claim_line(claims, frame, number);
	bool skipped = json_is_true(json_object_get(json_object_get(frame, "visibility"), "skipped"));
	json_decref(frame);
	if (!ok && p.instance)
		return tool_error(TOOL_DATAERR, where, "instance %ld: %s", p.instance, p.text);
	if (!ok)
		return tool_error(TOOL_DATAERR, where, "%s", p.text);
	/* A frame the scene skipped (sdgc-dataset(5), "visibility") has a
	 * line and no files: there is nothing in it for a tool to read. */
	return skipped || add_frame(ds, offset, index, capacity);
}

/* A dataset rendered in shards has one manifest per shard until
 * sdgc-merge joins them (and checks that no frame is missing). */
static bool has_shard_manifests(const char *dir)
{
	char pattern[4200];
	snprintf(pattern, sizeof pattern, "%s/frames.shard-*.jsonl", dir);
	glob_t found;
	bool any = glob(pattern, 0, NULL, &found) == 0 && found.gl_pathc > 0;
	globfree(&found);
	return any;
}

/* The whole manifest, NUL-terminated, into ds->text. */
static bool read_manifest(struct tool_dataset *ds, const char *path, size_t *length)
{
	struct stat st;
	if (stat(path, &st) != 0 && errno == ENOENT && has_shard_manifests(ds->dir))
		return tool_error(TOOL_NOINPUT, path, "missing, but there are shard manifests: "
				  "join them first with 'sdgc-merge -n N %s'", ds->dir);
	if (!tool_regular_file(path))
		return false;
	FILE *f = fopen(path, "rb");
	if (!f)
		return tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	size_t capacity = 1 << 16;
	*length = 0;
	bool ok = (ds->text = malloc(capacity)) != NULL;
	while (ok) {
		if (capacity - *length < 2) {
			char *grown = realloc(ds->text, 2 * capacity);
			if (!(ok = grown != NULL))
				break;
			ds->text = grown;
			capacity *= 2;
		}
		size_t n = fread(ds->text + *length, 1, capacity - *length - 1, f);
		*length += n;
		if (n == 0)
			break;
	}
	if (!ok)
		tool_error(TOOL_INTERNAL, path, "out of memory");
	else if (ferror(f))
		ok = tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	else
		ds->text[*length] = '\0';
	fclose(f);
	return ok;
}

/* Every line is checked once here, then only its place and frame index
 * are kept: a 10 000-frame manifest held as parsed JSON costs ten times
 * its size, so tools parse one frame at a time (tool_dataset_frame). */
static bool load_manifest(struct tool_dataset *ds, const char *path)
{
	size_t length = 0, capacity = 0;
	if (!read_manifest(ds, path, &length))
		return false;
	bool ok = true;
	long number = 0;
	struct claims claims = {NULL, 0, 0, false};
	for (size_t at = 0; ok && at < length; number++) {
		char *end = memchr(ds->text + at, '\n', length - at);
		/* sdgc ends every line it writes with a newline: one without is a
		 * line cut short by a crash or a copy, even if it happens to parse. */
		if (!end) {
			char where[4400];
			snprintf(where, sizeof where, "%s:%ld", path, number + 1);
			free(claims.items);
			return tool_error(TOOL_DATAERR, where, "truncated line (no newline at its end)");
		}
		*end = '\0';
		if (end > ds->text + at)
			ok = check_line(ds, path, number + 1, at, &capacity, &claims);
		at = (size_t)(end - ds->text) + 1;
	}
	ok = ok && check_claims(&claims, path);
	free(claims.items);
	return ok;
}

bool tool_dataset_load(struct tool_dataset *ds, const char *dir)
{
	*ds = (struct tool_dataset){.dir = strdup(dir), .classes = {.background = -1, .unlabeled = -1}};
	char path[4200];
	snprintf(path, sizeof path, "%s/classes.json", dir);
	bool ok = ds->dir && tool_classes_load(&ds->classes, path);
	if (ok) {
		snprintf(path, sizeof path, "%s/frames.jsonl", dir);
		ok = load_manifest(ds, path);
	}
	if (!ok)
		tool_dataset_finish(ds);
	return ok;
}

bool tool_begin(int *status, const char *dir, struct tool_dataset *ds)
{
	if (*status != TOOL_OK) {
		*status = *status == TOOL_HELP_SHOWN ? TOOL_OK : *status;
		return false;
	}
	if (!tool_dataset_load(ds, dir)) {
		*status = tool_status;
		return false;
	}
	return true;
}

void tool_dataset_finish(struct tool_dataset *ds)
{
	free(ds->text);
	free(ds->lines);
	free(ds->indices);
	free(ds->ranks);
	tool_classes_finish(&ds->classes);
	free(ds->dir);
	*ds = (struct tool_dataset){.classes = {.background = -1, .unlabeled = -1}};
}

json_t *tool_dataset_frame(const struct tool_dataset *ds, size_t i)
{
	json_t *frame = json_loads(ds->text + ds->lines[i], 0, NULL);
	if (!frame) /* the line parsed when loaded: only memory can fail now */
		tool_error(TOOL_INTERNAL, NULL, "out of memory");
	return frame;
}

const char *tool_frame_view(const json_t *frame)
{
	return json_string_value(json_object_get(frame, "view"));
}

long tool_dataset_image_id(const struct tool_dataset *ds, size_t i)
{
	return ds->views > 1 ? ds->indices[i] * ds->views + ds->ranks[i] : ds->indices[i];
}

long tool_frame_index(const json_t *frame)
{
	return (long)json_integer_value(json_object_get(frame, "index"));
}

int tool_frame_width(const json_t *frame)
{
	return (int)json_integer_value(json_object_get(json_object_get(frame, "camera"), "width"));
}

int tool_frame_height(const json_t *frame)
{
	return (int)json_integer_value(json_object_get(json_object_get(frame, "camera"), "height"));
}

bool tool_frame_path(const struct tool_dataset *ds, const json_t *frame, const char *kind,
		     char *out, size_t size)
{
	const char *file = json_string_value(json_object_get(json_object_get(frame, "files"), kind));
	if (!file) {
		char where[4400];
		snprintf(where, sizeof where, "%s/frames.jsonl", ds->dir);
		return tool_error(TOOL_DATAERR, where, "frame %ld names no \"%s\" file",
				  tool_frame_index(frame), kind);
	}
	snprintf(out, size, "%s/%s", ds->dir, file);
	return true;
}

void tool_instance_get(const json_t *instance, struct tool_instance *out)
{
	*out = (struct tool_instance){
		.id = (int)json_integer_value(json_object_get(instance, "id")),
		.class_id = (int)json_integer_value(json_object_get(instance, "class_id")),
		.pixels = (long)json_integer_value(json_object_get(instance, "pixels")),
	};
	const json_t *bbox = json_object_get(instance, "bbox");
	out->has_bbox = json_is_array(bbox);
	for (size_t i = 0; out->has_bbox && i < 4; i++)
		out->bbox[i] = (int)json_integer_value(json_array_get(bbox, i));
}

/* ---- Splits ----------------------------------------------------------------- */

const char *const tool_split_names[TOOL_SPLITS] = {"train", "val", "test"};

void tool_splitter_init(struct tool_splitter *s)
{
	*s = (struct tool_splitter){.fraction = {0.8, 0.1, 0.1}};
}

bool tool_splitter_option(struct tool_splitter *s, enum tool_split which, const char *value)
{
	char *end;
	errno = 0;
	double x = strtod(value, &end);
	if (errno || end == value || *end || !(x >= 0.0 && x <= 1.0)) {
		tool_usage_error("--%s: '%s' is not a fraction in [0, 1]", tool_split_names[which], value);
		return false;
	}
	if (!s->given) /* the first fraction given replaces the defaults */
		s->fraction[TOOL_TRAIN] = s->fraction[TOOL_VAL] = s->fraction[TOOL_TEST] = 0.0;
	s->given = true;
	s->fraction[which] = x;
	return true;
}

bool tool_splitter_check(struct tool_splitter *s)
{
	double sum = s->fraction[TOOL_TRAIN] + s->fraction[TOOL_VAL] + s->fraction[TOOL_TEST];
	if (fabs(sum - 1.0) > 1e-6) {
		tool_usage_error("--train, --val and --test add up to %g, not 1", sum);
		return false;
	}
	return true;
}

/* splitmix64's finaliser: every input bit moves every output bit, so
 * consecutive indices land in unrelated places. */
static uint64_t mix64(uint64_t x)
{
	x += 0x9e3779b97f4a7c15u;
	x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9u;
	x = (x ^ (x >> 27)) * 0x94d049bb133111ebu;
	return x ^ (x >> 31);
}

enum tool_split tool_split_of(const struct tool_splitter *s, long index)
{
	double u = (double)(mix64((uint64_t)index) >> 11) * 0x1.0p-53;
	double edge = 0.0;
	for (int k = 0; k < TOOL_SPLITS - 1; k++) {
		edge += s->fraction[k];
		if (u < edge)
			return (enum tool_split)k;
	}
	return TOOL_TEST;
}

enum tool_split tool_split_named(const char *name)
{
	for (int k = 0; k < TOOL_SPLITS; k++)
		if (strcmp(name, tool_split_names[k]) == 0)
			return (enum tool_split)k;
	return TOOL_SPLITS;
}

/* ---- Text built in memory ------------------------------------------------- */

void tool_text_printf(struct tool_text *t, const char *fmt, ...)
{
	while (!t->failed) {
		va_list args;
		va_start(args, fmt);
		size_t room = t->capacity - t->length;
		int n = vsnprintf(t->data ? t->data + t->length : NULL, room, fmt, args);
		va_end(args);
		if (n < 0) {
			t->failed = true;
		} else if ((size_t)n < room) {
			t->length += (size_t)n;
			return;
		} else {
			/* Too small: grow and format again. */
			size_t capacity = 2 * t->capacity + (size_t)n + 256;
			char *grown = realloc(t->data, capacity);
			if (grown) {
				t->data = grown;
				t->capacity = capacity;
			} else {
				t->failed = true;
			}
		}
	}
}

void tool_text_escaped(struct tool_text *t, const char *s)
{
	for (; *s; s++) {
		switch (*s) {
		case '&': tool_text_printf(t, "&amp;"); break;
		case '<': tool_text_printf(t, "&lt;"); break;
		case '>': tool_text_printf(t, "&gt;"); break;
		case '"': tool_text_printf(t, "&quot;"); break;
		case '\'': tool_text_printf(t, "&#39;"); break;
		default: tool_text_printf(t, "%c", *s);
		}
	}
}

/* ---- Output ----------------------------------------------------------------- */

bool tool_write_file(const char *path, const void *data, size_t size)
{
	char tmp[4200];
	snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
	FILE *f = fopen(tmp, "wb");
	if (!f)
		return tool_error(TOOL_IOERR, path, "%s", strerror(errno));
	bool ok = fwrite(data, 1, size, f) == size;
	ok = (fclose(f) == 0) && ok;
	if (ok && rename(tmp, path) != 0)
		ok = false;
	if (!ok) {
		int saved = errno;
		unlink(tmp);
		return tool_error(TOOL_IOERR, path, "%s", strerror(saved));
	}
	return true;
}

bool tool_make_dirs(const char *path)
{
	char buf[4200];
	snprintf(buf, sizeof buf, "%s", path);
	for (char *p = buf + 1; *p; p++) {
		if (*p != '/')
			continue;
		*p = '\0';
		if (mkdir(buf, 0777) != 0 && errno != EEXIST)
			return tool_error(TOOL_IOERR, buf, "%s", strerror(errno));
		*p = '/';
	}
	if (mkdir(buf, 0777) != 0 && errno != EEXIST)
		return tool_error(TOOL_IOERR, buf, "%s", strerror(errno));
	return true;
}
