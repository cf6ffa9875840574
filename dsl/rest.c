/* rest.c: how an asset lies at rest on a surface, for `rotation: resting`.
 *
 * Once per asset, at compile time, this finds the asset's convex hull
 * (with qhull's reentrant library, libqhull_r), its centre of mass, and
 * for every hull face whether the asset can lie on it and how likely a
 * dropped asset comes to rest on it. The sampler then only draws a face
 * from that table (src/sample/sample.c).
 *
 * The model is the quasi-static estimate of part-pose statistics
 * (Wiegley, Rao and Goldberg, "Computing a statistical distribution of
 * stable poses for a polyhedron", 1992; Goldberg et al., "Part pose
 * statistics: estimators and experiments", IEEE T-RA 1999): an asset
 * dropped in a uniformly random orientation, with no bouncing, first
 * touches the surface with the hull face that the downward direction,
 * seen from the centre of mass, passes through. Face f is therefore hit
 * with probability Omega_f / 4 pi, Omega_f the solid angle f subtends at
 * the centre of mass. A face is stable when the centre of mass projects
 * inside it; on an unstable face gravity tips the asset over the edge
 * nearest that projection onto the face beyond, and so on until a stable
 * face (each tip lowers the centre of mass, so the chain ends), which
 * gains the unstable face's share. Friction, bouncing and momentum are
 * outside the model: it is the estimate the cited experiments found
 * closest to real drops of rigid parts among the cheap ones.
 *
 * The centre of mass is of the solid, uniform density, when every part
 * is closed: primitives always are, a mesh is when each of its edges
 * (after welding vertices at equal positions) joins exactly two triangles
 * of opposite winding; a closed mesh's volume and centroid come from the
 * divergence theorem, summed over tetrahedra from the origin. When any
 * mesh part is open it cannot enclose a volume, so the whole asset is
 * taken as a thin shell of uniform thickness: the area-weighted centroid
 * of its surfaces, which is what a sheet, a cup or a shade of one
 * material weighs like. Parts are summed as if they did not overlap. */
#include "lower.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libqhull_r/qhull_ra.h>

/* Points around curved parts: the hull's faces of a cylinder or sphere
 * are this fine; the height it rests at is the exact shape's. */
enum { ROUND_STEPS = 32, SPHERE_RINGS = 8 };

/* The points the hull is taken of; `exact` marks those on the real
 * surface's hull (mesh vertices, box corners), whose lowest is exact. */
struct cloud {
	double *xyz;
	bool *exact;
	int count, cap;
};

static bool cloud_add(struct cloud *c, double x, double y, double z, bool exact)
{
	if (c->count == c->cap) {
		int cap = c->cap ? 2 * c->cap : 256;
		double *xyz = realloc(c->xyz, (size_t)cap * 3 * sizeof(*xyz));
		if (xyz)
			c->xyz = xyz;
		bool *flags = realloc(c->exact, (size_t)cap * sizeof(*flags));
		if (flags)
			c->exact = flags;
		if (!xyz || !flags)
			return false;
		c->cap = cap;
	}
	double *p = &c->xyz[3 * c->count];
	p[0] = x, p[1] = y, p[2] = z;
	c->exact[c->count++] = exact;
	return true;
}

static int compare_points(const void *a, const void *b)
{
	const double *p = a, *q = b;
	for (int k = 0; k < 3; k++)
		if (p[k] != q[k])
			return p[k] < q[k] ? -1 : 1;
	return 0;
}

/* Each point once: qhull leaves coplanar facets that meet at a repeated
 * point (two parts sharing a corner) unmerged. A point kept is exact if
 * any of its copies was. */
static void cloud_unique(struct cloud *c)
{
	struct tagged {
		double xyz[3];
		bool exact;
	} *t = malloc((size_t)c->count * sizeof(*t));
	if (!t)
		return;
	for (int i = 0; i < c->count; i++) {
		memcpy(t[i].xyz, &c->xyz[3 * i], sizeof(t[i].xyz));
		t[i].exact = c->exact[i];
	}
	qsort(t, (size_t)c->count, sizeof(*t), compare_points);
	int n = 0;
	for (int i = 0; i < c->count; i++) {
		if (n && compare_points(t[i].xyz, &c->xyz[3 * (n - 1)]) == 0) {
			c->exact[n - 1] = c->exact[n - 1] || t[i].exact;
			continue;
		}
		memcpy(&c->xyz[3 * n], t[i].xyz, sizeof(t[i].xyz));
		c->exact[n++] = t[i].exact;
	}
	c->count = n;
	free(t);
}

