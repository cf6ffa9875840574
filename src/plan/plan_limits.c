/* plan_limits.c: the defaults of the bounds in plan_limits.h, and --limit. */
#include "plan_limits.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

struct plan_limits plan_limits = {
	.resolution = 16384,
	.subframes = 65536,
	.scene_bytes = 16 << 20,
	/* libyaml's time grows with the square of the nesting depth. */
	.yaml_depth = 32,
	.yaml_nodes = 100000,
	.mesh_vertices = 64 << 20,
	.triangles = 256 << 20,
	.texture_pixels = 16384 * 16384,
};

static const struct {
	const char *name;
	size_t offset;
	const char *meaning;
} entries[] = {
	{"resolution", offsetof(struct plan_limits, resolution), "pixels along each side of the image"},
	{"subframes", offsetof(struct plan_limits, subframes), "samples per pixel"},
	{"scene_bytes", offsetof(struct plan_limits, scene_bytes), "bytes of the scene file"},
	{"yaml_depth", offsetof(struct plan_limits, yaml_depth), "nesting levels of the scene's YAML"},
	{"yaml_nodes", offsetof(struct plan_limits, yaml_nodes), "YAML nodes, alias copies included"},
	{"mesh_vertices", offsetof(struct plan_limits, mesh_vertices), "vertices of one mesh file"},
	{"triangles", offsetof(struct plan_limits, triangles), "triangles of all assets together"},
	{"texture_pixels", offsetof(struct plan_limits, texture_pixels), "texels of one texture or environment"},
};

static int64_t *field(size_t offset)
{
	return (int64_t *)((char *)&plan_limits + offset);
}

bool plan_limits_set(const char *assignment, char *err, size_t err_size)
{
	const char *eq = strchr(assignment, '=');
	size_t name_len = eq ? (size_t)(eq - assignment) : strlen(assignment);
	for (size_t i = 0; i < sizeof entries / sizeof *entries; i++) {
		if (strlen(entries[i].name) != name_len || strncmp(entries[i].name, assignment, name_len) != 0)
			continue;
		char *end;
		errno = 0;
		long long v = eq ? strtoll(eq + 1, &end, 10) : 0;
		int shift = eq && *end == 'K' ? 10 : eq && *end == 'M' ? 20 : eq && *end == 'G' ? 30 : 0;
		if (!eq || errno || end == eq + 1 || end[shift ? 1 : 0] || v < 1 || v > (INT64_MAX >> shift)) {
			snprintf(err, err_size, "--limit %s expects a positive number (with K, M or G), as in "
				 "%s=%lld", entries[i].name, entries[i].name, (long long)*field(entries[i].offset));
			return false;
		}
		*field(entries[i].offset) = (int64_t)v << shift;
		return true;
	}
	snprintf(err, err_size, "--limit: no limit named '%.*s' (see sdgc --help)", (int)name_len, assignment);
	return false;
}

void plan_limits_print(FILE *out)
{
	for (size_t i = 0; i < sizeof entries / sizeof *entries; i++)
		fprintf(out, "  %-15s %12lld  %s\n", entries[i].name, (long long)*field(entries[i].offset),
			entries[i].meaning);
}
