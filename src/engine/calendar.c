/* The event calendar (include/grains/calendar.h): its two forms, blocks of keys for
 * small systems, buckets for large ones. */
#include "grains/calendar.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- the blocked form (n <= GRAINS_CALENDAR_BLOCKS_MAX, use_blocks = 1) ----
 * The keys in blocks of GRAINS_CALENDAR_BLOCK = 16; each block's earliest key and its
 * particle are kept (block_min, block_arg: up to 32 of them, n <= 512; padded to a
 * multiple of 4). A change rescans the changed key's block (four AVX2 minima, then
 * the compares that find the first lane holding it) and, only when the earliest
 * particle was in that block, the block minima the same way (N = 350: 22, padded to
 * 24); no branch depends on where the minimum is. The order is (key, index): within a
 * block the first lane holding the minimum is the lowest index among equal keys, and
 * among the blocks the first one holding it has the lowest such index. 2point-0.01
 * (N = 350): ~100 instructions a change against a tournament tree's ~190
 * (docs/performance.md). The scalar twin (blocks_avx2 = 0, machines without AVX2)
 * always rescans the minima; test_calendar checks both against a linear search. */
enum { BLOCK = GRAINS_CALENDAR_BLOCK };

/* The earliest of k[0 .. len-1] (first position among equal keys). */
static inline int32_t first_min_scalar(const double *k, int32_t len)
{
    int32_t a = 0;
    for (int32_t q = 1; q < len; ++q)
        if (k[q] < k[a]) a = q;
    return a;
}

static void block_scalar(grains_calendar *c, int32_t b)
{
    int32_t a = first_min_scalar(c->key + (size_t)b * BLOCK, BLOCK);
    c->block_min[b] = c->key[b * BLOCK + a];
    c->block_arg[b] = b * BLOCK + a;
}

static void top_scalar(grains_calendar *c)
{
    c->top = c->block_arg[first_min_scalar(c->block_min, c->top_len)];
}

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

static int avx2_available(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}

/* the minimum of the four lanes of m, in every lane */
static inline __attribute__((target("avx2"), always_inline)) __m256d all_lanes_min(__m256d m)
{
    m = _mm256_min_pd(m, _mm256_permute2f128_pd(m, m, 1));
    return _mm256_min_pd(m, _mm256_permute_pd(m, 5));
}

static inline __attribute__((target("avx2"), always_inline)) unsigned equal_lanes(__m256d v, __m256d m)
{
    return (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(v, m, _CMP_EQ_OQ));
}

/* a[at] = x written as the whole aligned 32-byte group of four holding it (a load, a
 * blend, a store): the block's vector loads that follow then take the group from the
 * store as it is (a 32-byte load over a pending 8-byte store would wait for it to
 * complete: measured 0.94 of the tree's speed that way, 1.06 with the groups). */
static inline __attribute__((target("avx2"), always_inline)) void set_in_group(double *a, int32_t at, double x)
{
    static const int64_t one_lane[4][4] = {{-1, 0, 0, 0}, {0, -1, 0, 0}, {0, 0, -1, 0}, {0, 0, 0, -1}};
    double *g = a + (at & ~3);
    __m256d lane = _mm256_castsi256_pd(_mm256_loadu_si256((const __m256i *)one_lane[at & 3]));
    _mm256_store_pd(g, _mm256_blendv_pd(_mm256_load_pd(g), _mm256_set1_pd(x), lane));
}

/* The minimum of the 4 v lanes of k[0 .. 4 v - 1] and its first position (v a
 * constant: the loops unroll; keys are not NaN, so min_pd is the exact minimum and the
 * compare finds it again). */
static inline __attribute__((target("avx2"), always_inline)) double first_min_avx2(const double *k, int v,
                                                                                     int32_t *pos)
{
    __m256d m = _mm256_load_pd(k);
#pragma GCC unroll 8
    for (int q = 1; q < v; ++q) m = _mm256_min_pd(m, _mm256_load_pd(k + 4 * q));
    m = all_lanes_min(m);
    uint64_t lanes = 0;
#pragma GCC unroll 8
    for (int q = 0; q < v; ++q) lanes |= (uint64_t)equal_lanes(_mm256_load_pd(k + 4 * q), m) << (4 * q);
    *pos = __builtin_ctzll(lanes);
    return _mm256_cvtsd_f64(m);
}

