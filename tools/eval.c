/* sdgc-eval: how far a segmentation model's predictions are from the truth:
 * per-class intersection over union, their mean, pixel accuracy and the
 * confusion matrix.
 *
 * This is the metric the project's study judged every change by: train on
 * synthetic frames, predict on a few hand-labelled real photos, and read
 * the gap class by class. Masks are matched by file name (every truth mask
 * needs a prediction of the same name) and may be 8- or 16-bit PNGs; the
 * truth may also be a dataset folder, whose manifest names its masks.
 *
 * One confusion matrix over all pixels of all masks, rows the truth and
 * columns the prediction; pixels whose truth is the ignore id are left out.
 * For class c, IoU = TP / (TP + FP + FN) from that matrix; a class with no
 * pixel in either truth or prediction has no IoU and is left out of the
 * mean, as in the usual benchmarks. */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "toolkit.h"

static const char usage[] =
	"usage: sdgc-eval [options] PRED_DIR TRUTH_DIR\n"
	"Compare predicted semantic masks with true ones, matched by file name.\n"
	"TRUTH_DIR may be a dataset written by sdgc: its manifest's semantic masks.\n"
	"\n"
	"  -c, --classes FILE  class names and the ignore id (default: classes.json in\n"
	"                      TRUTH_DIR or its parent, then in PRED_DIR or its parent)\n"
	"  -i, --ignore ID     truth id left out (default: the classes' unlabeled id, or 255)\n"
	"      --json          print JSON instead of a table\n"
	"      --version       print the version and exit\n"
	"  -h, --help          print this help and exit\n";

struct options {
	const char *pred_dir, *truth_dir, *classes_path;
	long ignore; /* -1: from the class table */
	bool json;
};

/* ---- The confusion matrix over the ids that occur ------------------------ */

/* Ids are mapped to dense indices as they are met, so a 16-bit mask with a
 * handful of classes costs a handful of rows, not 65536. */
struct confusion {
	int32_t index_of[65536]; /* -1: not seen yet */
	int *ids;                 /* index -> id */
	size_t count, capacity;
	uint64_t *cells; /* capacity x capacity, row = truth index */
	uint64_t counted, ignored;
};

static void confusion_init(struct confusion *m)
{
	memset(m->index_of, 0xff, sizeof m->index_of); /* every entry -1 */
	m->ids = NULL;
	m->cells = NULL;
	m->count = m->capacity = 0;
	m->counted = m->ignored = 0;
}

static void confusion_finish(struct confusion *m)
{
	free(m->ids);
	free(m->cells);
}

static bool grow(struct confusion *m)
{
	size_t capacity = m->capacity ? 2 * m->capacity : 16;
	int *ids = realloc(m->ids, capacity * sizeof *ids);
	uint64_t *cells = calloc(capacity * capacity, sizeof *cells);
	if (!ids || !cells) {
		free(cells);
		if (ids)
			m->ids = ids;
		return tool_error(TOOL_INTERNAL, NULL, "out of memory");
	}
	/* Re-lay the old rows into the wider matrix. */
	for (size_t r = 0; r < m->count; r++)
		memcpy(cells + r * capacity, m->cells + r * m->capacity, m->count * sizeof *cells);
	free(m->cells);
	m->ids = ids;
	m->cells = cells;
	m->capacity = capacity;
	return true;
}

/* The dense index of `id`, adding it if new; -1 when out of memory. */
static int32_t index_of(struct confusion *m, int id)
{
	if (m->index_of[id] >= 0)
		return m->index_of[id];
	if (m->count == m->capacity && !grow(m))
		return -1;
	m->ids[m->count] = id;
	m->index_of[id] = (int32_t)m->count;
	return (int32_t)m->count++;
}

static bool add_pixels(struct confusion *m, const uint16_t *truth, const uint16_t *pred, size_t n,
		       long ignore)
{
	for (size_t i = 0; i < n; i++) {
		if (truth[i] == ignore) {
			m->ignored++;
			continue;
		}
		int32_t r = index_of(m, truth[i]), c = index_of(m, pred[i]);
		if (r < 0 || c < 0)
			return false;
		m->cells[(size_t)r * m->capacity + (size_t)c]++;
		m->counted++;
	}
	return true;
}

static uint64_t cell(const struct confusion *m, size_t r, size_t c)
{
	return m->cells[r * m->capacity + c];
}

/* ---- Per-class results ------------------------------------------------------ */

struct class_result {
	int id;
	uint64_t tp, fp, fn;
	double iou; /* < 0: no pixel in truth or prediction */
};

