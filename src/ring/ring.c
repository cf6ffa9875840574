/* ring.c: the lock-free slot queue between the renderer and the writers.
 *
 * Two ideas. First, the queues carry slot *indices*, not slots: the slots
 * are allocated once and never move, and an index is a small integer that
 * fits in a queue cell. Second, each queue is Dmitry Vyukov's bounded MPMC
 * queue ("Bounded MPMC queue", 1024cores.net, 2010), in which every cell
 * carries a sequence number that says whose turn it is, so pushers and
 * poppers agree without a lock:
 *
 *   A queue of capacity C (a power of two) has cells 0..C-1 and two
 *   ever-increasing counters, head (next push position) and tail (next pop
 *   position); position p lives in cell p mod C. Cell i starts with
 *   sequence i. For position p:
 *     sequence == p      the cell is empty and waits for the push of p;
 *     sequence == p + 1  the push of p is complete: it waits for the pop of p;
 *     sequence == p + C  the pop of p is complete: the cell now waits for the
 *                        push of p + C, one lap later.
 *   To push, read head = p and the cell's sequence s. If s == p, claim p by
 *   advancing head with a compare-and-swap (another pusher may win; then
 *   retry with the new head), write the value, and publish it by storing
 *   sequence p + 1 with release order. If s < p, the cell still holds the
 *   value from a lap ago: the queue is full. Popping mirrors this with tail,
 *   waiting for p + 1 and storing p + C.
 *
 * The release store of the sequence and the acquire load that sees it are
 * also what hands a slot's pixels from the renderer to a writer and back:
 * everything written before the push is visible after the pop.
 *
 * When a queue is full or empty the caller must wait. Frames take tens of
 * milliseconds, so waits are long by CPU standards: spin a little (the
 * other side is often just finishing), then yield, then sleep with an
 * exponentially growing nap capped at about a millisecond, so an idle
 * writer costs nothing and wakes within a millisecond of work arriving. */
#include "ring.h"

#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "clock.h"

/* ---- Waiting ------------------------------------------------------------ */

enum {
	BACKOFF_SPINS = 64,
	BACKOFF_YIELDS = 16,
	BACKOFF_FIRST_NAP_NS = 1000,
	BACKOFF_LONGEST_NAP_NS = 1000 * 1000,
};

struct backoff {
	int step;
	long nap_ns;
};

/* Tell the core we are spinning: it saves power and lets a sibling
 * hyperthread run. */
static void cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
	__builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
	__asm__ __volatile__("yield");
#endif
}

static void backoff_wait(struct backoff *b)
{
	if (b->step < BACKOFF_SPINS) {
		cpu_relax();
	} else if (b->step < BACKOFF_SPINS + BACKOFF_YIELDS) {
		sched_yield();
	} else {
		if (b->nap_ns == 0)
			b->nap_ns = BACKOFF_FIRST_NAP_NS;
		struct timespec nap = {0, b->nap_ns};
		nanosleep(&nap, NULL); /* EINTR only shortens the nap */
		b->nap_ns = b->nap_ns * 2 < BACKOFF_LONGEST_NAP_NS ? b->nap_ns * 2 : BACKOFF_LONGEST_NAP_NS;
	}
	b->step++;
}


/* ---- The queue ---------------------------------------------------------- */

bool ring_queue_init(struct ring_queue *queue, size_t capacity)
{
	/* At least two cells: with one, "holds the value of position p" and
	 * "free for position p + 1" would be the same sequence number. */
	size_t size = 2;
	while (size < capacity) {
		if (size > SIZE_MAX / 2)
			return false;
		size *= 2;
	}
	queue->cells = calloc(size, sizeof(*queue->cells));
	if (!queue->cells)
		return false;
	queue->mask = size - 1;
	for (size_t i = 0; i < size; i++)
		atomic_init(&queue->cells[i].sequence, i);
	atomic_init(&queue->head, 0);
	atomic_init(&queue->tail, 0);
	return true;
}

void ring_queue_finish(struct ring_queue *queue)
{
	free(queue->cells);
	queue->cells = NULL;
}

