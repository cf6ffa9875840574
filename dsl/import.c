/* import.c: import a mesh file in a child process (see import.h).
 *
 *   parent                              child
 *   pipe, fork  ------------------->   alarm(seconds), setrlimit(address space)
 *                                      aiImportFile: triangulate, bake the
 *                                      node transforms, merge every mesh
 *   read the reply, with a deadline <- write the reply, _exit(0)
 *   waitpid: a signal or a bad reply
 *   is an error, never a crash
 *
 * The child's standard error goes to a small sealed memory file, not to
 * the terminal: assimp prints its own diagnostics (an ai_assert, say),
 * and those would come before, and apart from, the located error. When
 * the import fails, their first line is folded into the message.
 *
 * The reply, in the machine's byte order (parent and child are one
 * program):
 *   "SDGM" u32 status            status 0: a mesh, 1: an error message
 *   error: u32 length, bytes
 *   mesh:  u32 vertices, u32 triangles, u32 flags (1 normals, 2 uvs,
 *          4 colour), f32 colour[3], f32 roughness, f32 metallic,
 *          u32 path lengths[3] (base colour texture, normal map,
 *          metallic-roughness map; 0 for none),
 *          f32 positions[3V], [f32 normals[3V]], [f32 uvs[2V]],
 *          u32 indices[3T], the three paths' bytes
 * The parent checks every count and index before it trusts them: the
 * child is running a parser on an untrusted file. */
#include "import.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <assimp/cimport.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "clock.h"
#include "input_file.h"

enum { FLAG_NORMALS = 1, FLAG_UVS = 2, FLAG_COLOR = 4 };

/* The images a file's material names, in the reply's order. */
enum { IMAGE_BASE_COLOR, IMAGE_NORMAL_MAP, IMAGE_METALLIC_ROUGHNESS, IMAGE_KINDS };

/* The longest image path the parent accepts from the child. */
enum { IMAGE_PATH_MAX = 4096 };

struct reply_header {
	char magic[4];
	uint32_t status;
};

struct mesh_header {
	uint32_t vertices, triangles, flags;
	float color[3];
	float roughness, metallic; /* glTF's factors, 1 where the file has none */
	uint32_t path_length[IMAGE_KINDS];
};

/* ---- The child ---------------------------------------------------------- */

static bool write_all(int fd, const void *data, size_t n)
{
	const char *p = data;
	while (n > 0) {
		ssize_t w = write(fd, p, n);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			return false;
		p += w, n -= (size_t)w;
	}
	return true;
}

static void child_error(int fd, const char *message)
{
	struct reply_header h = {{'S', 'D', 'G', 'M'}, 1};
	uint32_t n = (uint32_t)strlen(message);
	write_all(fd, &h, sizeof h);
	write_all(fd, &n, sizeof n);
	write_all(fd, message, n);
}

/* The path of the first image of `kind` the material names, or "" for
 * none; "*N" names an image embedded in the file, which is not kept. */
static void child_image(const struct aiMaterial *mat, enum aiTextureType kind, struct aiString *path)
{
	if (aiGetMaterialTexture(mat, kind, 0, path, NULL, NULL, NULL, NULL, NULL, NULL) != aiReturn_SUCCESS ||
	    path->data[0] == '*')
		path->length = 0, path->data[0] = '\0';
}

/* The material's images: the base colour texture (glTF's, else the
 * diffuse one), the tangent-space normal map, and glTF's packed
 * metallic-roughness map. assimp reports that one image as the
 * metalness, the diffuse-roughness and an unknown texture at once
 * (docs/design.md, decision 19); it is taken where the first two name
 * the same file, so two separate one-channel maps of another format are
 * not misread as its green and blue. */
