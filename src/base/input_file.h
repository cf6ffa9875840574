/* input_file.h: a file sdgc reads must be a regular file.
 *
 * A FIFO or a device named as a mesh or an image would block its reader
 * forever (or, like /dev/zero, never end), and a folder gets an importer's
 * puzzling "no reader for this format". The mesh and image readers ask
 * here before they open anything. (The scene file itself may be a pipe:
 * `sdgc <(make-scene)` is a use, and its size is bounded as it is read.) */
#ifndef SDGC_INPUT_FILE_H
#define SDGC_INPUT_FILE_H

#ifdef __cplusplus
extern "C" {
#endif

/* NULL when `path` is a regular file, or cannot be looked at (the open
 * that follows says why); else what it is instead, for a message: "a
 * folder", "a FIFO", "a device", "a socket". Links are followed. */
const char *input_file_not_regular(const char *path);

#ifdef __cplusplus
}
#endif

#endif
