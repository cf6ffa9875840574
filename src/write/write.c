/* write.c: the writer threads: slots in, files and manifest lines out.
 *
 * Each thread loops: take a rendered slot from the ring, encode each
 * enabled output into memory, write it atomically into its folder, hand
 * the frame's manifest line to the reorder buffer, and give the slot back.
 * Threads share nothing but the ring, the reorder buffer and the record of
 * the first error; each owns its encoder and its timers.
 *
 * A failure is the frame's, not the process's: the thread records errno
 * and message in the slot and in the writer, removes the files of that
 * frame it had already put in place (they would be unclaimed anyway), and
 * carries on draining the ring without writing, so the renderer, which
 * polls write_failed(), can stop and the run can end cleanly through main. */
#include "write.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "image_io.h"
#include "write_internal.h"

/* How each output is encoded. */
static const struct output_format {
	enum image_format format;
	int channels;
	enum image_type type;
	const char *extension;
} output_formats[PLAN_OUT_COUNT] = {
	[PLAN_OUT_RGB] = {IMAGE_PNG, 3, IMAGE_U8, "png"},
	[PLAN_OUT_SEMANTIC] = {IMAGE_PNG, 1, IMAGE_U8, "png"},
	[PLAN_OUT_INSTANCE] = {IMAGE_PNG, 1, IMAGE_U16, "png"},
	[PLAN_OUT_DEPTH] = {IMAGE_EXR, 1, IMAGE_F32, "exr"},
};

