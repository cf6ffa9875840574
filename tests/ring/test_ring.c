/* test_ring.c: the lock-free queue and the slot ring, under contention.
 *
 * The queue is tested alone first (order, full, empty), then with one
 * producer and four consumers passing 100 000 items with random small
 * delays: every item must come out exactly once. The ring is tested with 3
 * slots and 4 writers: no slot may ever be held by two threads, and a
 * consumer must see exactly what the producer wrote into the slot.
 *
 * Threads never call cmocka's assertions (they longjmp, which only works
 * on the test's own thread); they count problems, and the test asserts the
 * counts after joining. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "plan.h"
#include "ring.h"
#include "rng.h"

/* One time in eight, a pause of up to max_ns nanoseconds drawn from (key,
 * counter): seeded, so a failing interleaving is likely to come back. (A
 * nanosleep lasts at least the timer slack, ~50 us, so pausing every time
 * would make the test slow without making it harsher.) */
static void random_pause(uint64_t key, uint32_t counter, long max_ns)
{
	uint32_t r = rng_u32(key, counter);
	if (r % 8 != 0)
		return;
	struct timespec t = {0, (long)(r / 8 % (uint32_t)max_ns)};
	nanosleep(&t, NULL);
}

/* ---- The queue alone ---------------------------------------------------- */

static void queue_is_fifo_and_refuses_when_full_or_empty(void **state)
{
	(void)state;
	struct ring_queue q;
	assert_true(ring_queue_init(&q, 3));
	assert_int_equal(ring_queue_capacity(&q), 4);
	uint32_t v;
	assert_false(ring_queue_try_pop(&q, &v));
	/* Several laps, so every cell's sequence wraps around more than once. */
	for (uint32_t lap = 0; lap < 5; lap++) {
		for (uint32_t i = 0; i < 4; i++)
			assert_true(ring_queue_try_push(&q, lap * 10 + i));
		assert_false(ring_queue_try_push(&q, 99));
		for (uint32_t i = 0; i < 4; i++) {
			assert_true(ring_queue_try_pop(&q, &v));
			assert_int_equal(v, lap * 10 + i);
		}
		assert_false(ring_queue_try_pop(&q, &v));
	}
	ring_queue_finish(&q);
}

static void queue_pop_drains_after_close_then_stops(void **state)
{
	(void)state;
	struct ring_queue q;
	atomic_bool closed;
	atomic_init(&closed, false);
	assert_true(ring_queue_init(&q, 2));
	double waited = -1;
	ring_queue_push(&q, 7, &waited);
	assert_true(waited == 0.0);
	atomic_store(&closed, true);
	uint32_t v = 0;
	assert_true(ring_queue_pop(&q, &v, &closed, &waited));
	assert_int_equal(v, 7);
	assert_false(ring_queue_pop(&q, &v, &closed, &waited));
	assert_true(waited >= 0.0);
	ring_queue_finish(&q);
}

/* ---- The queue under contention ----------------------------------------- */

enum { STRESS_ITEMS = 100000, STRESS_CONSUMERS = 4, STOP = UINT32_MAX };

struct stress {
	struct ring_queue queue;
	atomic_uchar seen[STRESS_ITEMS]; /* how often each item came out */
	atomic_int bad;
};

struct consumer {
	struct stress *s;
	int id;
};

static void *stress_consumer(void *arg)
{
	struct consumer *c = arg;
	uint64_t key = rng_key(42, (uint64_t)c->id, 1);
	for (uint32_t n = 0;; n++) {
		uint32_t v;
		ring_queue_pop(&c->s->queue, &v, NULL, NULL);
		if (v == STOP)
			break;
		if (v >= STRESS_ITEMS)
			atomic_fetch_add(&c->s->bad, 1);
		else
			atomic_fetch_add(&c->s->seen[v], 1);
		random_pause(key, n, 4000);
	}
	return NULL;
}