static inline __attribute__((target("avx2"), always_inline)) void block_avx2(grains_calendar *c, int32_t b)
{
    int32_t pos;
    double m = first_min_avx2(c->key + (size_t)b * BLOCK, BLOCK / 4, &pos);
    set_in_group(c->block_min, b, m);
    c->block_arg[b] = b * BLOCK + pos;
}

/* The earliest of the block minima and its block (the first among equal ones): the
 * scan unrolled for each count of vectors (a switch on a count fixed at init: always
 * predicted). */
static inline __attribute__((target("avx2"), always_inline)) double top_block_avx2(const grains_calendar *c,
                                                                                     int32_t *block)
{
    const double *t = c->block_min;
    switch ((uint32_t)c->top_len / 4) {
    case 1: return first_min_avx2(t, 1, block);
    case 2: return first_min_avx2(t, 2, block);
    case 3: return first_min_avx2(t, 3, block);
    case 4: return first_min_avx2(t, 4, block);
    case 5: return first_min_avx2(t, 5, block);
    case 6: return first_min_avx2(t, 6, block);
    case 7: return first_min_avx2(t, 7, block);
    default: return first_min_avx2(t, 8, block);
    }
}

static inline __attribute__((target("avx2"), always_inline)) void top_avx2(grains_calendar *c)
{
    int32_t block;
    top_block_avx2(c, &block);
    c->top = c->block_arg[block];
}

/* The earliest particle's key is about to change: the earliest of the other blocks'
 * minima (block b's set to +inf for the scan, then restored) and the earliest of block
 * b without the earliest particle (its key likewise), neither depending on the new key. */
static __attribute__((target("avx2"))) void blocks_prepare_avx2(grains_calendar *c)
{
    const int32_t top = c->top, b = (int32_t)((uint32_t)top / BLOCK);
    const double top_key = c->key[top];
    int32_t other, lane;
    set_in_group(c->block_min, b, INFINITY);
    c->prep_other_min = top_block_avx2(c, &other);
    set_in_group(c->block_min, b, top_key);
    set_in_group(c->key, top, INFINITY);
    c->prep_rest_min = first_min_avx2(c->key + (size_t)b * BLOCK, BLOCK / 4, &lane);
    set_in_group(c->key, top, top_key);
    c->prep_other = other;
    c->prep_rest_lane = lane;
    c->prep_top = top;
}

/* Only block b changed. The earliest particle's change after
 * blocks_prepare_avx2: block b's new minimum is the earlier of the new
 * key and the rest of the block (ties to the lower lane), the earliest overall the
 * earlier of that and the other blocks' (ties to the lower block). Else, if the
 * earliest particle was elsewhere, its block's minimum is as it was: the new earliest
 * is the earlier of it and block b's (no scan of the minima; most kicked disks and
 * collision partners). If it was in block b, block b's new minimum is still the
 * earliest when not later than the old earliest key (the other blocks hold no earlier
 * key, and equal keys only at higher indices), unless it is the earliest disk whose key
 * grew: then the earliest is the earlier of block b's new minimum and the earliest of
 * the other blocks, whose scan (block b's minimum set to +inf first) does not wait for
 * block b's: the two scans overlap. The next event waits for this update, so its
 * latency counts (docs/performance.md). */
static __attribute__((target("avx2"))) void blocks_update_avx2(grains_calendar *c, int32_t i, double key)
{
    key += 0.0; /* (-0.0 as +0.0) */
    const int32_t prepared = c->prep_top;
    c->prep_top = -1;
    if (key == c->key[i]) return; /* the same (key, index) order (central-disc: most kicked disks) */
    const int32_t b = (int32_t)((uint32_t)i / BLOCK) /* (i >= 0: a shift) */, top = c->top;
    const double top_key = c->key[top]; /* (before the store: i may be top) */
    set_in_group(c->key, i, key);
    if (i == prepared) {
        const int32_t lane = i & (BLOCK - 1);
        const int take = key < c->prep_rest_min || (key == c->prep_rest_min && lane < c->prep_rest_lane);
        const double bmin = take ? key : c->prep_rest_min;
        const int32_t barg = b * BLOCK + (take ? lane : c->prep_rest_lane), other = c->prep_other;
        const double omin = c->prep_other_min;
        set_in_group(c->block_min, b, bmin);
        c->block_arg[b] = barg;
        c->top = bmin < omin || (bmin == omin && b < other) ? barg : c->block_arg[other];
        return;
    }
    const int top_here = (int32_t)((uint32_t)top / BLOCK) == b;
    if (i == top && key > top_key) {
        set_in_group(c->block_min, b, INFINITY);
        int32_t other, pos;
        const double omin = top_block_avx2(c, &other);
        const double bmin = first_min_avx2(c->key + (size_t)b * BLOCK, BLOCK / 4, &pos);
        set_in_group(c->block_min, b, bmin);
        c->block_arg[b] = b * BLOCK + pos;
        c->top = bmin < omin || (bmin == omin && b < other) ? b * BLOCK + pos : c->block_arg[other];
        return;
    }
    block_avx2(c, b);
    const double bmin = c->block_min[b];
    const int32_t barg = c->block_arg[b];
    if (!top_here) c->top = bmin < top_key || (bmin == top_key && barg < top) ? barg : top;
    else c->top = barg; /* (the earliest's block, its key not later than the earliest key before) */
}