static void child_images(const struct aiMaterial *mat, struct aiString paths[IMAGE_KINDS])
{
	child_image(mat, aiTextureType_BASE_COLOR, &paths[IMAGE_BASE_COLOR]);
	if (paths[IMAGE_BASE_COLOR].length == 0)
		child_image(mat, aiTextureType_DIFFUSE, &paths[IMAGE_BASE_COLOR]);
	child_image(mat, aiTextureType_NORMALS, &paths[IMAGE_NORMAL_MAP]);
	struct aiString roughness = {0};
	child_image(mat, aiTextureType_METALNESS, &paths[IMAGE_METALLIC_ROUGHNESS]);
	child_image(mat, aiTextureType_DIFFUSE_ROUGHNESS, &roughness);
	if (strcmp(roughness.data, paths[IMAGE_METALLIC_ROUGHNESS].data) != 0)
		paths[IMAGE_METALLIC_ROUGHNESS].length = 0;
}

/* glTF's roughness and metallic factors, where the file gives them. */
static void child_factors(const struct aiMaterial *mat, struct mesh_header *h)
{
	float f;
	if (aiGetMaterialFloatArray(mat, AI_MATKEY_ROUGHNESS_FACTOR, &f, NULL) == aiReturn_SUCCESS)
		h->roughness = f;
	if (aiGetMaterialFloatArray(mat, AI_MATKEY_METALLIC_FACTOR, &f, NULL) == aiReturn_SUCCESS)
		h->metallic = f;
}

/* The first material's base colour (glTF) or diffuse colour, factors and
 * images. */
static void child_look(const struct aiScene *scene, struct mesh_header *h, struct aiString paths[IMAGE_KINDS])
{
	h->roughness = h->metallic = 1.0f; /* glTF's defaults */
	if (scene->mNumMeshes == 0 || scene->mNumMaterials == 0)
		return;
	const struct aiMesh *mesh = scene->mMeshes[0];
	unsigned m = mesh->mMaterialIndex;
	const struct aiMaterial *mat = scene->mMaterials[m < scene->mNumMaterials ? m : 0];
	struct aiColor4D c;
	struct aiString name = {0};
	aiGetMaterialString(mat, AI_MATKEY_NAME, &name);
	/* assimp invents "DefaultMaterial" for files without one (STL, a bare
	 * OBJ): its grey is not the file's colour. */
	bool invented = strcmp(name.data, AI_DEFAULT_MATERIAL_NAME) == 0;
	if (mesh->mColors[0] && mesh->mNumVertices > 0) { /* PLY: colours per vertex, averaged */
		double sum[3] = {0, 0, 0};
		for (unsigned v = 0; v < mesh->mNumVertices; v++) {
			const struct aiColor4D *vc = &mesh->mColors[0][v];
			sum[0] += vc->r, sum[1] += vc->g, sum[2] += vc->b;
		}
		h->flags |= FLAG_COLOR;
		for (int k = 0; k < 3; k++)
			h->color[k] = (float)(sum[k] / mesh->mNumVertices);
	} else if (!invented && (aiGetMaterialColor(mat, AI_MATKEY_BASE_COLOR, &c) == aiReturn_SUCCESS ||
				 aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) == aiReturn_SUCCESS)) {
		h->flags |= FLAG_COLOR;
		h->color[0] = c.r, h->color[1] = c.g, h->color[2] = c.b;
	}
	child_factors(mat, h);
	child_images(mat, paths);
	for (int k = 0; k < IMAGE_KINDS; k++)
		h->path_length[k] = paths[k].length;
}

/* Count what the merged mesh holds; every mesh must have normals and uvs
 * for the merged one to have them. */
static void child_count(const struct aiScene *scene, struct mesh_header *h)
{
	h->flags |= FLAG_NORMALS | FLAG_UVS;
	for (unsigned i = 0; i < scene->mNumMeshes; i++) {
		const struct aiMesh *mesh = scene->mMeshes[i];
		if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
			continue;
		h->vertices += mesh->mNumVertices;
		for (unsigned f = 0; f < mesh->mNumFaces; f++)
			h->triangles += mesh->mFaces[f].mNumIndices == 3;
		if (!mesh->mNormals)
			h->flags &= ~(uint32_t)FLAG_NORMALS;
		if (!mesh->mTextureCoords[0])
			h->flags &= ~(uint32_t)FLAG_UVS;
	}
}

