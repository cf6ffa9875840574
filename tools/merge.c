/* merge.c: sdgc-merge, which joins the shards of a dataset into one.
 *
 * Shards of one dataset (see shard.h) write their frames into one folder,
 * each with its own manifest, frames.shard-I-of-N.jsonl. sdgc-merge checks
 * that every frame 0..N-1 is there exactly once with all the files its
 * line names, and then writes frames.jsonl, every line in index order --
 * byte for byte the manifest a single `sdgc -n N` run writes.
 *
 * Each manifest is already in index order (the writer guarantees it), so
 * the merge is a k-way merge of sorted streams: memory does not grow with
 * the dataset. An identical line in two manifests (a shard run twice, or a
 * frames.jsonl from an earlier merge) counts once; two different lines for
 * one index mean two datasets were mixed, and are an error.
 *
 * A scene with named views (dataset.json lists them) has one line per
 * view, the views of a frame in the cameras' order: lines are merged by
 * (index, view), and a frame counts as there only when all its views are.
 *
 * Every piece records the identity it was made with beside its manifest
 * (frames.shard-I-of-N.dataset.json, src/write/identity.h); a piece whose
 * identity is not the folder's dataset.json (other overrides, an edited
 * texture) is refused before anything is written, naming what differs.
 *
 * When frames are missing nothing is written; the missing ranges are
 * listed with the commands that render them (a shard's own command, with
 * --resume, so what it finished is kept), overrides included, and the
 * status is 75 (CLI_INCOMPLETE), which a job script can tell from the
 * errors that more rendering does not mend. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <inttypes.h>
#include <jansson.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "identity.h"

enum { MAX_MANIFESTS = 4096 };

static const char usage_text[] =
	"usage: sdgc-merge [options] -n N DIR\n"
	"\n"
	"Check that the dataset in DIR has every frame 0..N-1 exactly once with all\n"
	"its files, and write DIR/frames.jsonl from the shards' manifests.\n"
	"\n"
	"  -n, --frames N   the number of frames of the dataset\n"
	"      --scene FILE the scene, for the commands that render missing frames\n"
	"                   (default: the one DIR/dataset.json names)\n"
	"      --version    print the version and exit\n"
	"  -h, --help       print this help and exit\n"
	"\n"
	"Exit status: 0 merged, 75 frames missing (render them, then merge again),\n"
	"65 a bad or mixed manifest, 66 no manifest, 73 another dataset; see sdgc-merge(1).\n";

/* One manifest being read: its current line and that line's index. */
struct stream {
	char name[256];
	FILE *file;
	int64_t line_number;
	char *line;
	size_t capacity;
	int64_t index; /* -1 at the end */
	int64_t key;   /* index * views + the view's place: the merge order */
	bool incomplete; /* the current line's frame lacks a file */
	int shard, shards; /* from the name; -1 for frames.jsonl */
};

struct merge {
	const char *dir;
	int dir_fd;
	int64_t frames;
	const char *scene;
	int64_t seed;
	int stream_count;
	struct stream streams[MAX_MANIFESTS];
	int shards;              /* the N of frames.shard-I-of-N; 0 if none */
	int views;               /* lines per frame: dataset.json's "views", or 1 */
	char *view_names[64];    /* NULL-free when views > 1 */
	int64_t missing_ranges;
	char *dataset;           /* DIR/dataset.json's text */
	char *overrides;         /* " --set WORD" for each of its overrides */
	int status;              /* the worst error so far (cli.h); CLI_OK if none */
};

/* Print "sdgc-merge: MESSAGE", built whole, and keep the worst status.
 * Always false, so an error is reported and returned in one statement.
 * Missing frames are no error of this kind: they make the status
 * CLI_INCOMPLETE at the end, and only when nothing worse happened. */