/* A part's points: a mesh's vertices and a box's corners exactly, rings
 * of points on a cylinder's ends and on a sphere. */
static bool part_points(const struct plan_part *part, struct cloud *c)
{
	vec3 o = part->offset, s = part->size;
	bool ok = true;
	switch (part->shape) {
	case PLAN_SHAPE_BOX:
		for (int k = 0; k < 8; k++)
			ok = ok && cloud_add(c, o.x + (k & 1 ? 0.5 : -0.5) * s.x, o.y + (k & 2 ? 0.5 : -0.5) * s.y,
					     o.z + (k & 4 ? 0.5 : -0.5) * s.z, true);
		return ok;
	case PLAN_SHAPE_CYLINDER:
		for (int k = 0; k < 2 * ROUND_STEPS; k++) {
			double a = 2 * M_PI * (k % ROUND_STEPS) / ROUND_STEPS, y = (k < ROUND_STEPS ? -0.5 : 0.5) * s.y;
			ok = ok && cloud_add(c, o.x + s.x * cos(a), o.y + y, o.z + s.x * sin(a), false);
		}
		return ok;
	case PLAN_SHAPE_SPHERE:
		ok = cloud_add(c, o.x, o.y - s.x, o.z, false) && cloud_add(c, o.x, o.y + s.x, o.z, false);
		for (int ring = 1; ring < SPHERE_RINGS; ring++)
			for (int k = 0; k < ROUND_STEPS; k++) {
				double t = M_PI * ring / SPHERE_RINGS, a = 2 * M_PI * k / ROUND_STEPS;
				ok = ok && cloud_add(c, o.x + s.x * sin(t) * cos(a), o.y - s.x * cos(t),
						     o.z + s.x * sin(t) * sin(a), false);
			}
		return ok;
	case PLAN_SHAPE_MESH:
		for (int v = 0; v < part->mesh->vertex_count; v++) {
			const float *p = &part->mesh->positions[3 * v];
			ok = ok && cloud_add(c, (double)p[0] + o.x, (double)p[1] + o.y, (double)p[2] + o.z, true);
		}
		return ok;
	}
	return false;
}

/* ---- Centre of mass ------------------------------------------------------ */

/* A part's weight for the centre of mass: its volume (if closed) and its
 * surface area, each with its centroid. */
struct mass {
	bool closed;
	double volume, area;
	double volume_centre[3], area_centre[3];
};

static const float *mesh_at(const struct plan_mesh *m, uint32_t v)
{
	return &m->positions[3 * v];
}

static int compare_positions(const void *a, const void *b, void *mesh)
{
	const float *p = mesh_at(mesh, *(const uint32_t *)a), *q = mesh_at(mesh, *(const uint32_t *)b);
	for (int k = 0; k < 3; k++)
		if (p[k] != q[k])
			return p[k] < q[k] ? -1 : 1;
	return 0;
}

/* weld[v]: the first vertex at v's position, so seams split for normals
 * or texture coordinates do not open a closed surface. */
static uint32_t *weld_vertices(const struct plan_mesh *m)
{
	uint32_t *order = malloc((size_t)m->vertex_count * sizeof(*order));
	uint32_t *weld = malloc((size_t)m->vertex_count * sizeof(*weld));
	if (!order || !weld) {
		free(order), free(weld);
		return NULL;
	}
	for (int v = 0; v < m->vertex_count; v++)
		order[v] = (uint32_t)v;
	qsort_r(order, (size_t)m->vertex_count, sizeof(*order), compare_positions, (void *)m);
	for (int i = 0; i < m->vertex_count; i++)
		weld[order[i]] = i && compare_positions(&order[i - 1], &order[i], (void *)m) == 0
					 ? weld[order[i - 1]] : order[i];
	free(order);
	return weld;
}

struct edge {
	uint32_t lo, hi;
	int winding; /* +1 when the triangle runs lo -> hi */
};

static int compare_edges(const void *a, const void *b)
{
	const struct edge *e = a, *f = b;
	if (e->lo != f->lo)
		return e->lo < f->lo ? -1 : 1;
	return e->hi < f->hi ? -1 : e->hi > f->hi;
}