static void class_result(const struct confusion *m, size_t k, struct class_result *out)
{
	uint64_t truth = 0, pred = 0;
	for (size_t j = 0; j < m->count; j++) {
		truth += cell(m, k, j);
		pred += cell(m, j, k);
	}
	out->id = m->ids[k];
	out->tp = cell(m, k, k);
	out->fn = truth - out->tp;
	out->fp = pred - out->tp;
	uint64_t uni = out->tp + out->fp + out->fn;
	out->iou = uni ? (double)out->tp / (double)uni : -1.0;
}

/* Every class of the table gets a row before any pixel is counted, so a
 * class absent from every mask is still reported (with no IoU). */
static bool register_classes(struct confusion *m, const struct tool_classes *classes)
{
	for (size_t i = 0; i < classes->count; i++)
		if (index_of(m, classes->items[i].id) < 0)
			return false;
	return true;
}

static const struct confusion *sorting; /* qsort has no context argument */

static int compare_by_id(const void *a, const void *b)
{
	return sorting->ids[*(const size_t *)a] - sorting->ids[*(const size_t *)b];
}

/* Indices in increasing id order, for output; the matrix keeps the order
 * in which ids were met. */
static size_t *sorted_order(const struct confusion *m)
{
	size_t *order = malloc((m->count + 1) * sizeof *order);
	if (!order)
		return NULL;
	for (size_t k = 0; k < m->count; k++)
		order[k] = k;
	sorting = m;
	qsort(order, m->count, sizeof *order, compare_by_id);
	return order;
}

/* ---- Reading the masks -------------------------------------------------------- */

static bool ends_with_png(const char *name)
{
	size_t n = strlen(name);
	return n > 4 && strcmp(name + n - 4, ".png") == 0;
}

