/* order.c: append manifest lines in frame order, whichever writer finishes
 * first.
 *
 * Writers finish frames out of order (frame 13 may be small and quick while
 * a writer still encodes 12), but frames.jsonl must list frames in index
 * order, so runs with 1 or 8 writers give the same bytes. Each finished
 * frame leaves its line in a window of `capacity` entries (the ring's slot
 * count); whoever completes the frame at the window's start appends every
 * line that is now in order and slides the window.
 *
 * The window is bounded, so a writer whose frame is `capacity` or more
 * ahead waits (holding its slot, which in turn slows the renderer). That
 * cannot deadlock: the ready queue hands out frames in order, so the frame
 * at the window's start was taken before any later one, and its writer
 * never waits, since its own frame always fits.
 *
 * This is the one lock of the writer, held for a few microseconds per
 * frame; frames arrive tens of milliseconds apart. If appending fails (a
 * full disk), the partial line is cut off again, so frames.jsonl only ever
 * holds whole lines, and nothing more is appended.
 *
 * With -o DIR and standard output not a terminal, each appended line is
 * also written there, in the same order, after it is in the manifest: a
 * line on stdout always names a finished frame. With an archive (the
 * stream, or tar files) a frame goes to archive.c instead, which claims
 * its line (write_order_claim) once the frame is written where it goes. */
#include "write_internal.h"

#include <stdatomic.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

bool write_order_init(struct write_order *order, int fd, int64_t first_index, int64_t frame_count,
		      int capacity)
{
	memset(order, 0, sizeof(*order));
	if (capacity < 1)
		return false;
	order->entries = calloc((size_t)capacity, sizeof(*order->entries));
	if (!order->entries)
		return false;
	if (pthread_mutex_init(&order->lock, NULL) != 0)
		goto fail_entries;
	if (pthread_cond_init(&order->room, NULL) != 0)
		goto fail_lock;
	order->fd = fd;
	order->echo_fd = -1;
	atomic_init(&order->stdout_closed, false);
	order->next = first_index;
	order->end = first_index + frame_count;
	order->capacity = capacity;
	return true;
fail_lock:
	pthread_mutex_destroy(&order->lock);
fail_entries:
	free(order->entries);
	order->entries = NULL;
	return false;
}

void write_order_finish(struct write_order *order)
{
	if (!order->entries)
		return;
	for (int i = 0; i < order->capacity; i++) {
		free(order->entries[i].line);
		write_bundle_destroy(order->entries[i].files);
	}
	free(order->entries);
	order->entries = NULL;
	pthread_cond_destroy(&order->room);
	pthread_mutex_destroy(&order->lock);
}

static struct write_order_entry *entry_of(struct write_order *order, int64_t index)
{
	return &order->entries[index % order->capacity];
}

/* The line, once it is in the manifest, for `sdgc ... | jq`. A reader
 * that goes away (EPIPE) ends the run through write_stdout_closed; any
 * other failure is reported by write_finish. Either stops the echo. */
static void echo_line(struct write_order *order, const char *line, size_t n)
{
	if (order->echo_fd < 0 || order->echo_error || atomic_load(&order->stdout_closed))
		return;
	int error = write_all(order->echo_fd, line, n);
	if (error == EPIPE)
		atomic_store(&order->stdout_closed, true);
	else if (error)
		order->echo_error = error;
}

int write_order_claim(struct write_order *order, const char *text, size_t n, int64_t lines)
{
	int error = order->fd >= 0 ? write_all(order->fd, text, n) : 0;
	if (error) {
		/* Cut the partial line off; if even that fails, a reader still
		 * sees it has no newline. */
		if (ftruncate(order->fd, order->size) == 0)
			lseek(order->fd, order->size, SEEK_SET);
		return error;
	}
	order->size += order->fd >= 0 ? (off_t)n : 0;
	order->appended += lines;
	echo_line(order, text, n);
	return 0;
}

/* Append one frame (its line, or with an archive its files and line), or
 * after a failure drop it. EPIPE from the stream (the reader went away)
 * ends it quietly, as for the echo; any other error fails the run. Lock
 * held. */
static int append_frame(struct write_order *order, int64_t index, char *line,
			struct write_bundle *files, int64_t *failed_index)
{
	int error = 0;
	if (line && !order->error)
		error = order->archive ? write_archive_put(order->archive, order, index, files, line)
				       : write_order_claim(order, line, strlen(line), 1);
	if (error == EPIPE && order->archive) {
		atomic_store(&order->stdout_closed, true);
		order->error = EPIPE;
		error = 0;
	}
	if (error) {
		order->error = error;
		*failed_index = index;
	}
	free(line);
	write_bundle_destroy(files);
	return error;
}

/* Append the lines now in order and slide the window. Lock held. */
static int append_ready(struct write_order *order, int64_t *failed_index)
{
	int error = 0;
	bool moved = false;
	while (order->next < order->end && entry_of(order, order->next)->done) {
		struct write_order_entry *e = entry_of(order, order->next);
		int failed = append_frame(order, order->next, e->line, e->files, failed_index);
		error = error ? error : failed;
		*e = (struct write_order_entry){false, NULL, NULL};
		order->next++;
		moved = true;
	}
	if (moved)
		pthread_cond_broadcast(&order->room);
	return error;
}

int write_order_put(struct write_order *order, int64_t index, char *line,
		    struct write_bundle *files, int64_t *failed_index)
{
	pthread_mutex_lock(&order->lock);
	while (index >= order->next + order->capacity && index < order->end)
		pthread_cond_wait(&order->room, &order->lock);
	int error;
	if (index < order->next || index >= order->end || entry_of(order, index)->done) {
		free(line);
		write_bundle_destroy(files);
		*failed_index = index;
		error = EINVAL;
	} else {
		*entry_of(order, index) = (struct write_order_entry){true, line, files};
		error = append_ready(order, failed_index);
	}
	pthread_mutex_unlock(&order->lock);
	return error;
}

int write_order_drain(struct write_order *order, int64_t *failed_index)
{
	pthread_mutex_lock(&order->lock);
	int error = append_ready(order, failed_index);
	/* Frames that never came leave gaps; the lines after them are still
	 * whole frames, and appended in order. */
	for (int64_t i = order->next; i < order->next + order->capacity && i < order->end; i++) {
		struct write_order_entry *e = entry_of(order, i);
		if (!e->done)
			continue;
		int failed = append_frame(order, i, e->line, e->files, failed_index);
		error = error ? error : failed;
		*e = (struct write_order_entry){false, NULL, NULL};
	}
	pthread_mutex_unlock(&order->lock);
	return error;
}

void write_bundle_destroy(struct write_bundle *bundle)
{
	if (!bundle)
		return;
	for (int i = 0; i < bundle->count; i++)
		free(bundle->data[i]);
	free(bundle);
}