/* Closed: every edge of the welded mesh is in exactly two triangles,
 * once each way. */
static bool mesh_closed(const struct plan_mesh *m)
{
	uint32_t *weld = weld_vertices(m);
	struct edge *edges = malloc((size_t)m->triangle_count * 3 * sizeof(*edges));
	int count = 0;
	bool closed = weld && edges && m->triangle_count > 0;
	for (int t = 0; closed && t < m->triangle_count; t++) {
		const uint32_t *tri = &m->indices[3 * t];
		for (int k = 0; k < 3; k++) {
			uint32_t a = weld[tri[k]], b = weld[tri[(k + 1) % 3]];
			if (a != b)
				edges[count++] = a < b ? (struct edge){a, b, 1} : (struct edge){b, a, -1};
		}
	}
	if (closed)
		qsort(edges, (size_t)count, sizeof(*edges), compare_edges);
	for (int i = 0; closed && i < count; i += 2)
		closed = i + 1 < count && compare_edges(&edges[i], &edges[i + 1]) == 0 &&
			 edges[i].winding + edges[i + 1].winding == 0 &&
			 (i + 2 >= count || compare_edges(&edges[i + 1], &edges[i + 2]) != 0);
	free(weld), free(edges);
	return closed;
}

static void cross(const double a[3], const double b[3], double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double norm(const double a[3])
{
	return sqrt(dot(a, a));
}

/* A mesh's signed volume and its centroid by the divergence theorem
 * (tetrahedra from the origin), and its area and area centroid. */
static void mesh_mass(const struct plan_part *part, struct mass *out)
{
	const struct plan_mesh *m = part->mesh;
	double v6 = 0, vc[3] = {0, 0, 0}, area = 0, ac[3] = {0, 0, 0};
	for (int t = 0; t < m->triangle_count; t++) {
		double p[3][3];
		for (int k = 0; k < 3; k++)
			for (int j = 0; j < 3; j++)
				p[k][j] = mesh_at(m, m->indices[3 * t + k])[j];
		double e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
		double e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]}, n[3], bc[3];
		cross(e1, e2, n);
		cross(p[1], p[2], bc);
		double six = dot(p[0], bc), a = 0.5 * norm(n);
		v6 += six, area += a;
		for (int j = 0; j < 3; j++) {
			double sum = p[0][j] + p[1][j] + p[2][j];
			vc[j] += six * sum / 4.0, ac[j] += a * sum / 3.0;
		}
	}
	double o[3] = {part->offset.x, part->offset.y, part->offset.z};
	out->closed = mesh_closed(m) && fabs(v6) > 0;
	out->volume = fabs(v6) / 6.0, out->area = area;
	for (int j = 0; j < 3; j++) {
		out->volume_centre[j] = (v6 != 0 ? vc[j] / v6 : 0) + o[j];
		out->area_centre[j] = (area > 0 ? ac[j] / area : 0) + o[j];
	}
}

/* A part's mass: primitives in closed form, centred on their offset. */
static void part_mass(const struct plan_part *part, struct mass *out)
{
	double x = part->size.x, y = part->size.y, z = part->size.z;
	if (part->shape == PLAN_SHAPE_MESH) {
		mesh_mass(part, out);
		return;
	}
	*out = (struct mass){.closed = true,
			     .volume_centre = {part->offset.x, part->offset.y, part->offset.z},
			     .area_centre = {part->offset.x, part->offset.y, part->offset.z}};
	if (part->shape == PLAN_SHAPE_BOX)
		out->volume = x * y * z, out->area = 2 * (x * y + y * z + z * x);
	else if (part->shape == PLAN_SHAPE_CYLINDER) /* x: radius, y: height */
		out->volume = M_PI * x * x * y, out->area = 2 * M_PI * x * (x + y);
	else
		out->volume = 4.0 / 3.0 * M_PI * x * x * x, out->area = 4 * M_PI * x * x;
}

/* The asset's centre of mass: of the solid if every part is closed, else
 * of its surfaces as a shell (see the top of this file). */
