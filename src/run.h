/* run.h: one run of the pipeline, from scene file to finished dataset.
 *
 * run() is the whole pipeline (docs/design.md, "The pipeline") in one
 * function: compile the scene, build the assets, then for each frame
 * sample -> render -> hand to the writers, and finally wait for the
 * writers and print the summary. The command line (main.c) only fills a
 * struct run_options. */
#ifndef SDGC_RUN_H
#define SDGC_RUN_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>

#include "cli.h"
#include "render_timing.h"
#include "shard.h"

/* Exit statuses: the suite's (cli.h), named by what each means for a run,
 * as sdgc(1) documents them. */
enum run_status {
	RUN_OK = CLI_OK,
	RUN_FAILED = CLI_FAILED,         /* an internal failure (out of memory, Embree) */
	RUN_USAGE = CLI_USAGE,           /* bad command line                           */
	RUN_BAD_SCENE = CLI_DATAERR,     /* the scene does not compile                 */
	RUN_EXISTS = CLI_CANTCREAT,      /* the folder holds another dataset           */
	RUN_IO_ERROR = CLI_IOERR,        /* an output could not be written             */
	RUN_INTERRUPTED = CLI_SIGNAL + SIGINT, /* a signal s gives 128 + s             */
	RUN_BROKEN_PIPE = CLI_SIGNAL + SIGPIPE, /* standard output went away           */
};

/* How a run shows its progress on standard error (progress.h). */
enum run_progress {
	RUN_PROGRESS_NONE,     /* nothing but errors and the summary           */
	RUN_PROGRESS_TERMINAL, /* one line, redrawn in place                   */
	RUN_PROGRESS_LOG,      /* a whole line every so many seconds or frames */
};

/* Where a run's time and memory went, for the benchmark (tools/bench.c).
 * run() fills it when run_options.stats is set; times are wall-clock
 * seconds from CLOCK_MONOTONIC, summed over the frames. The renderer's
 * stages are the frame loop's, one after another; the writers' run beside
 * it on their own threads, summed over those threads, so the two sides do
 * not add up to the wall time. */
struct run_stats {
	int64_t frames;          /* frames rendered, each from every camera (and
	                            written, unless trace-only)                    */
	int width, height, subframes; /* of the plan, after --set */
	int writers;             /* writer threads started (0 when trace-only)     */
	double wall_s;           /* run() called -> the writers drained            */
	double startup_s;        /* run() called (the scene file read) -> the first frame begins */
	double first_frame_s;    /* run() called -> the first frame rendered       */
	double compile_s;        /* of which: scene file -> plan                   */
	double assets_s;         /* of which: the assets' Embree scenes built      */
	double loop_s;           /* the first frame begins -> the writers drained  */
	double sample_s;         /* sample_frame, and sample_view for each camera  */
	double visibility_s;     /* the visibility rules: draws and their estimates */
	int64_t visibility_draws; /* draws made for the rules, the kept ones too   */
	struct render_timing render; /* render_last_timing of every view, summed   */
	double slot_wait_s;      /* the renderer waiting for a free slot           */
	double encode_s, write_s; /* the writers: encoding, and files or the tar   */
	double writer_wait_s;    /* the writers waiting for a rendered slot        */
	int64_t peak_rss_bytes;  /* the process's high-water mark (getrusage): of
	                            the whole process so far, not of this run alone */
};

struct run_options {
	const char *scene_path;
	const char *output;   /* NULL: the scene's output.folder            */
	int64_t frames_per_tar; /* frames in each tar file; 0: not given    */
	int64_t first_frame;  /* index of the first frame                   */
	bool first_given;     /* --first: this run is a piece of a dataset  */
	int64_t frames;       /* how many, in the whole dataset             */
	struct shard shard;   /* which part of them this process renders    */
	uint64_t seed;
	int threads;          /* render threads; 0 = one per core           */
	int writers;          /* writer threads; 0 = chosen from the cores  */
	bool reference;       /* colour by the reference integrator (the same bytes) */
	int64_t max_memory;   /* bytes a run may need; 0 = 3/4 of the machine */
	enum run_progress progress; /* on stderr; NONE for the benchmark     */
	double progress_seconds;    /* RUN_PROGRESS_LOG: a line this often,  */
	int64_t progress_frames;    /* or every this many frames (0: never)  */
	bool resume;          /* continue the dataset in the folder          */
	bool force;           /* write over the dataset in the folder        */
	bool echo_lines;      /* print each manifest line on stdout too      */
	bool check;           /* --check: print the scene's summary, render nothing */
	bool print_plan;      /* --plan: print each sampled frame as JSON, render nothing */
	const char *const *sets; /* --set PATH=VALUE overrides, in order  */
	int set_count;
	const char *const *limits; /* --limit NAME=N as given, in order, for
	                              the commands the run prints             */
	int limit_count;
	const char *program;  /* as invoked (argv[0]), to begin the commands
	                         the run prints; NULL: "sdgc"                */
	/* Render every frame with render_scene_measure_trace_only on, and
	 * write nothing: no writers, no output folder (the benchmark's
	 * --trace-only). */
	bool trace_only;
	struct run_stats *stats; /* NULL, or filled by run() (see above)    */
};

/* Run the pipeline; returns an exit status. `stop` is polled between
 * frames: when it becomes a signal number, the run stops taking frames,
 * lets the writers finish and rename the frames already rendered, closes
 * the manifest and returns 128 + that number (130 for SIGINT, 143 for
 * SIGTERM). Standard output closing under it (EPIPE) ends it the same way,
 * with RUN_BROKEN_PIPE. */
int run(const struct run_options *options, volatile sig_atomic_t *stop);

#endif