static __attribute__((target("avx2"))) void rebuild_avx2(grains_calendar *c)
{
    c->prep_top = -1;
    for (int32_t b = 0; b < c->blocks; ++b) block_avx2(c, b);
    top_avx2(c);
}
#else
static void blocks_update(grains_calendar *c, int32_t i, double key);
static int avx2_available(void) { return 0; }
static void blocks_update_avx2(grains_calendar *c, int32_t i, double key)
{
    blocks_update(c, i, key);
}
static void rebuild_avx2(grains_calendar *c) { (void)c; }
static void blocks_prepare_avx2(grains_calendar *c) { (void)c; }
#endif

static void blocks_rebuild(grains_calendar *c)
{
    if (c->blocks_avx2) {
        rebuild_avx2(c);
        return;
    }
    for (int32_t b = 0; b < c->blocks; ++b) block_scalar(c, b);
    top_scalar(c);
}

static int blocks_init(grains_calendar *c, int32_t n)
{
    if (n > GRAINS_CALENDAR_BLOCKS_MAX) return -1;
    int32_t blocks = n > 0 ? (n + BLOCK - 1) / BLOCK : 1;
    int32_t top_len = (blocks + 3) & ~3; /* <= 32 */
    *c = (grains_calendar){.n = n, .use_blocks = 1, .blocks_avx2 = avx2_available(), .blocks = blocks,
                           .top_len = top_len, .prep_top = -1};
    /* (32-byte aligned for the vector loads; both sizes are multiples of 32) */
    c->key = aligned_alloc(32, sizeof *c->key * (size_t)blocks * BLOCK);
    c->block_min = aligned_alloc(32, sizeof *c->block_min * (size_t)top_len);
    c->block_arg = malloc(sizeof *c->block_arg * (size_t)top_len);
    if (!c->key || !c->block_min || !c->block_arg) return -1;
    for (int32_t i = 0; i < blocks * BLOCK; ++i) c->key[i] = INFINITY; /* padding: never first */
    for (int32_t b = 0; b < top_len; ++b) {
        c->block_min[b] = INFINITY;
        c->block_arg[b] = b * BLOCK;
    }
    blocks_rebuild(c);
    return 0;
}

static void blocks_update(grains_calendar *c, int32_t i, double key)
{
    key += 0.0; /* (-0.0 as +0.0) */
    if (key == c->key[i]) return; /* the same (key, index) order */
    c->key[i] = key;
    block_scalar(c, i / BLOCK);
    top_scalar(c);
}

/* ---- the bucketed form (larger n) ---- */

enum { IN_RING = -1, NOWHERE = -2 };

/* floor(key / w) for key >= 0; huge keys share one far bucket (ordered in the heap
 * by their keys when it is reached). */
static inline int64_t bucket_of(const grains_calendar *c, double key)
{
    double q = key * c->inv_width;
    return q < 4e18 ? (int64_t)q : (int64_t)4e18;
}

/* a before b: earlier key, then lower index */
static inline int before(const grains_calendar *c, int32_t a, int32_t b)
{
    double ka = c->key[a], kb = c->key[b];
    return ka < kb || (ka == kb && a < b);
}

static void sift_up(grains_calendar *c, int32_t pos)
{
    int32_t *h = c->heap, i = h[pos];
    while (pos > 0) {
        int32_t up = (pos - 1) >> 1;
        if (!before(c, i, h[up])) break;
        h[pos] = h[up];
        c->where[h[pos]] = pos;
        pos = up;
    }
    h[pos] = i;
    c->where[i] = pos;
}

static void sift_down(grains_calendar *c, int32_t pos)
{
    int32_t *h = c->heap, i = h[pos], n = c->heap_n;
    for (;;) {
        int32_t k = 2 * pos + 1;
        if (k >= n) break;
        if (k + 1 < n && before(c, h[k + 1], h[k])) ++k;
        if (!before(c, h[k], i)) break;
        h[pos] = h[k];
        c->where[h[pos]] = pos;
        pos = k;
    }
    h[pos] = i;
    c->where[i] = pos;
}