/* Write one per-vertex array of every triangle mesh, `n` floats a vertex. */
static bool child_write_vertices(int fd, const struct aiScene *scene, int which, int n)
{
	for (unsigned i = 0; i < scene->mNumMeshes; i++) {
		const struct aiMesh *mesh = scene->mMeshes[i];
		if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
			continue;
		const struct aiVector3D *src = which == 0 ? mesh->mVertices
					     : which == 1 ? mesh->mNormals : mesh->mTextureCoords[0];
		for (unsigned v = 0; v < mesh->mNumVertices; v++) {
			float p[3] = {src[v].x, src[v].y, src[v].z};
			if (!write_all(fd, p, (size_t)n * sizeof(float)))
				return false;
		}
	}
	return true;
}

static bool child_write_indices(int fd, const struct aiScene *scene)
{
	uint32_t base = 0;
	for (unsigned i = 0; i < scene->mNumMeshes; i++) {
		const struct aiMesh *mesh = scene->mMeshes[i];
		if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
			continue;
		for (unsigned f = 0; f < mesh->mNumFaces; f++) {
			const struct aiFace *face = &mesh->mFaces[f];
			if (face->mNumIndices != 3)
				continue;
			const unsigned *i = face->mIndices;
			uint32_t t[3] = {base + i[0], base + i[1], base + i[2]};
			if (!write_all(fd, t, sizeof t))
				return false;
		}
		base += mesh->mNumVertices;
	}
	return true;
}

/* AddressSanitizer, as gcc (__SANITIZE_ADDRESS__) and clang (__has_feature)
 * announce it. */
#if defined(__SANITIZE_ADDRESS__)
#define SDGC_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SDGC_UNDER_ASAN 1
#endif
#endif

