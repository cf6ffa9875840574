/* ring.h: the fixed set of slots that cycles between renderer and writers.
 *
 * The ring owns `slot_count` slots (slot.h), allocated once, and two
 * lock-free queues of slot indices: `free` (slots nobody is using) and
 * `ready` (rendered slots waiting for a writer). Memory therefore does not
 * grow with the number of frames, and when the writers fall behind the
 * renderer simply waits for a free slot (docs/design.md, decision 5).
 * Both waits are measured, so a run can say which side held it back.
 *
 * Threads: exactly one producer (the render loop) calls ring_acquire,
 * ring_submit and ring_close; any number of consumers (the writer threads)
 * call ring_take and ring_release. ring_create and ring_destroy run on one
 * thread while no other uses the ring.
 *
 * The lifecycle of a slot, as in slot.h, with the call that moves it:
 *
 *        ring_acquire            ring_submit             ring_take
 *   free -------------> rendering -----------> ready ---------------> writing
 *    ^                  (producer owns)                (one consumer owns) |
 *    +-------------------------- ring_release ------------------------------+
 *
 * A slot is owned by one thread at a time and is in at most one queue, so
 * its buffers need no lock: the queue's push (a release store) and pop (an
 * acquire load) carry everything written to the slot from one owner to the
 * next. After ring_submit or ring_release the caller must not touch the
 * slot again. The producer may also ring_release a slot it acquired and
 * will not submit (the run is stopping): the free queue takes pushes from
 * any thread. ring_close says no more slots will be submitted; consumers
 * then drain the ready queue and ring_take returns NULL to each of them.
 *
 * Ownership: ring_create allocates the ring and its slots; ring_destroy
 * frees them (every slot, whatever state it is in, so call it only after
 * the writers have stopped). */
#ifndef SDGC_RING_H
#define SDGC_RING_H

#include <stdalign.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "plan.h"
#include "slot.h"

/* ---- The ring ----------------------------------------------------------- */

struct ring;

/* `slot_count` slots, each sized for the plan by slot_init; NULL when
 * slot_count < 1 or memory runs out. */
struct ring *ring_create(int slot_count, const struct plan *plan);
void ring_destroy(struct ring *ring);
int ring_slot_count(const struct ring *ring);

/* Producer: wait until a slot is free and take it. */
struct slot *ring_acquire(struct ring *ring);
/* Producer: hand a filled slot to the writers. */
void ring_submit(struct ring *ring, struct slot *slot);
/* Producer: no more slots will be submitted. */
void ring_close(struct ring *ring);

/* Consumer: wait for a ready slot; NULL once the ring is closed and empty. */
struct slot *ring_take(struct ring *ring);
/* Consumer: give a written slot back to the free queue. */
void ring_release(struct ring *ring, struct slot *slot);

/* Seconds spent waiting so far: the producer for free slots, all consumers
 * together for ready ones. Safe to call from any thread at any time. */
struct ring_stats {
	double producer_wait_s, consumer_wait_s;
};
void ring_get_stats(const struct ring *ring, struct ring_stats *out);

/* ---- The building block: a bounded multi-producer multi-consumer queue --
 *
 * Exposed so tests can exercise it alone; the ring uses two of them. It is
 * Dmitry Vyukov's bounded MPMC queue (ring.c explains how it works). Values
 * are small integers (slot indices). The struct is defined here only so it
 * can live inside other structs; use it through the functions. */

struct ring_cell {
	atomic_size_t sequence;
	uint32_t value;
};

struct ring_queue {
	struct ring_cell *cells;
	size_t mask; /* capacity - 1; the capacity is a power of two */
	/* Producers and consumers each hammer their own counter: keep them on
	 * separate cache lines so one side's CAS does not slow the other. */
	alignas(64) atomic_size_t head; /* next position to push */
	alignas(64) atomic_size_t tail; /* next position to pop  */
};

/* Room for at least `capacity` values (rounded up to a power of two). */
bool ring_queue_init(struct ring_queue *queue, size_t capacity);
void ring_queue_finish(struct ring_queue *queue);
size_t ring_queue_capacity(const struct ring_queue *queue);

/* Never wait: false when the queue is full (push) or empty (pop). */
bool ring_queue_try_push(struct ring_queue *queue, uint32_t value);
bool ring_queue_try_pop(struct ring_queue *queue, uint32_t *value);

/* Wait, backing off, until there is room. `waited_s` (may be NULL)
 * receives the seconds spent waiting, 0 when there was room at once. */
void ring_queue_push(struct ring_queue *queue, uint32_t value, double *waited_s);
/* Wait until there is a value. With `closed` non-NULL, give up and return
 * false once *closed is true and the queue is empty; the closer must set it
 * after its last push. */
bool ring_queue_pop(struct ring_queue *queue, uint32_t *value, const atomic_bool *closed,
		    double *waited_s);

#endif