static bool centre_of_mass(const struct plan_asset *asset, double com[3], bool *solid)
{
	double volume = 0, area = 0, vc[3] = {0, 0, 0}, ac[3] = {0, 0, 0};
	*solid = true;
	for (int i = 0; i < asset->part_count; i++) {
		struct mass m;
		part_mass(&asset->parts[i], &m);
		*solid = *solid && m.closed;
		volume += m.volume, area += m.area;
		for (int j = 0; j < 3; j++)
			vc[j] += m.volume * m.volume_centre[j], ac[j] += m.area * m.area_centre[j];
	}
	double weight = *solid ? volume : area;
	for (int j = 0; j < 3; j++)
		com[j] = (*solid ? vc[j] : ac[j]) / weight;
	return weight > 0;
}

/* ---- The hull's faces ----------------------------------------------------- */

/* A hull face as qhull gives it: outward unit normal, plane offset
 * (n.x + offset = 0 on it), vertices in order about the normal, and the
 * face across each edge (vertex k to k + 1). */
struct face {
	double normal[3], offset, distance;
	int vertex_count;
	int *vertices;
	int *across;
	double solid_angle;
};

struct hull {
	int count;
	struct face *faces;
};

static void hull_free(struct hull *h)
{
	for (int f = 0; f < h->count; f++)
		free(h->faces[f].vertices), free(h->faces[f].across);
	free(h->faces);
}

static bool facet_has(qhT *qh, facetT *facet, int a, int b)
{
	bool has_a = false, has_b = false;
	vertexT *vertex, **vertexp;
	FOREACHvertex_(facet->vertices) {
		int id = qh_pointid(qh, vertex->point);
		has_a = has_a || id == a, has_b = has_b || id == b;
	}
	return has_a && has_b;
}

/* Face f's vertices in qhull's order, and its neighbour across each edge
 * (as face numbers, `number` mapping facet ids to them). */
static bool read_facet(qhT *qh, facetT *facet, const int *number, struct face *f)
{
	setT *ordered = qh_facet3vertex(qh, facet);
	f->vertex_count = qh_setsize(qh, ordered);
	f->vertices = malloc((size_t)f->vertex_count * sizeof(int));
	f->across = malloc((size_t)f->vertex_count * sizeof(int));
	bool ok = f->vertices && f->across;
	for (int k = 0; ok && k < f->vertex_count; k++)
		f->vertices[k] = qh_pointid(qh, ((vertexT *)SETelem_(ordered, k))->point);
	qh_settempfree(qh, &ordered);
	for (int k = 0; ok && k < f->vertex_count; k++) {
		int a = f->vertices[k], b = f->vertices[(k + 1) % f->vertex_count];
		facetT *neighbor, **neighborp;
		f->across[k] = -1;
		FOREACHneighbor_(facet)
			if (f->across[k] < 0 && facet_has(qh, neighbor, a, b))
				f->across[k] = number[neighbor->id];
		ok = f->across[k] >= 0;
	}
	for (int j = 0; j < 3; j++)
		f->normal[j] = facet->normal[j];
	f->offset = facet->offset;
	return ok;
}

/* Every face of the hull of `c`'s points; false when the points span no
 * volume (qhull's "initial simplex is flat"), which qhull reports to
 * /dev/null: the caller names the asset instead. Faces that meet at a
 * kink shallower than `flat` (a centrum that close to the neighbour's
 * plane: qhull's C-n pre-merge) are one face, since two parts' corners
 * rounded to floats put such kinks where the shape is plane, and no
 * real prop tips over an edge that slight. */
static bool hull_of(const struct cloud *c, double flat, struct hull *out)
{
	qhT qh_qh, *qh = &qh_qh;
	FILE *quiet = fopen("/dev/null", "w");
	*out = (struct hull){0};
	if (!quiet)
		return false;
	qh_zero(qh, quiet);
	char flags[64];
	snprintf(flags, sizeof flags, "qhull C-%.3g", flat);
	int failed = c->count < 4 || qh_new_qhull(qh, 3, c->count, c->xyz, False, flags, NULL, quiet);
	bool ok = !failed;
	if (ok) {
		int *number = calloc((size_t)qh->facet_id + 1, sizeof(int));
		out->faces = calloc((size_t)qh->num_facets, sizeof(*out->faces));
		facetT *facet;
		ok = number && out->faces;
		FORALLfacets
			if (ok)
				number[facet->id] = out->count++;
		out->count = 0;
		FORALLfacets
			ok = ok && read_facet(qh, facet, number, &out->faces[out->count++]);
		free(number);
	}
	if (!failed || c->count >= 4)
		qh_freeqhull(qh, !qh_ALL);
	int curlong, totlong;
	qh_memfreeshort(qh, &curlong, &totlong);
	fclose(quiet);
	return ok;
}

