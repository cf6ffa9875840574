/* prepare.c: the output folder made ready before the first frame.
 *
 * write_start calls it once, before any thread starts: the folder and its
 * output folders made (or found), every one opened relative to the
 * folder's descriptor and never through a link; the dataset's identity
 * (dataset.json) compared with the folder's, so a run never mixes two
 * datasets; an interrupted manifest scanned for --resume; classes.json and
 * dataset.json put in place. Tar files go into such a folder too, with
 * neither output folders nor a manifest: the tars hold both. For -o -,
 * the tar stream. Anything refused here is refused before a byte is
 * written. */
#include "write_internal.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "identity.h"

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
	if (w->target == WRITE_TO_TAR_FILES || strcmp(w->manifest_name, "frames.jsonl") == 0 || n < 6 ||
	    n + 8 > size)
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
	/* The manifests are looked for first: a run puts dataset.json in
	 * place before its manifest, so a manifest seen here has its
	 * dataset.json there by the time it is read below. Read the other way
	 * round, a shard starting beside another could read no dataset.json,
	 * then see the other's fresh manifest, and refuse the folder. */
	bool manifests = holds_manifest(w, manifest, sizeof manifest);
	if (!same_identity(w, "dataset.json", dataset, present, err, err_size) ||
	    (own && !same_identity(w, own, dataset, &own_present, err, err_size)))
		return false;
	if (*present || !manifests)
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
		write_format_error(err, err_size, error, what);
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
		write_format_error(err, err_size, error, what);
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
		write_format_error(err, err_size, error, what);
	}
	return !error;
}

/* classes.json and dataset.json for the head of each tar; malloc'd both,
 * or false with a message. */
static bool dataset_texts(const struct writer *w, char **classes, char **dataset, char *err,
			  size_t err_size)
{
	*classes = write_classes_json(w->plan);
	*dataset = write_dataset_json(w->plan, w->seed);
	if (*classes && *dataset)
		return true;
	free(*classes);
	free(*dataset);
	write_format_error(err, err_size, ENOMEM, "classes.json and dataset.json");
	return false;
}

/* Tar files: a run into a folder where some of its own are in place is
 * made before, as a run whose manifest is there (check_manifest), and so
 * is refused unless resumed or forced; resumed, it starts at the first
 * of them not whole. Then the archive that writes them. */
static bool prepare_tar_files(struct writer *w, char *err, size_t err_size)
{
	char name[WRITE_NAME_MAX], what[600];
	bool found = false;
	int error = 0;
	if (w->mode == WRITE_NEW)
		error = write_find_tar_file(w->folder_fd, w->tar_pattern, w->first_index, w->end_index,
					    w->frames_per_tar, &found, name, sizeof name);
	else if (w->mode == WRITE_RESUME)
		error = write_scan_tar_files(w->folder_fd, w->tar_pattern, w->first_index, w->end_index,
					     w->frames_per_tar, w->plan->camera_count, &w->resume_index);
	if (found) {
		snprintf(what, sizeof what, "already holds this run's tar file %s: --resume continues it, "
			 "--force writes over it", name);
		return refuse(w, err, err_size, what);
	}
	if (error) {
		snprintf(what, sizeof what, "%s: its tar files", w->folder);
		write_format_error(err, err_size, error, what);
		return false;
	}
	char *classes, *dataset;
	if (!dataset_texts(w, &classes, &dataset, err, err_size))
		return false;
	w->archive = write_archive_files(w->folder_fd, w->folder, w->tar_pattern, w->frames_per_tar,
					 w->end_index, w->plan->camera_count, w->enabled, classes, dataset,
					 err, err_size);
	free(classes);
	free(dataset);
	return w->archive != NULL;
}

/* folder/, a folder per enabled output, classes.json, dataset.json,
 * frames.jsonl (new, or resumed); or for tar files their folder,
 * classes.json, dataset.json and the archive. */
bool write_prepare_folder(struct writer *w, char *err, size_t err_size)
{
	char what[300];
	int error = write_make_folders(w->folder);
	if (error || (w->folder_fd = open(w->folder, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0) {
		snprintf(what, sizeof(what), "cannot create output folder %s", w->folder);
		write_format_error(err, err_size, error ? error : errno, what);
		return false;
	}
	char *dataset = write_dataset_json(w->plan, w->seed);
	bool present;
	if (!dataset)
		write_format_error(err, err_size, ENOMEM, "dataset.json");
	bool ok = dataset && check_dataset(w, dataset, &present, err, err_size);
	for (int k = 0; ok && w->target == WRITE_TO_FOLDER && k < PLAN_OUT_COUNT; k++) {
		if (!w->enabled[k])
			continue;
		const char *name = plan_output_name((enum plan_output_kind)k);
		if ((w->output_fd[k] = write_open_folder(w->folder_fd, name)) < 0) {
			snprintf(what, sizeof(what), "cannot create folder %s/%s", w->folder, name);
			write_format_error(err, err_size, errno, what);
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
	if (w->target == WRITE_TO_TAR_FILES)
		return prepare_tar_files(w, err, err_size);
	if (!check_manifest(w, err, err_size))
		return false;
	int flags = O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | (w->resuming ? 0 : O_TRUNC);
	w->manifest_fd = openat(w->folder_fd, w->manifest_name, flags, 0666);
	if (w->manifest_fd < 0) {
		snprintf(what, sizeof(what), "%s/%s", w->folder, w->manifest_name);
		write_format_error(err, err_size, errno, what);
		return false;
	}
	return !w->resuming || resume_manifest(w, err, err_size);
}

/* -o -: the tar stream on standard output, its head written. */
bool write_prepare_stream(struct writer *w, char *err, size_t err_size)
{
	char *classes, *dataset;
	if (!dataset_texts(w, &classes, &dataset, err, err_size))
		return false;
	w->archive = write_archive_stream(STDOUT_FILENO, w->enabled, classes, dataset, w->manifest_name,
					  err, err_size);
	free(classes);
	free(dataset);
	return w->archive != NULL;
}