static void queue_passes_every_item_once_under_contention(void **state)
{
	(void)state;
	struct stress *s = calloc(1, sizeof(*s));
	assert_non_null(s);
	assert_true(ring_queue_init(&s->queue, 8));
	pthread_t threads[STRESS_CONSUMERS];
	struct consumer consumers[STRESS_CONSUMERS];
	for (int i = 0; i < STRESS_CONSUMERS; i++) {
		consumers[i] = (struct consumer){s, i};
		assert_int_equal(pthread_create(&threads[i], NULL, stress_consumer, &consumers[i]), 0);
	}
	uint64_t key = rng_key(42, 99, 1);
	for (uint32_t i = 0; i < STRESS_ITEMS; i++) {
		ring_queue_push(&s->queue, i, NULL);
		random_pause(key, i, 2000);
	}
	for (int i = 0; i < STRESS_CONSUMERS; i++)
		ring_queue_push(&s->queue, STOP, NULL);
	for (int i = 0; i < STRESS_CONSUMERS; i++)
		pthread_join(threads[i], NULL);
	assert_int_equal(atomic_load(&s->bad), 0);
	int missing = 0, repeated = 0;
	for (int i = 0; i < STRESS_ITEMS; i++) {
		unsigned n = atomic_load(&s->seen[i]);
		missing += n == 0;
		repeated += n > 1;
	}
	assert_int_equal(missing, 0);
	assert_int_equal(repeated, 0);
	ring_queue_finish(&s->queue);
	free(s);
}

/* ---- The ring ----------------------------------------------------------- */

enum { RING_SLOTS = 3, RING_FRAMES = 3000, RING_WRITERS = 4 };

struct ring_test {
	struct ring *ring;
	pthread_mutex_t map_lock;          /* test bookkeeping only */
	struct slot *known[RING_SLOTS + 1];
	int known_count;
	atomic_int holders[RING_SLOTS + 1]; /* threads holding each slot now */
	atomic_uchar seen[RING_FRAMES];
	atomic_int bad;
};

/* Which slot is this? Learns each new pointer; more than RING_SLOTS
 * distinct pointers is itself an error (counted in the last entry). */
static int slot_number(struct ring_test *t, struct slot *slot)
{
	pthread_mutex_lock(&t->map_lock);
	int i = 0;
	while (i < t->known_count && t->known[i] != slot)
		i++;
	if (i == t->known_count && t->known_count <= RING_SLOTS)
		t->known[t->known_count++] = slot;
	pthread_mutex_unlock(&t->map_lock);
	return i < RING_SLOTS ? i : RING_SLOTS;
}

static void hold(struct ring_test *t, int n)
{
	if (atomic_fetch_add(&t->holders[n], 1) != 0)
		atomic_fetch_add(&t->bad, 1);
}

static void unhold(struct ring_test *t, int n)
{
	atomic_fetch_sub(&t->holders[n], 1);
}

static bool slot_shows(const struct slot *slot, int64_t frame)
{
	size_t pixels = (size_t)slot->width * (size_t)slot->height;
	for (size_t p = 0; p < pixels * 3; p++)
		if (slot->rgb[p] != (uint8_t)frame)
			return false;
	return slot->frame.index == frame;
}

static void *ring_consumer(void *arg)
{
	struct ring_test *t = arg;
	struct slot *slot;
	uint32_t n = 0;
	uint64_t key = rng_key(7, (uint64_t)(uintptr_t)&n, 2);
	while ((slot = ring_take(t->ring))) {
		int k = slot_number(t, slot);
		hold(t, k);
		int64_t frame = slot->frame.index;
		bool good = frame >= 0 && frame < RING_FRAMES && slot_shows(slot, frame);
		random_pause(key, n++, 20000);
		/* Still ours: nobody may have written into it meanwhile. */
		good = good && slot_shows(slot, frame);
		if (good)
			atomic_fetch_add(&t->seen[frame], 1);
		else
			atomic_fetch_add(&t->bad, 1);
		unhold(t, k);
		ring_release(t->ring, slot);
	}
	return NULL;
}

