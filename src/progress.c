/* progress.c: the run's progress line, its summary and the commands it
 * prints (see progress.h). Every line is built whole and written with one
 * call, so it never interleaves with the writers' error messages. */
#include "progress.h"

#include <inttypes.h>
#include <signal.h> /* sigabbrev_np, with _GNU_SOURCE (meson.build) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "identity.h"

/* A terminal line is redrawn at most this often: more is flicker, and at
 * thousands of small frames a second it would be most of the output. */
static const double terminal_redraw_s = 0.1;

void progress_init(struct progress *p, const struct run_options *opt, int64_t total,
		   int64_t done_before, double now)
{
	*p = (struct progress){
		.mode = opt->progress,
		.every_s = opt->progress_seconds,
		.every_frames = opt->progress_frames,
		.total = total,
		.done_before = done_before,
		.start = now,
		.last_s = now,
		.last_done = done_before,
	};
}

/* "0:42", "12:05" or "3:07:09". */
static void format_duration(char *out, size_t size, double seconds)
{
	long s = seconds > 0 && seconds < 1e9 ? (long)(seconds + 0.5) : 0;
	if (s >= 3600)
		snprintf(out, size, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
	else
		snprintf(out, size, "%ld:%02ld", s / 60, s % 60);
}

/* The line's text, without the terminal's \r or the log's newline. The
 * rate and the time left count only what this run rendered, so a resumed
 * run's kept frames do not make it look faster than it is. */
static void format_line(const struct progress *p, int64_t done, double now, char *out, size_t size)
{
	double elapsed = now - p->start;
	int64_t rendered = done - p->done_before;
	double rate = elapsed > 0 ? (double)rendered / elapsed : 0;
	char spent[32], left[32] = "?";
	format_duration(spent, sizeof spent, elapsed);
	if (rate > 0)
		format_duration(left, sizeof left, (double)(p->total - done) / rate);
	snprintf(out, size, "sdgc: %" PRId64 "/%" PRId64 " %s (%d%%), %.2f frames/s, %s elapsed, %s left",
		 done, p->total, cli_plural(p->total, "frame", "frames"),
		 p->total > 0 ? (int)(100 * done / p->total) : 100, rate, spent, left);
}

/* Is a log line due: the interval in frames or in seconds passed? */
static bool log_line_due(const struct progress *p, int64_t done, double now)
{
	return (p->every_frames > 0 && done - p->last_done >= p->every_frames) ||
	       (p->every_s > 0 && now - p->last_s >= p->every_s);
}

void progress_update(struct progress *p, int64_t done, double now)
{
	char line[256];
	if (p->mode == RUN_PROGRESS_TERMINAL) {
		if (now - p->last_s < terminal_redraw_s && done < p->total)
			return;
		format_line(p, done, now, line, sizeof line);
		fprintf(stderr, "\r%s\033[K", line); /* \033[K: clear what a longer line left */
		p->drawn = true;
	} else if (p->mode == RUN_PROGRESS_LOG) {
		if (!log_line_due(p, done, now))
			return;
		format_line(p, done, now, line, sizeof line);
		fprintf(stderr, "%s\n", line);
	} else {
		return;
	}
	fflush(stderr);
	p->last_s = now;
	p->last_done = done;
}

void progress_finish(struct progress *p)
{
	if (p->drawn)
		fputc('\n', stderr);
	p->drawn = false;
}

/* ---- Commands -------------------------------------------------------- */

/* Append `text` as one shell word. */
static void put_word(FILE *out, const char *text)
{
	char *word = identity_shell_word(text);
	fprintf(out, " %s", word ? word : text);
	free(word);
}

/* What every printed command begins with, so that it makes the same
 * frames: the program as invoked, the scene, the seed, every --set and
 * every --limit (without which the scene may not compile). */
static void put_command_head(FILE *out, const struct run_options *opt)
{
	char *program = identity_shell_word(opt->program ? opt->program : "sdgc");
	fputs(program ? program : "sdgc", out);
	free(program);
	put_word(out, opt->scene_path);
	fprintf(out, " --seed %" PRIu64, opt->seed);
	for (int i = 0; i < opt->set_count; i++) {
		fputs(" --set", out);
		put_word(out, opt->sets[i]);
	}
	for (int i = 0; i < opt->limit_count; i++) {
		fputs(" --limit", out);
		put_word(out, opt->limits[i]);
	}
	if (opt->max_memory > 0)
		fprintf(out, " --max-memory %" PRId64, opt->max_memory);
}

/* The same run again with --resume: the same frames, range and folder,
 * so the writer keeps what is there and renders the rest. */
static void put_resume_tail(FILE *out, const struct run_options *opt)
{
	fprintf(out, " -n %" PRId64, opt->frames);
	if (opt->first_given)
		fprintf(out, " --first %" PRId64, opt->first_frame);
	if (opt->shard.count > 1)
		fprintf(out, " --shard %" PRId64 "/%" PRId64, opt->shard.index, opt->shard.count);
	if (opt->output) {
		fputs(" -o", out);
		put_word(out, opt->output);
	}
	if (opt->frames_per_tar > 0) /* tar files of another size would be other files */
		fprintf(out, " --frames-per-tar %" PRId64, opt->frames_per_tar);
	fputs(" --resume", out);
}

/* Print `prefix`, then a command: the head, then `tail` (when given) or
 * the frames first .. first+count-1 as a piece. One write, whole. */
static void print_command(const char *prefix, const struct run_options *opt, bool resume,
			  int64_t first, int64_t count, const char *output)
{
	char *text = NULL;
	size_t size = 0;
	FILE *out = open_memstream(&text, &size);
	if (!out)
		return;
	fputs(prefix, out);
	put_command_head(out, opt);
	if (resume) {
		put_resume_tail(out, opt);
	} else {
		fprintf(out, " --first %" PRId64 " -n %" PRId64, first, count);
		if (output) {
			fputs(" -o", out);
			put_word(out, output);
		}
	}
	fputc('\n', out);
	if (fclose(out) == 0)
		fputs(text, stderr);
	free(text);
}

void progress_frame_command(const struct run_options *opt, int64_t index)
{
	print_command("sdgc: to render just this frame: ", opt, false, index, 1, NULL);
}

/* ---- The summary ----------------------------------------------------- */

/* How the run ended, in words: "complete", "interrupted by SIGINT", ... */
static void describe_ending(int status, char *out, size_t size)
{
	int signo = status - CLI_SIGNAL;
	if (status == RUN_OK)
		snprintf(out, size, "complete");
	else if (status == RUN_BROKEN_PIPE)
		snprintf(out, size, "stopped: standard output was closed");
	else if (status > CLI_SIGNAL && signo < NSIG && sigabbrev_np(signo))
		snprintf(out, size, "interrupted by SIG%s", sigabbrev_np(signo));
	else if (status == RUN_IO_ERROR)
		snprintf(out, size, "stopped: an output could not be written");
	else
		snprintf(out, size, "stopped by an error");
}

/* The figures line. The renderer's wait for free slots is the time the
 * writers (encoding, disk) held the run back; the writers' wait is the
 * time they had nothing to do. Either tells which side to give more
 * cores: --writers or -j. */
static void print_figures(const struct run_ending *end, const struct write_summary *ws,
			  const struct ring_stats *rs)
{
	char how[96];
	describe_ending(end->status, how, sizeof how);
	double seconds = end->seconds;
	double share = seconds > 0 ? 100.0 * rs->producer_wait_s / seconds : 0.0;
	const char *folder = strcmp(end->folder, "-") == 0 ? "the tar stream" : end->folder;
	fprintf(stderr, "sdgc: %s, %" PRId64 " of %" PRId64 " %s in %s: %" PRId64 " written in %.2f s, "
		"%.2f frames/s (renderer waited %.2f s for the writers, %.0f%% of the run; "
		"writers encoded %.2f s, waited %.2f s)\n",
		how, end->done, end->total, cli_plural(end->total, "frame", "frames"), folder,
		ws->frames_written, seconds, seconds > 0 ? (double)ws->frames_written / seconds : 0.0,
		rs->producer_wait_s, share, ws->encode_s + ws->write_s, rs->consumer_wait_s);
}

void progress_summary(const struct run_options *opt, const struct run_ending *end,
		      const struct write_summary *ws, const struct ring_stats *rs)
{
	print_figures(end, ws, rs);
	if (end->status == RUN_OK || end->done >= end->total)
		return;
	/* A stream cannot be continued: what it holds went to its reader.
	 * The rest is a piece of its own, --first K -n R. */
	if (strcmp(end->folder, "-") == 0)
		print_command("sdgc: to render the rest: ", opt, false, end->first + end->done,
			      end->total - end->done, "-");
	else
		print_command("sdgc: to resume: ", opt, true, 0, 0, NULL);
}
