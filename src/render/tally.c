/* tally.c: a pixel's subframes as they come, when it has enough, and the
 * colour they give it.
 *
 * With fixed subframes a pixel takes render.subframes of them. With
 * adaptive ones (render.subframes: {min, max, error}, sdgc-scene(5)) it
 * stops as soon as the estimated error of its mean is under `error`,
 * after at least `min` and at most `max`. The estimate is the standard
 * error of the mean of the exposed linear colour, each subframe's value
 * clipped to [0, 1] as the picture shows it, averaged over the three
 * channels: what the pixel adds to the picture's RMSE against a converged
 * one. It is looked at only every RENDER_STOP_EVERY subframes, where a
 * wave of wave.c ends, so the waves and the reference path tracer stop a
 * pixel at the same count; and it is the pixel's own samples only, so
 * which thread, shard or tile order renders it changes nothing
 * (docs/design.md, decision 25). One source for the rule: wave.c and
 * reference.c both call these functions. */
#include "paths.h"

#include <math.h>

static float clip01(float v)
{
	return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; /* NaN to 0 */
}

void render_tally_start(struct render_tally *t)
{
	*t = (struct render_tally){.sum = v3(0, 0, 0), .clipped = v3(0, 0, 0), .squares = v3(0, 0, 0)};
}

void render_tally_add(const struct render_ctx *ctx, struct render_tally *t, vec3 radiance)
{
	t->sum = v3_add(t->sum, radiance);
	t->count++;
	if (!(ctx->plan->render.subframes_error > 0.0f))
		return; /* fixed subframes: no estimate to keep */
	float s = ctx->exposure_scale;
	vec3 y = v3(clip01(radiance.x * s), clip01(radiance.y * s), clip01(radiance.z * s));
	t->clipped = v3_add(t->clipped, y);
	t->squares = v3_add(t->squares, v3(y.x * y.x, y.y * y.y, y.z * y.z));
}

/* The sample variance of one channel from its sums over n subframes. */
static float channel_variance(float sum, float squares, int n)
{
	float v = (squares - sum * sum / (float)n) / (float)(n - 1);
	return v > 0.0f ? v : 0.0f;
}

float render_tally_error(const struct render_tally *t)
{
	int n = t->count;
	if (n < 2)
		return INFINITY;
	float v = channel_variance(t->clipped.x, t->squares.x, n) +
		  channel_variance(t->clipped.y, t->squares.y, n) +
		  channel_variance(t->clipped.z, t->squares.z, n);
	return sqrtf(v / (3.0f * (float)n));
}

bool render_tally_done(const struct render_ctx *ctx, const struct render_tally *t)
{
	const struct plan_render *r = &ctx->plan->render;
	if (t->count >= r->subframes)
		return true;
	if (!(r->subframes_error > 0.0f) || t->count < r->subframes_min ||
	    t->count % RENDER_STOP_EVERY != 0)
		return false;
	return render_tally_error(t) <= r->subframes_error;
}

vec3 render_tally_mean(const struct render_ctx *ctx, const struct render_tally *t)
{
	return v3_scale(t->sum, ctx->exposure_scale / (float)t->count);
}

void render_tally_write(const struct render_ctx *ctx, const struct render_tally *t, size_t pixel)
{
	vec3 c = render_tally_mean(ctx, t);
	float *linear = ctx->slot->rgb_linear + 3 * pixel;
	linear[0] = c.x, linear[1] = c.y, linear[2] = c.z;
	if (ctx->slot->subframes)
		ctx->slot->subframes[pixel] = t->count < UINT16_MAX ? (uint16_t)t->count : UINT16_MAX;
}