static void ring_slots_never_shared(void **state)
{
	(void)state;
	struct plan *plan = plan_create();
	assert_non_null(plan);
	plan->render.width = 8;
	plan->render.height = 6;
	struct ring_test *t = calloc(1, sizeof(*t));
	assert_non_null(t);
	pthread_mutex_init(&t->map_lock, NULL);
	t->ring = ring_create(RING_SLOTS, plan);
	assert_non_null(t->ring);
	assert_int_equal(ring_slot_count(t->ring), RING_SLOTS);

	pthread_t threads[RING_WRITERS];
	for (int i = 0; i < RING_WRITERS; i++)
		assert_int_equal(pthread_create(&threads[i], NULL, ring_consumer, t), 0);
	uint64_t key = rng_key(7, 0, 3);
	for (int64_t f = 0; f < RING_FRAMES; f++) {
		struct slot *slot = ring_acquire(t->ring);
		int k = slot_number(t, slot);
		hold(t, k);
		slot->frame.index = f;
		memset(slot->rgb, (uint8_t)f, (size_t)slot->width * (size_t)slot->height * 3);
		random_pause(key, (uint32_t)f, 10000);
		unhold(t, k);
		ring_submit(t->ring, slot);
	}
	ring_close(t->ring);
	for (int i = 0; i < RING_WRITERS; i++)
		pthread_join(threads[i], NULL);

	assert_int_equal(atomic_load(&t->bad), 0);
	assert_true(t->known_count <= RING_SLOTS);
	for (int f = 0; f < RING_FRAMES; f++)
		assert_int_equal(atomic_load(&t->seen[f]), 1);
	/* Closed and drained: a late consumer gets NULL at once. */
	assert_null(ring_take(t->ring));
	struct ring_stats stats;
	ring_get_stats(t->ring, &stats);
	assert_true(stats.producer_wait_s >= 0.0 && stats.consumer_wait_s >= 0.0);

	ring_destroy(t->ring);
	pthread_mutex_destroy(&t->map_lock);
	free(t);
	plan_destroy(plan);
}

/* One slot, and a helper thread that holds up the other side for 20 ms:
 * first the consumer waits for work, then the producer for a free slot. */
struct wait_test {
	struct ring *ring;
	struct slot *slot;
};

static void sleep_ms(long ms)
{
	struct timespec t = {0, ms * 1000000L};
	nanosleep(&t, NULL);
}

static void *submit_late(void *arg)
{
	struct wait_test *w = arg;
	sleep_ms(20);
	ring_submit(w->ring, w->slot);
	return NULL;
}

static void *acquire_blocked(void *arg)
{
	struct wait_test *w = arg;
	w->slot = ring_acquire(w->ring);
	return NULL;
}

static void ring_waits_are_measured(void **state)
{
	(void)state;
	struct plan *plan = plan_create();
	plan->render.width = 2;
	plan->render.height = 2;
	struct wait_test w = {ring_create(1, plan), NULL};
	assert_non_null(w.ring);
	w.slot = ring_acquire(w.ring);

	pthread_t helper;
	assert_int_equal(pthread_create(&helper, NULL, submit_late, &w), 0);
	struct slot *taken = ring_take(w.ring);
	pthread_join(helper, NULL);
	assert_ptr_equal(taken, w.slot);

	w.slot = NULL;
	assert_int_equal(pthread_create(&helper, NULL, acquire_blocked, &w), 0);
	sleep_ms(20);
	ring_release(w.ring, taken);
	pthread_join(helper, NULL);
	assert_ptr_equal(w.slot, taken);

	struct ring_stats stats;
	ring_get_stats(w.ring, &stats);
	assert_true(stats.consumer_wait_s > 0.015 && stats.consumer_wait_s < 5.0);
	assert_true(stats.producer_wait_s > 0.015 && stats.producer_wait_s < 5.0);
	ring_destroy(w.ring);
	plan_destroy(plan);
}

static void ring_create_rejects_no_slots(void **state)
{
	(void)state;
	struct plan *plan = plan_create();
	assert_null(ring_create(0, plan));
	ring_destroy(NULL);
	plan_destroy(plan);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(queue_is_fifo_and_refuses_when_full_or_empty),
		cmocka_unit_test(queue_pop_drains_after_close_then_stops),
		cmocka_unit_test(queue_passes_every_item_once_under_contention),
		cmocka_unit_test(ring_slots_never_shared),
		cmocka_unit_test(ring_waits_are_measured),
		cmocka_unit_test(ring_create_rejects_no_slots),
	};
	return cmocka_run_group_tests_name("ring", tests, NULL, NULL);
}
