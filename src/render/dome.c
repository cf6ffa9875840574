/* dome.c: an equirectangular environment as a light that is sampled where
 * it is bright.
 *
 * The image's column u (0..1) is the azimuth phi = 2 pi u, measured from
 * -Z towards +X; its row v (0 at the top) the polar angle theta = pi v from
 * +Y. Radiance is constant over each texel (nearest lookup), so the
 * sampling pdf can match it exactly: a texel is drawn with probability
 * proportional to luminance * sin(theta) (the sine is the texel's share of
 * the sphere), by a marginal CDF over rows and a conditional one within
 * the row, and then a point uniformly inside it. The solid-angle pdf is
 *     p(texel) * width * height / (2 pi^2 sin theta).
 * The tables are built once per run, when the render scene is created,
 * for every image of the dome's set, and --check counts them
 * (render_dome_maps_bytes). */
#include "render_internal.h"

#include <math.h>
#include <stdlib.h>

static const float PI = (float)M_PI;

static float luminance(const float *rgb)
{
	return 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2];
}

/* The three tables' lengths in floats: the marginal CDF over the rows
 * (h + 1), each row's conditional CDF (w + 1 each) and each row's weight. */
static size_t marginal_floats(int h)
{
	return (size_t)h + 1;
}

static size_t conditional_floats(int w, int h)
{
	return (size_t)h * ((size_t)w + 1);
}

size_t render_dome_map_bytes(int width, int height)
{
	return (marginal_floats(height) + conditional_floats(width, height) + (size_t)height) * sizeof(float);
}

size_t render_dome_maps_bytes(const struct plan *plan)
{
	size_t bytes = 0;
	for (int d = 0; plan->has_dome && d < plan->dome.image.count; d++)
		bytes += render_dome_map_bytes(plan->dome.image.items[d]->width, plan->dome.image.items[d]->height);
	return bytes;
}

bool render_dome_map_init(struct render_dome_map *map, const struct plan_texture *image)
{
	*map = (struct render_dome_map){0};
	if (!image)
		return true;
	int w = image->width, h = image->height;
	map->marginal = malloc(marginal_floats(h) * sizeof(float));
	map->conditional = malloc(conditional_floats(w, h) * sizeof(float));
	map->row_weight = malloc((size_t)h * sizeof(float));
	if (!map->marginal || !map->conditional || !map->row_weight) {
		render_dome_map_finish(map);
		return false;
	}
	double total = 0;
	map->marginal[0] = 0;
	for (int y = 0; y < h; y++) {
		float sin_t = sinf(PI * ((float)y + 0.5f) / (float)h);
		float *cdf = map->conditional + (size_t)y * (size_t)(w + 1);
		double row = 0;
		cdf[0] = 0;
		for (int x = 0; x < w; x++) {
			row += luminance(image->rgb + 3 * ((size_t)y * (size_t)w + (size_t)x)) * sin_t;
			cdf[x + 1] = (float)row;
		}
		map->row_weight[y] = (float)row;
		total += row;
		map->marginal[y + 1] = (float)total;
	}
	map->width = w, map->height = h;
	map->total = (float)total;
	return true;
}

void render_dome_map_finish(struct render_dome_map *map)
{
	free(map->marginal);
	free(map->conditional);
	free(map->row_weight);
	*map = (struct render_dome_map){0};
}

/* The last index i with cdf[i] <= x, among cdf[0..n-1]. */
static int find(const float *cdf, int n, float x)
{
	int lo = 0, hi = n - 1;
	while (lo < hi) {
		int mid = (lo + hi + 1) / 2;
		if (cdf[mid] <= x)
			lo = mid;
		else
			hi = mid - 1;
	}
	return lo;
}

static vec3 direction(float u, float v)
{
	float theta = PI * v, phi = 2.0f * PI * u;
	return v3(sinf(theta) * sinf(phi), cosf(theta), -sinf(theta) * cosf(phi));
}

static float texel_pdf(const struct render_dome_map *map, int x, int y, float sin_t, vec3 *texel,
		       const struct plan_texture *image)
{
	const float *rgb = image->rgb + 3 * ((size_t)y * (size_t)map->width + (size_t)x);
	*texel = v3(rgb[0], rgb[1], rgb[2]);
	if (map->total <= 0.0f || sin_t <= 0.0f)
		return 0.0f;
	float p = luminance(rgb) * sinf(PI * ((float)y + 0.5f) / (float)map->height) / map->total;
	return p * (float)map->width * (float)map->height / (2.0f * PI * PI * sin_t);
}

vec3 render_dome_map_sample(const struct render_dome_map *map, const struct plan_texture *image,
			    float u1, float u2, float *pdf, vec3 *texel)
{
	int w = map->width, h = map->height;
	if (map->total <= 0.0f) {
		*pdf = 0.0f;
		*texel = v3(0, 0, 0);
		return v3(0, 1, 0);
	}
	/* Row, then column, each by its CDF; the remainder places the point
	 * inside the texel. */
	float xr = u1 * map->total;
	int y = find(map->marginal, h + 1, xr);
	y = y < h ? y : h - 1;
	while (map->row_weight[y] <= 0.0f && y > 0)
		y--;
	float fy = map->row_weight[y] > 0 ? (xr - map->marginal[y]) / map->row_weight[y] : 0.5f;
	const float *cdf = map->conditional + (size_t)y * (size_t)(w + 1);
	float xc = u2 * map->row_weight[y];
	int x = find(cdf, w + 1, xc);
	x = x < w ? x : w - 1;
	float cell = cdf[x + 1] - cdf[x];
	float fx = cell > 0.0f ? (xc - cdf[x]) / cell : 0.5f;
	float u = ((float)x + fminf(fmaxf(fx, 0.0f), 0.999f)) / (float)w;
	float v = ((float)y + fminf(fmaxf(fy, 0.0f), 0.999f)) / (float)h;
	*pdf = texel_pdf(map, x, y, sinf(PI * v), texel, image);
	return direction(u, v);
}

vec3 render_dome_map_lookup(const struct render_dome_map *map, const struct plan_texture *image,
			    vec3 dir, float *pdf)
{
	float theta = acosf(fminf(1.0f, fmaxf(-1.0f, dir.y)));
	float phi = atan2f(dir.x, -dir.z);
	float u = phi / (2.0f * PI);
	u = u < 0.0f ? u + 1.0f : u;
	float v = theta / PI;
	int x = (int)(u * (float)map->width), y = (int)(v * (float)map->height);
	x = x < map->width ? (x < 0 ? 0 : x) : map->width - 1;
	y = y < map->height ? (y < 0 ? 0 : y) : map->height - 1;
	vec3 texel;
	*pdf = texel_pdf(map, x, y, sinf(theta), &texel, image);
	return texel;
}