static void heap_push(grains_calendar *c, int32_t i)
{
    c->heap[c->heap_n] = i;
    sift_up(c, c->heap_n++);
}

static void heap_remove(grains_calendar *c, int32_t pos)
{
    int32_t last = c->heap[--c->heap_n];
    if (pos == c->heap_n) return;
    c->heap[pos] = last;
    c->where[last] = pos;
    if (pos > 0 && before(c, last, c->heap[(pos - 1) >> 1])) sift_up(c, pos);
    else sift_down(c, pos);
}

static void ring_link(grains_calendar *c, int32_t i, int64_t b)
{
    int32_t slot = (int32_t)(b & (c->nb - 1));
    c->next[i] = c->head[slot];
    c->head[slot] = i;
    c->where[i] = IN_RING;
    c->ring_count++;
}

/* Singly linked: the slot's list is walked to i (lists hold about one key). */
static void ring_unlink(grains_calendar *c, int32_t i, int64_t b)
{
    int32_t *link = &c->head[b & (c->nb - 1)];
    while (*link != i) link = &c->next[*link];
    *link = c->next[i];
    c->ring_count--;
}

/* Put particle i (not stored anywhere) where its key belongs. */
static void place(grains_calendar *c, int32_t i)
{
    double key = c->key[i];
    if (key == INFINITY) { c->where[i] = NOWHERE; return; }
    int64_t b = bucket_of(c, key);
    if (b <= c->cur) heap_push(c, i);
    else ring_link(c, i, b);
}

/* The heap is empty: move on to the next bucket holding keys and load them. After a
 * full turn of the ring without one (sparse far future), jump to the earliest. */
static void load(grains_calendar *c)
{
    int32_t steps = 0;
    while (c->heap_n == 0 && c->ring_count > 0) {
        if (++steps > c->nb) {
            int64_t first = INT64_MAX;
            for (int32_t s = 0; s < c->nb; ++s)
                for (int32_t j = c->head[s]; j >= 0; j = c->next[j]) {
                    int64_t b = bucket_of(c, c->key[j]);
                    if (b < first) first = b;
                }
            c->cur = first - 1;
            steps = 0;
        }
        c->cur++;
        int32_t slot = (int32_t)(c->cur & (c->nb - 1));
        for (int32_t *link = &c->head[slot]; *link >= 0;) {
            int32_t j = *link;
            if (bucket_of(c, c->key[j]) <= c->cur) {
                *link = c->next[j]; /* unlinked where it is found */
                c->ring_count--;
                heap_push(c, j);
            } else {
                link = &c->next[j];
            }
        }
        c->empty_steps += c->heap_n == 0;
    }
    c->loads++;
    c->loaded += c->heap_n;
}

/* Width from the keys: about two keys per bucket at the front, where the density of
 * pending times is about n_finite / (mean of key - min key). */
static void estimate_width(grains_calendar *c)
{
    double tmin = INFINITY, sum = 0.0;
    int32_t nf = 0;
    for (int32_t i = 0; i < c->n; ++i)
        if (c->key[i] < tmin) tmin = c->key[i];
    for (int32_t i = 0; i < c->n; ++i)
        if (c->key[i] < INFINITY) { sum += c->key[i] - tmin; ++nf; }
    if (nf == 0) return;
    double w = sum > 0.0 ? 2.0 * sum / ((double)nf * nf) : 1.0;
    if (!(w > 1e-300)) w = 1e-300;
    c->width = w;
    c->inv_width = 1.0 / w;
    c->tuned = 1;
}

static void rebuild_with_width(grains_calendar *c)
{
    for (int32_t s = 0; s < c->nb; ++s) c->head[s] = -1;
    c->heap_n = 0;
    c->ring_count = 0;
    double tmin = INFINITY;
    for (int32_t i = 0; i < c->n; ++i)
        if (c->key[i] < tmin) tmin = c->key[i];
    c->cur = tmin < INFINITY ? bucket_of(c, tmin) : 0;
    for (int32_t i = 0; i < c->n; ++i) place(c, i);
    if (c->heap_n == 0) load(c);
    c->updates = c->empty_steps = c->loads = c->loaded = 0;
}