static void child_import(int fd, const char *path, unsigned seconds)
{
	/* A crash inside the importer must kill the child by its signal, so the
	 * parent can say so; handlers inherited from the parent (a sanitizer's
	 * or a fuzzer's) would report it as their own. */
	static const int fatal[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
	for (size_t i = 0; i < sizeof fatal / sizeof *fatal; i++)
		signal(fatal[i], SIG_DFL);
	alarm(seconds);
#ifndef SDGC_UNDER_ASAN /* AddressSanitizer reserves terabytes of shadow address space */
	struct rlimit as = {DSL_IMPORT_BYTES, DSL_IMPORT_BYTES};
	setrlimit(RLIMIT_AS, &as);
#endif
	const struct aiScene *scene = aiImportFile(path, aiProcess_Triangulate | aiProcess_PreTransformVertices |
						   aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |
						   aiProcess_SortByPType);
	if (!scene) {
		child_error(fd, aiGetErrorString());
		return;
	}
	struct mesh_header h = {0};
	struct aiString paths[IMAGE_KINDS] = {0};
	child_count(scene, &h);
	child_look(scene, &h, paths);
	struct reply_header r = {{'S', 'D', 'G', 'M'}, 0};
	bool ok = write_all(fd, &r, sizeof r) && write_all(fd, &h, sizeof h) &&
		  child_write_vertices(fd, scene, 0, 3) &&
		  (!(h.flags & FLAG_NORMALS) || child_write_vertices(fd, scene, 1, 3)) &&
		  (!(h.flags & FLAG_UVS) || child_write_vertices(fd, scene, 2, 2)) &&
		  child_write_indices(fd, scene);
	for (int k = 0; ok && k < IMAGE_KINDS; k++)
		ok = write_all(fd, paths[k].data, paths[k].length);
	aiReleaseImport(scene);
}

/* ---- The parent --------------------------------------------------------- */

struct reader {
	int fd;
	double deadline; /* CLOCK_MONOTONIC seconds */
	bool timed_out;
};


/* Read exactly n bytes, or fail at end of file or at the deadline. */
static bool read_all(struct reader *r, void *data, size_t n)
{
	char *p = data;
	while (n > 0) {
		struct pollfd pfd = {r->fd, POLLIN, 0};
		double left = r->deadline - clock_seconds();
		if (left <= 0 || poll(&pfd, 1, (int)(left * 1000) + 1) == 0) {
			r->timed_out = true;
			return false;
		}
		ssize_t got = read(r->fd, p, n);
		if (got < 0 && (errno == EINTR || errno == EAGAIN))
			continue;
		if (got <= 0)
			return false;
		p += got, n -= (size_t)got;
	}
	return true;
}

static void *read_array(struct reader *r, struct arena *arena, size_t count, size_t size)
{
	void *data = arena_alloc(arena, count * size);
	return data && read_all(r, data, count * size) ? data : NULL;
}

/* Metres, Y up: scale, then (x, y, z) -> (x, z, -y) for a Z-up file. */
static void convert(float *v, int count, float scale, bool z_up)
{
	for (int i = 0; i < count; i++, v += 3) {
		float x = v[0] * scale, y = v[1] * scale, z = v[2] * scale;
		v[0] = x, v[1] = z_up ? z : y, v[2] = z_up ? -y : z;
	}
}

static const char *resolve_texture(struct arena *arena, const char *mesh_path, const char *name)
{
	const char *slash = strrchr(mesh_path, '/');
	if (name[0] == '/' || !slash)
		return arena_strdup(arena, name);
	size_t dir = (size_t)(slash - mesh_path) + 1, n = strlen(name);
	char *out = arena_alloc(arena, dir + n + 1);
	if (out) {
		memcpy(out, mesh_path, dir);
		memcpy(out + dir, name, n + 1);
	}
	return out;
}

/* One image path of the reply, `length` bytes, resolved against the mesh
 * file's folder. */
static bool read_image_path(struct reader *r, struct arena *arena, const char *mesh_path, uint32_t length,
			    const char **out)
{
	char name[IMAGE_PATH_MAX + 1];
	if (!read_all(r, name, length))
		return false;
	name[length] = '\0';
	return (*out = resolve_texture(arena, mesh_path, name)) != NULL;
}

/* A factor the child read, held to [0, 1]; not a number is glTF's 1. */
static float unit_factor(float f)
{
	return isnan(f) ? 1.0f : fminf(fmaxf(f, 0.0f), 1.0f);
}

static bool read_mesh(struct reader *r, const char *path, const struct dsl_import_options *o,
		      struct arena *arena, struct plan_mesh *mesh, struct dsl_mesh_look *look,
		      char *err, size_t err_size)
{
	struct mesh_header h;
	if (!read_all(r, &h, sizeof h))
		return false;
	if (h.vertices == 0 || h.triangles == 0) {
		snprintf(err, err_size, "%s has no triangles (%u vertices, %u triangles)", path, h.vertices,
			 h.triangles);
		return false;
	}
	if (h.vertices > PLAN_MESH_MAX_VERTICES || h.triangles > 2u * PLAN_MESH_MAX_VERTICES) {
		snprintf(err, err_size, "%s has %u vertices and %u triangles: expected at most %llu vertices "
			 "(raise it with --limit mesh_vertices=N)", path, h.vertices, h.triangles,
			 (unsigned long long)PLAN_MESH_MAX_VERTICES);
		return false;
	}
	for (int k = 0; k < IMAGE_KINDS; k++)
		if (h.path_length[k] > IMAGE_PATH_MAX) {
			snprintf(err, err_size, "%s names an image whose path is %u bytes long: expected at most %d",
				 path, h.path_length[k], IMAGE_PATH_MAX);
			return false;
		}
	*mesh = (struct plan_mesh){.vertex_count = (int)h.vertices, .triangle_count = (int)h.triangles};
	if (!(mesh->positions = read_array(r, arena, h.vertices, 3 * sizeof(float))) ||
	    ((h.flags & FLAG_NORMALS) && !(mesh->normals = read_array(r, arena, h.vertices, 3 * sizeof(float)))) ||
	    ((h.flags & FLAG_UVS) && !(mesh->uvs = read_array(r, arena, h.vertices, 2 * sizeof(float)))) ||
	    !(mesh->indices = read_array(r, arena, h.triangles, 3 * sizeof(uint32_t))))
		return false;
	for (size_t i = 0; i < 3 * (size_t)h.triangles; i++) {
		if (mesh->indices[i] >= h.vertices) {
			snprintf(err, err_size, "%s: a triangle names vertex %u of %u", path, mesh->indices[i],
				 h.vertices);
			return false;
		}
	}
	/* NaN or infinite coordinates would reach the BVH and every pixel that
	 * sees them: refuse them here, with the file's name. */
	for (size_t i = 0; i < 3 * (size_t)h.vertices; i++) {
		if (!isfinite(mesh->positions[i])) {
			snprintf(err, err_size, "%s: vertex %zu has a coordinate that is not a finite number",
				 path, i / 3 + 1);
			return false;
		}
	}
	convert(mesh->positions, mesh->vertex_count, o->scale, o->z_up);
	if (mesh->normals)
		convert(mesh->normals, mesh->vertex_count, 1.0f, o->z_up);
	*look = (struct dsl_mesh_look){.has_color = h.flags & FLAG_COLOR,
					.color = v3(h.color[0], h.color[1], h.color[2]),
					.roughness = unit_factor(h.roughness), .metallic = unit_factor(h.metallic)};
	const char **images[IMAGE_KINDS] = {&look->texture, &look->normal_map, &look->metallic_roughness};
	for (int k = 0; k < IMAGE_KINDS; k++)
		if (h.path_length[k] > 0 && !read_image_path(r, arena, path, h.path_length[k], images[k]))
			return false;
	return true;
}

/* The child's reply: a mesh, or the importer's own message. */
static bool read_reply(struct reader *r, const char *path, const struct dsl_import_options *o,
		       struct arena *arena, struct plan_mesh *mesh, struct dsl_mesh_look *look,
		       char *err, size_t err_size)
{
	struct reply_header h;
	err[0] = '\0';
	if (!read_all(r, &h, sizeof h) || memcmp(h.magic, "SDGM", 4) != 0)
		return false;
	if (h.status == 0)
		return read_mesh(r, path, o, arena, mesh, look, err, err_size);
	char message[512];
	uint32_t n;
	if (!read_all(r, &n, sizeof n))
		return false;
	n = n < sizeof message - 1 ? n : (uint32_t)sizeof message - 1;
	if (!read_all(r, message, n))
		return false;
	message[n] = '\0';
	message[strcspn(message, "\n")] = '\0';
	snprintf(err, err_size, "cannot import %s: %s", path, message[0] ? message : "unknown error");
	return false;
}

/* ---- The importer's own output ----------------------------------------- */

enum { NOISE_BYTES = 4096 };

/* A memory file for the child's standard error that cannot grow past
 * NOISE_BYTES (writes beyond fail), so an importer that prints without
 * end costs nothing; /dev/null where memory files are missing. */
static int open_noise(void)
{
	int fd = memfd_create("sdgc-import-stderr", MFD_CLOEXEC | MFD_ALLOW_SEALING);
	if (fd >= 0 && (ftruncate(fd, NOISE_BYTES) != 0 ||
			fcntl(fd, F_ADD_SEALS, F_SEAL_GROW | F_SEAL_SHRINK) != 0)) {
		close(fd);
		fd = -1;
	}
	return fd >= 0 ? fd : open("/dev/null", O_WRONLY | O_CLOEXEC);
}

/* The first line the child printed, appended to the message. */
static void fold_noise(int noise, char *err, size_t err_size)
{
	char said[256];
	ssize_t n = pread(noise, said, sizeof said - 1, 0);
	if (n <= 0)
		return;
	said[n] = '\0';
	said[strcspn(said, "\n")] = '\0';
	size_t used = strlen(err);
	if (said[0] && used < err_size)
		snprintf(err + used, err_size - used, " (the importer said: %s)", said);
}

/* Turn how the child ended into the message, if none was given yet. */
static void explain_exit(int status, bool timed_out, const char *path, unsigned seconds,
			 char *err, size_t err_size)
{
	if (err[0])
		return;
	if (timed_out || (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM))
		snprintf(err, err_size, "importing %s took more than %u s: the file is too large or malformed",
			 path, seconds);
	else if (WIFSIGNALED(status))
		snprintf(err, err_size, "the importer crashed on %s (signal %d): the file is malformed",
			 path, WTERMSIG(status));
	else
		snprintf(err, err_size, "cannot import %s: the importer stopped without a reply", path);
}

/* ---- What a file declares, checked before it is imported --------------- */

static bool has_extension(const char *path, const char *extension)
{
	size_t n = strlen(path), e = strlen(extension);
	return n > e && strcasecmp(path + n - e, extension) == 0;
}

/* A PLY header states each element's count before any data ("element
 * vertex N"): a count above the limit is refused from the header alone,
 * without waiting for the importer to allocate for it. The header is text
 * up to "end_header"; only its first 64 KiB are looked at. */
static bool ply_fits(const char *path, char *err, size_t err_size)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return true; /* the importer says why */
	char line[512];
	unsigned long long count = 0;
	bool fits = true;
	for (long seen = 0; fits && seen < 65536 && fgets(line, sizeof line, f); seen += (long)strlen(line)) {
		if (strncmp(line, "end_header", 10) == 0)
			break;
		if (sscanf(line, "element vertex %llu", &count) == 1 && count > PLAN_MESH_MAX_VERTICES)
			fits = false;
	}
	fclose(f);
	if (!fits)
		snprintf(err, err_size, "cannot import %s: its header declares %llu vertices, and at most "
			 "%llu are read (raise it with --limit mesh_vertices=N)", path, count,
			 (unsigned long long)PLAN_MESH_MAX_VERTICES);
	return fits;
}

