/* The event calendar: a bucketed priority queue over particles (a calendar queue,
 * O(1) amortised per change instead of the log2(N) of a tournament tree).
 *
 * Each particle holds at most one pending event time (its key, the earlier of
 * its predicted pair event and its local event: cell crossing or wall).
 * Time is cut into buckets of width w; bucket b = floor(key / w) lives in ring
 * slot b mod nb as an unordered singly linked list. Only the current bucket
 * (the one holding the earliest key) is ordered, in a small binary heap.
 * Changing a key unlinks and relinks the particle or moves it inside
 * the heap; when the heap empties, the next non-empty bucket is loaded.
 * The order is the total order (key, particle index): the earliest key first,
 * the lower index among equal keys, so the event sequence is deterministic and
 * independent of w (which is retuned on the fly: it changes only the cost).
 *
 * Hand-written rather than taken from a library because it is the hot path and
 * needs per-particle in-place key changes (a general queue of event records
 * would need their invalidation); everything is sized once at start (about
 * 24 bytes per particle). The ring has about as many slots as particles, so a slot's
 * list holds about one key: unlinking walks it (no back links, whose random writes
 * cost more than the walk).
 *
 * Small systems (n <= GRAINS_CALENDAR_BLOCKS_MAX = 512) use the blocked form instead
 * (src/engine/calendar.c), the same order: the keys in blocks of 16, each block's earliest
 * kept; a change rescans its block (four AVX2 minima and compares where the machine has
 * AVX2, decided at start-up; else the scalar twin) and, only where the earliest
 * particle's block changed, the block minima: ~50-100 instructions without a branch on
 * the keys, against ~190 for a tournament tree and ~260 for the bucketed form in a
 * clustered gas, whose front is sparse (docs/performance.md). The bucketed form stays
 * the one for large n, where a block scan is a cache miss. tests/unit/test_calendar.c
 * checks both against a linear search for the earliest (key, index) after every change.
 */
#ifndef GRAINS_CALENDAR_H
#define GRAINS_CALENDAR_H

#include <stddef.h>
#include <stdint.h>

typedef struct grains_calendar {
    int32_t n;          /* particles */
    double *key;        /* key[i]: pending event time of particle i (+inf: none), >= 0 */
    /* buckets */
    double width, inv_width;
    int tuned;          /* 0 until the width has been estimated from finite keys */
    int64_t cur;        /* the current bucket: heap = every key in buckets <= cur */
    int32_t nb;         /* ring slots, a power of two */
    int32_t *head;      /* head[slot]: first particle of the slot's list, -1 if empty */
    int32_t *next;       /* singly linked slot lists */
    int32_t *where;     /* >= 0: heap position; -1: in the ring; -2: key is +inf */
    int32_t ring_count;
    /* the current bucket's heap, ordered by (key, index) */
    int32_t *heap;
    int32_t heap_n;
    /* cost statistics for retuning the width */
    int64_t updates, empty_steps, loads, loaded;
    int32_t top;        /* the particle with the earliest key */
    /* blocks of keys (use_blocks = 1): key[] padded with +inf to
     * `blocks` blocks of GRAINS_CALENDAR_BLOCK keys, block_min[b] / block_arg[b] the
     * earliest key of block b and its particle (padded with +inf to top_len, a
     * multiple of 4); a change rescans its block and then the block minima */
    int use_blocks;
    int blocks_avx2;    /* 1: the scans four keys at a time (this machine has AVX2), 0: the scalar form */
    int32_t blocks, top_len;
    double *block_min;
    int32_t *block_arg;
    /* grains_calendar_prepare_top_change's results, for the next update if it is of
     * prep_top (-1: none): the earliest key among the other blocks' minima and its
     * block, the earliest of prep_top's block without it and its lane */
    int32_t prep_top, prep_other, prep_rest_lane;
    double prep_other_min, prep_rest_min;
} grains_calendar;

/* the keys of one block of the blocked calendar */
#define GRAINS_CALENDAR_BLOCK 16
/* the largest n of the blocked calendar (32 blocks) */
#define GRAINS_CALENDAR_BLOCKS_MAX 512

/* The blocked form for n <= GRAINS_CALENDAR_BLOCKS_MAX, else the bucketed form. */
int grains_calendar_init(grains_calendar *c, int32_t n);
void grains_calendar_free(grains_calendar *c);

/* Set the key (>= 0, not NaN) of particle i and restore the order. */
void grains_calendar_update(grains_calendar *c, int32_t i, double key);

/* The earliest particle's key is about to change (a particle event begins): the blocked
 * calendar finds now what does not depend on the new key (the earliest of the others),
 * so that the update, which the next event waits for, is a few comparisons. Changes no
 * order: any other update first, or a rebuild, discards it. A no-op for the bucketed form. */
void grains_calendar_prepare_top_change(grains_calendar *c);

/* Rebuild from the keys (O(N)), after setting c->key[] directly. */
void grains_calendar_rebuild(grains_calendar *c);

/* Memory held (bytes). */
size_t grains_calendar_bytes(const grains_calendar *c);

/* The particle with the earliest key (the lowest index among equal ones); 0 if all
 * keys are +inf. */
static inline int32_t grains_calendar_next(const grains_calendar *c) { return c->top; }
static inline double grains_calendar_next_time(const grains_calendar *c) { return c->key[grains_calendar_next(c)]; }

#endif