void grains_calendar_rebuild(grains_calendar *c)
{
    if (c->use_blocks) {
        blocks_rebuild(c);
        return;
    }
    if (!c->tuned) estimate_width(c);
    rebuild_with_width(c);
    c->top = c->heap_n > 0 ? c->heap[0] : 0;
}

int grains_calendar_init(grains_calendar *c, int32_t n)
{
    if (n <= GRAINS_CALENDAR_BLOCKS_MAX) {
        if (blocks_init(c, n) == 0) return 0;
        grains_calendar_free(c);
        return -1;
    }
    int32_t nb = 2;
    while (nb < n) nb *= 2;
    *c = (grains_calendar){.n = n, .nb = nb, .width = 1.0, .inv_width = 1.0};
    c->key = malloc(sizeof *c->key * (size_t)n);
    c->head = malloc(sizeof *c->head * (size_t)nb);
    c->next = malloc(sizeof *c->next * (size_t)n);
    c->where = malloc(sizeof *c->where * (size_t)n);
    c->heap = malloc(sizeof *c->heap * (size_t)n);
    if (!c->key || !c->head || !c->next || !c->where || !c->heap) {
        grains_calendar_free(c);
        return -1;
    }
    for (int32_t i = 0; i < n; ++i) c->key[i] = INFINITY;
    rebuild_with_width(c);
    c->top = c->heap_n > 0 ? c->heap[0] : 0;
    return 0;
}

void grains_calendar_free(grains_calendar *c)
{
    free(c->key);
    free(c->head);
    free(c->next);
    free(c->where);
    free(c->heap);
    free(c->block_min);
    free(c->block_arg);
    c->key = c->block_min = NULL;
    c->head = c->next = c->where = c->heap = c->block_arg = NULL;
}

size_t grains_calendar_bytes(const grains_calendar *c)
{
    if (c->use_blocks)
        return (size_t)c->blocks * GRAINS_CALENDAR_BLOCK * sizeof *c->key +
               (size_t)c->top_len * (sizeof *c->block_min + sizeof *c->block_arg);
    return (size_t)c->n * (sizeof *c->key + 3 * sizeof(int32_t)) + (size_t)c->nb * sizeof *c->head;
}

/* Every 4n changes, compare the cost with its ideal (a couple of keys per load, few
 * empty buckets) and rescale the width by 4 if far off. */
static void maybe_retune(grains_calendar *c)
{
    if (c->updates < 4 * (int64_t)c->n + 4096 || c->loads == 0) return;
    double per_load = (double)c->loaded / (double)c->loads;
    double empty = (double)c->empty_steps / (double)c->loads;
    double scale = per_load > 16.0 ? 0.25 : empty > 4.0 ? 4.0 : 1.0;
    if (scale == 1.0) {
        c->updates = c->empty_steps = c->loads = c->loaded = 0;
        return;
    }
    c->width *= scale;
    c->inv_width = 1.0 / c->width;
    rebuild_with_width(c);
}

/* The bucketed form's update: a function of its own, so that the blocked form's calls
 * (grains_calendar_update) do not save this one's registers. */
static __attribute__((noinline)) void update_buckets(grains_calendar *c, int32_t i, double key)
{
    int32_t w = c->where[i];
    if (w >= 0) {
        if (key < INFINITY && bucket_of(c, key) <= c->cur) {
            /* stays in the heap */
            double old = c->key[i];
            c->key[i] = key;
            if (key < old) sift_up(c, w); else sift_down(c, w);
        } else {
            heap_remove(c, w);
            c->key[i] = key;
            place(c, i);
        }
    } else if (w == IN_RING) {
        int64_t ob = bucket_of(c, c->key[i]);
        if (key < INFINITY && bucket_of(c, key) == ob) c->key[i] = key; /* same unordered list */
        else {
            ring_unlink(c, i, ob);
            c->key[i] = key;
            place(c, i);
        }
    } else {
        c->key[i] = key;
        place(c, i);
    }
    if (c->heap_n == 0) load(c);
    if (++c->updates >= 4 * (int64_t)c->n + 4096) maybe_retune(c);
    c->top = c->heap_n > 0 ? c->heap[0] : 0;
}

void grains_calendar_prepare_top_change(grains_calendar *c)
{
    if (c->use_blocks && c->blocks_avx2) blocks_prepare_avx2(c);
}

void grains_calendar_update(grains_calendar *c, int32_t i, double key)
{
    if (!c->use_blocks) update_buckets(c, i, key);
    else if (c->blocks_avx2) blocks_update_avx2(c, i, key);
    else blocks_update(c, i, key);
}
