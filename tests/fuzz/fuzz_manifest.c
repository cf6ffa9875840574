/* fuzz_manifest.c: libFuzzer target for the two manifest readers.
 *
 * A manifest is read back by `sdgc --resume` (write_scan_manifest: which
 * frames of an interrupted run are complete) and by the companion tools
 * (tool_dataset_load and tool_dataset_frame: every frame's line, checked).
 * Both meet whatever a crash, a full disk or a hand edit left in the file,
 * so raw bytes go through both. The promise: a clear answer, never a crash.
 * The resume scanner must also never keep more bytes than the file has. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "toolkit.h"
#include "write_internal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void scan_for_resume(const uint8_t *data, size_t size)
{
	int fd = memfd_create("frames.jsonl", 0);
	if (fd < 0)
		return;
	if (write(fd, data, size) == (ssize_t)size) {
		struct write_resume resume;
		if (write_scan_manifest(fd, 0, 1000000, NULL, &resume) == 0 && resume.kept > (off_t)size)
			abort(); /* would keep bytes that are not there */
	}
	close(fd);
}

/* The tools read a folder: classes.json (fixed here) and the input as
 * frames.jsonl. */
static void load_as_dataset(const uint8_t *data, size_t size)
{
	static char dir[64];
	if (!dir[0]) {
		strcpy(dir, "/tmp/sdgc-fuzz-XXXXXX");
		if (!mkdtemp(dir))
			return;
		char path[128];
		snprintf(path, sizeof path, "%s/classes.json", dir);
		FILE *f = fopen(path, "w");
		if (!f)
			return;
		fputs("{\"classes\":[{\"name\":\"background\",\"id\":0},{\"name\":\"thing\",\"id\":1},"
		      "{\"name\":\"unlabeled\",\"id\":255}],\"background\":0,\"unlabeled\":255}\n", f);
		fclose(f);
	}
	char path[128];
	snprintf(path, sizeof path, "%s/frames.jsonl", dir);
	FILE *f = fopen(path, "w");
	if (!f)
		return;
	fwrite(data, 1, size, f);
	fclose(f);
	struct tool_dataset ds;
	if (tool_dataset_load(&ds, dir)) {
		for (size_t i = 0; i < ds.count; i++) {
			json_t *frame = tool_dataset_frame(&ds, i);
			char file[256];
			if (frame)
				tool_frame_path(&ds, frame, "rgb", file, sizeof file);
			json_decref(frame);
		}
		tool_dataset_finish(&ds);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static bool ready;
	if (!ready) {
		tool_init("fuzz_manifest");
		ready = true;
	}
	scan_for_resume(data, size);
	load_as_dataset(data, size);
	return 0;
}
