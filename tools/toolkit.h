/* toolkit.h: what the companion tools share (toolkit.c, toolkit_image.c):
 * reading a dataset that sdgc wrote, its masks and images, the error
 * convention, the split hash and the class colours.
 *
 * A dataset is read through its manifest, never by guessing paths: every
 * frame's files are the "files" entries of its frames.jsonl line, so the
 * tools keep working when the writer adds outputs or renames folders. Masks
 * may be 8- or 16-bit PNGs; both are widened to uint16 on reading.
 *
 * Errors are printed whole as `tool: path: what went wrong` and remembered
 * as the program's exit status (tool_status), so a tool's main reports the
 * worst thing that happened with `return tool_status;`. Only main exits.
 *
 * Ownership: tool_*_load fill caller-owned structs and tool_*_finish free
 * what they hold; every pointer returned through `**out` is malloc'd and
 * freed by the caller, and so is every frame from tool_dataset_frame. */
#ifndef SDGC_TOOLKIT_H
#define SDGC_TOOLKIT_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "cli.h"

/* Exit statuses: the suite's (cli.h), named by what each means for a
 * tool that reads a dataset. */
enum tool_exit {
	TOOL_OK = CLI_OK,
	TOOL_INTERNAL = CLI_FAILED, /* out of memory, a failed encoder */
	TOOL_USAGE = CLI_USAGE,     /* unknown option, bad value */
	TOOL_DATAERR = CLI_DATAERR, /* a file is there but wrong: bad JSON, size mismatch */
	TOOL_NOINPUT = CLI_NOINPUT, /* an input file is missing or unreadable */
	TOOL_IOERR = CLI_IOERR,     /* an output could not be written */
};

/* Set once by tool_init; the status main returns. */
extern int tool_status;

void tool_init(const char *program);

/* Print `program: path: message` (path may be NULL) and raise tool_status
 * to `status` if it is worse. Always returns false, so an error can be
 * reported and returned in one statement. */
