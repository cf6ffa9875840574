/* sdgc-split: assign each frame of a dataset to train, val or test.
 *
 * The split of a frame is a hash of its index (tool_split_of), not a
 * shuffle of the frames there are now: a dataset grown from 10 000 frames to
 * 20 000 keeps every old frame where it was, so a model's validation set
 * never leaks into its next training set. The lists it writes hold the
 * frames' RGB files, one per line, relative to the dataset folder, which is
 * what training scripts and YOLO's data.yaml accept. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "toolkit.h"

static const char usage[] =
	"usage: sdgc-split [options] DATASET\n"
	"Assign every frame of DATASET to train, val or test by a hash of its index.\n"
	"\n"
	"  --train F, --val F, --test F   fractions, adding up to 1 (default 0.8 0.1 0.1)\n"
	"  -o, --output DIR   write DIR/train.txt, val.txt, test.txt (default: DATASET)\n"
	"  -l, --list         print 'INDEX SPLIT' lines to standard output instead\n"
	"      --version      print the version and exit\n"
	"  -h, --help         print this help and exit\n";

struct options {
	const char *dataset, *output;
	bool list;
	struct tool_splitter splitter;
};

static int parse_options(int argc, char **argv, struct options *o)
{
	static const struct option longs[] = {
		TOOL_SPLIT_OPTIONS,
		{"output", required_argument, NULL, 'o'},
		{"list", no_argument, NULL, 'l'},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0}};
	tool_splitter_init(&o->splitter);
	int c;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:lh", longs, NULL)) != -1) {
		switch (c) {
		case TOOL_OPT_TRAIN: case TOOL_OPT_VAL: case TOOL_OPT_TEST:
			if (!tool_splitter_option(&o->splitter, c - TOOL_OPT_TRAIN, optarg)) return TOOL_USAGE;
			break;
		case 'o': o->output = optarg; break;
		case 'l': o->list = true; break;
		case 'h': return tool_help(usage);
		case CLI_OPT_VERSION: return tool_version();
		default: return tool_bad_option(c, argv);
		}
	}
	if (optind != argc - 1)
		return tool_usage_error("expected one DATASET folder");
	o->dataset = argv[optind];
	if (!tool_splitter_check(&o->splitter))
		return TOOL_USAGE;
	return TOOL_OK;
}

/* Append one line to a growing in-memory list, written whole at the end. */
static bool append_line(char **text, size_t *length, const char *line)
{
	size_t n = strlen(line);
	char *grown = realloc(*text, *length + n + 2);
	if (!grown)
		return tool_error(TOOL_INTERNAL, NULL, "out of memory");
	memcpy(grown + *length, line, n);
	grown[*length + n] = '\n';
	*length += n + 1;
	grown[*length] = '\0';
	*text = grown;
	return true;
}

static bool write_lists(const struct tool_dataset *ds, const struct options *o)
{
	char *text[TOOL_SPLITS] = {NULL};
	size_t length[TOOL_SPLITS] = {0};
	bool ok = true;
	for (size_t i = 0; ok && i < ds->count; i++) {
		json_t *frame = tool_dataset_frame(ds, i);
		const char *rgb = json_string_value(json_object_get(json_object_get(frame, "files"), "rgb"));
		if (frame && !rgb)
			tool_error(TOOL_DATAERR, ds->dir, "frame %ld names no \"rgb\" file", ds->indices[i]);
		enum tool_split k = tool_split_of(&o->splitter, ds->indices[i]);
		ok = rgb && append_line(&text[k], &length[k], rgb);
		json_decref(frame);
	}
	const char *dir = o->output ? o->output : o->dataset;
	ok = ok && tool_make_dirs(dir);
	for (int k = 0; ok && k < TOOL_SPLITS; k++) {
		char path[4200];
		snprintf(path, sizeof path, "%s/%s.txt", dir, tool_split_names[k]);
		ok = tool_write_file(path, text[k] ? text[k] : "", length[k]);
		size_t lines = 0;
		for (size_t j = 0; j < length[k]; j++)
			lines += text[k][j] == '\n';
		if (ok)
			tool_note("%s: %zu %s in %s", tool_split_names[k], lines,
				  cli_plural((int64_t)lines, "frame", "frames"), path);
	}
	for (int k = 0; k < TOOL_SPLITS; k++)
		free(text[k]);
	return ok;
}

static void print_list(const struct tool_dataset *ds, const struct options *o)
{
	for (size_t i = 0; i < ds->count; i++) {
		long index = ds->indices[i];
		if (i > 0 && ds->indices[i - 1] == index)
			continue; /* another view of the same frame: one split for all */
		printf("%ld %s\n", index, tool_split_names[tool_split_of(&o->splitter, index)]);
	}
}

int main(int argc, char **argv)
{
	tool_init("sdgc-split");
	struct options o = {0};
	int status = parse_options(argc, argv, &o);
	struct tool_dataset ds;
	if (!tool_begin(&status, o.dataset, &ds))
		return status;
	if (o.list)
		print_list(&ds, &o);
	else
		write_lists(&ds, &o);
	tool_dataset_finish(&ds);
	if (fflush(stdout) != 0)
		tool_error(TOOL_IOERR, "standard output", "write failed");
	return tool_status;
}
