/* color.c: colour temperature in kelvin -> linear sRGB.
 *
 * The method, so it can be checked: Planck's law gives a blackbody's
 * spectral radiance; integrating it against the CIE 1931 2-degree colour
 * matching functions, tabulated from 360 to 830 nm in 1 nm steps
 * (cie1931.h), gives its XYZ; the standard XYZ -> linear sRGB matrix
 * (IEC 61966-2-1) gives RGB, negative components (outside the gamut,
 * below about 1900 K) are clipped, and the result is scaled to luminance
 * Y = 1 so temperature changes colour, not power.
 *
 * The white point is the Planckian locus's own, not D65's: 6500 K is a
 * blackbody, a little pinker than sRGB's white (D65 is daylight, 6504 K
 * off the locus), and no temperature gives exactly (1, 1, 1).
 * tests/render/blackbody.py holds the conversion to the same integral
 * done with the CIE's own table, from 1000 K to 40 000 K. */
#include "color.h"

#include <math.h>

#include "cie1931.h"

/* Planck's law, up to a constant factor that the normalisation removes. */
static double planck(double nm, double kelvin)
{
	const double c2 = 1.4387769e-2; /* h c / k_B in m K */
	double m = nm * 1e-9;
	return 1.0 / (m * m * m * m * m * (exp(c2 / (m * kelvin)) - 1.0));
}

vec3 color_blackbody_rgb(float kelvin)
{
	double X = 0, Y = 0, Z = 0;
	for (int nm = CIE1931_FIRST_NM; nm <= CIE1931_LAST_NM; nm++) {
		const double *bar = cie1931_xyz_bar[nm - CIE1931_FIRST_NM];
		double p = planck(nm, kelvin);
		X += p * bar[0], Y += p * bar[1], Z += p * bar[2];
	}
	double r = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
	double g = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
	double b = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
	r = r > 0 ? r : 0, g = g > 0 ? g : 0, b = b > 0 ? b : 0;
	double lum = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
	if (lum <= 0)
		return v3(1, 1, 1);
	return v3((float)(r / lum), (float)(g / lum), (float)(b / lum));
}
