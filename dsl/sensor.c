/* sensor.c: the `sensor` section -- the camera's sensor and processing,
 * which src/render/sensor.c applies to the linear image of each frame.
 *
 * Every key is optional and a distribution drawn per frame from the
 * stream its path names ("sensor.iso"); a key left out is a constant, so
 * it draws nothing. A scene without the section has the ideal sensor of
 * every scene before it, and its frames keep their bytes. */
#include "lower.h"

#include "rng.h"

/* A constant default, with the stream its key would have had. */
static struct plan_dist constant(float x, float y, float z, int dim, const char *path)
{
	return (struct plan_dist){.kind = PLAN_DIST_CONST, .dim = dim, .lo = {x, y, z},
				  .stream = rng_stream_of(path)};
}

/* sensor -> { iso?: dist (1..409600, default 100),
 *             electrons?: dist (per linear 1 at ISO 100, 1..1e9, default 10000),
 *             read_noise?: dist (electrons, 0..100000, default 3),
 *             vignetting?: dist (0..1, default 0),
 *             white_balance?: dist of [r, g, b] (each 0..16, default [1, 1, 1]) } */
bool dsl_lower_sensor(struct dsl_ctx *ctx, const struct node *node)
{
	static const char *const keys[] = {"iso?", "electrons?", "read_noise?", "vignetting?",
					   "white_balance?", NULL};
	struct plan_sensor *s = &ctx->plan->sensor;
	*s = (struct plan_sensor){
		.enabled = true,
		.iso = constant(100, 0, 0, 1, "sensor.iso"),
		.electrons = constant(10000, 0, 0, 1, "sensor.electrons"),
		.read_noise = constant(3, 0, 0, 1, "sensor.read_noise"),
		.vignetting = constant(0, 0, 0, 1, "sensor.vignetting"),
		.white_balance = constant(1, 1, 1, 3, "sensor.white_balance"),
	};
	const struct node *v;
	if (!dsl_want_map(ctx, node, "sensor"))
		return false;
	bool ok = dsl_check_keys(ctx, node, "sensor", keys);
	if ((v = dsl_lookup(node, "iso")))
		ok = dsl_dist(ctx, v, "sensor.iso", 1, RANGE_CLOSED(1, 409600), &s->iso) && ok;
	if ((v = dsl_lookup(node, "electrons")))
		ok = dsl_dist(ctx, v, "sensor.electrons", 1, RANGE_CLOSED(1, 1e9), &s->electrons) && ok;
	if ((v = dsl_lookup(node, "read_noise")))
		ok = dsl_dist(ctx, v, "sensor.read_noise", 1, RANGE_CLOSED(0, 100000), &s->read_noise) && ok;
	if ((v = dsl_lookup(node, "vignetting")))
		ok = dsl_dist(ctx, v, "sensor.vignetting", 1, RANGE_CLOSED(0, 1), &s->vignetting) && ok;
	if ((v = dsl_lookup(node, "white_balance")))
		ok = dsl_dist(ctx, v, "sensor.white_balance", 3, RANGE_CLOSED(0, 16), &s->white_balance) && ok;
	return ok;
}