static int compare_names(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The .png names in `dir`, sorted, so results do not depend on readdir. */
static bool list_masks(const char *dir, char ***names, size_t *count)
{
	DIR *d = opendir(dir);
	if (!d)
		return tool_error(TOOL_NOINPUT, dir, "%s", strerror(errno));
	size_t capacity = 0;
	*names = NULL;
	*count = 0;
	bool ok = true;
	struct dirent *e;
	while (ok && (e = readdir(d))) {
		if (!ends_with_png(e->d_name))
			continue;
		if (*count == capacity) {
			capacity = capacity ? 2 * capacity : 64;
			char **grown = realloc(*names, capacity * sizeof *grown);
			if (!grown) {
				ok = tool_error(TOOL_INTERNAL, NULL, "out of memory");
				break;
			}
			*names = grown;
		}
		(*names)[(*count)++] = strdup(e->d_name);
	}
	closedir(d);
	if (ok && *count == 0)
		ok = tool_error(TOOL_NOINPUT, dir, "no .png masks here");
	if (ok)
		qsort(*names, *count, sizeof **names, compare_names);
	return ok;
}

static bool compare_pair(struct confusion *m, const char *pred_path, const char *truth_path,
			 long ignore)
{
	int tw, th, pw, ph;
	uint16_t *truth = NULL, *pred = NULL;
	bool ok = tool_read_mask(truth_path, &tw, &th, &truth);
	if (ok && access(pred_path, R_OK) != 0)
		ok = tool_error(TOOL_NOINPUT, pred_path, "%s (every truth mask needs a prediction of the same name)",
				strerror(errno));
	ok = ok && tool_read_mask(pred_path, &pw, &ph, &pred);
	if (ok && (tw != pw || th != ph))
		ok = tool_error(TOOL_DATAERR, pred_path, "size %dx%d, but the truth %s is %dx%d", pw, ph,
				truth_path, tw, th);
	ok = ok && add_pixels(m, truth, pred, (size_t)tw * (size_t)th, ignore);
	free(truth);
	free(pred);
	return ok;
}

/* TRUTH_DIR is a dataset sdgc wrote: the truth is the manifest's semantic
 * masks, each matched with the prediction of the same file name. */
static bool accumulate_dataset(struct confusion *m, const struct options *o, long ignore)
{
	struct tool_dataset ds;
	if (!tool_dataset_load(&ds, o->truth_dir))
		return false;
	bool ok = ds.count > 0 || tool_error(TOOL_DATAERR, o->truth_dir, "the manifest has no frames");
	for (size_t i = 0; ok && i < ds.count; i++) {
		char pred_path[4400], truth_path[4200];
		json_t *frame = tool_dataset_frame(&ds, i);
		ok = frame && tool_frame_path(&ds, frame, "semantic", truth_path, sizeof truth_path);
		json_decref(frame);
		const char *slash = strrchr(truth_path, '/');
		snprintf(pred_path, sizeof pred_path, "%s/%s", o->pred_dir, slash ? slash + 1 : truth_path);
		ok = ok && compare_pair(m, pred_path, truth_path, ignore);
	}
	tool_dataset_finish(&ds);
	return ok;
}

static bool accumulate(struct confusion *m, const struct options *o, long ignore)
{
	char manifest[4200];
	snprintf(manifest, sizeof manifest, "%s/frames.jsonl", o->truth_dir);
	if (access(manifest, F_OK) == 0)
		return accumulate_dataset(m, o, ignore);
	char **names = NULL;
	size_t count = 0;
	if (!list_masks(o->truth_dir, &names, &count))
		return false;
	bool ok = true;
	for (size_t i = 0; ok && i < count; i++) {
		char pred_path[4200], truth_path[4200];
		snprintf(pred_path, sizeof pred_path, "%s/%s", o->pred_dir, names[i]);
		snprintf(truth_path, sizeof truth_path, "%s/%s", o->truth_dir, names[i]);
		ok = compare_pair(m, pred_path, truth_path, ignore);
	}
	for (size_t i = 0; i < count; i++)
		free(names[i]);
	free(names);
	return ok;
}

/* ---- The class table ------------------------------------------------------------ */

static bool find_classes(const struct options *o, struct tool_classes *classes)
{
	if (o->classes_path)
		return tool_classes_load(classes, o->classes_path);
	const char *dirs[2] = {o->truth_dir, o->pred_dir};
	for (int d = 0; d < 2; d++) {
		for (int up = 0; up < 2; up++) {
			char path[4200];
			snprintf(path, sizeof path, "%s%s/classes.json", dirs[d], up ? "/.." : "");
			if (access(path, F_OK) == 0)
				return tool_classes_load(classes, path);
		}
	}
	/* No table: ids are their own names, and 255 is unlabeled as in sdgc. */
	*classes = (struct tool_classes){.background = -1, .unlabeled = 255};
	return true;
}

/* ---- Output --------------------------------------------------------------------- */

static void name_of(const struct tool_classes *classes, int id, char *out, size_t size)
{
	const char *name = tool_class_name(classes, id);
	if (name)
		snprintf(out, size, "%s", name);
	else
		snprintf(out, size, "id %d", id);
}

static double mean_iou(const struct confusion *m, long ignore, size_t *classes_in_mean)
{
	double sum = 0.0;
	*classes_in_mean = 0;
	for (size_t k = 0; k < m->count; k++) {
		struct class_result r;
		class_result(m, k, &r);
		if (r.id == ignore || r.iou < 0)
			continue;
		sum += r.iou;
		(*classes_in_mean)++;
	}
	return *classes_in_mean ? sum / (double)*classes_in_mean : 0.0;
}

static double pixel_accuracy(const struct confusion *m)
{
	uint64_t correct = 0;
	for (size_t k = 0; k < m->count; k++)
		correct += cell(m, k, k);
	return m->counted ? (double)correct / (double)m->counted : 0.0;
}

static void print_table(const struct confusion *m, const size_t *order,
			const struct tool_classes *classes, long ignore)
{
	printf("%-16s %5s %8s %12s %12s %12s\n", "class", "id", "IoU", "TP", "FP", "FN");
	for (size_t i = 0; i < m->count; i++) {
		struct class_result r;
		class_result(m, order[i], &r);
		if (r.id == ignore)
			continue;
		char name[64];
		name_of(classes, r.id, name, sizeof name);
		char iou[16] = "-";
		if (r.iou >= 0)
			snprintf(iou, sizeof iou, "%.4f", r.iou);
		printf("%-16s %5d %8s %12llu %12llu %12llu\n", name, r.id, iou, (unsigned long long)r.tp,
		       (unsigned long long)r.fp, (unsigned long long)r.fn);
	}
	size_t in_mean;
	double miou = mean_iou(m, ignore, &in_mean);
	printf("\nmIoU %.4f over %zu %s; pixel accuracy %.4f over %llu %s (%llu ignored, id %ld)\n",
	       miou, in_mean, cli_plural((int64_t)in_mean, "class", "classes"), pixel_accuracy(m),
	       (unsigned long long)m->counted, cli_plural((int64_t)m->counted, "pixel", "pixels"),
	       (unsigned long long)m->ignored, ignore);
	printf("\nconfusion matrix (rows: true id, columns: predicted id)\n%6s", "");
	for (size_t c = 0; c < m->count; c++)
		printf(" %10d", m->ids[order[c]]);
	putchar('\n');
	for (size_t r = 0; r < m->count; r++) {
		if (m->ids[order[r]] == ignore)
			continue;
		printf("%6d", m->ids[order[r]]);
		for (size_t c = 0; c < m->count; c++)
			printf(" %10llu", (unsigned long long)cell(m, order[r], order[c]));
		putchar('\n');
	}
}

static json_t *class_json(const struct confusion *m, const struct tool_classes *classes, size_t k)
{
	struct class_result r;
	class_result(m, k, &r);
	char name[64];
	name_of(classes, r.id, name, sizeof name);
	return json_pack("{s:i,s:s,s:o,s:I,s:I,s:I}", "id", r.id, "name", name, "iou",
			 r.iou >= 0 ? json_real(r.iou) : json_null(), "tp", (json_int_t)r.tp, "fp",
			 (json_int_t)r.fp, "fn", (json_int_t)r.fn);
}

/* The matrix is square over every id met, the ignore id included (its row
 * is zero: those pixels are not counted; its column counts predictions of
 * "unlabeled" where the truth has a class). */
static bool print_json(const struct confusion *m, const size_t *order,
		       const struct tool_classes *classes, long ignore)
{
	json_t *list = json_array(), *ids = json_array(), *matrix = json_array();
	for (size_t i = 0; i < m->count; i++) {
		size_t k = order[i];
		json_array_append_new(ids, json_integer(m->ids[k]));
		json_t *row = json_array();
		for (size_t c = 0; c < m->count; c++)
			json_array_append_new(row, json_integer((json_int_t)cell(m, k, order[c])));
		json_array_append_new(matrix, row);
		if (m->ids[k] != ignore)
			json_array_append_new(list, class_json(m, classes, k));
	}
	size_t in_mean;
	double miou = mean_iou(m, ignore, &in_mean);
	json_t *root = json_pack("{s:o,s:f,s:I,s:f,s:I,s:I,s:I,s:{s:o,s:o}}", "classes", list, "miou", miou,
				 "classes_in_mean", (json_int_t)in_mean, "pixel_accuracy", pixel_accuracy(m),
				 "pixels", (json_int_t)m->counted, "ignored", (json_int_t)m->ignored,
				 "ignore_id", (json_int_t)ignore, "confusion", "ids", ids, "matrix", matrix);
	if (!root)
		return tool_error(TOOL_INTERNAL, NULL, "out of memory");
	bool ok = json_dumpf(root, stdout, JSON_INDENT(2) | JSON_REAL_PRECISION(10)) == 0;
	putchar('\n');
	json_decref(root);
	return ok;
}

/* ---- Main ------------------------------------------------------------------------ */

static int parse_options(int argc, char **argv, struct options *o)
{
	/* --json has no letter: -j is the thread count in sdgc and sdgc-bench. */
	enum { OPT_JSON = 256 };
	static const struct option longs[] = {
		{"classes", required_argument, NULL, 'c'},
		{"ignore", required_argument, NULL, 'i'},
		{"json", no_argument, NULL, OPT_JSON},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0}};
	o->ignore = -1;
	int c;
	char *end;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:i:h", longs, NULL)) != -1) {
		switch (c) {
		case 'c': o->classes_path = optarg; break;
		case 'i':
			o->ignore = strtol(optarg, &end, 10);
			if (end == optarg || *end || o->ignore < 0 || o->ignore > 65535)
				return tool_usage_error("--ignore: '%s' is not an id in 0..65535", optarg);
			break;
		case OPT_JSON: o->json = true; break;
		case 'h': return tool_help(usage);
		case CLI_OPT_VERSION: return tool_version();
		default: return tool_bad_option(c, argv);
		}
	}
	if (optind != argc - 2)
		return tool_usage_error("expected PRED_DIR and TRUTH_DIR");
	o->pred_dir = argv[optind];
	o->truth_dir = argv[optind + 1];
	return TOOL_OK;
}

