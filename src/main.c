/* main.c: the command line -> struct run_options -> run(). Nothing else.
 *
 * Conventions (jq's, and every program of the suite's: cli.h): --help
 * prints to stdout and exits 0; a usage error prints to stderr and exits
 * 2. Standard output carries data only: the manifest lines with
 * --manifest-stdout, the tar stream with -o -, what --check and --plan
 * print; progress and the summary go to standard error. Only this file
 * calls exit. */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plan_limits.h"
#include "run.h"
#include "shard.h"

static const char usage_text[] =
	"usage: sdgc [options] SCENE\n"
	"\n"
	"Render frames of the scene file SCENE with exact annotations.\n"
	"\n"
	"  -n, --frames N     number of frames to render (default 1)\n"
	"      --first K      index of the first frame (default 0)\n"
	"      --shard I/N    render only shard I of N of the frames (or 'auto':\n"
	"                     from a Slurm job array or a Kubernetes indexed Job)\n"
	"      --shards N     the shard count, with --shard auto on Kubernetes\n"
	"  -o, --output DIR   output folder (default: the scene's output.folder);\n"
	"                     '-' streams the dataset to stdout as one tar of\n"
	"                     WebDataset samples; 'DIR/%06d.tar' writes tar files\n"
	"      --frames-per-tar N  frames in each tar file (default 100)\n"
	"      --seed S       seed of the run (default 0)\n"
	"  -j, --threads N    render threads (default: one per core)\n"
	"      --writers N    writer threads (default: one per four cores)\n"
	"      --manifest-stdout  also print each manifest line on stdout as its\n"
	"                     frame is finished, for | jq (default: stdout quiet)\n"
	"      --progress-every N|Ns  with stderr not a terminal, a progress line\n"
	"                     every N frames or N seconds (default 60s; 0: none)\n"
	"      --reference    colour by the reference path tracer: the same bytes,\n"
	"                     several times slower (to check a surprising picture)\n"
	"      --max-memory SIZE  refuse a run whose estimate (see --check) is larger;\n"
	"                     SIZE in bytes, or with K, M or G (default: 3/4 of RAM)\n"
	"      --limit NAME=N raise (or lower) one of the limits below\n"
	"      --resume       continue the dataset already in the output folder\n"
	"      --force        write over the dataset already in the output folder\n"
	"      --set PATH=VALUE  override a value of the scene (YAML), repeatable\n"
	"      --check        check the scene, print its summary, render nothing\n"
	"      --plan         print each sampled frame as a JSON line, render nothing\n"
	"      --version      print the version and exit\n"
	"  -h, --help         print this help and exit\n"
	"\n"
	"See sdgc(1) and sdgc-scene(5).\n";

static volatile sig_atomic_t interrupted;

/* The first SIGINT or SIGTERM asks the run to stop cleanly (run.h); the
 * handler then resets itself, so a second one kills at once. */
static void on_signal(int signo)
{
	interrupted = signo;
}

static void handle_signals(void)
{
	struct sigaction sa = {.sa_handler = on_signal, .sa_flags = SA_RESETHAND};
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	/* A closed pipe (`| head`) and a file-size limit (`ulimit -f`) become
	 * errors of the write that met them, EPIPE and EFBIG, instead of
	 * killing the process in the middle of a frame. */
	signal(SIGPIPE, SIG_IGN);
	signal(SIGXFSZ, SIG_IGN);
}

/* Installed from the executable's preinit_array, which the dynamic loader
 * runs before the shared libraries' initialisers: those (OpenImageIO's
 * format plugins, OpenVDB, GDAL) take most of the half second before
 * main, and a SIGINT then must still end the run with 130, not kill it.
 * Nothing is written before the run starts, so the flag is enough. */
static void install_handlers_first(int argc, char **argv, char **envp)
{
	(void)argc, (void)argv, (void)envp;
	handle_signals();
}
__attribute__((section(".preinit_array"), used))
static void (*const preinit_handlers)(int, char **, char **) = install_handlers_first;

/* Parse a whole decimal integer in [min, max]. */
static bool parse_int(const char *text, int64_t min, int64_t max, int64_t *out)
{
	char *end;
	errno = 0;
	long long v = strtoll(text, &end, 10);
	if (errno || end == text || *end || v < min || v > max)
		return false;
	*out = v;
	return true;
}

/* --progress-every: N frames, or Ns seconds; 0 turns the lines off. */
static bool parse_interval(const char *text, struct run_options *opt)
{
	char *end;
	errno = 0;
	long long v = strtoll(text, &end, 10);
	bool seconds = *end == 's';
	if (errno || end == text || (seconds ? end[1] : *end) || v < 0 || v > INT32_MAX)
		return false;
	opt->progress_seconds = seconds ? (double)v : 0;
	opt->progress_frames = seconds ? 0 : v;
	return true;
}

