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

#include <dirent.h>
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

#include "clock.h"
#include "identity.h"
#include "image_io.h"
#include "write_internal.h"

/* ELOOP comes only from O_NOFOLLOW here (fs.c): the name is a link. */
void write_format_error(char *buf, size_t size, int error, const char *what)
{
	char why[128];
	snprintf(buf, size, "%s: %s", what, error == ELOOP ? "is a symbolic link, and sdgc writes "
		 "through none" : strerror_r(error, why, sizeof(why)));
}

/* ---- Errors ------------------------------------------------------------- */

/* Keep the first failure for write_finish, and raise the flag the renderer
 * polls only once the message is whole, so whoever sees the flag reads all
 * of it. */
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
	/* Cut a long message short rather than fail (a long folder name). */
	size_t n = strnlen(message, sizeof(slot->write_error) - 1);
	memcpy(slot->write_error, message, n);
	slot->write_error[n] = '\0';
}

/* ---- One frame ---------------------------------------------------------- */

static void output_name(const struct writer *w, char *buf, size_t size, const struct frame *frame,
			enum plan_output_kind kind)
{
	write_file_name(w->plan, frame, kind, buf, size);
}


/* What a failed append was writing: the manifest, or what the archive
 * says (standard output, a tar file, a scratch file in $TMPDIR). */
static void manifest_path(const struct writer *w, char *buf, size_t size)
{
	if (w->archive)
		snprintf(buf, size, "%s", write_archive_what(w->archive));
	else
		snprintf(buf, size, "%s/%s", w->folder, w->manifest_name);
}

/* The writer orders lines by (frame, view): line number `index * views +
 * view` of the whole dataset. With one camera that is the frame index. */
static int64_t line_of(const struct writer *w, const struct frame *frame)
{
	return frame->index * w->plan->camera_count + frame->view;
}

static int64_t frame_of_line(const struct writer *w, int64_t line)
{
	return line < 0 ? line : line / w->plan->camera_count;
}

/* A copy of an encoded file, for a tar: the encoder's buffer is reused by
 * the next encode, and the frame may wait for its turn. Its field in the
 * sample is the output's name and the file's extension, "depth.exr". */
static int keep_for_tar(const struct writer *w, struct write_bundle *bundle, enum plan_output_kind kind,
			const char *name, const void *data, size_t size)
{
	int i = bundle->count;
	if (!(bundle->data[i] = malloc(size > 0 ? size : 1)))
		return ENOMEM;
	memcpy(bundle->data[i], data, size);
	bundle->size[i] = size;
	snprintf(bundle->path[i], sizeof(bundle->path[i]), "%s/%s", plan_output_name(kind), name);
	snprintf(bundle->field[i], sizeof(bundle->field[i]), "%s.%s", plan_output_name(kind),
		 write_format_of(w->plan, kind).extension);
	bundle->count++;
	return 0;
}

/* Encode one output of the frame and put it in place, or with an archive
 * into the frame's bundle. */
static bool write_output(struct writer_thread *t, struct slot *slot, enum plan_output_kind kind,
			 struct write_bundle *bundle)
{
	struct writer *w = t->writer;
	struct write_format f = write_format_of(w->plan, kind);
	struct image_settings settings = write_settings_of(w->plan, &slot->frame);
	char name[WRITE_NAME_MAX], what[300], message[512];
	output_name(w, name, sizeof(name), &slot->frame, kind);
	snprintf(what, sizeof(what), "%s/%s/%s", w->folder, plan_output_name(kind), name);

	const void *data;
	size_t size;
	char why[190];
	double start = clock_seconds();
	const void *pixels = write_pixels(w->plan, slot, kind, &t->scratch);
	bool encoded = pixels && image_encode_with(t->encoder, f.format, &settings, slot->width,
						   slot->height, f.channels, f.type, pixels, &data,
						   &size, why, sizeof(why));
	if (!pixels)
		snprintf(why, sizeof(why), "out of memory");
	double encoded_at = clock_seconds();
	t->encode_s += encoded_at - start;
	if (!encoded) {
		snprintf(message, sizeof(message), "%s: %s", what, why);
		fail_slot(slot, EIO, message); /* no errno of its own: call it EIO */
		return false;
	}
	int error = bundle ? keep_for_tar(w, bundle, kind, name, data, size)
			   : write_file_at(w->output_fd[kind], name, data, size);
	t->write_s += clock_seconds() - encoded_at;
	if (error) {
		write_format_error(message, sizeof(message), error, what);
		fail_slot(slot, error, message);
		return false;
	}
	return true;
}

/* Take back the files of a frame that will not be claimed. */
static void remove_outputs(struct writer *w, const struct frame *frame, const bool placed[PLAN_OUT_COUNT])
{
	for (int k = 0; k < PLAN_OUT_COUNT; k++) {
		if (!placed[k])
			continue;
		char name[WRITE_NAME_MAX];
		output_name(w, name, sizeof(name), frame, (enum plan_output_kind)k);
		unlinkat(w->output_fd[k], name, 0);
	}
}

