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
	bool tar_mode;         /* -o -: everything goes into `tar` on stdout */
	struct write_tar *tar;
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


/* ELOOP comes only from O_NOFOLLOW here (fs.c): the name is a link. */
static void format_error(char *buf, size_t size, int error, const char *what)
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

static const char *scratch_folder(void);

/* What a failed append or close was writing: the manifest, or with a tar
 * stream its scratch file in $TMPDIR for a line (`line`), and standard
 * output for a frame's files. */
static void manifest_path(const struct writer *w, bool line, char *buf, size_t size)
{
	if (!w->tar)
		snprintf(buf, size, "%s/%s", w->folder, w->manifest_name);
	else if (line)
		snprintf(buf, size, "%s: the tar stream's temporary frames.jsonl", scratch_folder());
	else
		snprintf(buf, size, "standard output");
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

/* A copy of an encoded file, for the tar stream: the encoder's buffer is
 * reused by the next encode, and the frame may wait for its turn. */
static int keep_for_tar(struct write_bundle *bundle, enum plan_output_kind kind, const char *name,
			const void *data, size_t size)
{
	int i = bundle->count;
	if (!(bundle->data[i] = malloc(size > 0 ? size : 1)))
		return ENOMEM;
	memcpy(bundle->data[i], data, size);
	bundle->size[i] = size;
	snprintf(bundle->path[i], sizeof(bundle->path[i]), "%s/%s", plan_output_name(kind), name);
	bundle->count++;
	return 0;
}

/* Encode one output of the frame and put it in place, or with a tar
 * stream into the frame's bundle. */
static bool write_output(struct writer_thread *t, struct slot *slot, enum plan_output_kind kind,
			 struct write_bundle *bundle)
{
	struct writer *w = t->writer;
	struct write_format f = write_format_of(w->plan, kind);
	struct image_settings settings = write_settings_of(w->plan);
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
	int error = bundle ? keep_for_tar(bundle, kind, name, data, size)
			   : write_file_at(w->output_fd[kind], name, data, size);
	t->write_s += clock_seconds() - encoded_at;
	if (error) {
		format_error(message, sizeof(message), error, what);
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
	if (ok && w->tar && !(files = calloc(1, sizeof(*files)))) {
		fail_slot(slot, ENOMEM, "out of memory for the frame's files");
		ok = false;
	}
	for (int k = 0; ok && k < PLAN_OUT_COUNT; k++) {
		if (!w->enabled[k])
			continue;
		ok = write_output(t, slot, (enum plan_output_kind)k, files);
		placed[k] = ok && !files;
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
		char message[400], what[300];
		manifest_path(w, w->order.error_in_line, what, sizeof what);
		format_error(message, sizeof(message), error, error == EINVAL ? "frame submitted twice" : what);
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

/* A small file of the folder, whole and NUL-terminated; NULL when it
 * cannot be read (errno ENOENT when it is not there). */
static char *read_at(int dir_fd, const char *name)
{
	int fd = openat(dir_fd, name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
	if (fd < 0)
		return NULL;
	size_t used = 0, capacity = 4096;
	char *text = malloc(capacity);
	ssize_t n = 0;
	while (text && (n = read(fd, text + used, capacity - used - 1)) > 0) {
		used += (size_t)n;
		if (capacity - used < 2) {
			char *grown = realloc(text, capacity *= 2);
			if (!grown)
				free(text);
			text = grown;
		}
	}
	int error = n < 0 ? errno : 0;
	close(fd);
	if (!text || error) {
		free(text);
		errno = error ? error : ENOMEM;
		return NULL;
	}
	text[used] = '\0';
	return text;
}

/* A refusal to write into the folder; write_start turns it into EEXIST. */
static bool refuse(struct writer *w, char *err, size_t err_size, const char *why)
{
	snprintf(err, err_size, "%s %s", w->folder, why);
	w->refused = true;
	return false;
}

/* Does the folder hold a manifest (frames*.jsonl, any piece's)? Its name
 * goes in `name`. */
static bool holds_manifest(struct writer *w, char *name, size_t size)
{
	int fd = openat(w->folder_fd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	DIR *dir = fd >= 0 ? fdopendir(fd) : NULL;
	if (!dir) {
		if (fd >= 0)
			close(fd);
		return false;
	}
	bool found = false;
	for (struct dirent *e; !found && (e = readdir(dir));) {
		size_t n = strlen(e->d_name);
		found = strncmp(e->d_name, "frames", 6) == 0 && n > 6 && strcmp(e->d_name + n - 6, ".jsonl") == 0;
		if (found)
			snprintf(name, size, "%s", e->d_name);
	}
	closedir(dir);
	return found;
}

/* The identity file `name` in the folder against this run's: true when it
 * is absent (*present false) or the same; else a refusal naming the part
 * that differs. */
static bool same_identity(struct writer *w, const char *name, const char *dataset, bool *present,
			  char *err, size_t err_size)
{
	char *old = read_at(w->folder_fd, name), why[1024];
	*present = old != NULL;
	bool same = !old || identity_same(dataset, "here", old, "in the folder", why, sizeof why);
	free(old);
	if (same)
		return true;
	char what[1400];
	snprintf(what, sizeof what, "holds another dataset (%s): %s; choose another folder, or --force "
		 "writes over it", name, why);
	return refuse(w, err, err_size, what);
}

/* This piece's own record of its identity, beside its manifest
 * (frames.shard-00001-of-00004.dataset.json), so sdgc-merge can tell a
 * piece made with other settings even after --force replaced the
 * folder's dataset.json. NULL for a whole run: its identity is the
 * folder's. */
static const char *piece_identity_name(const struct writer *w, char *buf, size_t size)
{
	size_t n = strlen(w->manifest_name);
	if (strcmp(w->manifest_name, "frames.jsonl") == 0 || n < 6 || n + 8 > size)
		return NULL;
	snprintf(buf, size, "%.*s.dataset.json", (int)(n - 6), w->manifest_name);
	return buf;
}

/* The folder's dataset is this run's, or the run may not write into it
 * (unless --force): its dataset.json and this piece's record must hold
 * this run's identity, and manifests without a dataset.json are of an
 * unknown one. *present says dataset.json is there already. */
static bool check_dataset(struct writer *w, const char *dataset, bool *present, char *err,
			  size_t err_size)
{
	char piece[300], manifest[256];
	const char *own = piece_identity_name(w, piece, sizeof piece);
	bool own_present;
	*present = false;
	if (w->mode == WRITE_FORCE)
		return true;
	if (!same_identity(w, "dataset.json", dataset, present, err, err_size) ||
	    (own && !same_identity(w, own, dataset, &own_present, err, err_size)))
		return false;
	if (*present || !holds_manifest(w, manifest, sizeof manifest))
		return true;
	char why[400];
	snprintf(why, sizeof why, "holds frames (%s) but no dataset.json, so what made them cannot be "
		 "known: choose another folder, or --force writes over it", manifest);
	return refuse(w, err, err_size, why);
}

/* dataset.json, when the folder has none yet (or with --force), and this
 * piece's own record. Two pieces starting at once may race to create
 * dataset.json: the loser compares its identity with the winner's. */
static bool put_dataset(struct writer *w, const char *dataset, bool present, char *err,
			size_t err_size)
{
	char piece[300], what[300];
	const char *own = piece_identity_name(w, piece, sizeof piece), *name = "dataset.json";
	size_t n = strlen(dataset);
	int error = present ? 0 : w->mode == WRITE_FORCE ? write_file_at(w->folder_fd, name, dataset, n)
							: write_shared_file_at(w->folder_fd, name, dataset, n);
	bool raced;
	if (error == EEXIST)
		return same_identity(w, name, dataset, &raced, err, err_size);
	if (!error && own)
		error = write_file_at(w->folder_fd, name = own, dataset, n);
	if (error) {
		snprintf(what, sizeof(what), "%s/%s", w->folder, name);
		format_error(err, err_size, error, what);
	}
	return !error;
}

/* This run's own manifest already there: the run was made before, and
 * only --resume (continue it) or --force (start it again) may touch it.
 * Other shards' manifests in the folder are theirs, and no concern. */
static bool check_manifest(struct writer *w, char *err, size_t err_size)
{
	if (faccessat(w->folder_fd, w->manifest_name, F_OK, 0) != 0)
		return true;
	if (w->mode == WRITE_NEW) {
		char why[200];
		snprintf(why, sizeof(why), "already holds a dataset (%s): --resume continues it, "
			 "--force writes over it", w->manifest_name);
		return refuse(w, err, err_size, why);
	}
	w->resuming = w->mode == WRITE_RESUME;
	return true;
}

/* Keep the lines of the frames already done, cut off the rest, and place
 * the file's end where the next line goes. */
static bool resume_manifest(struct writer *w, char *err, size_t err_size)
{
	char what[300];
	struct write_resume r;
	int error = write_scan_manifest(w->manifest_fd, w->first_index, w->end_index, w->plan, &r);
	if (!error && r.starts_at >= 0 && r.starts_at != w->first_index) {
		snprintf(what, sizeof(what), "holds frames from %" PRId64 " on, and this run starts at "
			 "%" PRId64 ": resume with the same --first", r.starts_at, w->first_index);
		return refuse(w, err, err_size, what);
	}
	if (!error && !r.whole && ftruncate(w->manifest_fd, r.kept) != 0)
		error = errno;
	off_t end = error ? -1 : lseek(w->manifest_fd, 0, SEEK_END);
	if (!error && end < 0)
		error = errno;
	if (error) {
		snprintf(what, sizeof(what), "%s/%s", w->folder, w->manifest_name);
		format_error(err, err_size, error, what);
		return false;
	}
	w->resume_index = r.next;
	w->manifest_size = end;
	return true;
}

/* A file every shard writes the same (classes.json), consumed: created
 * atomically when absent, else it must be identical; --force replaces it. */
static bool put_shared(struct writer *w, const char *name, char *text, char *err,
		       size_t err_size)
{
	int error = !text ? ENOMEM
		    : w->mode == WRITE_FORCE ? write_file_at(w->folder_fd, name, text, strlen(text))
					      : write_shared_file_at(w->folder_fd, name, text, strlen(text));
	free(text);
	char what[300];
	snprintf(what, sizeof(what), "%s/%s", w->folder, name);
	if (error == EEXIST) {
		snprintf(err, err_size, "%s holds another %s: refusing to mix two datasets in one folder",
			 what, strcmp(name, "classes.json") == 0 ? "class table" : "dataset");
		w->refused = true;
	} else if (error) {
		format_error(err, err_size, error, what);
	}
	return !error;
}

/* folder/, a folder per enabled output, classes.json, dataset.json,
 * frames.jsonl (new, or resumed). */
static bool prepare_folder(struct writer *w, char *err, size_t err_size)
{
	char what[300];
	int error = write_make_folders(w->folder);
	if (error || (w->folder_fd = open(w->folder, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0) {
		snprintf(what, sizeof(what), "cannot create output folder %s", w->folder);
		format_error(err, err_size, error ? error : errno, what);
		return false;
	}
	char *dataset = write_dataset_json(w->plan, w->seed);
	bool present;
	if (!dataset)
		format_error(err, err_size, ENOMEM, "dataset.json");
	bool ok = dataset && check_dataset(w, dataset, &present, err, err_size);
	for (int k = 0; ok && k < PLAN_OUT_COUNT; k++) {
		if (!w->enabled[k])
			continue;
		const char *name = plan_output_name((enum plan_output_kind)k);
		if ((w->output_fd[k] = write_open_folder(w->folder_fd, name)) < 0) {
			snprintf(what, sizeof(what), "cannot create folder %s/%s", w->folder, name);
			format_error(err, err_size, errno, what);
			ok = false;
		}
	}
	if (!ok) {
		free(dataset);
		return false;
	}
	if (!put_shared(w, "classes.json", write_classes_json(w->plan), err, err_size)) {
		free(dataset);
		return false;
	}
	ok = put_dataset(w, dataset, present, err, err_size);
	free(dataset);
	if (!ok)
		return false;
	if (!check_manifest(w, err, err_size))
		return false;
	int flags = O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | (w->resuming ? 0 : O_TRUNC);
	w->manifest_fd = openat(w->folder_fd, w->manifest_name, flags, 0666);
	if (w->manifest_fd < 0) {
		snprintf(what, sizeof(what), "%s/%s", w->folder, w->manifest_name);
		format_error(err, err_size, errno, what);
		return false;
	}
	return !w->resuming || resume_manifest(w, err, err_size);
}

/* The folder of the tar stream's scratch file. */
static const char *scratch_folder(void)
{
	const char *dir = getenv("TMPDIR");
	return dir && dir[0] ? dir : "/tmp";
}

/* An unnamed file in $TMPDIR for the tar stream's manifest lines: it
 * vanishes with the process, whatever way that ends. It is made new
 * (O_TMPFILE, or O_EXCL under a random name), never opened through a
 * link someone left there. */
static int open_scratch(void)
{
	const char *dir = scratch_folder();
	int fd = open(dir, O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
	if (fd >= 0 || (errno != EOPNOTSUPP && errno != EISDIR))
		return fd;
	/* A file system without O_TMPFILE: a named file, unlinked at once. */
	char path[4096];
	snprintf(path, sizeof(path), "%s/sdgc-manifest-XXXXXX", dir);
	if ((fd = mkostemp(path, O_CLOEXEC)) >= 0)
		unlink(path);
	return fd;
}

/* -o -: the tar stream on standard output, its folders, classes.json and
 * dataset.json first, and the scratch file for frames.jsonl. */
static bool prepare_tar(struct writer *w, char *err, size_t err_size)
{
	int error = 0;
	w->tar = write_tar_create(STDOUT_FILENO, &error);
	for (int k = 0; w->tar && !error && k < PLAN_OUT_COUNT; k++)
		if (w->enabled[k])
			error = write_tar_folder(w->tar, plan_output_name((enum plan_output_kind)k));
	char *classes = write_classes_json(w->plan), *dataset = write_dataset_json(w->plan, w->seed);
	if (w->tar && !error)
		error = classes ? write_tar_file(w->tar, "classes.json", classes, strlen(classes)) : ENOMEM;
	if (w->tar && !error)
		error = dataset ? write_tar_file(w->tar, "dataset.json", dataset, strlen(dataset)) : ENOMEM;
	free(classes);
	free(dataset);
	if (error) {
		format_error(err, err_size, error, "standard output");
		return false;
	}
	if ((w->manifest_fd = open_scratch()) < 0) {
		char what[300];
		snprintf(what, sizeof what, "%s: a temporary file for the tar stream's frames.jsonl",
			 scratch_folder());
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
	write_tar_destroy(w->tar);
	for (int i = 0; w->threads && i < w->threads_allocated; i++) {
		image_encoder_destroy(w->threads[i].encoder);
		free(w->threads[i].scratch.data);
	}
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
	w->resume_index = opts->first_index;
	w->mode = opts->mode;
	w->seed = opts->seed;
	w->echo_lines = opts->echo_lines;
	w->tar_mode = strcmp(opts->folder, "-") == 0;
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
		 opts->frame_count > INT64_MAX - opts->first_index ||
		 opts->first_index + opts->frame_count > INT64_MAX / plan->camera_count)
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
	if (!check_options(plan, opts, ring, err, err_size)) {
		errno = EINVAL;
		return NULL;
	}
	struct writer *w = create(plan, opts, ring);
	if (!w) {
		format_error(err, err_size, ENOMEM, "cannot start the writer");
		errno = ENOMEM;
		return NULL;
	}
	if (!(w->tar_mode ? prepare_tar(w, err, err_size) : prepare_folder(w, err, err_size)))
		goto fail;
	int64_t views = plan->camera_count;
	if (!write_order_init(&w->order, w->manifest_fd, w->resume_index * views,
			      (w->end_index - w->resume_index) * views, ring_slot_count(ring))) {
		format_error(err, err_size, ENOMEM, "cannot start the writer");
		goto fail;
	}
	w->order_ready = true;
	w->order.size = w->manifest_size;
	w->order.echo_fd = w->echo_lines && !w->tar_mode ? STDOUT_FILENO : -1;
	w->order.tar = w->tar;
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

/* The end of the tar stream: frames.jsonl, whose lines waited in the
 * scratch file, then the archive's end. Not after a failure: a reader must
 * not take a cut-short stream for a whole one, and tar(1) reports a stream
 * without its end. */
static void finish_tar(struct writer *w)
{
	int error = 0;
	if (w->order.error || atomic_load(&w->failed))
		return;
	error = write_tar_file_from(w->tar, "frames.jsonl", w->manifest_fd, w->order.size);
	if (!error)
		error = write_tar_close(w->tar);
	if (error == EPIPE) {
		atomic_store(&w->order.stdout_closed, true);
	} else if (error) {
		char message[256];
		format_error(message, sizeof(message), error, "standard output");
		record_failure(w, error, frame_of_line(w, w->order.next), message);
	}
}

/* Lines still in the window, then the file itself. */
static void close_manifest(struct writer *w)
{
	char message[400], what[300];
	int64_t bad_line = -1;
	int error = write_order_drain(&w->order, &bad_line);
	int64_t bad_index = frame_of_line(w, bad_line);
	manifest_path(w, w->order.error_in_line, what, sizeof what);
	if (error) {
		format_error(message, sizeof(message), error, what);
		record_failure(w, error, bad_index, message);
	}
	if (w->tar)
		finish_tar(w);
	int fd = w->manifest_fd;
	w->manifest_fd = -1;
	if (close(fd) != 0) {
		error = errno;
		manifest_path(w, true, what, sizeof what);
		format_error(message, sizeof(message), error, what);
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
		format_error(message, sizeof(message), writer->order.echo_error, "standard output");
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