/* ---- Stability and drop probabilities ------------------------------------ */

static void point_of(const struct cloud *c, int v, const double com[3], double out[3])
{
	for (int j = 0; j < 3; j++)
		out[j] = c->xyz[3 * v + j] - com[j];
}

/* The solid angle face f subtends at the centre of mass, over a fan of
 * triangles, each by Van Oosterom and Strackee's formula (IEEE T-BME 1983). */
static double solid_angle(const struct cloud *c, const struct face *f, const double com[3])
{
	double a[3], b[3], d[3], bd[3], total = 0;
	point_of(c, f->vertices[0], com, a);
	for (int k = 1; k + 1 < f->vertex_count; k++) {
		point_of(c, f->vertices[k], com, b);
		point_of(c, f->vertices[k + 1], com, d);
		cross(b, d, bd);
		double la = norm(a), lb = norm(b), ld = norm(d);
		double below = la * lb * ld + dot(a, b) * ld + dot(a, d) * lb + dot(b, d) * la;
		total += 2 * atan2(fabs(dot(a, bd)), below);
	}
	return total;
}

/* How far point p (in face f's plane) lies outside edge k, positive
 * outside; the vertices run counter-clockwise about the outward normal. */
static double outside_edge(const struct cloud *c, const struct face *f, int k, const double p[3])
{
	double zero[3] = {0, 0, 0}, a[3], b[3], e[3], ap[3], n[3];
	point_of(c, f->vertices[k], zero, a);
	point_of(c, f->vertices[(k + 1) % f->vertex_count], zero, b);
	for (int j = 0; j < 3; j++)
		e[j] = b[j] - a[j], ap[j] = p[j] - a[j];
	cross(e, ap, n);
	return -dot(n, f->normal) / norm(e);
}

/* Distance from p to edge k as a segment. */
static double edge_distance(const struct cloud *c, const struct face *f, int k, const double p[3])
{
	const double *a = &c->xyz[3 * f->vertices[k]], *b = &c->xyz[3 * f->vertices[(k + 1) % f->vertex_count]];
	double e[3], ap[3], t;
	for (int j = 0; j < 3; j++)
		e[j] = b[j] - a[j], ap[j] = p[j] - a[j];
	t = fmax(0, fmin(1, dot(ap, e) / dot(e, e)));
	for (int j = 0; j < 3; j++)
		ap[j] -= t * e[j];
	return norm(ap);
}

/* Put each face's vertices counter-clockwise about its normal. */
static void orient(const struct cloud *c, struct face *f)
{
	double zero[3] = {0, 0, 0}, area[3] = {0, 0, 0};
	for (int k = 0; k < f->vertex_count; k++) {
		double a[3], b[3], ab[3];
		point_of(c, f->vertices[k], zero, a);
		point_of(c, f->vertices[(k + 1) % f->vertex_count], zero, b);
		cross(a, b, ab);
		for (int j = 0; j < 3; j++)
			area[j] += ab[j];
	}
	if (dot(area, f->normal) >= 0)
		return;
	for (int i = 0, j = f->vertex_count - 1; i < j; i++, j--) {
		int v = f->vertices[i];
		f->vertices[i] = f->vertices[j], f->vertices[j] = v;
	}
	/* across[k] was edge k -> k+1; reversed, edge k is the old n-2-k */
	int n = f->vertex_count, *old = malloc((size_t)n * sizeof(int));
	if (!old)
		return;
	memcpy(old, f->across, (size_t)n * sizeof(int));
	for (int k = 0; k < n; k++)
		f->across[k] = old[(2 * n - 2 - k) % n];
	free(old);
}

/* The edge of face f an asset lying on it tips over: the one nearest the
 * centre of mass's foot `p` (ties: the one p is further beyond); -1 when
 * p is inside by more than `tolerance`, so the face is stable. */
