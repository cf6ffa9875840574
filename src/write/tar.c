/* tar.c: the dataset as one tar stream on standard output (`-o -`).
 *
 * `sdgc scene.yaml -n 1000 -o - | ssh host 'tar x -C data'` needs no
 * temporary folder: the stream holds exactly the files `-o DIR` writes,
 * under the same names, and extracts to the same bytes. Entries come in
 * this order: the folders, classes.json and dataset.json, then each
 * frame's files in frame order (the reorder buffer of order.c calls
 * write_tar_file when a frame's turn comes), and frames.jsonl last, since
 * a tar entry must state its size before its bytes. Until then the
 * manifest lines wait in an unnamed temporary file, so memory does not
 * grow with the number of frames.
 *
 * libarchive writes the format (POSIX pax, which is plain ustar unless a
 * name or size needs more) and blocks the output in 10 KiB records, as
 * tar(1) does. Its errors carry the errno of the failed write: EPIPE when
 * the reader went away. */
#include "write_internal.h"

#include <archive.h>
#include <archive_entry.h>
#include <errno.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

struct write_tar {
	struct archive *archive;
	time_t mtime; /* one time for every entry: when the run started */
};

/* The errno behind libarchive's last failure (EIO when it has none). */
static int tar_error(struct write_tar *tar)
{
	int error = archive_errno(tar->archive);
	return error > 0 ? error : EIO;
}

struct write_tar *write_tar_create(int fd, int *error)
{
	struct write_tar *tar = calloc(1, sizeof(*tar));
	if (!tar || !(tar->archive = archive_write_new())) {
		free(tar);
		*error = ENOMEM;
		return NULL;
	}
	tar->mtime = time(NULL);
	if (archive_write_set_format_pax_restricted(tar->archive) != ARCHIVE_OK ||
	    archive_write_open_fd(tar->archive, fd) != ARCHIVE_OK) {
		*error = tar_error(tar);
		archive_write_free(tar->archive);
		free(tar);
		return NULL;
	}
	return tar;
}

/* One entry's header: a file of `size` bytes, or a folder. */
static int put_header(struct write_tar *tar, const char *path, bool folder, int64_t size)
{
	struct archive_entry *entry = archive_entry_new();
	if (!entry)
		return ENOMEM;
	archive_entry_set_pathname(entry, path);
	archive_entry_set_filetype(entry, folder ? AE_IFDIR : AE_IFREG);
	archive_entry_set_perm(entry, folder ? 0755 : 0644);
	archive_entry_set_size(entry, folder ? 0 : size);
	archive_entry_set_mtime(entry, tar->mtime, 0);
	int error = archive_write_header(tar->archive, entry) == ARCHIVE_OK ? 0 : tar_error(tar);
	archive_entry_free(entry);
	return error;
}

int write_tar_folder(struct write_tar *tar, const char *path)
{
	return put_header(tar, path, true, 0);
}

int write_tar_file(struct write_tar *tar, const char *path, const void *data, size_t size)
{
	int error = put_header(tar, path, false, (int64_t)size);
	if (!error && size > 0 && archive_write_data(tar->archive, data, size) != (la_ssize_t)size)
		error = tar_error(tar);
	return error;
}

int write_tar_file_from(struct write_tar *tar, const char *path, int fd, off_t size)
{
	int error = put_header(tar, path, false, (int64_t)size);
	char buffer[65536];
	for (off_t at = 0; !error && at < size;) {
		size_t want = size - at < (off_t)sizeof(buffer) ? (size_t)(size - at) : sizeof(buffer);
		ssize_t n = pread(fd, buffer, want, at);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			error = n < 0 ? errno : EIO; /* the file is shorter than it was */
		else if (archive_write_data(tar->archive, buffer, (size_t)n) != n)
			error = tar_error(tar);
		else
			at += n;
	}
	return error;
}

int write_tar_close(struct write_tar *tar)
{
	return archive_write_close(tar->archive) == ARCHIVE_OK ? 0 : tar_error(tar);
}

void write_tar_destroy(struct write_tar *tar)
{
	if (!tar)
		return;
	archive_write_free(tar->archive);
	free(tar);
}