int main(int argc, char **argv)
{
	tool_init("sdgc-eval");
	struct options o = {0};
	int status = parse_options(argc, argv, &o);
	if (status != TOOL_OK)
		return status == TOOL_HELP_SHOWN ? TOOL_OK : status;
	struct tool_classes classes;
	if (!find_classes(&o, &classes))
		return tool_status;
	long ignore = o.ignore >= 0 ? o.ignore : classes.unlabeled >= 0 ? classes.unlabeled : 255;
	struct confusion *m = malloc(sizeof *m); /* 256 KiB of index: not on the stack */
	bool ok = m != NULL || tool_error(TOOL_INTERNAL, NULL, "out of memory");
	if (ok)
		confusion_init(m);
	ok = ok && register_classes(m, &classes) && accumulate(m, &o, ignore);
	size_t *order = ok ? sorted_order(m) : NULL;
	if (ok && !order)
		ok = tool_error(TOOL_INTERNAL, NULL, "out of memory");
	if (ok && o.json)
		print_json(m, order, &classes, ignore);
	else if (ok)
		print_table(m, order, &classes, ignore);
	free(order);
	if (m)
		confusion_finish(m);
	free(m);
	tool_classes_finish(&classes);
	if (fflush(stdout) != 0)
		tool_error(TOOL_IOERR, "standard output", "write failed");
	return tool_status;
}
