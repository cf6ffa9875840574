/* k8s_command.c: reads back examples/kubernetes/office-indexed-job.yaml as a
 * Kubernetes indexed Job and prints its container's command, one argument
 * per line, for test_slurm.sh to run under Slurm -- so the Slurm test runs
 * the very command line the Kubernetes example gives. With --image it
 * prints the container's image instead, the name test_container.sh
 * builds and runs that command in.
 *
 * It checks what the Job API needs of an indexed Job that sdgc shards:
 * apiVersion batch/v1, kind Job, completionMode Indexed, completions a
 * positive integer equal to the command's --shards, parallelism, a pod
 * template with restartPolicy Never or OnFailure and one container with a
 * name, an image and a command. The YAML is read with the scene compiler's
 * own parser (dsl_parse). */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "diag.h"
#include "node.h"

static const struct node *get(const struct node *map, const char *key)
{
	if (!map || map->kind != NODE_MAP)
		return NULL;
	node_each(child, map)
		if (strcmp(child->key->text, key) == 0)
			return child;
	return NULL;
}

static const char *text(const struct node *n)
{
	return n && n->kind == NODE_SCALAR ? n->text : NULL;
}

static bool is(const struct node *n, const char *value)
{
	const char *t = text(n);
	return t && strcmp(t, value) == 0;
}

static int invalid(const char *file, const char *what)
{
	fprintf(stderr, "k8s_command: %s: not a valid indexed Job: %s\n", file, what);
	return 1;
}

static char *read_all(const char *path, size_t *length)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	static char buf[1 << 16];
	*length = fread(buf, 1, sizeof buf - 1, f);
	fclose(f);
	buf[*length] = '\0';
	return buf;
}

int main(int argc, char **argv)
{
	bool want_image = argc == 3 && strcmp(argv[2], "--image") == 0;
	if (argc != 2 && !want_image) {
		fprintf(stderr, "usage: k8s_command JOB.yaml [--image]\n");
		return 2;
	}
	size_t length;
	const char *yaml = read_all(argv[1], &length);
	if (!yaml) {
		perror(argv[1]);
		return 1;
	}
	struct arena arena;
	arena_init(&arena);
	struct diag diag;
	diag_init_stderr(&diag);
	bool empty;
	const struct node *job = dsl_parse(&arena, &diag, argv[1], yaml, length, &empty);
	if (!job)
		return invalid(argv[1], "YAML syntax");
	const struct node *spec = get(job, "spec");
	const struct node *pod = get(get(get(spec, "template"), "spec"), "containers");
	const struct node *restart = get(get(get(spec, "template"), "spec"), "restartPolicy");
	if (!is(get(job, "apiVersion"), "batch/v1") || !is(get(job, "kind"), "Job"))
		return invalid(argv[1], "apiVersion batch/v1 and kind Job");
	if (!text(get(get(job, "metadata"), "name")))
		return invalid(argv[1], "metadata.name");
	if (!is(get(spec, "completionMode"), "Indexed"))
		return invalid(argv[1], "spec.completionMode Indexed");
	const char *completions = text(get(spec, "completions"));
	if (!completions || atoi(completions) < 1 || !text(get(spec, "parallelism")))
		return invalid(argv[1], "spec.completions and spec.parallelism");
	if (!is(restart, "Never") && !is(restart, "OnFailure"))
		return invalid(argv[1], "restartPolicy Never or OnFailure (a Job's pods)");
	if (!pod || pod->kind != NODE_SEQ || pod->count != 1)
		return invalid(argv[1], "one container");
	const struct node *container = pod->first;
	const struct node *command = get(container, "command");
	if (!text(get(container, "name")) || !text(get(container, "image")) || !command ||
	    command->kind != NODE_SEQ)
		return invalid(argv[1], "the container's name, image and command");
	const char *shards = NULL;
	node_each(arg, command) {
		if (!text(arg))
			return invalid(argv[1], "command arguments must be strings");
		if (arg->next && strcmp(arg->text, "--shards") == 0)
			shards = text(arg->next);
		if (!want_image)
			puts(arg->text);
	}
	if (!shards || strcmp(shards, completions) != 0)
		return invalid(argv[1], "the command's --shards must equal spec.completions");
	if (want_image)
		puts(text(get(container, "image")));
	arena_finish(&arena);
	return 0;
}