static int tipping_edge(const struct cloud *c, const struct face *f, const double p[3], double tolerance)
{
	int best = -1;
	double best_distance = INFINITY, best_outside = -INFINITY, most_outside = -INFINITY;
	for (int k = 0; k < f->vertex_count; k++) {
		double outside = outside_edge(c, f, k, p), distance = edge_distance(c, f, k, p);
		most_outside = fmax(most_outside, outside);
		if (outside < -tolerance)
			continue;
		if (distance < best_distance - tolerance ||
		    (distance <= best_distance + tolerance && outside > best_outside))
			best = k, best_distance = distance, best_outside = outside;
	}
	return most_outside < -tolerance ? -1 : best;
}

/* ---- The table the plan keeps --------------------------------------------- */

/* The rotation that turns unit vector n onto -Y (Rodrigues' formula about
 * n x -Y; a half turn about X when n is +Y). */
static xform face_down(const double n[3])
{
	double k[3] = {n[2], 0, -n[0]}, c = -n[1], s2 = k[0] * k[0] + k[2] * k[2];
	double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
	if (s2 < 1e-24) {
		if (c < 0)
			r[1][1] = r[2][2] = -1;
	} else {
		double K[3][3] = {{0, -k[2], k[1]}, {k[2], 0, -k[0]}, {-k[1], k[0], 0}}, f = (1 - c) / s2;
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				double kk = 0;
				for (int m = 0; m < 3; m++)
					kk += K[i][m] * K[m][j];
				r[i][j] += K[i][j] + f * kk;
			}
	}
	xform t = {{{0}}};
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			t.m[i][j] = (float)r[i][j];
	return t;
}

/* The asset's lowest height once turned by `down`: over the exact points,
 * and the exact support of each cylinder and sphere. */
static float lowest_after(const struct plan_asset *asset, const struct cloud *c, const xform *down)
{
	double low = INFINITY;
	const float *r = down->m[1];
	for (int v = 0; v < c->count; v++)
		if (c->exact[v])
			low = fmin(low, r[0] * c->xyz[3 * v] + r[1] * c->xyz[3 * v + 1] + r[2] * c->xyz[3 * v + 2]);
	for (int i = 0; i < asset->part_count; i++) {
		const struct plan_part *p = &asset->parts[i];
		double centre = r[0] * p->offset.x + r[1] * p->offset.y + r[2] * p->offset.z;
		if (p->shape == PLAN_SHAPE_SPHERE)
			low = fmin(low, centre - p->size.x);
		else if (p->shape == PLAN_SHAPE_CYLINDER) /* axis Y turns to (r[1]) */
			low = fmin(low, centre - 0.5 * p->size.y * fabs(r[1]) -
					       p->size.x * sqrt(fmax(0, 1 - (double)r[1] * r[1])));
	}
	return (float)low;
}

/* Follow face f's tips to the stable face it ends on. The centre of mass
 * drops with each tip, so a chain longer than the faces is rounding at a
 * marginal face: it ends on the face nearest the centre of mass, which is
 * always stable. */
static int rolls_to(const struct hull *h, const int *tips, int f)
{
	for (int steps = 0; tips[f] >= 0 && steps <= h->count; steps++)
		f = h->faces[f].across[tips[f]];
	if (tips[f] < 0)
		return f;
	int nearest = 0;
	for (int g = 1; g < h->count; g++)
		if (h->faces[g].distance < h->faces[nearest].distance)
			nearest = g;
	return nearest;
}

/* The face's corners, for props stacked on it, in the asset's frame. */
static bool face_corners(struct arena *arena, const struct cloud *c, const struct face *hf,
			 struct plan_rest_face *pf)
{
	vec3 *corners = arena_alloc(arena, (size_t)hf->vertex_count * sizeof(*corners));
	if (!corners)
		return false;
	for (int k = 0; k < hf->vertex_count; k++) {
		const double *p = &c->xyz[3 * hf->vertices[k]];
		corners[k] = v3((float)p[0], (float)p[1], (float)p[2]);
	}
	pf->vertex_count = hf->vertex_count;
	pf->vertices = corners;
	return true;
}

/* The plan's table from the hull: each face's stability, where it rolls,
 * its share of the drop, and how to lay the asset on it. */
