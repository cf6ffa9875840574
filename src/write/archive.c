/* archive.c: where a run's tars go: one stream on standard output (-o -),
 * or tar files of a fixed number of frames (-o 'shards/%06d.tar').
 *
 * Both hold the sample layout (samples.c), and both are fed by the
 * reorder buffer, so lines arrive in order, under its lock. The stream is
 * one tar: its head is written before the first frame, each frame's
 * sample as its turn comes, and its manifest at the end; a frame counts
 * as written once it is in the stream.
 *
 * Tar file k holds frames [k * per_tar, (k + 1) * per_tar), the last one
 * of the run fewer (docs/design.md, decision 18). It is written under a
 * temporary name in its folder (.000003.tar.tmp) and renamed into place
 * once it holds all of them, and only then do its frames count as
 * written (their lines are claimed: counted and echoed), so a tar file in
 * place is whole, and the very bytes an uninterrupted run writes. A tar
 * file left short (the run stopped in its middle, or a frame of it
 * failed) is never put in place; --resume renders it again.
 *
 * Each tar's manifest lines wait in an unnamed temporary file in $TMPDIR
 * until its last member, so memory does not grow with the tar's frames. */
#include "write_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- Targets and names -------------------------------------------------- */

/* The width of a "%d" conversion at `p` (after the '%': "d", "06d"), or
 * -1 when it is none. *zero says it pads with zeros. */
static int conversion_width(const char *p, bool *zero, int *length)
{
	const char *start = p;
	if ((*zero = *p == '0'))
		p++;
	int width = 0;
	while (*p >= '0' && *p <= '9' && width < 100)
		width = width * 10 + (*p++ - '0');
	*length = (int)(p - start) + 1;
	return *p == 'd' && width <= 20 ? width : -1;
}

bool write_target_of(const char *output, enum write_target *target, char *err, size_t err_size)
{
	const char *slash = strrchr(output, '/'), *name = slash ? slash + 1 : output;
	size_t n = strlen(name);
	*target = strcmp(output, "-") == 0 ? WRITE_TO_STREAM : WRITE_TO_FOLDER;
	if (*target == WRITE_TO_STREAM || !strchr(name, '%') || n < 4 || strcmp(name + n - 4, ".tar") != 0)
		return true;
	int conversions = 0;
	for (const char *p = name; *p; p++) {
		if (*p != '%')
			continue;
		bool zero;
		int length;
		if (p[1] == '%')
			p++;
		else if (conversion_width(p + 1, &zero, &length) >= 0)
			conversions++, p += length;
		else
			conversions = 2; /* not one we know: refused below */
	}
	*target = WRITE_TO_TAR_FILES;
	if (conversions == 1)
		return true;
	snprintf(err, err_size, "'%s': a pattern of tar files holds one %%d (or %%06d), the number of the "
		 "tar file, and %%%% for a percent sign", output);
	return false;
}

void write_tar_name(const char *pattern, int64_t number, char *buf, size_t size)
{
	size_t at = 0;
	for (const char *p = pattern; *p && at + 1 < size; p++) {
		bool zero;
		int length, width = *p == '%' && p[1] != '%' ? conversion_width(p + 1, &zero, &length) : -1;
		if (width >= 0) {
			int n = snprintf(buf + at, size - at, zero ? "%0*" PRId64 : "%*" PRId64, width, number);
			at += n > 0 ? (size_t)n : 0;
			p += length;
		} else {
			buf[at++] = *p;
			p += *p == '%'; /* "%%" is one '%' */
		}
	}
	buf[at < size ? at : size - 1] = '\0';
}

void write_tar_manifest_name(int64_t number, int64_t per_tar, char *buf, size_t size)
{
	snprintf(buf, size, "frames.first-%08" PRId64 ".jsonl", number * per_tar);
}

/* ---- The scratch file ----------------------------------------------------- */

const char *write_scratch_folder(void)
{
	const char *dir = getenv("TMPDIR");
	return dir && dir[0] ? dir : "/tmp";
}

/* An unnamed file in $TMPDIR for a tar's manifest lines: it vanishes
 * with the process, whatever way that ends. It is made new (O_TMPFILE,
 * or O_EXCL under a random name), never opened through a link someone
 * left there. */
