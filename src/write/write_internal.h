/* write_internal.h: the pieces of the writer, shared by the files of
 * src/write/ and by its tests; not part of the writer's interface.
 *
 *   formats.c   how each output is encoded, and the pixels it encodes
 *   fs.c        folders, and files written atomically (temporary + rename)
 *   manifest.c  the JSON text of classes.json, dataset.json and of one
 *               manifest line
 *   resume.c    what an interrupted run's manifest (or tar files) says is done
 *   tar.c       tar archives through libarchive
 *   samples.c   a tar in the sample layout: what goes in it, in what order
 *   archive.c   where such tars go: the stream of -o -, or tar files
 *   order.c     the reorder buffer that appends frames in order
 *   prepare.c   the folder (or tar stream) made ready before frame one
 *   write.c     the threads, tying these together
 *
 * Functions that can fail on a system call return 0 or the errno, so the
 * writer can report ENOSPC and EIO as they are. */
#ifndef SDGC_WRITE_INTERNAL_H
#define SDGC_WRITE_INTERNAL_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "image_io.h"
#include "plan.h"
#include "ring.h"
#include "slot.h"
#include "write.h"

/* Room for one file's name in its output folder: 8 digits, a view's name
 * (up to 64 bytes), the dots and the extension. */
#define WRITE_NAME_MAX 96

/* ---- formats.c ---------------------------------------------------------- */

/* How one output of the plan is encoded, and its file name's extension. */
struct write_format {
	enum image_format format;
	int channels;
	enum image_type type;
	const char *extension;
};
struct write_format write_format_of(const struct plan *plan, enum plan_output_kind kind);

/* The name of a frame's file of `kind` in that output's folder:
 * "00000012.png", or with named views "00000012.left.png". */
void write_file_name(const struct plan *plan, const struct frame *frame, enum plan_output_kind kind,
		     char *buf, size_t size);
/* The encoders' settings for a frame's files: the scene's, with the JPEG
 * quality the frame drew. */
struct image_settings write_settings_of(const struct plan *plan, const struct frame *frame);

/* A writer thread's buffer for converted pixels, grown as needed. */
struct write_scratch {
	void *data;
	size_t size;
};

/* The pixels to encode for `kind`: the slot's own buffer, or converted
 * into `scratch`; NULL when memory runs out. */
const void *write_pixels(const struct plan *plan, const struct slot *slot,
			 enum plan_output_kind kind, struct write_scratch *scratch);

/* ---- fs.c --------------------------------------------------------------- */

/* mkdir -p: create `path` and any missing parents. */
int write_make_folders(const char *path);

/* Open the folder `name` inside `dir_fd` (AT_FDCWD for the working
 * directory), creating it first if it is missing; -1 with errno set. */
int write_open_folder(int dir_fd, const char *name);

/* Write `name` inside `dir_fd` atomically: the bytes go to ".<name>.tmp",
 * created fresh, which is then renamed over `name`. On failure the
 * temporary is removed and `name` is untouched. `name` must not contain a
 * slash, so nothing is ever written outside `dir_fd`. */
int write_file_at(int dir_fd, const char *name, const void *data, size_t size);

/* A file every shard of a dataset writes with the same content (classes.json):
 * written atomically when absent; when present it must hold exactly `data`,
 * else EEXIST. Safe when several processes race to write it. */
int write_shared_file_at(int dir_fd, const char *name, const void *data, size_t size);

/* write(2) all of `size` bytes, retrying short writes and EINTR. */
int write_all(int fd, const void *data, size_t size);

/* ---- manifest.c --------------------------------------------------------- */

/* classes.json, pretty-printed, ending in a newline; malloc'd. */
char *write_classes_json(const struct plan *plan);

/* dataset.json, pretty-printed: the dataset's identity (identity.h), the
 * scene's path, and the command that renders any frame of it again. */
char *write_dataset_json(const struct plan *plan, uint64_t seed);

/* The manifest line of the frame in `slot`, ending in a newline, naming the
 * files of the outputs in `enabled`; malloc'd, NULL when memory runs out. */
char *write_frame_line(const struct plan *plan, const struct slot *slot,
		       const bool enabled[PLAN_OUT_COUNT]);

/* ---- resume.c ----------------------------------------------------------- */

/* What an interrupted run left in frames.jsonl. */
struct write_resume {
	int64_t next;      /* the first frame whose line is missing */
	off_t kept;        /* bytes of the whole lines of frames first..next-1 */
	int64_t starts_at; /* index of its first line; -1 when it has none */
	bool whole;        /* nothing after those lines needs cutting off */
};

/* Read the manifest open on `fd` (left where it was) for the lines of
 * frames first, first + 1, ... up to end: with named views in `plan`, one
 * line per view in the cameras' order (plan NULL: one unnamed view).
 * Returns 0 or an errno. */
int write_scan_manifest(int fd, int64_t first, int64_t end, const struct plan *plan,
			struct write_resume *out);

