/* import.h: mesh files -> struct plan_mesh, at arm's length.
 *
 * dsl_import_mesh() reads one mesh file (OBJ with MTL, PLY, STL, glTF 2.0
 * and GLB, FBX, DAE: the formats tested, of those assimp reads) into
 * triangles in metres, Y up,
 * together with the file's own base colour, texture and maps. It never runs
 * assimp in this process (docs/design.md, decision 7): a forked child imports
 * the file under a time limit (alarm) and a memory limit (setrlimit) and
 * hands the result back through a pipe in the small format described in
 * import.c; a child that crashes, spins or runs out of memory becomes an
 * ordinary error message.
 *
 * Ownership: the arrays of *mesh and the image paths are allocated in
 * `arena`, which the caller owns (the plan's). */
#ifndef SDGC_DSL_IMPORT_H
#define SDGC_DSL_IMPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "arena.h"
#include "plan_limits.h"
#include "plan.h"

struct dsl_import_options {
	float scale;      /* metres per file unit, times the scene's scale */
	bool z_up;        /* the file's up axis is +Z: turn it to +Y */
	unsigned seconds; /* the child's time limit; 0 = DSL_IMPORT_SECONDS */
};

/* A child that imports for longer than this is killed. $SDGC_IMPORT_SECONDS
 * overrides it (tests use it to keep a spinning import short). */
#define DSL_IMPORT_SECONDS 20
/* The child's address space limit. */
#define DSL_IMPORT_BYTES ((size_t)4 << 30)
/* Larger meshes are refused: a file's claim, not a need. The bound is
 * plan_limits.mesh_vertices (plan_limits.h), 64 Mi by default. */
#define PLAN_MESH_MAX_VERTICES ((uint64_t)plan_limits.mesh_vertices)

/* The look a file gives its mesh: the first material's base colour,
 * glTF's roughness and metallic factors (1 where it has none), and its
 * images (paths resolved against the file's folder, NULL for none): the
 * base colour texture, the tangent-space normal map and the packed
 * metallic-roughness map (roughness in green, metallic in blue). */
struct dsl_mesh_look {
	bool has_color;
	vec3 color;
	float roughness, metallic;
	const char *texture, *normal_map, *metallic_roughness;
};

/* Is `path` named as one of the formats sdgc reads: .obj, .ply, .stl,
 * .gltf, .glb, .fbx, .dae, in any case? dsl_import_mesh refuses others. */
bool dsl_mesh_format_supported(const char *path);

bool dsl_import_mesh(const char *path, const struct dsl_import_options *options,
		      struct arena *arena, struct plan_mesh *mesh, struct dsl_mesh_look *look,
		      char *err, size_t err_size);

/* A two-triangle square of size x by z in the XZ plane, facing +Y. */
bool dsl_mesh_plane(struct arena *arena, float size_x, float size_z, struct plan_mesh *mesh);

#endif
