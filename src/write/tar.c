/* tar.c: tar archives through libarchive, written and read back.
 *
 * The writer's tars (the stream of -o - and the tar files of a pattern,
 * samples.c says what goes in them) are written here: folders, files and
 * hard links, every entry owned by no one, mode 0644 (0755 for a folder)
 * and dated 0, the epoch, so a tar is a pure function of the frames it
 * holds, as each frame is of its index: a resumed run or another shard
 * writes the very same bytes. (`tar x -m` dates the files at extraction
 * instead.) libarchive writes the format (POSIX pax, which is plain ustar
 * unless a name or size needs more) and blocks the output in 10 KiB
 * records, as tar(1) does, through our own write callback, so that a
 * tar given up on (write_tar_destroy) is closed into nothing: its end
 * records go nowhere and libarchive frees all it holds (its
 * archive_write_fail leaves the output buffer allocated). The errors
 * carry the errno of the failed write: EPIPE when the reader went away.
 *
 * --resume reads a tar file back (write_tar_count_lines) to learn whether
 * it holds every frame it should. */
#include "write_internal.h"

#include <archive.h>
#include <archive_entry.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct write_tar {
	struct archive *archive;
	int fd;
	bool abandoned; /* being destroyed unclosed: write nothing more */
};

/* The errno behind libarchive's last failure (EIO when it has none). */
static int tar_error(struct write_tar *tar)
{
	int error = archive_errno(tar->archive);
	return error > 0 ? error : EIO;
}

/* libarchive's output: each block to the fd whole, as
 * archive_write_open_fd writes it, or nowhere once abandoned. */
static la_ssize_t write_block(struct archive *archive, void *data, const void *buffer, size_t length)
{
	struct write_tar *tar = data;
	for (size_t at = 0; !tar->abandoned && at < length;) {
		ssize_t n = write(tar->fd, (const char *)buffer + at, length - at);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0) {
			int error = n < 0 ? errno : EIO;
			archive_set_error(archive, error, "%s", strerror(error));
			return -1;
		}
		at += (size_t)n;
	}
	return (la_ssize_t)length;
}

/* The last block padded to a whole record on a pipe, a device or
 * standard output, as tar(1) and archive_write_open_fd do, and left
 * short in a regular file. */
static void set_last_block(struct write_tar *tar)
{
	struct stat st;
	bool stream = fstat(tar->fd, &st) != 0 || S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ||
		      S_ISFIFO(st.st_mode) || tar->fd == STDOUT_FILENO;
	archive_write_set_bytes_in_last_block(tar->archive, stream ? 0 : 1);
}

struct write_tar *write_tar_create(int fd, int *error)
{
	struct write_tar *tar = calloc(1, sizeof(*tar));
	if (!tar || !(tar->archive = archive_write_new())) {
		free(tar);
		*error = ENOMEM;
		return NULL;
	}
	tar->fd = fd;
	set_last_block(tar);
	if (archive_write_set_format_pax_restricted(tar->archive) != ARCHIVE_OK ||
	    archive_write_open2(tar->archive, tar, NULL, write_block, NULL, NULL) != ARCHIVE_OK) {
		*error = tar_error(tar);
		archive_write_free(tar->archive);
		free(tar);
		return NULL;
	}
	return tar;
}

/* One entry's header: a file of `size` bytes, a folder, or with `link`
 * a hard link to the earlier entry of that name. */
static int put_header(struct write_tar *tar, const char *path, bool folder, int64_t size,
		      const char *link)
{
	struct archive_entry *entry = archive_entry_new();
	if (!entry)
		return ENOMEM;
	archive_entry_set_pathname(entry, path);
	archive_entry_set_filetype(entry, folder ? AE_IFDIR : AE_IFREG);
	archive_entry_set_perm(entry, folder ? 0755 : 0644);
	archive_entry_set_size(entry, folder || link ? 0 : size);
	if (link)
		archive_entry_set_hardlink(entry, link);
	archive_entry_set_mtime(entry, 0, 0);
	int error = archive_write_header(tar->archive, entry) == ARCHIVE_OK ? 0 : tar_error(tar);
	archive_entry_free(entry);
	return error;
}

int write_tar_folder(struct write_tar *tar, const char *path)
{
	return put_header(tar, path, true, 0, NULL);
}

int write_tar_link(struct write_tar *tar, const char *path, const char *target)
{
	return put_header(tar, path, false, 0, target);
}

int write_tar_file(struct write_tar *tar, const char *path, const void *data, size_t size)
{
	int error = put_header(tar, path, false, (int64_t)size, NULL);
	if (!error && size > 0 && archive_write_data(tar->archive, data, size) != (la_ssize_t)size)
		error = tar_error(tar);
	return error;
}

int write_tar_file_from(struct write_tar *tar, const char *path, int fd, off_t size)
{
	int error = put_header(tar, path, false, (int64_t)size, NULL);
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

/* A tar not closed is left cut short (no end records) for its reader to
 * see, rather than ended as whole: abandoned, its close writes nothing. */
void write_tar_destroy(struct write_tar *tar)
{
	if (!tar)
		return;
	tar->abandoned = true;
	archive_write_free(tar->archive);
	free(tar);
}

/* ---- Reading back ------------------------------------------------------- */

/* The newlines in the data of the entry being read. */
static int count_newlines(struct archive *archive, int64_t *lines)
{
	char buffer[65536];
	la_ssize_t n;
	*lines = 0;
	while ((n = archive_read_data(archive, buffer, sizeof buffer)) > 0)
		for (la_ssize_t i = 0; i < n; i++)
			*lines += buffer[i] == '\n';
	return n == 0 ? 0 : EIO;
}

int write_tar_count_lines(int fd, const char *member, int64_t *lines)
{
	struct archive *archive = archive_read_new();
	if (!archive)
		return ENOMEM;
	int error = ENOENT;
	struct archive_entry *entry;
	if (archive_read_support_format_tar(archive) != ARCHIVE_OK ||
	    archive_read_open_fd(archive, fd, 65536) != ARCHIVE_OK)
		error = EIO;
	else
		while (error == ENOENT && archive_read_next_header(archive, &entry) == ARCHIVE_OK)
			if (strcmp(archive_entry_pathname(entry), member) == 0)
				error = count_newlines(archive, lines);
	archive_read_free(archive);
	return error;
}
