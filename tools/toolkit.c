/* toolkit.c: reading an sdgc dataset for the companion tools (see
 * toolkit.h): the error convention, classes.json, frames.jsonl with each
 * line checked, the split hash, text building and atomic output files.
 * Images are in toolkit_image.c, so a tool that reads no image (sdgc-split)
 * does not link OpenImageIO and starts in a fraction of the time. */
#include "toolkit.h"

#include <errno.h>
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

const char *tool_program(void)
{
	return program_name;
}

/* ---- Errors ------------------------------------------------------------ */

bool tool_error(int status, const char *path, const char *fmt, ...)
{
	/* Built whole, then written once, so lines never interleave. */
	char message[1024];
	va_list args;
	va_start(args, fmt);
	vsnprintf(message, sizeof message, fmt, args);
	va_end(args);
	if (path)
		fprintf(stderr, "%s: %s: %s\n", program_name, path, message);
	else
		fprintf(stderr, "%s: %s\n", program_name, message);
	if (status > tool_status || tool_status == TOOL_OK)
		tool_status = status;
	return false;
}

int tool_usage_error(const char *fmt, ...)
{
	char message[1024];
	va_list args;
	va_start(args, fmt);
	vsnprintf(message, sizeof message, fmt, args);
	va_end(args);
	fprintf(stderr, "%s: %s\nTry '%s --help'.\n", program_name, message, program_name);
	tool_status = TOOL_USAGE;
	return TOOL_USAGE;
}

/* ---- classes.json ------------------------------------------------------- */

static json_t *load_json(const char *path)
{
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
		classes->items[classes->count++] = (struct tool_class){strdup(name), (int)json_integer_value(id)};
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

/* ---- frames.jsonl -------------------------------------------------------- */

static bool is_int(const json_t *object, const char *key)
{
	return json_is_integer(json_object_get(object, key));
}

/* What the tools rely on in an instance; NULL if fine, else what is wrong. */
static const char *check_instance(const json_t *instance)
{
	if (!is_int(instance, "id") || !is_int(instance, "class_id") || !is_int(instance, "pixels"))
		return "an instance lacks an integer \"id\", \"class_id\" or \"pixels\"";
	const json_t *bbox = json_object_get(instance, "bbox");
	if (json_is_null(bbox) && json_integer_value(json_object_get(instance, "pixels")) == 0)
		return NULL;
	if (!json_is_array(bbox) || json_array_size(bbox) != 4)
		return "a visible instance has no 4-number \"bbox\"";
	for (size_t i = 0; i < 4; i++)
		if (!json_is_integer(json_array_get(bbox, i)))
			return "a \"bbox\" holds a non-integer";
	return NULL;
}

/* NULL if the line has everything the tools use, else what is missing. */
static const char *check_frame(const json_t *frame)
{
	if (!json_is_object(frame))
		return "not a JSON object";
	if (!is_int(frame, "index") || json_integer_value(json_object_get(frame, "index")) < 0)
		return "no non-negative integer \"index\"";
	if (!json_is_object(json_object_get(frame, "files")))
		return "no \"files\" object";
	const json_t *camera = json_object_get(frame, "camera");
	if (!is_int(camera, "width") || !is_int(camera, "height") ||
	    json_integer_value(json_object_get(camera, "width")) <= 0 ||
	    json_integer_value(json_object_get(camera, "height")) <= 0)
		return "no positive \"camera\" \"width\" and \"height\"";
	const json_t *instances = json_object_get(frame, "instances");
	if (!json_is_array(instances))
		return "no \"instances\" array";
	size_t i;
	const json_t *instance;
	json_array_foreach(instances, i, instance) {
		const char *problem = check_instance(instance);
		if (problem)
			return problem;
	}
	return NULL;
}

static bool add_frame(struct tool_dataset *ds, json_t *frame, size_t *capacity)
{
	if (ds->count == *capacity) {
		size_t grown = *capacity ? 2 * *capacity : 64;
		json_t **frames = realloc(ds->frames, grown * sizeof *frames);
		if (!frames)
			return tool_error(TOOL_INTERNAL, NULL, "out of memory");
		ds->frames = frames;
		*capacity = grown;
	}
	ds->frames[ds->count++] = frame;
	return true;
}

static bool parse_line(struct tool_dataset *ds, const char *path, long number, const char *line,
		       size_t *capacity)
{
	char where[4400];
	snprintf(where, sizeof where, "%s:%ld", path, number);
	json_error_t error;
	json_t *frame = json_loads(line, 0, &error);
	if (!frame)
		return tool_error(TOOL_DATAERR, where, "invalid JSON (a truncated line?): %s", error.text);
	const char *problem = check_frame(frame);
	if (problem) {
		json_decref(frame);
		return tool_error(TOOL_DATAERR, where, "%s", problem);
	}
	if (!add_frame(ds, frame, capacity)) {
		json_decref(frame);
		return false;
	}
	return true;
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

static bool load_manifest(struct tool_dataset *ds, const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f && errno == ENOENT && has_shard_manifests(ds->dir))
		return tool_error(TOOL_NOINPUT, path, "missing, but there are shard manifests: "
				  "join them first with 'sdgc-merge -n N %s'", ds->dir);
	if (!f)
		return tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	char *line = NULL;
	size_t line_size = 0, capacity = 0;
	long number = 0;
	bool ok = true;
	ssize_t n;
	while (ok && (n = getline(&line, &line_size, f)) >= 0) {
		number++;
		/* sdgc ends every line it writes with a newline: one without is a
		 * line cut short by a crash or a copy, even if it happens to parse. */
		if (n == 0 || line[n - 1] != '\n') {
			char where[4400];
			snprintf(where, sizeof where, "%s:%ld", path, number);
			ok = tool_error(TOOL_DATAERR, where, "truncated line (no newline at its end)");
			break;
		}
		if (n > 1)
			ok = parse_line(ds, path, number, line, &capacity);
	}
	if (ok && ferror(f))
		ok = tool_error(TOOL_NOINPUT, path, "%s", strerror(errno));
	free(line);
	fclose(f);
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

void tool_dataset_finish(struct tool_dataset *ds)
{
	for (size_t i = 0; i < ds->count; i++)
		json_decref(ds->frames[i]);
	free(ds->frames);
	tool_classes_finish(&ds->classes);
	free(ds->dir);
	*ds = (struct tool_dataset){.classes = {.background = -1, .unlabeled = -1}};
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
