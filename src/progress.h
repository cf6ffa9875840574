/* progress.h: what a run tells its user on standard error while it renders
 * and when it ends, so that standard output carries data only.
 *
 *   - On a terminal, one progress line redrawn in place: frames done of the
 *     run's, the percentage, frames/s, the time elapsed and the time left.
 *   - In a log (standard error a file or a pipe: Slurm, Kubernetes, `2>`),
 *     the same line as a whole line every N seconds or N frames, so a log
 *     grows by a line a minute, not by a manifest line a frame.
 *   - At the end, one summary: whether the run completed, was interrupted
 *     (SIGINT, SIGTERM) or was stopped (standard output closed, an error),
 *     how many of its frames are done, and for an unfinished run the exact
 *     command that resumes it.
 *
 * The line's text is the same in both modes, so a reader of either parses
 * it one way:
 *     sdgc: 40/100 frames (40%), 12.31 frames/s, 0:03 elapsed, 0:05 left */
#ifndef SDGC_PROGRESS_H
#define SDGC_PROGRESS_H

#include <stdbool.h>
#include <stdint.h>

#include "ring.h"
#include "run.h"
#include "write.h"

struct progress {
	enum run_progress mode;
	double every_s;       /* log mode: a line after this many seconds (0: never) */
	int64_t every_frames; /* log mode: or after this many frames (0: never)     */
	int64_t total;        /* the frames of this run's range                     */
	int64_t done_before;  /* of them, already in the folder (--resume)          */
	double start;         /* when the render loop began                         */
	double last_s;        /* when the line was last printed                     */
	int64_t last_done;    /* how many frames were done then                     */
	bool drawn;           /* a terminal line is on screen, ended by no newline  */
};

/* Before the first frame: `done_before` of the `total` frames are there. */
void progress_init(struct progress *p, const struct run_options *opt, int64_t total,
		   int64_t done_before, double now);

/* After each frame: `done` frames of the total are rendered. */
void progress_update(struct progress *p, int64_t done, double now);

/* Ends a terminal line, so what follows starts on a line of its own. */
void progress_finish(struct progress *p);

/* How a run that rendered ended, for its summary. */
struct run_ending {
	int status;          /* run()'s exit status                           */
	const char *folder;  /* the output folder, "-" for a tar stream       */
	int64_t first, total; /* the run's range: frames first .. first+total-1 */
	int64_t done;        /* of them, complete and in the manifest          */
	double seconds;      /* the whole run, from the scene read            */
};

/* The summary line, and for a run that did not complete the command that
 * resumes it (a folder) or renders the rest (a tar stream). */
void progress_summary(const struct run_options *opt, const struct run_ending *end,
		      const struct write_summary *ws, const struct ring_stats *rs);

/* The command that renders just frame `index`, for a frame that failed. */
void progress_frame_command(const struct run_options *opt, int64_t index);

#endif
