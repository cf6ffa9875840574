/* fixture.c: the hand-built plan, known frames and file helpers of
 * fixture.h. Nothing here uses cmocka, so failures surface in the tests. */
#include "fixture.h"

#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ring.h"

struct plan *fixture_plan(void)
{
	struct plan *plan = plan_create();
	if (!plan)
		return NULL;
	plan->render.width = 8;
	plan->render.height = 6;

	static const char *const names[] = {"background", "crate", "lamp"};
	plan->class_count = 3;
	plan->classes = arena_alloc(&plan->arena, 3 * sizeof(*plan->classes));
	for (int c = 0; c < 3; c++)
		plan->classes[c] = (struct plan_class){.name = arena_strdup(&plan->arena, names[c]), .id = (uint16_t)c};

	plan->asset_count = 1;
	plan->assets = arena_alloc(&plan->arena, sizeof(*plan->assets));
	plan->assets[0] = (struct plan_asset){.name = "crate_box", .bounds_min = {-0.5f, 0, -0.5f},
					      .bounds_max = {0.5f, 1, 0.5f}};

	plan->material_count = 1;
	plan->materials = arena_alloc(&plan->arena, sizeof(*plan->materials));
	plan->materials[0] = (struct plan_material){.name = "grey"};

	plan->object_count = 1;
	plan->objects = arena_alloc(&plan->arena, sizeof(*plan->objects));
	plan->objects[0] = (struct plan_object){.name = "crate", .asset = 0, .class_id = 1,
						.probability = 1.0f};
	return plan;
}

static void fill_frame(struct frame *f, int64_t index)
{
	f->seed = 7;
	f->index = index;
	f->camera = (struct frame_camera){
		.position = {1, 2, 3}, .look_at = {0, 0.5f, 0}, .up = {0, 1, 0},
		.right = {1, 0, 0}, .true_up = {0, 1, 0}, .back = {0, 0, 1},
		.fov_y_deg = 60, .fx = 5.196152f, .fy = 5.196152f, .cx = 4, .cy = 3,
		.width = 8, .height = 6,
	};
	f->sphere_light_count = 1;
	f->sphere_lights[0] = (struct frame_sphere_light){
		.position = {0, 3, 0}, .radius = 0.1f, .power = 50.0f + (float)index,
		.temperature = 3000, .rgb = {1, 0.8f, 0.6f}, .radiance = {10, 8, 6},
	};
	f->has_dome = true;
	f->dome_radiance = (vec3){0.2f, 0.2f, 0.25f};
	f->dome_scale = 0.2f;
	f->instance_count = 1;
	f->instances[0] = (struct frame_instance){
		.asset = 0, .material = 0, .class_id = 1, .name = "crate",
		.to_world = xform_identity(), .albedo = {0.5f, 0.5f, 0.5f}, .roughness = 0.25f,
	};
	f->instances[0].to_world.m[0][3] = 0.5f;
	f->dropped_placements = (int)(index % 2);
}

void fixture_fill(struct slot *slot, int64_t index)
{
	fill_frame(&slot->frame, index);
	bool visible = index % 3 != 2;
	for (int y = 0; y < slot->height; y++) {
		for (int x = 0; x < slot->width; x++) {
			size_t p = (size_t)y * (size_t)slot->width + (size_t)x;
			for (int c = 0; c < 3; c++)
				slot->rgb[p * 3 + (size_t)c] = (uint8_t)(index * 37 + (int64_t)p * 3 + c);
			bool crate = visible && x >= 2 && x <= 4 && y >= 1 && y <= 3;
			slot->instance[p] = crate ? 1 : 0;
			slot->semantic[p] = crate ? 1 : y == 0 ? 255 : 0;
			slot->depth[p] = y == 0 ? INFINITY : (float)index + 0.25f * (float)p;
		}
	}
	slot_count_instances(slot);
}

bool fixture_run_with(const struct plan *plan, const struct write_options *opts, int64_t submit,
		      int slots, struct write_summary *summary)
{
	memset(summary, 0, sizeof(*summary));
	struct ring *ring = ring_create(slots, plan);
	if (!ring) {
		snprintf(summary->error, sizeof(summary->error), "ring_create failed");
		return false;
	}
	struct writer *writer = write_start(plan, opts, ring, summary->error, sizeof(summary->error));
	if (!writer) {
		ring_destroy(ring);
		return false;
	}
	int64_t end = opts->first_index + submit;
	for (int64_t i = write_resume_index(writer); i < end && !write_failed(writer); i++) {
		struct slot *slot = ring_acquire(ring);
		fixture_fill(slot, i);
		ring_submit(ring, slot);
	}
	ring_close(ring);
	bool ok = write_finish(writer, summary);
	ring_destroy(ring);
	return ok;
}

bool fixture_run(const struct plan *plan, const char *folder, int64_t first, int64_t count,
		 int slots, int writers, struct write_summary *summary)
{
	struct write_options opts = {.folder = folder, .first_index = first, .frame_count = count,
				     .writer_count = writers, .mode = WRITE_FORCE};
	return fixture_run_with(plan, &opts, count, slots, summary);
}

char *fixture_temp_folder(void)
{
	const char *base = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	size_t n = strlen(base) + 32;
	char *path = malloc(n);
	if (!path)
		return NULL;
	snprintf(path, n, "%s/sdgc-write-XXXXXX", base);
	if (!mkdtemp(path)) {
		free(path);
		return NULL;
	}
	return path;
}

static int remove_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
	(void)st;
	(void)flag;
	(void)ftw;
	remove(path);
	return 0;
}

void fixture_remove_tree(const char *path)
{
	nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

char *fixture_read_file(const char *path, size_t *size)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	char *data = NULL;
	size_t used = 0, cap = 0;
	for (;;) {
		if (used + 4096 + 1 > cap) {
			cap = (used + 4096 + 1) * 2;
			char *grown = realloc(data, cap);
			if (!grown) {
				free(data);
				fclose(f);
				return NULL;
			}
			data = grown;
		}
		size_t n = fread(data + used, 1, 4096, f);
		used += n;
		if (n < 4096)
			break;
	}
	fclose(f);
	data[used] = '\0';
	if (size)
		*size = used;
	return data;
}

static int temporaries;

static int count_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
	(void)st;
	(void)flag;
	size_t n = strlen(path + ftw->base);
	if (n >= 4 && strcmp(path + ftw->base + n - 4, ".tmp") == 0)
		temporaries++;
	return 0;
}

int fixture_count_temporaries(const char *path)
{
	temporaries = 0;
	nftw(path, count_entry, 16, FTW_PHYS);
	return temporaries;
}

bool fixture_exists(const char *path)
{
	return access(path, F_OK) == 0;
}