static bool merge_error(struct merge *m, int status, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static bool merge_error(struct merge *m, int status, const char *fmt, ...)
{
	char message[2048];
	va_list args;
	va_start(args, fmt);
	vsnprintf(message, sizeof message, fmt, args);
	va_end(args);
	fprintf(stderr, "sdgc-merge: %s\n", message);
	if (status > m->status)
		m->status = status;
	return false;
}

/* ---- Reading manifests -------------------------------------------------- */

/* frames.jsonl (a whole run, or an earlier merge), frames.shard-I-of-N.jsonl
 * (sdgc --shard I/N) or frames.first-K.jsonl (sdgc --first K). */
static bool is_manifest_name(const char *name, int *shard, int *shards, bool *piece)
{
	*shard = *shards = -1;
	*piece = false;
	if (strcmp(name, "frames.jsonl") == 0)
		return true;
	char tail;
	long long first;
	if (sscanf(name, "frames.first-%lld.json%c", &first, &tail) == 2 && tail == 'l' &&
	    strlen(name) == strlen("frames.first-.jsonl") + 8)
		return *piece = true;
	return sscanf(name, "frames.shard-%d-of-%d.json%c", shard, shards, &tail) == 3 && tail == 'l' &&
	       strlen(name) == strlen("frames.shard--of-.jsonl") + 10 && *shards > 0;
}

/* Does every file the line names exist as a regular file? Names the first
 * one missing in `missing`. */
static bool files_present(const struct merge *m, json_t *line, char *missing, size_t size)
{
	json_t *files = json_object_get(line, "files");
	const char *kind;
	json_t *path;
	json_object_foreach(files, kind, path) {
		const char *p = json_string_value(path);
		struct stat st;
		if (!p || strstr(p, "..") || p[0] == '/' || fstatat(m->dir_fd, p, &st, AT_SYMLINK_NOFOLLOW) != 0 ||
		    !S_ISREG(st.st_mode)) {
			snprintf(missing, size, "%s", p ? p : kind);
			return false;
		}
	}
	return json_is_object(files);
}

/* The place of a line's view among the dataset's, 0 for a line without
 * one in a dataset without views, -1 when it does not belong. */
static int view_of(const struct merge *m, const char *view)
{
	if (m->views == 1)
		return view ? -1 : 0;
	for (int v = 0; view && v < m->views; v++)
		if (strcmp(view, m->view_names[v]) == 0)
			return v;
	return -1;
}

/* Read the stream's next line and its index. Returns false on a bad line. */
static bool advance(struct merge *m, struct stream *s)
{
	s->incomplete = false;
	ssize_t n = getline(&s->line, &s->capacity, s->file);
	if (n < 0) {
		s->index = s->key = -1;
		return true;
	}
	s->line_number++;
	json_error_t error;
	json_t *json = json_loads(s->line, 0, &error);
	json_t *index = json ? json_object_get(json, "index") : NULL;
	if (!json_is_integer(index)) {
		merge_error(m, CLI_DATAERR, "%s/%s:%" PRId64 ": %s", m->dir, s->name, s->line_number,
			    json ? "no frame index" : error.text);
		json_decref(json);
		return false;
	}
	int64_t next = json_integer_value(index);
	int view = view_of(m, json_string_value(json_object_get(json, "view")));
	if (view < 0 || next < 0 || next > (INT64_MAX - view) / m->views) {
		merge_error(m, CLI_DATAERR, "%s/%s:%" PRId64 ": frame %" PRId64 " has a view that dataset.json "
			    "does not list", m->dir, s->name, s->line_number, next);
		json_decref(json);
		return false;
	}
	int64_t key = next * m->views + view;
	char missing[512];
	bool ok = true;
	if (key <= s->key) {
		ok = merge_error(m, CLI_DATAERR, "%s/%s:%" PRId64 ": frame %" PRId64 " is out of order", m->dir,
				 s->name, s->line_number, next);
	} else if (!files_present(m, json, missing, sizeof missing)) {
		/* The frame counts as missing: its command renders it again. */
		fprintf(stderr, "sdgc-merge: %s/%s:%" PRId64 ": frame %" PRId64 " claims %s, which is missing\n",
			m->dir, s->name, s->line_number, next, missing);
		s->incomplete = true;
	}
	json_t *seed = json_object_get(json, "seed");
	if (json_is_integer(seed))
		m->seed = json_integer_value(seed);
	json_decref(json);
	s->index = next;
	s->key = key;
	return ok;
}

/* A whole small file of DIR, NUL-terminated; NULL when it cannot be read. */
static char *read_small(const struct merge *m, const char *name)
{
	int fd = openat(m->dir_fd, name, O_RDONLY | O_CLOEXEC);
	FILE *file = fd >= 0 ? fdopen(fd, "r") : NULL;
	if (!file) {
		if (fd >= 0)
			close(fd);
		return NULL;
	}
	char *text = NULL;
	size_t capacity = 0;
	ssize_t n = getdelim(&text, &capacity, '\0', file);
	fclose(file);
	if (n < 0) {
		free(text);
		return NULL;
	}
	return text;
}

/* A piece's recorded identity (frames.X.dataset.json beside frames.X.jsonl)
 * against the folder's; a piece without one (frames.jsonl, or a piece of
 * an older sdgc) is the folder's. */
static bool same_identity_as_folder(struct merge *m, const char *manifest)
{
	char name[300], where[320], why[1024];
	size_t n = strlen(manifest);
	if (strcmp(manifest, "frames.jsonl") == 0 || n + 8 > sizeof name)
		return true;
	snprintf(name, sizeof name, "%.*s.dataset.json", (int)(n - 6), manifest);
	char *piece = read_small(m, name);
	snprintf(where, sizeof where, "in %s", name);
	bool same = !piece || identity_same(piece, where, m->dataset, "in dataset.json", why, sizeof why);
	free(piece);
	if (!same) {
		merge_error(m, CLI_CANTCREAT, "%s/%s was made as another dataset: %s; nothing is written", m->dir,
			    manifest, why);
	}
	return same;
}

static bool open_manifests(struct merge *m)
{
	DIR *dir = fdopendir(dup(m->dir_fd));
	if (!dir)
		return merge_error(m, CLI_NOINPUT, "%s: %s", m->dir, strerror(errno));
	struct dirent *entry;
	bool ok = true;
	while ((entry = readdir(dir)) && ok) {
		int shard, shards;
		bool piece;
		if (!is_manifest_name(entry->d_name, &shard, &shards, &piece))
			continue;
		(void)piece;
		if (m->stream_count == MAX_MANIFESTS) {
			ok = merge_error(m, CLI_DATAERR, "%s: more than %d manifests", m->dir, MAX_MANIFESTS);
			break;
		}
		if (shards > 0 && m->shards && shards != m->shards) {
			ok = merge_error(m, CLI_DATAERR, "%s: shards of %d and of %d runs are mixed", m->dir,
					 m->shards, shards);
			break;
		}
		if (shards > 0)
			m->shards = shards;
		if (!same_identity_as_folder(m, entry->d_name)) {
			ok = false;
			break;
		}
		struct stream *s = &m->streams[m->stream_count++];
		*s = (struct stream){.index = -1, .key = -1, .shard = shard, .shards = shards};
		snprintf(s->name, sizeof s->name, "%s", entry->d_name);
		int fd = openat(m->dir_fd, s->name, O_RDONLY | O_CLOEXEC);
		s->file = fd >= 0 ? fdopen(fd, "r") : NULL;
		if (!s->file)
			ok = merge_error(m, CLI_NOINPUT, "%s/%s: %s", m->dir, s->name, strerror(errno));
	}
	closedir(dir);
	for (int i = 0; i < m->stream_count && ok; i++)
		ok = advance(m, &m->streams[i]);
	return ok;
}

/* ---- Merging ------------------------------------------------------------ */

/* A gap gets the command that renders exactly its frames as a new piece
 * (its own manifest, frames.first-K.jsonl); with --resume, running the
 * command again after an interruption continues it. */
static void report_missing(struct merge *m, int64_t from, int64_t to)
{
	if (m->missing_ranges++ == 0)
		fprintf(stderr, "sdgc-merge: %s is incomplete; missing frames:\n", m->dir);
	fprintf(stderr, "  %" PRId64 "-%" PRId64 "  render them with:\n", from, to - 1);
	char *scene = identity_shell_word(m->scene ? m->scene : "SCENE"), *dir = identity_shell_word(m->dir);
	fprintf(stderr, "    sdgc %s --seed %" PRId64 "%s --first %" PRId64 " -n %" PRId64 " -o %s --resume\n",
		scene ? scene : "SCENE", m->seed, m->overrides ? m->overrides : "", from, to - from,
		dir ? dir : m->dir);
	free(scene);
	free(dir);
}

/* Take line `key` (frame index * views + view) from every stream at it;
 * write it to `out`. `found` tells whether it is there with all its files. */
static bool take_line(struct merge *m, int64_t key, FILE *out, bool *found)
{
	int64_t index = key / m->views;
	const char *line = NULL;
	const char *first_name = NULL;
	char *copy = NULL;
	bool ok = true;
	*found = false;
	for (int i = 0; i < m->stream_count; i++) {
		struct stream *s = &m->streams[i];
		if (s->key != key)
			continue;
		if (!line) {
			copy = strdup(s->line);
			line = copy, first_name = s->name;
		} else if (strcmp(line, s->line) != 0) {
			ok = merge_error(m, CLI_DATAERR, "frame %" PRId64 " differs between %s and %s: two datasets "
					 "are mixed", index, first_name, s->name);
		}
		*found = *found || !s->incomplete;
		ok = advance(m, s) && ok;
	}
	if (line && out)
		fputs(line, out);
	free(copy);
	return ok;
}

/* The first frame index from `index` on that some stream holds, or
 * m->frames when none does: the frames before it are missing, and are
 * passed over at once, so the work follows what the folder holds, not
 * -n. A stream left behind `index` (out of order, already reported)
 * holds nothing ahead. */
static int64_t next_held(const struct merge *m, int64_t index)
{
	int64_t next = m->frames;
	for (int i = 0; i < m->stream_count; i++) {
		int64_t key = m->streams[i].key;
		if (key >= 0 && key / m->views >= index && key / m->views < next)
			next = key / m->views;
	}
	return next;
}

static bool merge_all(struct merge *m, FILE *out)
{
	bool ok = true;
	int64_t gap_from = -1;
	for (int64_t index = 0; index < m->frames; index++) {
		int64_t next = next_held(m, index);
		if (next > index) {
			gap_from = gap_from < 0 ? index : gap_from;
			if ((index = next) >= m->frames)
				break;
		}
		bool found = true;
		for (int v = 0; v < m->views; v++) {
			bool there;
			ok = take_line(m, index * m->views + v, ok ? out : NULL, &there) && ok;
			found = found && there;
		}
		if (!found && gap_from < 0)
			gap_from = index;
		if (found && gap_from >= 0) {
			report_missing(m, gap_from, index);
			gap_from = -1;
		}
	}
	if (gap_from >= 0)
		report_missing(m, gap_from, m->frames);
	for (int i = 0; i < m->stream_count; i++) {
		if (m->streams[i].index >= m->frames) {
			ok = merge_error(m, CLI_DATAERR, "%s has frame %" PRId64 ", beyond the %" PRId64 " of the "
					 "dataset", m->streams[i].name, m->streams[i].index, m->frames);
		}
	}
	return ok && m->missing_ranges == 0;
}

/* ---- The program -------------------------------------------------------- */

/* DIR/dataset.json, which every piece of one dataset shares: without it
 * what made the pieces cannot be known, and nothing is merged. It names
 * the scene and the overrides for the commands that render missing
 * frames. The frame count is not there -- shards of any size share one
 * dataset.json -- so -n is needed. */
static bool read_dataset_json(struct merge *m)
{
	if (!(m->dataset = read_small(m, "dataset.json")))
		return merge_error(m, CLI_CANTCREAT, "%s/dataset.json: %s: what made the pieces cannot be "
				   "known; nothing is written", m->dir, strerror(errno));
	json_t *dataset = json_loads(m->dataset, 0, NULL);
	json_t *scene = json_object_get(dataset, "scene"), *overrides = json_object_get(dataset, "overrides");
	if (!m->scene && json_is_string(scene))
		m->scene = strdup(json_string_value(scene));
	size_t i;
	json_t *o;
	json_array_foreach(overrides, i, o) {
		const char *given = json_string_value(json_object_get(o, "given"));
		char *word = given ? identity_shell_word(given) : NULL, *longer = NULL;
		if (word && asprintf(&longer, "%s --set %s", m->overrides ? m->overrides : "", word) >= 0) {
			free(m->overrides);
			m->overrides = longer;
		}
		free(word);
	}
	json_decref(dataset);
	return true;
}

/* The views of every frame, in line order, from dataset.json; a dataset
 * without "views" has one unnamed view. */
static bool views_from_dataset_json(struct merge *m)
{
	char path[4096];
	snprintf(path, sizeof path, "%s/dataset.json", m->dir);
	json_t *dataset = json_load_file(path, 0, NULL);
	json_t *views = json_object_get(dataset, "views");
	bool ok = true;
	m->views = 1;
	if (views) {
		size_t n = json_array_size(views);
		ok = n >= 1 && n <= sizeof m->view_names / sizeof m->view_names[0];
		for (size_t v = 0; ok && v < n; v++) {
			const char *name = json_string_value(json_array_get(views, v));
			ok = name && (m->view_names[v] = strdup(name));
		}
		if (ok)
			m->views = (int)n;
		else
			merge_error(m, CLI_DATAERR, "%s: \"views\" is not a list of names", path);
	}
	json_decref(dataset);
	return ok;
}

/* Free what the merge holds; the exit status: the worst error, else
 * CLI_INCOMPLETE when frames are missing, else CLI_OK. */
static int finish(struct merge *m)
{
	for (int i = 0; i < m->stream_count; i++) {
		if (m->streams[i].file)
			fclose(m->streams[i].file);
		free(m->streams[i].line);
	}
	for (size_t v = 0; v < sizeof m->view_names / sizeof m->view_names[0]; v++)
		free(m->view_names[v]);
	free(m->dataset);
	free(m->overrides);
	if (m->status == CLI_OK && m->missing_ranges > 0)
		return CLI_INCOMPLETE;
	return m->status;
}

/* The command line into `m`: CLI_OK, a usage error's status, or -1 when
 * --help or --version was printed and the program should stop with 0. */
static int parse_options(int argc, char **argv, struct merge *m)
{
	static const struct option options[] = {
		{"frames", required_argument, NULL, 'n'},
		{"scene", required_argument, NULL, 's'},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{0},
	};
	int c, status;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":n:h", options, NULL)) != -1) {
		char *end;
		switch (c) {
		case 'n':
			m->frames = strtoll(optarg, &end, 10);
			if (*end || m->frames < 1)
				return cli_usage_error("sdgc-merge", "-n expects a positive number of frames, not '%s'",
						       optarg);
			break;
		case 's': m->scene = optarg; break;
		case CLI_OPT_VERSION: status = cli_print_version("sdgc-merge"); return status ? status : -1;
		case 'h': status = cli_print_help(usage_text); return status ? status : -1;
		case ':': return cli_usage_error("sdgc-merge", "option '%s' needs a value", argv[optind - 1]);
		default: return cli_usage_error("sdgc-merge", "unknown option '%s'", argv[optind - 1]);
		}
	}
	if (optind != argc - 1)
		return cli_usage_error("sdgc-merge", "expected one DIR");
	if (m->frames == 0)
		return cli_usage_error("sdgc-merge", "how many frames has the dataset? give -n N");
	m->dir = argv[optind];
	return CLI_OK;
}

