/* color.c: colour temperature in kelvin -> linear sRGB.
 *
 * The method, so it can be checked: Planck's law gives a blackbody's
 * spectral radiance; integrating it against the CIE 1931 2-degree colour
 * matching functions from 360 to 830 nm (1 nm steps) gives its XYZ; the
 * standard XYZ -> linear sRGB (D65) matrix gives RGB, negative components
 * (outside the gamut, below about 1900 K) are clipped, and the result is
 * scaled to luminance Y = 1 so temperature changes colour, not power.
 *
 * The matching functions are the multi-lobe Gaussian fit of Wyman, Sloan
 * and Shirley, "Simple Analytic Approximations to the CIE XYZ Color
 * Matching Functions", JCGT 2(2), 2013, which is within the accuracy of the
 * tabulated data for this purpose. */
#include "color.h"

#include <math.h>

static double lobe(double x, double mu, double s1, double s2)
{
	double t = (x - mu) / (x < mu ? s1 : s2);
	return exp(-0.5 * t * t);
}

static void cie_xyz_bar(double nm, double *x, double *y, double *z)
{
	*x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
	     0.065 * lobe(nm, 501.1, 20.4, 26.2);
	*y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
	*z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
}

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
	for (int nm = 360; nm <= 830; nm++) {
		double xb, yb, zb, p = planck(nm, kelvin);
		cie_xyz_bar(nm, &xb, &yb, &zb);
		X += p * xb, Y += p * yb, Z += p * zb;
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