int write_open_scratch(void)
{
	const char *dir = write_scratch_folder();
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

/* ---- The archive ---------------------------------------------------------- */

struct write_archive {
	bool files;                   /* tar files, not the stream */
	const bool *enabled;          /* the writer's outputs */
	char *classes, *dataset;      /* the head of every tar */
	char manifest[WRITE_NAME_MAX];/* the name of the tar's manifest */
	struct write_tar *tar;        /* the tar being written; NULL between tar files */
	int scratch;                  /* its manifest lines so far */
	off_t scratch_size;
	int64_t lines;                /* lines in the tar so far */
	/* Tar files only: */
	int folder_fd;
	const char *folder, *pattern;
	int64_t per_tar, end, number; /* number: of the tar file being written */
	int views;
	int tar_fd;                   /* its temporary, open; -1 when none */
	char name[WRITE_NAME_MAX], temp[WRITE_NAME_MAX + 8];
	char what[700];               /* what the last failure was writing */
};

/* A failure's errno, with what it was writing noted for the message. */
static int failed(struct write_archive *a, int error, const char *what)
{
	if (error)
		snprintf(a->what, sizeof a->what, "%s", what);
	return error;
}

static int scratch_failed(struct write_archive *a, int error)
{
	char what[600];
	if (a->files)
		snprintf(what, sizeof what, "%s: the temporary manifest of %s/%s", write_scratch_folder(),
			 a->folder, a->name);
	else
		snprintf(what, sizeof what, "%s: the tar stream's temporary %s", write_scratch_folder(),
			 a->manifest);
	return failed(a, error, what);
}

static int tar_failed(struct write_archive *a, int error)
{
	char what[600];
	if (a->files)
		snprintf(what, sizeof what, "%s/%s", a->folder, a->name);
	else
		snprintf(what, sizeof what, "standard output");
	return failed(a, error, what);
}

static struct write_archive *create(bool files, const bool enabled[PLAN_OUT_COUNT], const char *classes,
				    const char *dataset)
{
	struct write_archive *a = calloc(1, sizeof(*a));
	if (!a)
		return NULL;
	a->files = files;
	a->enabled = enabled;
	a->tar_fd = -1;
	a->classes = strdup(classes);
	a->dataset = strdup(dataset);
	a->scratch = write_open_scratch();
	if (!a->classes || !a->dataset || a->scratch < 0) {
		write_archive_destroy(a);
		return NULL;
	}
	return a;
}

/* Why create() failed, as a message. */
static void create_error(char *err, size_t err_size, int error)
{
	char what[300];
	snprintf(what, sizeof what, "%s: a temporary file for a tar's manifest", write_scratch_folder());
	write_format_error(err, err_size, error, what);
}

struct write_archive *write_archive_stream(int fd, const bool enabled[PLAN_OUT_COUNT],
					   const char *classes, const char *dataset,
					   const char *manifest, char *err, size_t err_size)
{
	struct write_archive *a = create(false, enabled, classes, dataset);
	int error = a ? 0 : errno ? errno : ENOMEM;
	if (a) {
		snprintf(a->manifest, sizeof a->manifest, "%s", manifest);
		a->tar = write_tar_create(fd, &error);
		if (a->tar)
			error = write_samples_head(a->tar, enabled, classes, dataset);
		if (error)
			write_format_error(err, err_size, error, "standard output");
	} else {
		create_error(err, err_size, error);
	}
	if (error) {
		write_archive_destroy(a);
		return NULL;
	}
	return a;
}

struct write_archive *write_archive_files(int folder_fd, const char *folder, const char *pattern,
					  int64_t per_tar, int64_t end, int views,
					  const bool enabled[PLAN_OUT_COUNT], const char *classes,
					  const char *dataset, char *err, size_t err_size)
{
	struct write_archive *a = create(true, enabled, classes, dataset);
	if (!a) {
		create_error(err, err_size, errno ? errno : ENOMEM);
		return NULL;
	}
	a->folder_fd = folder_fd;
	a->folder = folder;
	a->pattern = pattern;
	a->per_tar = per_tar;
	a->end = end;
	a->views = views;
	return a;
}

/* The next line into the tar's scratch manifest. */
static int keep_line(struct write_archive *a, const char *text, size_t n)
{
	for (size_t at = 0; at < n;) {
		ssize_t written = pwrite(a->scratch, text + at, n - at, a->scratch_size + (off_t)at);
		if (written < 0 && errno == EINTR)
			continue;
		if (written <= 0)
			return scratch_failed(a, written < 0 ? errno : EIO);
		at += (size_t)written;
	}
	a->scratch_size += (off_t)n;
	return 0;
}

/* Tar file `number`, begun under its temporary name with its head. A
 * temporary left by a crashed run is removed first, and ours is made new,
 * so nobody else's file is ever written into. */
static int begin_file(struct write_archive *a, int64_t number)
{
	a->number = number;
	a->lines = 0;
	a->scratch_size = 0;
	write_tar_name(a->pattern, number, a->name, sizeof a->name);
	write_tar_manifest_name(number, a->per_tar, a->manifest, sizeof a->manifest);
	snprintf(a->temp, sizeof a->temp, ".%s.tmp", a->name);
	int error = unlinkat(a->folder_fd, a->temp, 0) != 0 && errno != ENOENT ? errno : 0;
	if (!error && (a->tar_fd = openat(a->folder_fd, a->temp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC,
					  0666)) < 0)
		error = errno;
	if (!error)
		a->tar = write_tar_create(a->tar_fd, &error);
	if (!error)
		error = write_samples_head(a->tar, a->enabled, a->classes, a->dataset);
	if (error)
		return tar_failed(a, error);
	return ftruncate(a->scratch, 0) == 0 ? 0 : scratch_failed(a, errno);
}

/* Take back the tar file being written: its temporary removed. */
static void drop_file(struct write_archive *a)
{
	write_tar_destroy(a->tar);
	a->tar = NULL;
	if (a->tar_fd >= 0) {
		close(a->tar_fd);
		a->tar_fd = -1;
		unlinkat(a->folder_fd, a->temp, 0);
	}
}

/* Claim the lines of the tar file now in place, from its scratch file. */
static int claim_lines(struct write_archive *a, struct write_order *order)
{
	char buffer[65536];
	int error = 0;
	for (off_t at = 0; !error && at < a->scratch_size;) {
		size_t want = a->scratch_size - at < (off_t)sizeof buffer ? (size_t)(a->scratch_size - at)
									   : sizeof buffer;
		ssize_t n = pread(a->scratch, buffer, want, at);
		if (n <= 0)
			return scratch_failed(a, n < 0 ? errno : EIO);
		int64_t lines = 0;
		for (ssize_t i = 0; i < n; i++)
			lines += buffer[i] == '\n';
		error = write_order_claim(order, buffer, (size_t)n, lines);
		at += n;
	}
	return error;
}

/* The tar file being written, ended and renamed into place if it holds
 * every line it should, and its lines claimed; else dropped. */
static int finish_file(struct write_archive *a, struct write_order *order)
{
	int64_t last = (a->number + 1) * a->per_tar < a->end ? (a->number + 1) * a->per_tar : a->end;
	if (a->lines != (last - a->number * a->per_tar) * a->views) {
		drop_file(a);
		return 0;
	}
	int error = write_samples_tail(a->tar, a->manifest, a->scratch, a->scratch_size);
	write_tar_destroy(a->tar);
	a->tar = NULL;
	/* close() can report a deferred write error (NFS, quotas): check it. */
	if (close(a->tar_fd) != 0 && !error)
		error = errno;
	a->tar_fd = -1;
	if (!error && renameat(a->folder_fd, a->temp, a->folder_fd, a->name) != 0)
		error = errno;
	if (error) {
		unlinkat(a->folder_fd, a->temp, 0);
		return tar_failed(a, error);
	}
	return claim_lines(a, order);
}

int write_archive_put(struct write_archive *a, struct write_order *order, int64_t line,
		      const struct write_bundle *files, const char *text)
{
	int error = 0;
	if (a->files) {
		int64_t number = line / a->views / a->per_tar;
		if (a->tar && number != a->number)
			error = finish_file(a, order);
		if (!error && !a->tar)
			error = begin_file(a, number);
	}
	/* A skipped frame (no files) is no sample: a reader that asks each
	 * sample for its image would stop on it. Its line is in the manifest. */
	if (!error && files->count > 0 && (error = write_samples_frame(a->tar, files, text)) != 0)
		return tar_failed(a, error);
	size_t n = strlen(text);
	if (!error)
		error = keep_line(a, text, n);
	if (!error)
		a->lines++;
	/* The stream's frame is out to its reader: it counts now. */
	return error || a->files ? error : write_order_claim(order, text, n, 1);
}

int write_archive_end(struct write_archive *a, struct write_order *order)
{
	if (a->files)
		return a->tar ? finish_file(a, order) : 0;
	return tar_failed(a, write_samples_tail(a->tar, a->manifest, a->scratch, a->scratch_size));
}

void write_archive_destroy(struct write_archive *a)
{
	if (!a)
		return;
	drop_file(a);
	if (a->scratch >= 0)
		close(a->scratch);
	free(a->classes);
	free(a->dataset);
	free(a);
}

const char *write_archive_what(const struct write_archive *a)
{
	return a->what;
}