/* The material files an OBJ's `mtllib` lines name, which the importer
 * opens: a FIFO or device among them would hold it until its time limit. */
static bool obj_materials_regular(const char *path, char *err, size_t err_size)
{
	FILE *f = fopen(path, "r");
	if (!f)
		return true;
	const char *slash = strrchr(path, '/');
	int folder = slash ? (int)(slash - path) + 1 : 0;
	char line[4096], name[4096], material[8200];
	const char *kind = NULL;
	while (!kind && fgets(line, sizeof line, f)) {
		if (sscanf(line, " mtllib %4095[^\r\n]", name) != 1)
			continue;
		snprintf(material, sizeof material, "%.*s%s", folder, path, name);
		kind = input_file_not_regular(material);
	}
	fclose(f);
	if (kind)
		snprintf(err, err_size, "cannot import %s: its material file %s (mtllib) is %s, not a "
			 "file", path, material, kind);
	return !kind;
}

/* The formats sdgc documents and tests (sdgc-scene(5), test_meshes):
 * assimp reads forty more, but each is another parser of untrusted
 * input, and none of them is tested here. */
static const char *const mesh_extensions[] = {".obj", ".ply", ".stl", ".gltf", ".glb", ".fbx", ".dae",
					       NULL};

bool dsl_mesh_format_supported(const char *path)
{
	for (const char *const *e = mesh_extensions; *e; e++)
		if (has_extension(path, *e))
			return true;
	return false;
}