struct writer_thread {
	struct writer *writer;
	pthread_t thread;
	struct image_encoder *encoder;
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

static double now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static void format_error(char *buf, size_t size, int error, const char *what)
{
	char why[128];
	snprintf(buf, size, "%s: %s", what, strerror_r(error, why, sizeof(why)));
}

/* ---- Errors ------------------------------------------------------------- */

/* Keep the first failure for write_finish, and raise the flag the renderer
 * polls. The message is built whole before it is stored (style.md). */
static void record_failure(struct writer *w, int error, int64_t index, const char *message)
{
	pthread_mutex_lock(&w->lock);
	if (!atomic_load(&w->failed)) {
		w->error_errno = error;
		w->failed_index = index;
		snprintf(w->error, sizeof(w->error), "frame %" PRId64 ": %s", index, message);
		atomic_store(&w->failed, true);
	}
	pthread_mutex_unlock(&w->lock);
}

static void fail_slot(struct slot *slot, int error, const char *message)
{
	slot->write_errno = error;
	snprintf(slot->write_error, sizeof(slot->write_error), "%s", message);
}

/* ---- One frame ---------------------------------------------------------- */

static const void *output_pixels(const struct slot *slot, enum plan_output_kind kind)
{
	switch (kind) {
	case PLAN_OUT_RGB: return slot->rgb;
	case PLAN_OUT_SEMANTIC: return slot->semantic;
	case PLAN_OUT_INSTANCE: return slot->instance;
	case PLAN_OUT_DEPTH: return slot->depth;
	case PLAN_OUT_COUNT: break;
	}
	return NULL;
}

static void output_name(char *buf, size_t size, int64_t index, enum plan_output_kind kind)
{
	snprintf(buf, size, "%08" PRId64 ".%s", index, output_formats[kind].extension);
}

/* Encode one output of the frame and put it in place. */
static bool write_output(struct writer_thread *t, struct slot *slot, enum plan_output_kind kind)
{
	struct writer *w = t->writer;
	const struct output_format *f = &output_formats[kind];
	char name[32], what[64], message[256];
	output_name(name, sizeof(name), slot->frame.index, kind);
	snprintf(what, sizeof(what), "%s/%s", plan_output_name(kind), name);

	const void *data;
	size_t size;
	char why[190];
	double start = now_s();
	bool encoded = image_encode(t->encoder, f->format, slot->width, slot->height, f->channels,
				    f->type, output_pixels(slot, kind), &data, &size, why, sizeof(why));
	double encoded_at = now_s();
	t->encode_s += encoded_at - start;
	if (!encoded) {
		snprintf(message, sizeof(message), "%s: %s", what, why);
		fail_slot(slot, EIO, message); /* no errno of its own: call it EIO */
		return false;
	}
	int error = write_file_at(w->output_fd[kind], name, data, size);
	t->write_s += now_s() - encoded_at;
	if (error) {
		format_error(message, sizeof(message), error, what);
		fail_slot(slot, error, message);
		return false;
	}
	return true;
}

/* Take back the files of a frame that will not be claimed. */
static void remove_outputs(struct writer *w, int64_t index, const bool placed[PLAN_OUT_COUNT])
{
	for (int k = 0; k < PLAN_OUT_COUNT; k++) {
		if (!placed[k])
			continue;
		char name[32];
		output_name(name, sizeof(name), index, (enum plan_output_kind)k);
		unlinkat(w->output_fd[k], name, 0);
	}
}

static void write_frame(struct writer_thread *t, struct slot *slot)
{
	struct writer *w = t->writer;
	int64_t index = slot->frame.index;
	slot->write_errno = 0;
	slot->write_error[0] = '\0';
	if (index < w->first_index || index >= w->end_index) {
		/* A caller's bug; fail the run rather than write stray files. */
		fail_slot(slot, EINVAL, "frame index outside the run");
		record_failure(w, EINVAL, index, slot->write_error);
		return;
	}

	/* Write the frame's files, unless an earlier frame has failed: then
	 * the run is over and only the ring needs draining. */
	bool failed_before = atomic_load(&w->failed);
	bool ok = !failed_before;
	bool placed[PLAN_OUT_COUNT] = {false};
	for (int k = 0; ok && k < PLAN_OUT_COUNT; k++) {
		if (!w->enabled[k])
			continue;
		ok = write_output(t, slot, (enum plan_output_kind)k);
		placed[k] = ok;
	}

	/* Build its manifest line, or clear up after it. */
	char *line = NULL;
	if (ok && !(line = write_frame_line(w->plan, slot, w->enabled))) {
		fail_slot(slot, ENOMEM, "cannot build the manifest line");
		ok = false;
	}
	if (failed_before) {
		fail_slot(slot, ECANCELED, "not written: an earlier frame failed");
	} else if (!ok) {
		remove_outputs(w, index, placed);
		record_failure(w, slot->write_errno, index, slot->write_error);
	}

	/* Hand the line over; failed frames too, so later lines are not held. */
	int64_t bad_index = index;
	int error = write_order_put(&w->order, index, line, &bad_index);
	if (error) {
		char message[256];
		format_error(message, sizeof(message), error,
			     error == EINVAL ? "frame submitted twice" : "frames.jsonl");
		record_failure(w, error, bad_index, message);
	}
}

static void *writer_main(void *arg)
{
	struct writer_thread *t = arg;
	struct writer *w = t->writer;
	pthread_mutex_lock(&w->lock);
	while (w->gate == GATE_WAIT)
		pthread_cond_wait(&w->gate_changed, &w->lock);
	bool go = w->gate == GATE_OPEN;
	pthread_mutex_unlock(&w->lock);
	if (!go)
		return NULL;

	struct slot *slot;
	while ((slot = ring_take(w->ring))) {
		write_frame(t, slot);
		ring_release(w->ring, slot);
	}
	return NULL;
}

/* ---- Start -------------------------------------------------------------- */

/* folder/, a folder per enabled output, classes.json, frames.jsonl. */
static bool prepare_folder(struct writer *w, char *err, size_t err_size)
{
	char what[300];
	int error = write_make_folders(w->folder);
	if (error || (w->folder_fd = open(w->folder, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0) {
		snprintf(what, sizeof(what), "cannot create output folder %s", w->folder);
		format_error(err, err_size, error ? error : errno, what);
		return false;
	}
	for (int k = 0; k < PLAN_OUT_COUNT; k++) {
		if (!w->enabled[k])
			continue;
		const char *name = plan_output_name((enum plan_output_kind)k);
		if ((w->output_fd[k] = write_open_folder(w->folder_fd, name)) < 0) {
			snprintf(what, sizeof(what), "cannot create folder %s/%s", w->folder, name);
			format_error(err, err_size, errno, what);
			return false;
		}
	}
	char *classes = write_classes_json(w->plan);
	error = classes ? write_shared_file_at(w->folder_fd, "classes.json", classes, strlen(classes)) : ENOMEM;
	free(classes);
	if (error == EEXIST) {
		snprintf(err, err_size, "%s/classes.json holds another class table: "
			 "refusing to mix two datasets in one folder", w->folder);
		return false;
	}
	if (error) {
		snprintf(what, sizeof(what), "%s/classes.json", w->folder);
		format_error(err, err_size, error, what);
		return false;
	}
	w->manifest_fd = openat(w->folder_fd, w->manifest_name, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
	if (w->manifest_fd < 0) {
		snprintf(what, sizeof(what), "%s/%s", w->folder, w->manifest_name);
		format_error(err, err_size, errno, what);
		return false;
	}
	return true;
}

static void open_gate(struct writer *w, enum gate gate)
{
	pthread_mutex_lock(&w->lock);
	w->gate = gate;
	pthread_cond_broadcast(&w->gate_changed);
	pthread_mutex_unlock(&w->lock);
}

static void join_threads(struct writer *w)
{
	for (int i = 0; i < w->thread_count; i++)
		pthread_join(w->threads[i].thread, NULL);
	w->thread_count = 0;
}

static bool start_threads(struct writer *w, int count, char *err, size_t err_size)
{
	w->threads = calloc((size_t)count, sizeof(*w->threads));
	if (!w->threads) {
		format_error(err, err_size, ENOMEM, "cannot start the writer threads");
		return false;
	}
	w->threads_allocated = count;
	for (int i = 0; i < count; i++) {
		struct writer_thread *t = &w->threads[i];
		t->writer = w;
		t->encoder = image_encoder_create();
		int error = t->encoder ? pthread_create(&t->thread, NULL, writer_main, t) : ENOMEM;
		if (error) {
			format_error(err, err_size, error, "cannot start the writer threads");
			open_gate(w, GATE_ABORT);
			join_threads(w);
			return false;
		}
		w->thread_count = i + 1;
	}
	open_gate(w, GATE_OPEN);
	return true;
}

static void destroy(struct writer *w)
{
	if (!w)
		return;
	for (int i = 0; w->threads && i < w->threads_allocated; i++)
		image_encoder_destroy(w->threads[i].encoder);
	free(w->threads);
	if (w->order_ready)
		write_order_finish(&w->order);
	if (w->manifest_fd >= 0)
		close(w->manifest_fd);
	for (int k = 0; k < PLAN_OUT_COUNT; k++)
		if (w->output_fd[k] >= 0)
			close(w->output_fd[k]);
	if (w->folder_fd >= 0)
		close(w->folder_fd);
	if (w->lock_ready) {
		pthread_cond_destroy(&w->gate_changed);
		pthread_mutex_destroy(&w->lock);
	}
	free(w);
}

static struct writer *create(const struct plan *plan, const struct write_options *opts,
			     struct ring *ring)
{
	struct writer *w = calloc(1, sizeof(*w));
	if (!w)
		return NULL;
	w->plan = plan;
	w->ring = ring;
	w->folder = opts->folder;
	w->manifest_name = opts->manifest_name ? opts->manifest_name : "frames.jsonl";
	w->first_index = opts->first_index;
	w->end_index = opts->first_index + opts->frame_count;
	w->folder_fd = w->manifest_fd = -1;
	for (int k = 0; k < PLAN_OUT_COUNT; k++) {
		w->output_fd[k] = -1;
		w->enabled[k] = plan->output.enabled[k];
	}
	w->failed_index = -1;
	atomic_init(&w->failed, false);
	if (pthread_mutex_init(&w->lock, NULL) != 0) {
		free(w);
		return NULL;
	}
	if (pthread_cond_init(&w->gate_changed, NULL) != 0) {
		pthread_mutex_destroy(&w->lock);
		free(w);
		return NULL;
	}
	w->lock_ready = true;
	return w;
}

static bool check_options(const struct plan *plan, const struct write_options *opts,
			  const struct ring *ring, char *err, size_t err_size)
{
	const char *problem = NULL;
	if (!plan || !opts || !ring)
		problem = "no plan, options or ring";
	else if (!opts->folder || !opts->folder[0])
		problem = "no output folder";
	else if (opts->first_index < 0 || opts->frame_count < 0 ||
		 opts->frame_count > INT64_MAX - opts->first_index)
		problem = "frame indices out of range";
	else if (opts->writer_count < 1)
		problem = "at least one writer thread is needed";
	if (problem)
		snprintf(err, err_size, "%s", problem);
	return problem == NULL;
}

struct writer *write_start(const struct plan *plan, const struct write_options *opts,
			   struct ring *ring, char *err, size_t err_size)
{
	if (!check_options(plan, opts, ring, err, err_size))
		return NULL;
	struct writer *w = create(plan, opts, ring);
	if (!w) {
		format_error(err, err_size, ENOMEM, "cannot start the writer");
		return NULL;
	}
	if (!prepare_folder(w, err, err_size))
		goto fail;
	if (!write_order_init(&w->order, w->manifest_fd, opts->first_index, opts->frame_count,
			      ring_slot_count(ring))) {
		format_error(err, err_size, ENOMEM, "cannot start the writer");
		goto fail;
	}
	w->order_ready = true;
	if (!start_threads(w, opts->writer_count, err, err_size))
		goto fail;
	return w;
fail:
	destroy(w);
	return NULL;
}

bool write_failed(const struct writer *writer)
{
	return writer && atomic_load(&writer->failed);
}

/* ---- Finish ------------------------------------------------------------- */

/* Lines still in the window, then the file itself. */
static void close_manifest(struct writer *w)
{
	char message[256];
	int64_t bad_index = -1;
	int error = write_order_drain(&w->order, &bad_index);
	if (error) {
		format_error(message, sizeof(message), error, "frames.jsonl");
		record_failure(w, error, bad_index, message);
	}
	int fd = w->manifest_fd;
	w->manifest_fd = -1;
	if (close(fd) != 0) {
		error = errno;
		format_error(message, sizeof(message), error, "frames.jsonl");
		record_failure(w, error, w->order.next, message);
	}
}

bool write_finish(struct writer *writer, struct write_summary *summary)
{
	struct write_summary s = {0, 0.0, 0.0, 0, "", -1};
	if (!writer) {
		snprintf(s.error, sizeof(s.error), "no writer");
		if (summary)
			*summary = s;
		return false;
	}
	join_threads(writer);
	close_manifest(writer);
	for (int i = 0; i < writer->threads_allocated; i++) {
		s.encode_s += writer->threads[i].encode_s;
		s.write_s += writer->threads[i].write_s;
	}
	s.frames_written = writer->order.appended;
	bool ok = !atomic_load(&writer->failed);
	if (!ok) {
		s.error_errno = writer->error_errno;
		s.failed_index = writer->failed_index;
		snprintf(s.error, sizeof(s.error), "%s", writer->error);
	}
	if (summary)
		*summary = s;
	destroy(writer);
	return ok;
}