/* The tar files a run of frames [first, end) writes, `per_tar` frames
 * each (first a multiple of it), named by `pattern` in the folder open on
 * `folder_fd`. write_scan_tar_files: *next is the first frame of the
 * first of them that is missing or holds fewer lines than it should
 * (`views` a frame). write_find_tar_file: whether any of them is there,
 * its name in `name`. Both return 0 or an errno. */
int write_scan_tar_files(int folder_fd, const char *pattern, int64_t first, int64_t end,
			 int64_t per_tar, int views, int64_t *next);
int write_find_tar_file(int folder_fd, const char *pattern, int64_t first, int64_t end,
			int64_t per_tar, bool *found, char *name, size_t size);

/* ---- tar.c -------------------------------------------------------------- */

/* A tar written to `fd`; NULL with *error set on failure. Every function
 * returns 0 or an errno (EPIPE: the reader went away). */
struct write_tar;
struct write_tar *write_tar_create(int fd, int *error);
int write_tar_folder(struct write_tar *tar, const char *path);
int write_tar_file(struct write_tar *tar, const char *path, const void *data, size_t size);
/* A hard link `path` to the entry `target` written before it. */
int write_tar_link(struct write_tar *tar, const char *path, const char *target);
/* The first `size` bytes of the file open on `fd`, read with pread. */
int write_tar_file_from(struct write_tar *tar, const char *path, int fd, off_t size);
/* Ends the archive (its two empty records) and flushes it. */
int write_tar_close(struct write_tar *tar);
void write_tar_destroy(struct write_tar *tar);
/* The lines of the entry `member` of the tar file open on `fd`: 0, ENOENT
 * when it has no such entry, or another errno when it cannot be read. */
int write_tar_count_lines(int fd, const char *member, int64_t *lines);

/* ---- samples.c ---------------------------------------------------------- */

/* The folder inside a tar that WebDataset skips: the dataset's own files. */
#define WRITE_META "__meta__"

/* The encoded files of one frame (one view), held until its turn in a
 * tar; malloc'd, freed by write_bundle_destroy (which accepts NULL). */
struct write_bundle {
	char key[WRITE_NAME_MAX]; /* the sample's: "00000012", "00000012_left" */
	int count;
	char path[PLAN_OUT_COUNT][WRITE_NAME_MAX + 16]; /* "semantic/" + the name */
	char field[PLAN_OUT_COUNT][32];                 /* "semantic.png" */
	void *data[PLAN_OUT_COUNT];
	size_t size[PLAN_OUT_COUNT];
};
void write_bundle_destroy(struct write_bundle *bundle);

/* The key of a frame's sample: its index as in its file names, and with
 * named views "_" and the view's name (a key holds no dot). */
void write_sample_key(const struct plan *plan, const struct frame *frame, char *buf, size_t size);

/* The members of a tar in the sample layout, in order: the head (folders,
 * classes.json and dataset.json), one call per frame's line, then the
 * tail (the manifest `name`, from the first `size` bytes of `fd`) which
 * also ends the tar. */
int write_samples_head(struct write_tar *tar, const bool enabled[PLAN_OUT_COUNT], const char *classes,
		       const char *dataset);
int write_samples_frame(struct write_tar *tar, const struct write_bundle *files, const char *line);
int write_samples_tail(struct write_tar *tar, const char *name, int fd, off_t size);

/* ---- archive.c ---------------------------------------------------------- */

/* Where the tars of a run go, and when a frame in them counts as written:
 * the stream's at once, a tar file's when the file is in place. */
struct write_archive;
struct write_order;

/* The stream on `fd`, its head written; its manifest is `manifest`. */
struct write_archive *write_archive_stream(int fd, const bool enabled[PLAN_OUT_COUNT],
					   const char *classes, const char *dataset,
					   const char *manifest, char *err, size_t err_size);
/* Tar files in the folder open on `folder_fd` (named `folder` in
 * messages), each named by `pattern` (write_tar_name) and holding frames
 * [k * per_tar, (k + 1) * per_tar) of the run, which ends before `end`;
 * `views` lines a frame. */
struct write_archive *write_archive_files(int folder_fd, const char *folder, const char *pattern,
					  int64_t per_tar, int64_t end, int views,
					  const bool enabled[PLAN_OUT_COUNT], const char *classes,
					  const char *dataset, char *err, size_t err_size);
/* Line `line` (frame line / views) with its files into the archive; the
 * order's claim (order.c) counts it once it is written. 0 or an errno. */
int write_archive_put(struct write_archive *archive, struct write_order *order, int64_t line,
		      const struct write_bundle *files, const char *text);
/* After the last line: the stream's tail, or the last tar file put in
 * place if it holds all its frames (else it is dropped, as one is when
 * the frames after it begin before it is whole). 0 or an errno. */
int write_archive_end(struct write_archive *archive, struct write_order *order);
/* Takes back a tar file not yet in place. Accepts NULL. */
void write_archive_destroy(struct write_archive *archive);
/* What the archive's last failure was writing, for the message. */
const char *write_archive_what(const struct write_archive *archive);

