/* fs.c: the writer's file system calls: folders, and atomic files.
 *
 * A file is never visible under its final name until it is complete: it is
 * written as ".<name>.tmp" next to its final place and renamed over it, and
 * rename(2) within one folder is atomic. So a crash or a full disk can leave
 * a stray temporary, never a truncated image that looks finished.
 *
 * Everything is opened relative to a folder descriptor (openat, renameat),
 * and names never contain a slash: whatever the frame index or the folder's
 * later fate, nothing is written outside the output folder. A symbolic
 * link planted in the folder is never followed: folders and files are
 * opened with O_NOFOLLOW (a link there is ELOOP, reported as an I/O
 * error), and a new file is created with O_EXCL and renamed over its
 * name, which replaces a link rather than writing through it.
 *
 * There is no fsync: it would cost a disk flush per image, and the promise
 * is about crashes of sdgc, not of the machine. After a power cut the
 * manifest may lead the data; --resume can verify the files it trusts. */
#include "write_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int make_one(const char *path)
{
	if (mkdir(path, 0777) == 0 || errno == EEXIST)
		return 0;
	return errno;
}

int write_make_folders(const char *path)
{
	char *copy = strdup(path);
	if (!copy)
		return ENOMEM;
	int error = 0;
	/* Each parent in turn: cut the path at every slash but a leading one. */
	for (char *p = copy + 1; *p && !error; p++) {
		if (*p != '/')
			continue;
		*p = '\0';
		error = make_one(copy);
		*p = '/';
	}
	if (!error)
		error = make_one(copy);
	free(copy);
	return error;
}

int write_open_folder(int dir_fd, const char *name)
{
	if (mkdirat(dir_fd, name, 0777) != 0 && errno != EEXIST)
		return -1;
	/* O_DIRECTORY turns "exists but is a file" into ENOTDIR, and with
	 * O_NOFOLLOW so is "is a link" (to anywhere): that one is told apart
	 * as ELOOP, the error of a link met by O_NOFOLLOW. */
	int fd = openat(dir_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
	struct stat st;
	if (fd < 0 && errno == ENOTDIR && fstatat(dir_fd, name, &st, AT_SYMLINK_NOFOLLOW) == 0 &&
	    S_ISLNK(st.st_mode))
		errno = ELOOP;
	return fd;
}

int write_all(int fd, const void *data, size_t size)
{
	const char *p = data;
	while (size > 0) {
		ssize_t n = write(fd, p, size);
		if (n < 0) {
			if (errno == EINTR)
				continue;
			return errno;
		}
		if (n == 0)
			return EIO; /* no progress and no error: do not loop forever */
		p += n;
		size -= (size_t)n;
	}
	return 0;
}

/* A fresh temporary `temp` holding data[0..size), closed. A temporary left
 * by a crashed run would make O_EXCL fail: it is removed first, and ours is
 * created new, so nobody else's file is ever written into. */
static int write_temporary(int dir_fd, const char *temp, const void *data, size_t size)
{
	if (unlinkat(dir_fd, temp, 0) != 0 && errno != ENOENT)
		return errno;
	int fd = openat(dir_fd, temp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
	if (fd < 0)
		return errno;
	int error = write_all(fd, data, size);
	/* close() can report a deferred write error (NFS, quotas): check it. */
	if (close(fd) != 0 && !error)
		error = errno;
	if (error)
		unlinkat(dir_fd, temp, 0);
	return error;
}

int write_file_at(int dir_fd, const char *name, const void *data, size_t size)
{
	char temp[256];
	if (strchr(name, '/') || snprintf(temp, sizeof(temp), ".%s.tmp", name) >= (int)sizeof(temp))
		return EINVAL;
	int error = write_temporary(dir_fd, temp, data, size);
	if (!error && renameat(dir_fd, temp, dir_fd, name) != 0)
		error = errno;
	if (error)
		unlinkat(dir_fd, temp, 0);
	return error;
}

/* Does `name` in dir_fd hold exactly data[0..size)? 0 if so, EEXIST if it
 * holds something else, or the errno of reading it (ENOENT if absent). */
static int compare_file_at(int dir_fd, const char *name, const void *data, size_t size)
{
	int fd = openat(dir_fd, name, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
	if (fd < 0)
		return errno;
	char buf[4096];
	const char *expected = data;
	size_t seen = 0;
	int result = 0;
	for (;;) {
		ssize_t n = read(fd, buf, sizeof buf);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			result = errno;
			break;
		}
		if (n == 0) {
			result = seen == size ? 0 : EEXIST;
			break;
		}
		if (seen + (size_t)n > size || memcmp(buf, expected + seen, (size_t)n) != 0) {
			result = EEXIST;
			break;
		}
		seen += (size_t)n;
	}
	close(fd);
	return result;
}

int write_shared_file_at(int dir_fd, const char *name, const void *data, size_t size)
{
	int found = compare_file_at(dir_fd, name, data, size);
	if (found != ENOENT)
		return found;
	/* Absent: write a temporary of our own (the pid keeps two shards'
	 * temporaries apart) and link it into place. link(), unlike rename(),
	 * never replaces a file, so when two shards race, one wins and the
	 * other compares against the winner's file. */
	char temp[256];
	if (strchr(name, '/') ||
	    snprintf(temp, sizeof temp, ".%s.%ld.tmp", name, (long)getpid()) >= (int)sizeof temp)
		return EINVAL;
	int error = write_temporary(dir_fd, temp, data, size);
	if (!error && linkat(dir_fd, temp, dir_fd, name, 0) != 0)
		error = errno == EEXIST ? compare_file_at(dir_fd, name, data, size) : errno;
	unlinkat(dir_fd, temp, 0);
	return error;
}
