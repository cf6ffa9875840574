/* tool_run.h: what the companion tools' tests share -- running a real
 * program with its output captured in files, and reading files back.
 *
 * Programs are found through the environment tests/tools/meson.build sets:
 * $SDGC (the generator) and $SDGC_TOOLS (the folder of sdgc-eval, ...).
 * Header-only on purpose: each test is one program plus this. Every tool
 * that reads images starts OpenImageIO, about a quarter of a second of
 * start-up, so checks that need many runs start them all at once
 * (start_program, then finish_program for each). */
#ifndef SDGC_TEST_TOOL_RUN_H
#define SDGC_TEST_TOOL_RUN_H

#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "../test_files.h"

/* A run's exit status and its standard output and error, whole. */
struct run_result {
	int status;
	char *out, *err;
};


static void spit(const char *path, const char *text, size_t length)
{
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(text, 1, length, f) != length) {
		fprintf(stderr, "cannot write %s\n", path);
		abort();
	}
	fclose(f);
}

/* The path of a program: "sdgc" from $SDGC, "sdgc-eval" etc. from $SDGC_TOOLS. */
static void program_path(const char *program, char *out, size_t size)
{
	if (strcmp(program, "sdgc") == 0) {
		const char *sdgc = getenv("SDGC");
		snprintf(out, size, "%s", sdgc ? sdgc : "sdgc");
		return;
	}
	const char *dir = getenv("SDGC_TOOLS");
	snprintf(out, size, "%s/%s", dir ? dir : ".", program);
}

/* A started program: its pid and where its streams go. */
struct started {
	pid_t pid;
	char out_path[1024], err_path[1024];
};

/* Start `program` with the arguments in `args` (NULL-terminated), its
 * streams captured in files named after `tag` under `scratch`. */
static struct started start_program(const char *scratch, const char *tag, const char *program,
				    const char *const *args)
{
	struct started s;
	char path[1024];
	char *argv[64];
	int argc = 0;
	program_path(program, path, sizeof path);
	argv[argc++] = path;
	for (; argc < 63 && args[argc - 1]; argc++)
		argv[argc] = (char *)args[argc - 1];
	argv[argc] = NULL;
	snprintf(s.out_path, sizeof s.out_path, "%s/%s.stdout", scratch, tag);
	snprintf(s.err_path, sizeof s.err_path, "%s/%s.stderr", scratch, tag);
	fflush(NULL);
	s.pid = fork();
	if (s.pid == 0) {
		int out = open(s.out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		int err = open(s.err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		dup2(out, STDOUT_FILENO);
		dup2(err, STDERR_FILENO);
		execv(path, argv);
		_exit(127);
	}
	return s;
}

static struct run_result finish_program(const struct started *s)
{
	int status = 0;
	waitpid(s->pid, &status, 0);
	struct run_result r = {
		.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status),
		.out = test_read_file(s->out_path, NULL),
		.err = test_read_file(s->err_path, NULL),
	};
	return r;
}

/* Run `program` with NULL-terminated arguments and wait for it; `scratch`
 * is a folder for the captured streams. The caller frees out and err. */
static struct run_result run_program(const char *scratch, const char *program, ...)
{
	const char *args[64];
	int n = 0;
	va_list list;
	va_start(list, program);
	for (const char *a; n < 63 && (a = va_arg(list, const char *));)
		args[n++] = a;
	va_end(list);
	args[n] = NULL;
	struct started s = start_program(scratch, "run", program, args);
	return finish_program(&s);
}

static void run_result_finish(struct run_result *r)
{
	free(r->out);
	free(r->err);
}

/* A fresh folder under /tmp; "rm -rf" of it at the end. */
static void make_scratch(char *out, size_t size, const char *name)
{
	snprintf(out, size, "/tmp/sdgc-%s-XXXXXX", name);
	if (!mkdtemp(out)) {
		perror("mkdtemp");
		abort();
	}
}

static void remove_tree(const char *dir)
{
	char command[1200];
	snprintf(command, sizeof command, "rm -rf '%s'", dir);
	if (system(command) != 0)
		fprintf(stderr, "could not remove %s\n", dir);
}

#endif