size_t ring_queue_capacity(const struct ring_queue *queue)
{
	return queue->mask + 1;
}

/* The signed distance between a cell's sequence and the position we want,
 * computed in unsigned arithmetic so it stays right when the counters wrap. */
static intptr_t lap(size_t sequence, size_t position)
{
	return (intptr_t)(sequence - position);
}

bool ring_queue_try_push(struct ring_queue *queue, uint32_t value)
{
	size_t pos = atomic_load_explicit(&queue->head, memory_order_relaxed);
	struct ring_cell *cell;
	for (;;) {
		cell = &queue->cells[pos & queue->mask];
		size_t seq = atomic_load_explicit(&cell->sequence, memory_order_acquire);
		intptr_t diff = lap(seq, pos);
		if (diff == 0) {
			/* The cell is free for position pos: try to claim it. On
			 * failure the CAS reloads pos and we look again. */
			if (atomic_compare_exchange_weak_explicit(&queue->head, &pos, pos + 1,
								  memory_order_relaxed, memory_order_relaxed))
				break;
		} else if (diff < 0) {
			return false; /* still holds last lap's value: full */
		} else {
			/* Another pusher claimed pos already; catch up. */
			pos = atomic_load_explicit(&queue->head, memory_order_relaxed);
		}
	}
	cell->value = value;
	atomic_store_explicit(&cell->sequence, pos + 1, memory_order_release);
	return true;
}

bool ring_queue_try_pop(struct ring_queue *queue, uint32_t *value)
{
	size_t pos = atomic_load_explicit(&queue->tail, memory_order_relaxed);
	struct ring_cell *cell;
	for (;;) {
		cell = &queue->cells[pos & queue->mask];
		size_t seq = atomic_load_explicit(&cell->sequence, memory_order_acquire);
		intptr_t diff = lap(seq, pos + 1);
		if (diff == 0) {
			if (atomic_compare_exchange_weak_explicit(&queue->tail, &pos, pos + 1,
								  memory_order_relaxed, memory_order_relaxed))
				break;
		} else if (diff < 0) {
			return false; /* the push of pos has not been published: empty */
		} else {
			pos = atomic_load_explicit(&queue->tail, memory_order_relaxed);
		}
	}
	*value = cell->value;
	/* Free the cell for the push one lap ahead. */
	atomic_store_explicit(&cell->sequence, pos + queue->mask + 1, memory_order_release);
	return true;
}

void ring_queue_push(struct ring_queue *queue, uint32_t value, double *waited_s)
{
	if (waited_s)
		*waited_s = 0.0;
	if (ring_queue_try_push(queue, value))
		return;
	double start = clock_seconds();
	struct backoff b = {0, 0};
	do
		backoff_wait(&b);
	while (!ring_queue_try_push(queue, value));
	if (waited_s)
		*waited_s = clock_seconds() - start;
}

bool ring_queue_pop(struct ring_queue *queue, uint32_t *value, const atomic_bool *closed,
		    double *waited_s)
{
	if (waited_s)
		*waited_s = 0.0;
	if (ring_queue_try_pop(queue, value))
		return true;
	double start = clock_seconds();
	struct backoff b = {0, 0};
	bool got;
	for (;;) {
		/* Read `closed` before the last try: the closer set it after its
		 * final push completed, so the acquire load makes every push
		 * visible, and an empty queue now is empty for good. */
		if (closed && atomic_load_explicit(closed, memory_order_acquire)) {
			got = ring_queue_try_pop(queue, value);
			break;
		}
		backoff_wait(&b);
		if (ring_queue_try_pop(queue, value)) {
			got = true;
			break;
		}
	}
	if (waited_s)
		*waited_s = clock_seconds() - start;
	return got;
}

/* ---- The ring ----------------------------------------------------------- */

struct ring {
	struct ring_queue free_slots;  /* consumers push, the producer pops */
	struct ring_queue ready_slots; /* the producer pushes, consumers pop */
	atomic_bool closed;
	/* Nanoseconds, so the totals can be added to atomically. */
	atomic_uint_fast64_t producer_wait_ns, consumer_wait_ns;
	int slot_count;
	struct slot *slots;
};

