/* samples.c: a tar in the sample layout, which WebDataset reads as it is
 * and tar x turns into the folder layout (docs/design.md, decision 18).
 *
 * WebDataset (and the readers built like it) makes a sample of the
 * regular files in a row whose names share everything before the first
 * dot of their last part, the key, and skips every other entry: folders,
 * links, and names under a folder "__name__/". So each line of a run,
 * one frame or one view of it, is one sample:
 *
 *     00000012.rgb.png  00000012.semantic.png  00000012.instance.png
 *     00000012.depth.exr  00000012.json          (the frame's manifest line)
 *
 * (with views 00000012_left.rgb.png ...: a key holds no dot), followed by
 * hard links under the folder layout's names, rgb/00000012.png and so on,
 * which WebDataset skips and tar x makes into second names of the same
 * files. The dataset's own files are regular members under __meta__/,
 * which WebDataset skips, each linked under its folder-layout name:
 *
 *     __meta__/ rgb/ semantic/ ...                  the folders
 *     __meta__/classes.json    classes.json  (link)
 *     __meta__/dataset.json    dataset.json  (link)
 *     ... the frames' samples and their links, in line order ...
 *     __meta__/frames.jsonl    frames.jsonl  (link)  last: a tar entry
 *                                            states its size first
 *
 * A training loop reads every sample as it arrives, its labels in its
 * json, and tar x of the same bytes gives the folder -o DIR writes (with
 * the samples' names and __meta__/ beside it), whose manifest lines name
 * files that are there. */
#include "write_internal.h"

#include <inttypes.h>
#include <stdio.h>
#include <string.h>

void write_sample_key(const struct plan *plan, const struct frame *frame, char *buf, size_t size)
{
	if (plan_has_views(plan))
		snprintf(buf, size, "%08" PRId64 "_%s", frame->index, plan->cameras[frame->view].name);
	else
		snprintf(buf, size, "%08" PRId64, frame->index);
}

/* A file of the dataset's own: under __meta__/, and linked to its name. */
static int put_meta(struct write_tar *tar, const char *name, const void *data, size_t size)
{
	char path[WRITE_NAME_MAX + 16];
	snprintf(path, sizeof path, WRITE_META "/%s", name);
	int error = write_tar_file(tar, path, data, size);
	return error ? error : write_tar_link(tar, name, path);
}

int write_samples_head(struct write_tar *tar, const bool enabled[PLAN_OUT_COUNT], const char *classes,
		       const char *dataset)
{
	int error = write_tar_folder(tar, WRITE_META);
	for (int k = 0; !error && k < PLAN_OUT_COUNT; k++)
		if (enabled[k])
			error = write_tar_folder(tar, plan_output_name((enum plan_output_kind)k));
	if (!error)
		error = put_meta(tar, "classes.json", classes, strlen(classes));
	return error ? error : put_meta(tar, "dataset.json", dataset, strlen(dataset));
}

int write_samples_frame(struct write_tar *tar, const struct write_bundle *files, const char *line)
{
	char member[PLAN_OUT_COUNT][2 * WRITE_NAME_MAX], json[WRITE_NAME_MAX + 8];
	int error = 0;
	for (int i = 0; !error && i < files->count; i++) {
		snprintf(member[i], sizeof member[i], "%s.%s", files->key, files->field[i]);
		error = write_tar_file(tar, member[i], files->data[i], files->size[i]);
	}
	snprintf(json, sizeof json, "%s.json", files->key);
	if (!error)
		error = write_tar_file(tar, json, line, strlen(line));
	for (int i = 0; !error && i < files->count; i++)
		error = write_tar_link(tar, files->path[i], member[i]);
	return error;
}

int write_samples_tail(struct write_tar *tar, const char *name, int fd, off_t size)
{
	char path[WRITE_NAME_MAX + 16];
	snprintf(path, sizeof path, WRITE_META "/%s", name);
	int error = write_tar_file_from(tar, path, fd, size);
	if (!error)
		error = write_tar_link(tar, name, path);
	return error ? error : write_tar_close(tar);
}