/* The manifest inside tar file `number`: "frames.first-KKKKKKKK.jsonl",
 * named after its first frame as the piece it is, so that the manifests
 * of several tar files extracted into one folder are apart, and
 * sdgc-merge joins them. */
void write_tar_manifest_name(int64_t number, int64_t per_tar, char *buf, size_t size);

/* ---- order.c ------------------------------------------------------------ */

/* Lines of frames [next, next + capacity) waiting for their turn; frame i
 * lives in entries[i % capacity]. */
struct write_order_entry {
	bool done;
	char *line; /* NULL for a frame that failed: nothing to append */
	struct write_bundle *files; /* with an archive: the frame's files */
};

struct write_order {
	pthread_mutex_t lock;
	pthread_cond_t room; /* signalled whenever `next` advances */
	int fd;              /* frames.jsonl, opened by the caller; -1: none */
	off_t size;          /* bytes of complete lines in the file */
	int echo_fd;         /* -1, or where each appended line is also written */
	int echo_error;      /* errno of a failed echo other than EPIPE; then no more */
	atomic_bool stdout_closed; /* the echo met EPIPE: the reader went away */
	struct write_archive *archive; /* NULL, or where each frame and line goes */
	int error;           /* errno of the first failed append; then no more */
	int64_t next, end;   /* next frame to append; one past the last */
	int64_t appended;
	int capacity;
	struct write_order_entry *entries;
};

bool write_order_init(struct write_order *order, int fd, int64_t first_index, int64_t frame_count,
		      int capacity);
void write_order_finish(struct write_order *order);

/* Hand over the line of frame `index` and, with an archive, its files
 * (ownership of both passes; NULL when the frame failed) and append every
 * frame whose turn has come. Waits while
 * `index` is `capacity` or more frames ahead of the next to append. Returns
 * 0, EINVAL for an index outside the run or given twice, or the errno of a
 * failed append, with *failed_index set to the frame whose line it was. */
int write_order_put(struct write_order *order, int64_t index, char *line,
		    struct write_bundle *files, int64_t *failed_index);

/* After the last put: append what is left in order, skipping frames that
 * never came. Same return as write_order_put. */
int write_order_drain(struct write_order *order, int64_t *failed_index);

/* Claim `lines` whole lines, `n` bytes of `text`: appended to the
 * manifest (if any; cut back to whole lines if that fails), counted and
 * echoed. The lock must be held (archive.c calls it from within a put). */
int write_order_claim(struct write_order *order, const char *text, size_t n, int64_t lines);

/* ---- The writer itself (write.c, prepare.c) ----------------------------- */

struct writer_thread {
	struct writer *writer;
	pthread_t thread;
	struct image_encoder *encoder;
	struct write_scratch scratch; /* converted pixels (formats.c) */
	double encode_s, write_s;
};

/* Threads wait at a gate until all are created, so a failed
 * pthread_create can send the others home without touching the ring. */
enum gate { GATE_WAIT, GATE_OPEN, GATE_ABORT };

struct writer {
	const struct plan *plan;
	struct ring *ring;
	const char *folder;
	const char *manifest_name;      /* frames.jsonl, or this shard's own */
	int64_t first_index, end_index; /* the frames of this run */
	enum write_mode mode;
	uint64_t seed;
	bool resuming, refused;
	int64_t resume_index;  /* the first frame to write */
	off_t manifest_size;   /* bytes kept in frames.jsonl */
	bool echo_lines;
	enum write_target target;
	const char *tar_pattern; /* tar files: the name of each in `folder` */
	int64_t frames_per_tar;
	char *folder_part;       /* tar files: the pattern's folder, malloc'd */
	struct write_archive *archive; /* the stream or tar files; NULL for a folder */
	int folder_fd;
	int output_fd[PLAN_OUT_COUNT]; /* -1 for disabled outputs */
	bool enabled[PLAN_OUT_COUNT];
	int manifest_fd;
	bool order_ready;
	struct write_order order;

	pthread_mutex_t lock; /* guards the gate and the first error */
	pthread_cond_t gate_changed;
	enum gate gate;
	atomic_bool failed;
	int error_errno;
	char error[512];
	int64_t failed_index;

	int thread_count;      /* started and not yet joined */
	int threads_allocated; /* entries of `threads`, each with an encoder */
	struct writer_thread *threads;
	bool lock_ready;
};

/* `what`: the error's text, where ELOOP (O_NOFOLLOW met a link) says so. */
void write_format_error(char *buf, size_t size, int error, const char *what);
/* Before the first frame: the output folder made or checked, its
 * identity compared, the manifest (or tar files) to resume scanned, and
 * for tar files their archive (prepare.c). */
bool write_prepare_folder(struct writer *w, char *err, size_t err_size);
/* The same for -o -: the tar stream. */
bool write_prepare_stream(struct writer *w, char *err, size_t err_size);
/* Where a tar's temporary manifest is made ($TMPDIR or /tmp), and an
 * unnamed file there for it (-1 with errno set). */
const char *write_scratch_folder(void);
int write_open_scratch(void);

#endif
