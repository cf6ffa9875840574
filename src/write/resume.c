/* resume.c: how much of an interrupted run is already done.
 *
 * --resume trusts frames.jsonl and nothing else (DESIGN.md, decision 6): a
 * line is appended only after all of its frame's files were renamed into
 * place, so every whole line names a complete frame. The writer appends
 * lines in index order, so an interrupted run leaves the lines of frames
 * first, first + 1, ..., k - 1, perhaps followed by a torn last line (a
 * kill in the middle of a write) or, after a failed frame, a few lines
 * past a gap. Only the unbroken run of lines from `first` is kept;
 * whatever follows is cut off and its frames are rendered again. A frame
 * is a pure function of its index, so rendering one twice gives the same
 * bytes, and the resumed dataset is the uninterrupted one, byte for byte. */
#include "write_internal.h"

#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* The "index" of one manifest line, or -1 when it is not a whole line of
 * a manifest (no newline at its end, not JSON, no index). */
static int64_t line_index(const char *line, ssize_t length)
{
	if (length < 2 || line[length - 1] != '\n')
		return -1;
	json_t *root = json_loadb(line, (size_t)length, 0, NULL);
	json_t *index = json_object_get(root, "index");
	int64_t value = json_is_integer(index) ? (int64_t)json_integer_value(index) : -1;
	json_decref(root);
	return value;
}

int write_scan_manifest(int fd, int64_t first, int64_t end, struct write_resume *out)
{
	*out = (struct write_resume){.next = first, .kept = 0, .starts_at = -1};
	int copy = dup(fd);
	FILE *f = copy >= 0 ? fdopen(copy, "r") : NULL;
	if (!f) {
		int error = errno;
		if (copy >= 0)
			close(copy);
		return error;
	}
	char *line = NULL;
	size_t capacity = 0;
	ssize_t length;
	bool broken = false;
	errno = 0;
	while (out->next < end && (length = getline(&line, &capacity, f)) > 0) {
		int64_t index = line_index(line, length);
		if (out->starts_at < 0)
			out->starts_at = index;
		if (index != out->next) {
			broken = true;
			break;
		}
		out->next++;
		out->kept += (off_t)length;
	}
	int error = ferror(f) ? (errno ? errno : EIO) : 0;
	out->whole = !broken;
	free(line);
	fclose(f);
	return error;
}
