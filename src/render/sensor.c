/* sensor.c: the camera's sensor, between the light the paths bring and
 * the file that stores it (docs/design.md, decision 21).
 *
 * The renderer's linear image is what an ideal sensor records: each
 * pixel's mean radiance times 2^exposure, in the units of the 8-bit file,
 * where 1 is white. A real sensor counts photoelectrons, so its image is
 * noisy, and its lens and its processing shade and tint it. Per pixel and
 * channel, in the order the light meets them (v is the linear value):
 *
 *   1. Vignetting, in the lens: the light falls off with the square of
 *      the distance r from the principal point, v (1 - V (r / R)^2), with
 *      R half the image's diagonal, so V is the share of the light lost
 *      in the corners of an image whose principal point is its centre.
 *   2. Shot noise, of the photons: at ISO 100 a linear 1 is `electrons`
 *      photoelectrons; at ISO N the camera amplifies N / 100 times more,
 *      so a linear 1 is E = electrons * 100 / N of them. A pixel collects
 *      a Poisson count of mean v E.
 *   3. Read noise, of the electronics: a Gaussian of `read_noise`
 *      electrons' standard deviation, added to the count.
 *   4. Back to linear units, over E: the mean stays v, and the variance is
 *      v / E + (read_noise / E)^2 (the test render_sensor holds it there).
 *   5. White balance: the camera's gain on each channel, g_c, which a
 *      scene draws around 1 as the error of an automatic white balance.
 *      It comes after the noise, as a camera applies it to its raw data,
 *      so it scales the noise of its channel too.
 * Nothing clips here: the 8-bit encoding clips at white, and an EXR keeps
 * what lies beyond, with the read noise's negative values around black,
 * as a raw file less its black level has them.
 *
 * Every number is keyed by (seed, frame, view, pixel) under a stream of
 * the sensor's own (RENDER_STREAM_SENSOR), so the noise is the same
 * whatever thread resolves the pixel, and no other number of the frame
 * changes. The logarithm and exponential are short series of our own, as
 * the renderer's sines are (bsdf.h), so the bytes are the same on every
 * machine, whichever libm it has (docs/design.md, decision 10). */
#include "render_internal.h"

#include <math.h>

#include "rng.h"

/* Mean counts from here on are drawn from the normal distribution of the
 * same mean and variance, rounded to whole electrons; below, exactly, by
 * inversion. At 32 electrons the two differ in variance by 1/12 electron
 * squared (the rounding's) and in skewness by 0.18, far below anything a
 * model can see in a pixel, while inversion would take ever more steps. */
#define POISSON_NORMAL_FROM 32.0
/* Inversion's steps: at a mean below 32, the count exceeds 128 with a
 * probability far below the 2^-24 of a uniform's resolution. */
#define POISSON_MAX_STEPS 128

/* ln x for x in (0, 1]: x = m 2^e with m in [sqrt(1/2), sqrt(2)), and
 * ln m = 2 atanh s with s = (m - 1) / (m + 1), |s| < 0.172, whose series
 * to s^13 is within 1e-12 of it. */
static double log_unit(double x)
{
	int e;
	double m = frexp(x, &e);
	if (m < 0.70710678118654752) {
		m *= 2.0;
		e--;
	}
	double s = (m - 1.0) / (m + 1.0), s2 = s * s;
	double series = 1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 +
			s2 * (1.0 / 13))))));
	return (double)e * 0.69314718055994531 + 2.0 * s * series;
}

/* e^-x for x in [0, 64): 2^-k e^-r with r = x - k ln 2 in [-0.35, 0.35],
 * e^-r by its Taylor series to r^13, within 1e-15 of it. */
static double exp_negative(double x)
{
	int k = (int)(x * 1.4426950408889634 + 0.5);
	double r = -(x - (double)k * 0.69314718055994531), term = 1.0, sum = 1.0;
	for (int i = 1; i <= 13; i++) {
		term *= r / (double)i;
		sum += term;
	}
	return ldexp(sum, -k);
}

/* Two independent standard normals from two uniforms (Box and Muller,
 * 1958); u0 in (0, 1]. */
static void two_normals(float u0, float u1, double *z0, double *z1)
{
	double radius = sqrt(-2.0 * log_unit((double)u0));
	float s, c;
	render_sincos_turns(u1, &s, &c);
	*z0 = radius * (double)c;
	*z1 = radius * (double)s;
}

/* A Poisson count of mean `mean` from the uniform u, or, for a large
 * mean, from the standard normal z. */
static double photon_count(double mean, float u, double z)
{
	if (!(mean > 0.0))
		return 0.0; /* black, or NaN: no photons */
	if (mean >= POISSON_NORMAL_FROM) {
		double n = floor(mean + sqrt(mean) * z + 0.5);
		return n > 0.0 ? n : 0.0;
	}
	/* The first k whose cumulative probability is above u. */
	double p = exp_negative(mean), cumulative = p;
	int k = 0;
	while (cumulative <= (double)u && k < POISSON_MAX_STEPS) {
		k++;
		p *= mean / (double)k;
		cumulative += p;
	}
	return (double)k;
}

/* What the lens lets through at pixel (x, y): 1 - V (r / R)^2, at least 0
 * (a principal point far off centre puts corners beyond R). */
static double vignette(const struct frame *frame, int x, int y)
{
	const struct frame_camera *cam = &frame->camera;
	double dx = (double)x + 0.5 - (double)cam->cx, dy = (double)y + 0.5 - (double)cam->cy;
	double w = (double)cam->width, h = (double)cam->height;
	double share = (dx * dx + dy * dy) / (0.25 * (w * w + h * h));
	double pass = 1.0 - (double)frame->sensor.vignetting * share;
	return pass > 0.0 ? pass : 0.0;
}

uint64_t render_sensor_key(const struct frame *frame)
{
	return rng_subkey(rng_key(frame->seed, (uint64_t)frame->index, RENDER_STREAM_SENSOR),
			  (uint64_t)frame->view);
}

/* One pixel's three channels, in place, from the pixel's own key. */
static void record_pixel(const struct frame *frame, uint64_t pixel_key, double pass, float rgb[3])
{
	const struct frame_sensor *s = &frame->sensor;
	double per_unit = (double)s->electrons * 100.0 / (double)s->iso; /* E */
	const float gain[3] = {s->white_balance.x, s->white_balance.y, s->white_balance.z};
	for (int c = 0; c < 3; c++) {
		if (!isfinite(rgb[c]))
			continue; /* no count to draw; the encoding says what it is */
		uint32_t n = 3 * (uint32_t)c;
		double z_shot, z_read;
		two_normals(1.0f - rng_float(pixel_key, n + 1), rng_float(pixel_key, n + 2), &z_shot, &z_read);
		double mean = (double)rgb[c] * pass * per_unit;
		double count = photon_count(mean, rng_float(pixel_key, n), z_shot);
		double electrons = count + (double)s->read_noise * z_read;
		rgb[c] = (float)(electrons / per_unit * (double)gain[c]);
	}
}

void render_sensor_block(const struct frame *frame, uint64_t key, float *rgb_linear, int x0, int y0,
			 int x1, int y1)
{
	int width = frame->camera.width;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++) {
			uint64_t pixel = (uint64_t)y * (uint64_t)width + (uint64_t)x;
			record_pixel(frame, rng_subkey(key, pixel), vignette(frame, x, y), &rgb_linear[3 * pixel]);
		}
}
