/* plan_limits.h: the bounds on what one run of sdgc accepts.
 *
 * Scene files, mesh files and textures come from users and from the
 * internet; each of these bounds turns a file that would exhaust memory or
 * time into a clear error. Every bound has a default that serves real
 * scenes and can be raised on the command line, `--limit NAME=VALUE`
 * (sdgc(1) lists them). They are the process's settings, like its rlimits:
 * main sets them once, before compiling, and every stage only reads them. */
#ifndef SDGC_PLAN_LIMITS_H
#define SDGC_PLAN_LIMITS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

struct plan_limits {
	int64_t resolution;     /* pixels along each side of the image        */
	int64_t subframes;      /* samples per pixel                          */
	int64_t scene_bytes;    /* size of the scene file                     */
	int64_t yaml_depth;     /* nesting of the scene's YAML                */
	int64_t yaml_nodes;     /* nodes, alias copies included               */
	int64_t mesh_vertices;  /* vertices of one mesh file                  */
	int64_t triangles;      /* triangles of all assets together           */
	int64_t texture_pixels; /* texels of one texture or environment image */
};

extern struct plan_limits plan_limits;

/* Apply "NAME=VALUE" (VALUE a positive integer, or with K, M or G). */
bool plan_limits_set(const char *assignment, char *err, size_t err_size);

/* One line per limit: name, current value, meaning. */
void plan_limits_print(FILE *out);

#endif
