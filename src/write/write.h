/* write.h: the writer threads, the last stage of the pipeline.
 *
 * The writer turns rendered slots into files. write_start prepares the
 * output folder and starts `writer_count` threads; each loops
 *
 *     ring_take -> encode and write the frame's files -> manifest -> ring_release
 *
 * until the ring is closed and drained; write_finish joins them.
 *
 * Two promises (docs/design.md, decision 6):
 *   - Nothing half-written is ever claimed. Each file is written under a
 *     temporary name in its folder (".00000012.png.tmp") and renamed into
 *     place; a frame's line is appended to frames.jsonl only after all its
 *     files are in place. A frame that fails leaves no file and no line.
 *   - The manifest is the same whatever the number of writers: lines are
 *     appended in frame index order (a small reorder buffer holds lines that
 *     finish early), and everything in a line comes from the slot. With the
 *     plan's named views a slot is one view of a frame and has its own line;
 *     the lines go in (index, view) order, the views as the plan lists them.
 *
 * The producer must submit frames first_index, first_index + 1, ... in
 * order (with views, every view of a frame in the plan's order before the
 * next frame), each once, stopping wherever it likes: a writer whose frame is far
 * ahead waits for the earlier ones to be appended, so a frame that is never
 * submitted while later ones are would stall the writers. A frame outside
 * [first_index, first_index + frame_count), or one submitted twice, fails
 * the run with EINVAL.
 *
 * Errors (ENOSPC, EIO, a failed encode) never stop the process: a writer
 * thread stores the errno and message in the slot (slot.h) and in the
 * writer; write_failed() lets the render loop stop early, and write_finish
 * reports the first error. Frames taken after a failure are not written.
 *
 * Layout of the output folder, for the outputs the plan enables:
 *     classes.json           the class table: written atomically when absent;
 *                            when present (another shard wrote it) it must be
 *                            identical, or the run refuses to mix datasets
 *     dataset.json           scene hash, seed, sdgc version, command line: the
 *                            same from every shard, or the run refuses
 *     frames.jsonl           one JSON object per finished frame (or the
 *                            shard's own manifest_name)
 *     rgb/00000012.png       8-bit sRGB (or .jpg; or .exr, linear)
 *     semantic/00000012.png  class ids, 8-bit unless an id is above 255
 *     instance/00000012.png  instance ids, 8- or 16-bit by the scene
 *     depth/00000012.exr     float32 metres, +inf where rays escaped (or
 *                            .png, 16-bit millimetres, 0 where they escaped)
 * and with named views the view's name before the extension in each,
 * rgb/00000012.left.png, with dataset.json listing the views.
 * With the folder "-", the same files go, in frame order, into one tar on
 * standard output, each line a WebDataset sample (00000012.rgb.png ...
 * 00000012.json) with the folder layout's names as hard links, and the
 * manifest last (samples.c). With a pattern such as "shards/%06d.tar"
 * they go into tar files of frames_per_tar frames each, laid out alike,
 * each put in place once whole, beside classes.json and dataset.json
 * (archive.c).
 *
 * With echo_lines, each line is also written to standard output once it
 * is in the manifest (with tar files, once its tar file is in place);
 * EPIPE there (or on the tar stream) is no error of the run's:
 * write_stdout_closed() turns true and the renderer stops. */
#ifndef SDGC_WRITE_H
#define SDGC_WRITE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "plan.h"
#include "ring.h"

/* What to do when the folder already holds this run's manifest (its
 * frames.jsonl, or its shard's own): refuse to mix two runs, continue the
 * one that is there, or start it again. A dataset.json or classes.json of
 * another dataset is refused in every mode but WRITE_FORCE. A folder
 * without either is started afresh in every mode. */
enum write_mode { WRITE_NEW, WRITE_RESUME, WRITE_FORCE };

/* Where a run writes (write_target_of tells from the -o value). */
enum write_target {
	WRITE_TO_FOLDER,    /* the folder layout */
	WRITE_TO_STREAM,    /* "-": one tar in the sample layout on standard output */
	WRITE_TO_TAR_FILES, /* "DIR/%06d.tar": tar files of frames_per_tar frames */
};

/* Which target `output` names: "-" the stream; a path whose last part
 * ends in ".tar" and holds a '%' a pattern of tar files, which must then
 * hold exactly one "%d" conversion, with an optional 0 flag and width
 * ("%06d": the tar file's number), and "%%" for a percent sign; anything
 * else a folder. False, with the reason in `err`, for a bad pattern. */
bool write_target_of(const char *output, enum write_target *target, char *err, size_t err_size);

/* The name of tar file `number` by `pattern` (its last part). */
void write_tar_name(const char *pattern, int64_t number, char *buf, size_t size);

struct write_options {
	const char *folder;  /* output (already resolved: -o or plan->output.folder): a
	                        folder, "-" or a pattern of tar files (write_target_of) */
	int64_t first_index; /* index of the first frame of the run, >= 0 */
	int64_t frame_count;
	int writer_count;    /* >= 1 */
	const char *manifest_name; /* "frames.jsonl", or a shard's own; NULL = "frames.jsonl" */
	enum write_mode mode;
	uint64_t seed;       /* recorded in dataset.json */
	bool echo_lines;     /* also print each manifest line on standard output */
	int64_t frames_per_tar; /* tar files: frames in each; first_index a multiple of it */
};

struct write_summary {
	int64_t frames_written;  /* frames appended to frames.jsonl (lines / views) */
	double encode_s, write_s; /* summed over the writer threads */
	int error_errno;         /* of the first failure; 0 if none (or no errno) */
	char error[512];         /* the first failure's message, "" if none */
	int64_t failed_index;    /* the frame of the first failure, -1 if none */
	bool stdout_closed;      /* standard output went away (EPIPE) */
};

struct writer;

/* Creates the folder tree (folder/ and a folder per enabled output),
 * writes classes.json and dataset.json, opens frames.jsonl and starts the
 * threads. The plan and ring must outlive the writer. Returns NULL with a
 * message in `err` on failure, and errno EEXIST when the folder holds a
 * dataset that `mode` does not allow writing into.
 *
 * WRITE_RESUME trusts frames.jsonl and nothing else: the whole lines at its
 * start that name frames first_index, first_index + 1, ... are kept, and
 * anything after them (a frame after a gap, a torn line) is cut off and
 * rendered again, which gives the same bytes. The folder's dataset.json
 * must be the one this run would write. */
struct writer *write_start(const struct plan *plan, const struct write_options *opts,
			   struct ring *ring, char *err, size_t err_size);

/* The first frame the renderer must submit: first_index, or with
 * WRITE_RESUME the first frame the manifest does not hold yet. */
int64_t write_resume_index(const struct writer *writer);

/* True once standard output was closed under the run (EPIPE: `| head`):
 * the renderer should stop as it does for a signal. */
bool write_stdout_closed(const struct writer *writer);

/* True once any frame failed; the renderer should stop early. */
bool write_failed(const struct writer *writer);

/* Call after ring_close: joins the threads, closes the manifest and frees
 * the writer (NULL is accepted and reports failure). `summary` may be
 * NULL. Returns false if any frame failed. */
bool write_finish(struct writer *writer, struct write_summary *summary);

/* A frame's "lights" as its manifest line has them (a jansson array, new;
 * NULL when memory runs out): `sdgc --plan` prints the very same, so what
 * it shows is what the renderer gets. */
struct json_t;
struct json_t *write_lights_json(const struct frame *frame);

#endif
