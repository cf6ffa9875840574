/* test_nan.c: degenerate geometry never puts NaN in an image.
 *
 * A mesh of zero-area triangles (repeated and collinear vertices) and
 * props scaled by 1e-30 (whose normal matrices underflow) are rendered by
 * the real program; the linear colour (EXR) and the depth are scanned
 * pixel by pixel: no NaN anywhere, and depth is either a distance or +inf
 * where the ray escaped. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "image_io.h"

static const char mesh[] =
	"# zero-area triangles: repeated and collinear vertices\n"
	"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 0 1 0\n"
	"f 1 2 3\nf 4 5 4\nf 1 4 5\nf 1 2 4\n";

static const char scene[] =
	"render: {resolution: [32, 32], subframes: 4, max_bounces: 3}\n"
	"output: {write: [rgb, depth], rgb: {format: exr, precision: float}}\n"
	"classes: {background: 0, thing: 1, unlabeled: 255}\n"
	"materials: {grey: {diffuse: [0.5, 0.5, 0.5]}}\n"
	"assets:\n"
	"  bad: {mesh: degenerate.obj}\n"
	"  cube: {box: [1, 1, 1]}\n"
	"objects:\n"
	"  - {name: floor, asset: cube, position: [0, -0.5, 0], material: grey}\n"
	"  - {name: zero_area, asset: bad, position: [0, 0.5, 0], material: grey, class: thing}\n"
	"scatter:\n"
	"  - {name: tiny, assets: [cube], count: 5, onto: {rectangle: {x: [-1, 1], z: [-1, 1], height: 0}},\n"
	"     scale: 1e-30, material: grey, class: thing}\n"
	"lights:\n"
	"  - sphere: {position: [0, 3, 0], radius: 0.2, power: 100}\n"
	"  - dome: {radiance: 0.1}\n"
	"camera: {position: [0, 1, 3], look_at: [0, 0.3, 0]}\n";

static int fail(const char *what)
{
	fprintf(stderr, "FAIL: %s\n", what);
	return 1;
}

static void write_text(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (f) {
		fputs(text, f);
		fclose(f);
	}
}

/* Count NaNs (and, for depth, negative values) in one EXR. */
static int scan(const char *path, int channels, bool depth)
{
	int w, h, c;
	void *pixels;
	char err[256];
	if (!image_read(path, &w, &h, &c, IMAGE_F32, &pixels, err, sizeof err) || c != channels)
		return fail(err[0] ? err : "unexpected channel count");
	const float *p = pixels;
	int bad = 0;
	for (size_t i = 0; i < (size_t)w * (size_t)h * (size_t)c; i++)
		bad += isnan(p[i]) || (depth && p[i] <= 0.0f) || (!depth && !isfinite(p[i]));
	free(pixels);
	if (bad)
		fprintf(stderr, "FAIL: %s has %d bad values\n", path, bad);
	return bad != 0;
}

int main(void)
{
	const char *sdgc = getenv("SDGC");
	if (!sdgc)
		return fail("$SDGC is not set");
	char dir[] = "/tmp/sdgc-nan-XXXXXX";
	if (!mkdtemp(dir))
		return fail("mkdtemp");
	char path[512], out[128];
	snprintf(path, sizeof path, "%s/degenerate.obj", dir);
	write_text(path, mesh);
	snprintf(path, sizeof path, "%s/scene.yaml", dir);
	write_text(path, scene);
	snprintf(out, sizeof out, "%s/out", dir);
	pid_t pid = fork();
	if (pid == 0) {
		freopen("/dev/null", "w", stdout);
		execl(sdgc, sdgc, path, "-n", "3", "-o", out, (char *)NULL);
		_exit(127);
	}
	int status;
	waitpid(pid, &status, 0);
	if (pid < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
		return fail("sdgc did not render the degenerate scene");
	int failures = 0;
	for (int i = 0; i < 3; i++) {
		snprintf(path, sizeof path, "%s/rgb/%08d.exr", out, i);
		failures += scan(path, 3, false);
		snprintf(path, sizeof path, "%s/depth/%08d.exr", out, i);
		failures += scan(path, 1, true);
	}
	char command[300];
	snprintf(command, sizeof command, "rm -rf '%s'", dir);
	if (system(command) != 0)
		fprintf(stderr, "note: could not remove %s\n", dir);
	if (!failures)
		printf("PASS: no NaN in 3 frames of zero-area triangles and 1e-30 scales\n");
	return failures != 0;
}
