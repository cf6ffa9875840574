/* color.h: the colour of light, for the sampler and the renderer alike.
 *
 * A lamp's colour temperature is drawn by the sampler (a distribution in
 * kelvin) and shone by the renderer (an RGB power), so the conversion
 * lives below both. */
#ifndef SDGC_COLOR_H
#define SDGC_COLOR_H

#include "vecmath.h"

/* Linear sRGB colour of a blackbody at `kelvin`, scaled to luminance 1
 * (color.c gives the method). */
vec3 color_blackbody_rgb(float kelvin);

#endif
