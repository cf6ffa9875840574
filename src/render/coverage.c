/* coverage.c: what a coarse grid of pixel-centre rays sees, for the
 * visibility rules (src/visibility.c, docs/design.md, decision 20).
 *
 * A frame's rules are checked before it is rendered, so the check must
 * cost a small part of a render: the image is cut into `columns` x rows
 * cells of about square shape, and one ray through each cell's centre,
 * through the lens and in the exact tree as the masks' rays
 * (docs/design.md, decisions 4, 8 and 17), says which instance covers the
 * cell. Each cell stands for width * height / cells of the image's
 * pixels. With as many columns as the image, the cells are its pixels and
 * the counts are the instance mask's own. */
#include "render_internal.h"

#include <math.h>

/* The grid's rows for `columns` columns of a width x height image: the
 * same aspect, at least 1 and at most the image's rows. */
static int grid_rows(int columns, int width, int height)
{
	int rows = (int)lroundf((float)columns * (float)height / (float)width);
	return rows < 1 ? 1 : rows > height ? height : rows;
}

/* Trace the centre rays of cells [first, first + n) of row `row` (n <= 16)
 * as one packet and count what they hit. */
static void trace_cells(const struct render_scene *scene, const struct frame_camera *cam,
			const struct render_coverage *grid, int row, int first, int n,
			struct render_coverage *out)
{
	struct embree_packet rays = {.coherent = true};
	float py = ((float)row + 0.5f) * (float)cam->height / (float)grid->rows;
	for (int k = 0; k < n; k++) {
		float px = ((float)(first + k) + 0.5f) * (float)cam->width / (float)grid->columns;
		embree_packet_set(&rays, k, cam->position, camera_ray(cam, px, py), INFINITY);
		rays.active |= 1u << k;
	}
	struct embree_hit hits[16];
	embree_intersect_packet(scene->embree, EMBREE_EXACT, &rays, hits);
	for (int k = 0; k < n; k++) {
		if (hits[k].hit)
			out->cells[hits[k].instance]++;
		else
			out->missed++;
	}
}

bool render_coverage(struct render_scene *scene, const struct frame *frame, int columns,
		     struct render_coverage *out, char *err, size_t err_size)
{
	const struct frame_camera *cam = &frame->camera;
	out->columns = columns < 1 ? 1 : columns > cam->width ? cam->width : columns;
	out->rows = grid_rows(out->columns, cam->width, cam->height);
	out->pixels_per_cell = (double)cam->width * (double)cam->height /
			       ((double)out->columns * (double)out->rows);
	out->missed = 0;
	for (int i = 0; i < frame->instance_count; i++)
		out->cells[i] = 0;
	if (!embree_scene_update(scene->embree, frame, err, err_size))
		return false;
	for (int row = 0; row < out->rows; row++)
		for (int first = 0; first < out->columns; first += 16)
			trace_cells(scene, cam, out, row, first,
				    out->columns - first < 16 ? out->columns - first : 16, out);
	return true;
}