static void add_wait(atomic_uint_fast64_t *total_ns, double seconds)
{
	if (seconds > 0.0)
		atomic_fetch_add_explicit(total_ns, (uint_fast64_t)(seconds * 1e9), memory_order_relaxed);
}

static uint32_t slot_index(const struct ring *ring, const struct slot *slot)
{
	ptrdiff_t i = slot - ring->slots;
	/* A slot from elsewhere is a caller's bug that would corrupt the
	 * queues; stop loudly rather than lose a slot. */
	if (i < 0 || i >= ring->slot_count)
		abort();
	return (uint32_t)i;
}

struct ring *ring_create(int slot_count, const struct plan *plan)
{
	if (slot_count < 1)
		return NULL;
	/* aligned_alloc, because the queue counters are over-aligned to keep
	 * them on separate cache lines; its size must be a multiple of 64. */
	size_t size = (sizeof(struct ring) + 63) / 64 * 64;
	struct ring *ring = aligned_alloc(64, size);
	if (!ring)
		return NULL;
	memset(ring, 0, size);
	atomic_init(&ring->closed, false);
	atomic_init(&ring->producer_wait_ns, 0);
	atomic_init(&ring->consumer_wait_ns, 0);
	ring->slots = calloc((size_t)slot_count, sizeof(*ring->slots));
	if (!ring->slots)
		goto fail;
	for (int i = 0; i < slot_count; i++) {
		if (!slot_init(&ring->slots[i], plan))
			goto fail;
		ring->slot_count = i + 1; /* how many to finish on failure */
	}
	if (!ring_queue_init(&ring->free_slots, (size_t)slot_count) ||
	    !ring_queue_init(&ring->ready_slots, (size_t)slot_count))
		goto fail;
	/* Every slot starts free. The queues hold at least slot_count, and a
	 * slot is in at most one queue, so no push in this file ever waits. */
	for (int i = 0; i < slot_count; i++)
		ring_queue_try_push(&ring->free_slots, (uint32_t)i);
	return ring;
fail:
	ring_destroy(ring);
	return NULL;
}

void ring_destroy(struct ring *ring)
{
	if (!ring)
		return;
	for (int i = 0; i < ring->slot_count; i++)
		slot_finish(&ring->slots[i]);
	free(ring->slots);
	ring_queue_finish(&ring->free_slots);
	ring_queue_finish(&ring->ready_slots);
	free(ring);
}

int ring_slot_count(const struct ring *ring)
{
	return ring->slot_count;
}

struct slot *ring_acquire(struct ring *ring)
{
	uint32_t i;
	double waited;
	ring_queue_pop(&ring->free_slots, &i, NULL, &waited);
	add_wait(&ring->producer_wait_ns, waited);
	return &ring->slots[i];
}

void ring_submit(struct ring *ring, struct slot *slot)
{
	ring_queue_push(&ring->ready_slots, slot_index(ring, slot), NULL);
}

void ring_close(struct ring *ring)
{
	atomic_store_explicit(&ring->closed, true, memory_order_release);
}

struct slot *ring_take(struct ring *ring)
{
	uint32_t i;
	double waited;
	bool got = ring_queue_pop(&ring->ready_slots, &i, &ring->closed, &waited);
	add_wait(&ring->consumer_wait_ns, waited);
	return got ? &ring->slots[i] : NULL;
}

void ring_release(struct ring *ring, struct slot *slot)
{
	ring_queue_push(&ring->free_slots, slot_index(ring, slot), NULL);
}

void ring_get_stats(const struct ring *ring, struct ring_stats *out)
{
	out->producer_wait_s =
		(double)atomic_load_explicit(&ring->producer_wait_ns, memory_order_relaxed) * 1e-9;
	out->consumer_wait_s =
		(double)atomic_load_explicit(&ring->consumer_wait_ns, memory_order_relaxed) * 1e-9;
}