static void write_frame(struct writer_thread *t, struct slot *slot)
{
	struct writer *w = t->writer;
	int64_t index = slot->frame.index;
	slot->write_errno = 0;
	slot->write_error[0] = '\0';
	if (index < w->first_index || index >= w->end_index || slot->frame.view < 0 ||
	    slot->frame.view >= w->plan->camera_count) {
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
	struct write_bundle *files = NULL;
	if (ok && w->archive && !(files = calloc(1, sizeof(*files)))) {
		fail_slot(slot, ENOMEM, "out of memory for the frame's files");
		ok = false;
	}
	if (files)
		write_sample_key(w->plan, &slot->frame, files->key, sizeof files->key);
	/* A skipped frame has its line and no files (frame.h). */
	bool skipped = frame_skipped(w->plan, &slot->frame);
	const bool none[PLAN_OUT_COUNT] = {false};
	const bool *enabled = skipped ? none : w->enabled;
	for (int k = 0; ok && k < PLAN_OUT_COUNT; k++) {
		if (!enabled[k])
			continue;
		ok = write_output(t, slot, (enum plan_output_kind)k, files);
		placed[k] = ok && !files;
	}

	/* Build its manifest line, or clear up after it. */
	char *line = NULL;
	if (ok && !(line = write_frame_line(w->plan, slot, enabled))) {
		fail_slot(slot, ENOMEM, "cannot build the manifest line");
		ok = false;
	}
	if (failed_before) {
		fail_slot(slot, ECANCELED, "not written: an earlier frame failed");
	} else if (!ok) {
		remove_outputs(w, &slot->frame, placed);
		record_failure(w, slot->write_errno, index, slot->write_error);
	}

	/* Hand the line over; failed frames too, so later lines are not held. */
	if (!ok) {
		write_bundle_destroy(files);
		files = NULL;
	}
	int64_t bad_line = line_of(w, &slot->frame);
	int error = write_order_put(&w->order, bad_line, line, files, &bad_line);
	int64_t bad_index = frame_of_line(w, bad_line);
	if (error) {
		char message[800], what[700];
		manifest_path(w, what, sizeof what);
		write_format_error(message, sizeof(message), error, error == EINVAL ? "frame submitted twice" : what);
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
		write_format_error(err, err_size, ENOMEM, "cannot start the writer threads");
		return false;
	}
	w->threads_allocated = count;
	for (int i = 0; i < count; i++) {
		struct writer_thread *t = &w->threads[i];
		t->writer = w;
		t->encoder = image_encoder_create();
		int error = t->encoder ? pthread_create(&t->thread, NULL, writer_main, t) : ENOMEM;
		if (error) {
			write_format_error(err, err_size, error, "cannot start the writer threads");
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
	write_archive_destroy(w->archive);
	for (int i = 0; w->threads && i < w->threads_allocated; i++) {
		image_encoder_destroy(w->threads[i].encoder);
		free(w->threads[i].scratch.data);
	}
	free(w->threads);
	free(w->folder_part);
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

/* Tar files go into the pattern's folder ("." when it names none),
 * each named by its last part. */
static bool split_pattern(struct writer *w, const char *pattern)
{
	const char *slash = strrchr(pattern, '/');
	w->tar_pattern = slash ? slash + 1 : pattern;
	if (!slash)
		w->folder_part = strdup(".");
	else if (slash == pattern)
		w->folder_part = strdup("/");
	else
		w->folder_part = strndup(pattern, (size_t)(slash - pattern));
	w->folder = w->folder_part;
	return w->folder_part != NULL;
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
	w->resume_index = opts->first_index;
	w->mode = opts->mode;
	w->seed = opts->seed;
	w->echo_lines = opts->echo_lines;
	w->frames_per_tar = opts->frames_per_tar;
	char unused[8];
	write_target_of(opts->folder, &w->target, unused, sizeof unused); /* checked before */
	if (w->target == WRITE_TO_TAR_FILES && !split_pattern(w, opts->folder)) {
		free(w);
		return NULL;
	}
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
	enum write_target target;
	if (!plan || !opts || !ring)
		problem = "no plan, options or ring";
	else if (!opts->folder || !opts->folder[0])
		problem = "no output folder";
	else if (opts->first_index < 0 || opts->frame_count < 0 ||
		 opts->frame_count > INT64_MAX - opts->first_index ||
		 opts->first_index + opts->frame_count > INT64_MAX / plan->camera_count)
		problem = "frame indices out of range";
	else if (opts->writer_count < 1)
		problem = "at least one writer thread is needed";
	else if (!write_target_of(opts->folder, &target, err, err_size))
		return false;
	else if (target == WRITE_TO_TAR_FILES && (opts->frames_per_tar < 1 ||
						 opts->first_index % opts->frames_per_tar != 0))
		problem = "tar files need frames_per_tar >= 1 and a first frame that is a multiple of it";
	if (problem)
		snprintf(err, err_size, "%s", problem);
	return problem == NULL;
}

struct writer *write_start(const struct plan *plan, const struct write_options *opts,
			   struct ring *ring, char *err, size_t err_size)
{
	if (!check_options(plan, opts, ring, err, err_size)) {
		errno = EINVAL;
		return NULL;
	}
	struct writer *w = create(plan, opts, ring);
	if (!w) {
		write_format_error(err, err_size, ENOMEM, "cannot start the writer");
		errno = ENOMEM;
		return NULL;
	}
	if (!(w->target == WRITE_TO_STREAM ? write_prepare_stream(w, err, err_size)
					   : write_prepare_folder(w, err, err_size)))
		goto fail;
	int64_t views = plan->camera_count;
	if (!write_order_init(&w->order, w->manifest_fd, w->resume_index * views,
			      (w->end_index - w->resume_index) * views, ring_slot_count(ring))) {
		write_format_error(err, err_size, ENOMEM, "cannot start the writer");
		goto fail;
	}
	w->order_ready = true;
	w->order.size = w->manifest_size;
	w->order.echo_fd = w->echo_lines && w->target != WRITE_TO_STREAM ? STDOUT_FILENO : -1;
	w->order.archive = w->archive;
	w->first_index = w->resume_index; /* frames before it are done: never written */
	if (!start_threads(w, opts->writer_count, err, err_size))
		goto fail;
	return w;
fail:;
	bool refused = w->refused;
	destroy(w);
	errno = refused ? EEXIST : EIO;
	return NULL;
}

int64_t write_resume_index(const struct writer *writer)
{
	return writer->resume_index;
}

bool write_stdout_closed(const struct writer *writer)
{
	return writer && atomic_load(&writer->order.stdout_closed);
}

bool write_failed(const struct writer *writer)
{
	return writer && atomic_load(&writer->failed);
}

/* ---- Finish ------------------------------------------------------------- */

/* The end of the archive: the stream's manifest, whose lines waited in
 * a scratch file, and its end, or the last tar file put in place. Not
 * after a failure: a reader must not take a cut-short stream for a whole
 * one (tar(1) reports a stream without its end), and the tar file being
 * written is dropped. */
static void finish_archive(struct writer *w)
{
	if (w->order.error || atomic_load(&w->failed))
		return;
	pthread_mutex_lock(&w->order.lock);
	int error = write_archive_end(w->archive, &w->order);
	pthread_mutex_unlock(&w->order.lock);
	if (error == EPIPE && w->target == WRITE_TO_STREAM) {
		atomic_store(&w->order.stdout_closed, true);
	} else if (error) {
		char message[800], what[700];
		manifest_path(w, what, sizeof what);
		write_format_error(message, sizeof(message), error, what);
		record_failure(w, error, frame_of_line(w, w->order.next), message);
	}
}

/* Lines still in the window, then the archive's end or the manifest file
 * closed. */
static void close_manifest(struct writer *w)
{
	char message[800], what[700];
	int64_t bad_line = -1;
	int error = write_order_drain(&w->order, &bad_line);
	int64_t bad_index = frame_of_line(w, bad_line);
	manifest_path(w, what, sizeof what);
	if (error) {
		write_format_error(message, sizeof(message), error, what);
		record_failure(w, error, bad_index, message);
	}
	if (w->archive)
		finish_archive(w);
	int fd = w->manifest_fd;
	w->manifest_fd = -1;
	if (fd >= 0 && close(fd) != 0) {
		error = errno;
		manifest_path(w, what, sizeof what);
		write_format_error(message, sizeof(message), error, what);
		record_failure(w, error, frame_of_line(w, w->order.next), message);
	}
}

bool write_finish(struct writer *writer, struct write_summary *summary)
{
	struct write_summary s = {0, 0.0, 0.0, 0, "", -1, false};
	if (!writer) {
		snprintf(s.error, sizeof(s.error), "no writer");
		if (summary)
			*summary = s;
		return false;
	}
	join_threads(writer);
	close_manifest(writer);
	if (writer->order.echo_error) {
		char message[256];
		write_format_error(message, sizeof(message), writer->order.echo_error, "standard output");
		record_failure(writer, writer->order.echo_error, frame_of_line(writer, writer->order.next), message);
	}
	for (int i = 0; i < writer->threads_allocated; i++) {
		s.encode_s += writer->threads[i].encode_s;
		s.write_s += writer->threads[i].write_s;
	}
	s.frames_written = writer->order.appended / writer->plan->camera_count;
	s.stdout_closed = atomic_load(&writer->order.stdout_closed);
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