static struct plan_rest *rest_table(struct arena *arena, const struct plan_asset *asset, const struct cloud *c,
				    const struct hull *h, const int *tips, const double com[3], bool solid)
{
	struct plan_rest *rest = arena_alloc(arena, sizeof(*rest));
	struct plan_rest_face *faces = arena_alloc(arena, (size_t)h->count * sizeof(*faces));
	int *stable = arena_alloc(arena, (size_t)h->count * sizeof(*stable));
	float *cumulative = arena_alloc(arena, (size_t)h->count * sizeof(*cumulative));
	if (!rest || !faces || !stable || !cumulative)
		return NULL;
	double total = 0, *share = calloc((size_t)h->count, sizeof(*share));
	if (!share)
		return NULL;
	for (int f = 0; f < h->count; f++)
		total += h->faces[f].solid_angle;
	for (int f = 0; f < h->count; f++)
		share[rolls_to(h, tips, f)] += h->faces[f].solid_angle / total;
	*rest = (struct plan_rest){.centre_of_mass = v3((float)com[0], (float)com[1], (float)com[2]),
				   .solid = solid, .face_count = h->count, .faces = faces,
				   .stable = stable, .cumulative = cumulative};
	double running = 0;
	for (int f = 0; f < h->count; f++) {
		const struct face *hf = &h->faces[f];
		struct plan_rest_face *pf = &faces[f];
		pf->normal = v3((float)hf->normal[0], (float)hf->normal[1], (float)hf->normal[2]);
		pf->down = face_down(hf->normal);
		pf->lowest = lowest_after(asset, c, &pf->down);
		pf->solid_angle = (float)hf->solid_angle;
		pf->rolls_to = rolls_to(h, tips, f);
		pf->stable = pf->rolls_to == f;
		pf->probability = pf->stable ? (float)share[f] : 0.0f;
		if (!face_corners(arena, c, hf, pf)) {
			free(share);
			return NULL;
		}
		if (pf->stable) {
			running += share[f];
			stable[rest->stable_count] = f;
			cumulative[rest->stable_count++] = (float)running;
		}
	}
	cumulative[rest->stable_count - 1] = 1.0f;
	free(share);
	return rest;
}

/* Distances, solid angles and tipping edges of every face; false when
 * the centre of mass is not inside the hull by more than `tolerance`
 * (a hull too thin to stand on). */
static bool classify(const struct cloud *c, struct hull *h, const double com[3], double tolerance, int *tips)
{
	for (int f = 0; f < h->count; f++) {
		struct face *hf = &h->faces[f];
		orient(c, hf);
		hf->distance = -(dot(hf->normal, com) + hf->offset);
		if (hf->distance <= tolerance)
			return false;
		double foot[3];
		for (int j = 0; j < 3; j++)
			foot[j] = com[j] + hf->distance * hf->normal[j];
		hf->solid_angle = solid_angle(c, hf, com);
		tips[f] = tipping_edge(c, hf, foot, tolerance);
	}
	return true;
}

static double diameter(const struct plan_asset *a)
{
	vec3 d = v3_sub(a->bounds_max, a->bounds_min);
	return v3_len(d);
}

bool dsl_rest_asset(struct dsl_ctx *ctx, int index, const struct node *where, const char *path,
		    bool support)
{
	struct plan_asset *asset = &ctx->plan->assets[index];
	if (asset->rest)
		return true;
	struct cloud c = {0};
	struct hull h = {0};
	double com[3];
	bool solid, ok = true;
	for (int i = 0; ok && i < asset->part_count; i++)
		ok = part_points(&asset->parts[i], &c);
	cloud_unique(&c);
	double size = diameter(asset);
	bool flat = ok && (!centre_of_mass(asset, com, &solid) || !hull_of(&c, 1e-6 * size, &h));
	int *tips = ok && !flat ? malloc((size_t)h.count * sizeof(*tips)) : NULL;
	flat = flat || (tips && !classify(&c, &h, com, 1e-6 * size, tips));
	if (ok && !flat)
		ok = tips && (asset->rest = rest_table(&ctx->plan->arena, asset, &c, &h, tips, com, solid));
	if (flat && support)
		diag_error(ctx->diag, dsl_at(ctx, where), "%s: asset '%s' is flat (its points lie in one plane), "
			   "so it has no top face to stack on; give it thickness", path, asset->name);
	else if (flat)
		diag_error(ctx->diag, dsl_at(ctx, where), "%s: asset '%s' is flat (its points lie in one plane), "
			   "so it has no face to rest on; give it thickness, or turn it with rotation_y",
			   path, asset->name);
	free(tips), hull_free(&h), free(c.xyz), free(c.exact);
	return ok && !flat;
}