/* A size in bytes, with an optional K, M or G (powers of 1024). */
static bool parse_size(const char *text, int64_t *out)
{
	char *end;
	errno = 0;
	long long v = strtoll(text, &end, 10);
	int shift = *end == 'K' ? 10 : *end == 'M' ? 20 : *end == 'G' ? 30 : 0;
	if (shift)
		end++;
	if (errno || end == text || *end || v < 1 || v > (INT64_MAX >> shift))
		return false;
	*out = (int64_t)v << shift;
	return true;
}

/* A line redrawn in place only where nothing else may write: on a
 * terminal, and not beside manifest lines, which go to that terminal or
 * to a reader (jq) that may print there. Elsewhere, whole lines. */
static enum run_progress progress_mode(const struct run_options *opt)
{
	if (isatty(STDERR_FILENO) && !opt->echo_lines)
		return RUN_PROGRESS_TERMINAL;
	return opt->progress_seconds > 0 || opt->progress_frames > 0 ? RUN_PROGRESS_LOG
								      : RUN_PROGRESS_NONE;
}

int main(int argc, char **argv)
{
	enum { OPT_SEED = 256, OPT_WRITERS, OPT_FIRST, OPT_SHARD, OPT_SHARDS, OPT_RESUME,
	       OPT_FORCE, OPT_SET, OPT_CHECK, OPT_PLAN, OPT_MAX_MEMORY, OPT_LIMIT, OPT_REFERENCE,
	       OPT_MANIFEST_STDOUT, OPT_PROGRESS_EVERY, OPT_FRAMES_PER_TAR };
	static const struct option long_options[] = {
		{"frames", required_argument, NULL, 'n'},
		{"first", required_argument, NULL, OPT_FIRST},
		{"shard", required_argument, NULL, OPT_SHARD},
		{"shards", required_argument, NULL, OPT_SHARDS},
		{"output", required_argument, NULL, 'o'},
		{"frames-per-tar", required_argument, NULL, OPT_FRAMES_PER_TAR},
		{"seed", required_argument, NULL, OPT_SEED},
		{"threads", required_argument, NULL, 'j'},
		{"writers", required_argument, NULL, OPT_WRITERS},
		{"manifest-stdout", no_argument, NULL, OPT_MANIFEST_STDOUT},
		{"progress-every", required_argument, NULL, OPT_PROGRESS_EVERY},
		{"reference", no_argument, NULL, OPT_REFERENCE},
		{"max-memory", required_argument, NULL, OPT_MAX_MEMORY},
		{"limit", required_argument, NULL, OPT_LIMIT},
		{"resume", no_argument, NULL, OPT_RESUME},
		{"force", no_argument, NULL, OPT_FORCE},
		{"set", required_argument, NULL, OPT_SET},
		{"check", no_argument, NULL, OPT_CHECK},
		{"plan", no_argument, NULL, OPT_PLAN},
		CLI_VERSION_OPTION,
		{"help", no_argument, NULL, 'h'},
		{0},
	};
	/* A log gets a line a minute: a Slurm job of 500 frames logs a few
	 * dozen lines, not a manifest line a frame. */
	struct run_options opt = {.frames = 1, .progress_seconds = 60, .program = argv[0]};
	const char *sets[argc], *limits[argc]; /* at most one per argument */
	opt.sets = sets;
	opt.limits = limits;
	int c;
	int64_t value, shards = 0;
	char limit_err[256];
	const char *shard_spec = NULL;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":n:o:j:h", long_options, NULL)) != -1) {
		switch (c) {
		case 'n':
			if (!parse_int(optarg, 1, INT64_MAX / 2, &value))
				return cli_usage_error("sdgc", "-n expects a positive number of frames, not '%s'", optarg);
			opt.frames = value;
			break;
		case OPT_FIRST:
			if (!parse_int(optarg, 0, INT64_MAX / 2, &value))
				return cli_usage_error("sdgc", "--first expects a frame index >= 0, not '%s'", optarg);
			opt.first_frame = value;
			opt.first_given = true;
			break;
		case OPT_SHARD: shard_spec = optarg; break;
		case OPT_SHARDS:
			if (!parse_int(optarg, 1, INT32_MAX, &shards))
				return cli_usage_error("sdgc", "--shards expects a positive count, not '%s'", optarg);
			break;
		case 'o':
			if (!optarg[0]) /* the scene's folder would not be what was meant */
				return cli_usage_error("sdgc", "-o expects a folder, or '-' for a tar stream: the name is empty");
			opt.output = optarg;
			break;
		case OPT_FRAMES_PER_TAR:
			if (!parse_int(optarg, 1, INT32_MAX, &value))
				return cli_usage_error("sdgc", "--frames-per-tar expects a positive count, not '%s'", optarg);
			opt.frames_per_tar = value;
			break;
		case OPT_SEED:
			if (!parse_int(optarg, 0, INT64_MAX, &value))
				return cli_usage_error("sdgc", "--seed expects a number >= 0, not '%s'", optarg);
			opt.seed = (uint64_t)value;
			break;
		case 'j':
			if (!parse_int(optarg, 0, 1024, &value))
				return cli_usage_error("sdgc", "-j expects a thread count in 0..1024, not '%s'", optarg);
			opt.threads = (int)value;
			break;
		case OPT_LIMIT:
			if (!plan_limits_set(optarg, limit_err, sizeof limit_err))
				return cli_usage_error("sdgc", "%s", limit_err);
			limits[opt.limit_count++] = optarg;
			break;
		case OPT_MAX_MEMORY:
			if (!parse_size(optarg, &opt.max_memory))
				return cli_usage_error("sdgc", "--max-memory expects a size such as 2G or 512M, not '%s'", optarg);
			break;
		case OPT_WRITERS:
			if (!parse_int(optarg, 1, 64, &value))
				return cli_usage_error("sdgc", "--writers expects a count in 1..64, not '%s'", optarg);
			opt.writers = (int)value;
			break;
		case OPT_MANIFEST_STDOUT: opt.echo_lines = true; break;
		case OPT_PROGRESS_EVERY:
			if (!parse_interval(optarg, &opt))
				return cli_usage_error("sdgc", "--progress-every expects N frames or Ns seconds, "
						       "such as 100 or 30s, not '%s'", optarg);
			break;
		case OPT_RESUME: opt.resume = true; break;
		case OPT_FORCE: opt.force = true; break;
		case OPT_REFERENCE: opt.reference = true; break;
		case OPT_SET:
			if (!strchr(optarg, '=') || optarg[0] == '=')
				return cli_usage_error("sdgc", "--set expects PATH=VALUE, not '%s'", optarg);
			sets[opt.set_count++] = optarg;
			break;
		case OPT_CHECK: opt.check = true; break;
		case OPT_PLAN: opt.print_plan = true; break;
		case CLI_OPT_VERSION: return cli_print_version("sdgc");
		case 'h':
			fputs(usage_text, stdout);
			printf("\nLimits (--limit NAME=N; each bounds what a scene, mesh or image may ask):\n");
			plan_limits_print(stdout);
			return fflush(stdout) == 0 ? RUN_OK : RUN_IO_ERROR;
		case ':': return cli_usage_error("sdgc", "option '%s' needs a value", argv[optind - 1]);
		default: return cli_usage_error("sdgc", "unknown option '%s'", argv[optind - 1]);
		}
	}
	if (optind != argc - 1)
		return cli_usage_error("sdgc", "%s",
				       optind >= argc ? "expected one SCENE file" : "expected exactly one SCENE file");
	opt.scene_path = argv[optind];
	char err[256];
	if (!shard_resolve(shard_spec, shards, getenv, &opt.shard, err, sizeof err))
		return cli_usage_error("sdgc", "%s", err);
	if (opt.resume && opt.force)
		return cli_usage_error("sdgc", "--resume and --force exclude each other");
	/* Both print to standard output, one text and one JSON lines: together
	 * they would break the reader of either. */
	if (opt.check && opt.print_plan)
		return cli_usage_error("sdgc", "--check and --plan exclude each other: run one, then the other");
	bool tar = opt.output && strcmp(opt.output, "-") == 0;
	if (tar && isatty(STDOUT_FILENO))
		return cli_usage_error("sdgc", "-o - writes a tar stream: redirect or pipe standard output");
	if (tar && (opt.resume || opt.force))
		return cli_usage_error("sdgc", "--resume and --force need an output folder, not -o -");
	if (tar && opt.echo_lines)
		return cli_usage_error("sdgc", "--manifest-stdout and -o - exclude each other: "
				       "the tar stream on standard output holds the manifest already");
	opt.progress = progress_mode(&opt);

	int status = run(&opt, &interrupted);
	/* run() polls the signal between frames; one that came earlier (while
	 * the scene compiled, or while opening it waited on a FIFO and was
	 * cut short) and made it fail still ends as an interruption. */
	return interrupted && status != RUN_OK ? 128 + interrupted : status;
}
