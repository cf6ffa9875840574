/* print_blackbody.c: color_blackbody_rgb for each kelvin on the command
 * line, one "kelvin r g b" line each, for blackbody.py to judge. */
#include <stdio.h>
#include <stdlib.h>

#include "color.h"

int main(int argc, char **argv)
{
	for (int i = 1; i < argc; i++) {
		float kelvin = strtof(argv[i], NULL);
		vec3 c = color_blackbody_rgb(kelvin);
		printf("%s %.9g %.9g %.9g\n", argv[i], (double)c.x, (double)c.y, (double)c.z);
	}
	return 0;
}
