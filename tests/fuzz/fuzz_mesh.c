/* fuzz_mesh.c: libFuzzer target for the mesh import path.
 *
 * The first byte picks a format (OBJ, PLY, STL, glTF, GLB, DAE, FBX), the
 * rest is the file. dsl_import_mesh() runs assimp in a forked child and
 * reads its reply through our pipe format, converts units and axes and
 * resolves the texture path. What is under test is our side: the parent's
 * reader and conversion, and our code in the child that walks assimp's
 * scene; a crash inside assimp itself kills only the child, by its signal,
 * which the parent reports as an ordinary error (docs/design.md,
 * decision 7). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "arena.h"
#include "import.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static const char *const formats[] = {"obj", "ply", "stl", "gltf", "glb", "dae", "fbx"};
	if (size < 1)
		return 0;
	char path[64];
	snprintf(path, sizeof path, "/tmp/sdgc-fuzz-mesh-%ld.%s", (long)getpid(),
		 formats[data[0] % (sizeof formats / sizeof *formats)]);
	FILE *f = fopen(path, "wb");
	if (!f)
		return 0;
	fwrite(data + 1, 1, size - 1, f);
	fclose(f);
	struct arena arena;
	arena_init(&arena);
	struct plan_mesh mesh;
	struct dsl_mesh_look look;
	char err[512];
	struct dsl_import_options options = {.scale = 0.01f, .z_up = (data[0] & 0x80) != 0, .seconds = 2};
	if (dsl_import_mesh(path, &options, &arena, &mesh, &look, err, sizeof err)) {
		/* Everything the renderer will index must be in range. */
		for (int t = 0; t < 3 * mesh.triangle_count; t++)
			if (mesh.indices[t] >= (uint32_t)mesh.vertex_count)
				abort();
	}
	arena_finish(&arena);
	unlink(path);
	return 0;
}
