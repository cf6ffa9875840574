/* resume.c: how much of an interrupted run is already done.
 *
 * --resume trusts frames.jsonl and nothing else (docs/design.md,
 * decision 6): a line is appended only once all of its frame's files are
 * renamed into place, so every whole line names a complete frame. The
 * writer appends lines in index order, so an interrupted run leaves the
 * lines of frames first, first + 1, ..., k - 1, perhaps followed by a torn
 * last line (a kill in the middle of a write) or, after a failed frame, a
 * few lines past a gap. Only the unbroken run of lines from `first` is kept;
 * whatever follows is cut off and its frames are rendered again. A frame
 * is a pure function of its index, so rendering one twice gives the same
 * bytes, and the resumed dataset is the uninterrupted one, byte for byte.
 *
 * With named views a frame has one line per view, in the cameras' order;
 * a frame counts as done only when all of them are there, so a run cut
 * between two views of a frame renders that whole frame again.
 *
 * Tar files have no manifest beside them: a tar file is in place only
 * once it is whole (archive.c), so each of the run's, in order, is done
 * when it is there and its own manifest holds all its lines. That count
 * tells a whole tar file from the short last one of a run with fewer
 * frames, which the longer run must fill. */
#include "write_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The "index" of one manifest line, and its "view" (NULL when it has
 * none), or -1 when it is not a whole line of a manifest (no newline at
 * its end, not JSON, no index). `view` must be freed. */
static int64_t line_index(const char *line, ssize_t length, char **view)
{
	*view = NULL;
	if (length < 2 || line[length - 1] != '\n')
		return -1;
	json_t *root = json_loadb(line, (size_t)length, 0, NULL);
	json_t *index = json_object_get(root, "index");
	int64_t value = json_is_integer(index) ? (int64_t)json_integer_value(index) : -1;
	const char *name = json_string_value(json_object_get(root, "view"));
	if (name && !(*view = strdup(name)))
		value = -1;
	json_decref(root);
	return value;
}

/* Is this the line the writer appends at (frame `next`, view `v`)? */
static bool expected_line(const struct plan *plan, int64_t index, const char *view, int64_t next, int v)
{
	if (index != next)
		return false;
	if (!plan || !plan_has_views(plan))
		return view == NULL;
	return view && strcmp(view, plan->cameras[v].name) == 0;
}

int write_scan_manifest(int fd, int64_t first, int64_t end, const struct plan *plan,
			struct write_resume *out)
{
	*out = (struct write_resume){.next = first, .kept = 0, .starts_at = -1};
	int views = plan ? plan->camera_count : 1, view = 0;
	off_t pending = 0; /* bytes of the lines of frame `next` seen so far */
	int copy = dup(fd);
	FILE *f = copy >= 0 ? fdopen(copy, "r") : NULL;
	if (!f) {
		int error = errno;
		if (copy >= 0)
			close(copy);
		return error;
	}
	char *line = NULL, *name = NULL;
	size_t capacity = 0;
	ssize_t length;
	bool broken = false;
	errno = 0;
	while (out->next < end && (length = getline(&line, &capacity, f)) > 0) {
		int64_t index = line_index(line, length, &name);
		if (out->starts_at < 0)
			out->starts_at = index;
		bool expected = expected_line(plan, index, name, out->next, view);
		free(name);
		if (!expected) {
			broken = true;
			break;
		}
		pending += (off_t)length;
		if (++view == views) { /* the frame's last view: it is done */
			out->next++;
			out->kept += pending;
			pending = 0, view = 0;
		}
	}
	int error = ferror(f) ? (errno ? errno : EIO) : 0;
	/* A frame with only some of its views is cut off and rendered again. */
	out->whole = !broken && view == 0;
	free(line);
	fclose(f);
	return error;
}

/* The lines tar file `number` of a run ending before `end` holds. */
static int64_t tar_file_lines(int64_t number, int64_t per_tar, int64_t end, int views)
{
	int64_t last = (number + 1) * per_tar < end ? (number + 1) * per_tar : end;
	return (last - number * per_tar) * views;
}

/* Is tar file `number` there and whole? 0 and *whole set, or an errno. */
static int tar_file_whole(int folder_fd, const char *pattern, int64_t number, int64_t per_tar,
			  int64_t end, int views, bool *whole)
{
	char name[WRITE_NAME_MAX], manifest[WRITE_NAME_MAX], member[WRITE_NAME_MAX + 16];
	write_tar_name(pattern, number, name, sizeof name);
	write_tar_manifest_name(number, per_tar, manifest, sizeof manifest);
	snprintf(member, sizeof member, WRITE_META "/%s", manifest);
	*whole = false;
	int fd = openat(folder_fd, name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
	if (fd < 0)
		return errno == ENOENT ? 0 : errno;
	int64_t lines = 0;
	/* One that cannot be read is no more whole than a short one: it is
	 * written again. */
	*whole = write_tar_count_lines(fd, member, &lines) == 0 &&
		 lines == tar_file_lines(number, per_tar, end, views);
	close(fd);
	return 0;
}

int write_scan_tar_files(int folder_fd, const char *pattern, int64_t first, int64_t end,
			 int64_t per_tar, int views, int64_t *next)
{
	bool whole = true;
	int error = 0;
	for (*next = first; !error && *next < end; *next += per_tar) {
		error = tar_file_whole(folder_fd, pattern, *next / per_tar, per_tar, end, views, &whole);
		if (!whole)
			break;
	}
	if (*next > end)
		*next = end;
	return error;
}

int write_find_tar_file(int folder_fd, const char *pattern, int64_t first, int64_t end,
			int64_t per_tar, bool *found, char *name, size_t size)
{
	*found = false;
	for (int64_t number = first / per_tar; !*found && number * per_tar < end; number++) {
		write_tar_name(pattern, number, name, size);
		struct stat st;
		*found = fstatat(folder_fd, name, &st, AT_SYMLINK_NOFOLLOW) == 0;
		if (!*found && errno != ENOENT)
			return errno;
	}
	return 0;
}