bool tool_error(int status, const char *path, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* A usage error: the message, then "Try 'program --help' ...". */
int tool_usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* What the work came to, as status for a person, on standard error
 * ("sdgc-yolo: 6 frames, 4 classes: yolo/data.yaml"): standard output
 * is for data alone, so a tool's output can always be piped. */
void tool_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Is `path` there and a regular file? Else an error (66 when it is
 * missing or unreadable, 65 when it is a folder, a FIFO or a device,
 * which is refused rather than opened: a FIFO would wait forever). */
bool tool_regular_file(const char *path);

/* ---- The class table (classes.json) ---------------------------------------- */

struct tool_class {
	char *name;
	int id;
	bool has_color;   /* the scene's preview colour, "color": [r, g, b] */
	uint8_t color[3];
	bool distractor;  /* "distractor": true: in the masks, not an object to find */
};

struct tool_classes {
	struct tool_class *items; /* in the file's order */
	size_t count;
	int background; /* -1 when the file names none */
	int unlabeled;  /* -1 when the file names none */
};

bool tool_classes_load(struct tool_classes *classes, const char *path);
void tool_classes_finish(struct tool_classes *classes);
/* The name of class `id`, or NULL. */
const char *tool_class_name(const struct tool_classes *classes, int id);
/* Object classes: everything but background and unlabeled, which are not
 * things a detector is asked to find. */
bool tool_class_is_object(const struct tool_classes *classes, int id);
/* Is class `id` marked "distractor" in classes.json? */
bool tool_class_is_distractor(const struct tool_classes *classes, int id);

/* ---- The dataset (a folder with classes.json and frames.jsonl) ------------ */

struct tool_dataset {
	char *dir;
	struct tool_classes classes;
	size_t count;   /* frames in the manifest */
	long *indices;  /* [count]: each frame's index, in manifest order */
	char *text;     /* the manifest, each line NUL-terminated */
	size_t *lines;  /* [count]: where each frame's line starts in text */
	/* A scene with named views writes one line per (frame, view), the
	 * views of a frame one after another: `views` is the most lines any
	 * index has (1 without views), ranks[i] the place of line i among its
	 * frame's. */
	int views;
	int *ranks;     /* [count] */
};

/* Load classes.json and frames.jsonl. Each line is checked for what the
 * tools rely on (index, files, camera size, instances with id, class_id,
 * pixels, bbox), in the ranges sdgc writes (ids of 16 bits, boxes inside
 * the image with their corners in order), and no two lines may be one
 * frame (index and view) or name one file, so a truncated or hand-edited
 * line is reported with its line number instead of turning into a wrong
 * annotation or a crash later. */
bool tool_dataset_load(struct tool_dataset *ds, const char *dir);
void tool_dataset_finish(struct tool_dataset *ds);

/* What a tool's parse_options returns once it has printed --help or
 * --version: stop, successfully. (Otherwise TOOL_OK, or TOOL_USAGE after
 * its message.) */
enum { TOOL_HELP_SHOWN = -1 };

/* For a tool's parse_options, on -h and --version: print the help text or
 * "PROGRAM VERSION", and return TOOL_HELP_SHOWN (or TOOL_IOERR when
 * standard output cannot take it). */
int tool_help(const char *usage);
int tool_version(void);
/* getopt_long's ':' (a value missing) or '?' (an unknown option), with
 * opterr = 0 and a ':' leading the short options: the usage error, in the
 * words every program of the suite uses. */
int tool_bad_option(int c, char *const *argv);

/* How every tool that reads a dataset begins, after parse_options: with
 * *status what that returned, load the dataset in `dir` into *ds. False
 * when the tool should stop, with *status what main returns: TOOL_OK
 * after --help, the usage error, or the dataset's loading error. */
bool tool_begin(int *status, const char *dir, struct tool_dataset *ds);

/* Frame i (0 .. count-1, manifest order) parsed anew: a new reference the
 * caller json_decref's; NULL (error printed) only when out of memory. */
json_t *tool_dataset_frame(const struct tool_dataset *ds, size_t i);

long tool_frame_index(const json_t *frame);
/* The line's "view" (the camera's name), or NULL for a scene with one camera. */
const char *tool_frame_view(const json_t *frame);
/* An id for line i that no other line of the dataset has: its frame index
 * without views, else index * views + rank, which is the line's place in a
 * whole dataset. */
long tool_dataset_image_id(const struct tool_dataset *ds, size_t i);
int tool_frame_width(const json_t *frame);
int tool_frame_height(const json_t *frame);
/* The full path of the frame's `kind` file ("rgb", "semantic", ...);
 * false (with an error printed) when the manifest names none. */
bool tool_frame_path(const struct tool_dataset *ds, const json_t *frame, const char *kind,
		     char *out, size_t size);

/* One instance of a frame's "instances" array. */
struct tool_instance {
	int id, class_id;
	long pixels;
	int bbox[4]; /* x_min, y_min, x_max, y_max, inclusive; valid when pixels > 0 */
	bool has_bbox;
};
void tool_instance_get(const json_t *instance, struct tool_instance *out);

/* ---- Images ---------------------------------------------------------------- */

/* A one-channel id mask, 8- or 16-bit PNG, widened to uint16. */
bool tool_read_mask(const char *path, int *width, int *height, uint16_t **ids);
/* An RGB image as 8-bit RGB (grey is replicated, alpha dropped). */
bool tool_read_rgb(const char *path, int *width, int *height, uint8_t **rgb);
/* A one-channel float image (depth). */
bool tool_read_depth(const char *path, int *width, int *height, float **depth);

/* Colours that stay the same for an id from run to run and tool to tool:
 * the class's own colour when classes.json gives one (the scene's
 * `color`), else background dark grey, unlabeled black, other ids spread
 * around the hue circle by a golden-ratio step so neighbouring ids differ. */
void tool_class_colour(const struct tool_classes *classes, int id, uint8_t rgb[3]);
void tool_instance_colour(int id, uint8_t rgb[3]);

/* ---- Splits ---------------------------------------------------------------- */

enum tool_split { TOOL_TRAIN, TOOL_VAL, TOOL_TEST, TOOL_SPLITS };
extern const char *const tool_split_names[TOOL_SPLITS];

/* The split of a frame depends only on its index and the fractions: a
 * 64-bit mix of the index is turned into a number in [0, 1) and compared
 * with the cumulative fractions. Growing a dataset adds indices and never
 * moves the old ones. */
struct tool_splitter {
	double fraction[TOOL_SPLITS];
	bool given; /* any --train/--val/--test on the command line */
};
void tool_splitter_init(struct tool_splitter *s);
/* Handle --train/--val/--test VALUE; false (usage error printed) on a bad value. */
bool tool_splitter_option(struct tool_splitter *s, enum tool_split which, const char *value);
/* --train, --val and --test, long options only (their letters would clash
 * with other tools'), the same in every tool that splits: a tool lists
 * TOOL_SPLIT_OPTIONS among its long options and hands these three values
 * to tool_splitter_option, as TOOL_OPT_TRAIN + the split. */
enum { TOOL_OPT_TRAIN = 0x4100, TOOL_OPT_VAL, TOOL_OPT_TEST };
#define TOOL_SPLIT_OPTIONS                                  \
	{"train", required_argument, NULL, TOOL_OPT_TRAIN}, \
	{"val", required_argument, NULL, TOOL_OPT_VAL},     \
	{"test", required_argument, NULL, TOOL_OPT_TEST}
/* After option parsing: the fractions must add up to 1. */
bool tool_splitter_check(struct tool_splitter *s);
enum tool_split tool_split_of(const struct tool_splitter *s, long index);
/* "train" -> TOOL_TRAIN; TOOL_SPLITS if unknown. */
enum tool_split tool_split_named(const char *name);

/* ---- Text built in memory ------------------------------------------------- */

/* A growing string; a failed allocation sets `failed` and later appends do
 * nothing, so a builder checks once at the end. Start with {0}; free data. */
struct tool_text {
	char *data;
	size_t length, capacity;
	bool failed;
};
void tool_text_printf(struct tool_text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Append `s` with &, <, >, " and ' escaped for HTML and SVG. */
void tool_text_escaped(struct tool_text *t, const char *s);

/* ---- Output ---------------------------------------------------------------- */

/* Write a whole file through a temporary name and rename, as sdgc does, so
 * a failed run never leaves a half-written output that looks complete. */
bool tool_write_file(const char *path, const void *data, size_t size);
/* mkdir -p */
bool tool_make_dirs(const char *path);

#endif