/* What the file's own header says, where it says it. A file that is not
 * regular is not opened here (a FIFO would block the open); the caller
 * refuses those, and the child's time limit holds for what is left. */
static bool declared_fits(const char *path, char *err, size_t err_size)
{
	if (input_file_not_regular(path))
		return true;
	if (has_extension(path, ".ply"))
		return ply_fits(path, err, err_size);
	if (has_extension(path, ".obj"))
		return obj_materials_regular(path, err, err_size);
	return true;
}

static unsigned import_seconds(const struct dsl_import_options *o)
{
	const char *env = getenv("SDGC_IMPORT_SECONDS");
	long s = env ? strtol(env, NULL, 10) : 0;
	if (s > 0 && s < 3600)
		return (unsigned)s;
	return o->seconds ? o->seconds : DSL_IMPORT_SECONDS;
}

bool dsl_import_mesh(const char *path, const struct dsl_import_options *options,
		      struct arena *arena, struct plan_mesh *mesh, struct dsl_mesh_look *look,
		      char *err, size_t err_size)
{
	unsigned seconds = import_seconds(options);
	if (!dsl_mesh_format_supported(path)) {
		snprintf(err, err_size, "cannot import %s: sdgc reads mesh files named .obj, .ply, .stl, "
			 ".gltf, .glb, .fbx or .dae (in any case), and this is none", path);
		return false;
	}
	if (!declared_fits(path, err, err_size))
		return false;
	int fds[2];
	if (pipe(fds) != 0) {
		snprintf(err, err_size, "cannot import %s: pipe: %s", path, strerror(errno));
		return false;
	}
	int noise = open_noise();
	fflush(NULL); /* the child must not flush our buffered output again */
	pid_t child = fork();
	if (child < 0) {
		snprintf(err, err_size, "cannot import %s: fork: %s", path, strerror(errno));
		close(fds[0]), close(fds[1]);
		if (noise >= 0)
			close(noise);
		return false;
	}
	if (child == 0) {
		close(fds[0]);
		if (noise >= 0)
			dup2(noise, STDERR_FILENO);
		child_import(fds[1], path, seconds);
		_exit(0);
	}
	close(fds[1]);
	struct reader r = {fds[0], clock_seconds() + seconds + 2, false};
	bool ok = read_reply(&r, path, options, arena, mesh, look, err, err_size);
	close(fds[0]);
	if (r.timed_out)
		kill(child, SIGKILL);
	int status = 0;
	while (waitpid(child, &status, 0) < 0 && errno == EINTR)
		;
	if (!ok)
		explain_exit(status, r.timed_out, path, seconds, err, err_size);
	if (!ok && noise >= 0)
		fold_noise(noise, err, err_size);
	if (noise >= 0)
		close(noise);
	return ok;
}