/* Merge every manifest into a temporary, renamed to frames.jsonl only
 * when the dataset is complete. */
static void merge_into_place(struct merge *m)
{
	const char *temp = ".frames.jsonl.merge.tmp";
	int fd = openat(m->dir_fd, temp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
	FILE *out = fd >= 0 ? fdopen(fd, "w") : NULL;
	if (!out) {
		merge_error(m, CLI_IOERR, "%s/%s: %s", m->dir, temp, strerror(errno));
		return;
	}
	bool ok = merge_all(m, out);
	if (fclose(out) != 0 && ok)
		ok = merge_error(m, CLI_IOERR, "%s/%s: %s", m->dir, temp, strerror(errno));
	if (ok && renameat(m->dir_fd, temp, m->dir_fd, "frames.jsonl") != 0)
		ok = merge_error(m, CLI_IOERR, "%s/frames.jsonl: %s", m->dir, strerror(errno));
	if (!ok) {
		unlinkat(m->dir_fd, temp, 0);
		return;
	}
	fprintf(stderr, "sdgc-merge: %s: %" PRId64 " %s from %d %s, complete\n", m->dir, m->frames,
		cli_plural(m->frames, "frame", "frames"), m->stream_count,
		cli_plural(m->stream_count, "manifest", "manifests"));
}

int main(int argc, char **argv)
{
	static struct merge m; /* large: the stream table */
	int status = parse_options(argc, argv, &m);
	if (status != CLI_OK)
		return status < 0 ? CLI_OK : status;
	m.dir_fd = open(m.dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (m.dir_fd < 0) {
		merge_error(&m, CLI_NOINPUT, "%s: %s", m.dir, strerror(errno));
		return finish(&m);
	}
	if (read_dataset_json(&m) && views_from_dataset_json(&m) && open_manifests(&m)) {
		if (m.stream_count == 0)
			merge_error(&m, CLI_NOINPUT, "%s: no manifests (frames*.jsonl)", m.dir);
		else
			merge_into_place(&m);
	}
	return finish(&m);
}