bool dsl_mesh_plane(struct arena *arena, float size_x, float size_z, struct plan_mesh *mesh)
{
	static const float corners[4][2] = {{-0.5f, -0.5f}, {0.5f, -0.5f}, {0.5f, 0.5f}, {-0.5f, 0.5f}};
	static const uint32_t triangles[6] = {0, 2, 1, 0, 3, 2}; /* counter-clockwise seen from +Y */
	*mesh = (struct plan_mesh){.vertex_count = 4, .triangle_count = 2};
	mesh->positions = arena_alloc(arena, 12 * sizeof(float));
	mesh->normals = arena_alloc(arena, 12 * sizeof(float));
	mesh->uvs = arena_alloc(arena, 8 * sizeof(float));
	mesh->indices = arena_alloc(arena, sizeof triangles);
	if (!mesh->positions || !mesh->normals || !mesh->uvs || !mesh->indices)
		return false;
	for (int i = 0; i < 4; i++) {
		float *p = &mesh->positions[3 * i], *n = &mesh->normals[3 * i];
		p[0] = corners[i][0] * size_x, p[1] = 0, p[2] = corners[i][1] * size_z;
		n[0] = 0, n[1] = 1, n[2] = 0;
		mesh->uvs[2 * i] = corners[i][0] + 0.5f, mesh->uvs[2 * i + 1] = corners[i][1] + 0.5f;
	}
	memcpy(mesh->indices, triangles, sizeof triangles);
	return true;
}
