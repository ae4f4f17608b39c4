/* The neighbour-scan kernel (private to the engine): the pair test of one disk (a)
 * against candidate disks, keeping a's earliest pair event.
 *
 * scan_candidates_scalar is the simple form; scan_candidates_avx2 (scan_avx2.c) tests
 * four candidates at once with the same IEEE operations in the same order, so both give
 * the same bits (test_engine_scan compares them on random candidates). The scan is about half of all the
 * engine's time, and a scalar test costs a square root and a division whose latency
 * (~35 cycles) the four lanes share. */
#ifndef GRAINS_ENGINE_SCAN_H
#define GRAINS_ENGINE_SCAN_H

#include <math.h>
#include <stdint.h>

#include "engine_internal.h"
#include "grains/kinematics.h"

typedef struct pair_scan {
    double ax, ay, avx, avy;  /* a at sim->time */
    double now, horizon, s;
    int32_t i, exclude;       /* a, and a partner to skip (-1: none) */
    int symmetric;            /* 1: a contact is also kept by the candidate if earlier than its own */
    uint32_t acount;
    double best;              /* a's earliest pair event so far */
    int32_t best_j;
    uint32_t best_count;
} pair_scan;

/* Absolute time of the next contact of a with disk j (image shifted by (sx, sy)), or
 * INFINITY: receding, missing, a itself, the excluded partner, or beyond the horizon. */
static inline double scan_pair_time(const grains_sim *sim, const pair_scan *ps, int32_t j, double sx, double sy)
{
    const grains_particle *b = &sim->p[j];
    double dtb = ps->now - b->t;
    grains_vec2 dr = vec2((ps->ax - (b->x + b->vx * dtb)) + sx, (ps->ay - (b->y + b->vy * dtb)) + sy);
    grains_vec2 dv = vec2(ps->avx - b->vx, ps->avy - b->vy);
    double t = ps->now + pair_contact_time_branchless(dr, dv, ps->s);
    int skip = (j == ps->i) | (j == ps->exclude) | !(t <= ps->horizon);
    return skip ? INFINITY : t;
}

/* scan_pair_time with a branch past the square root and the division when the pair
 * recedes or misses: for the sparse scans, whose few candidates per disk leave the
 * latency of those two exposed, while most pairs miss (the branch is mostly not taken).
 * A hit computes the same expressions as pair_contact_time_branchless: the same bits. */
static inline double scan_pair_time_early(const grains_sim *sim, const pair_scan *ps, int32_t j, double sx, double sy)
{
    const grains_particle *b = &sim->p[j];
    double dtb = ps->now - b->t;
    grains_vec2 dr = vec2((ps->ax - (b->x + b->vx * dtb)) + sx, (ps->ay - (b->y + b->vy * dtb)) + sy);
    grains_vec2 dv = vec2(ps->avx - b->vx, ps->avy - b->vy);
    double bb = dr.x * dv.x + dr.y * dv.y;
    double r2 = dr.x * dr.x + dr.y * dr.y;
    double c = r2 - ps->s * ps->s;
    double v2 = dv.x * dv.x + dv.y * dv.y;
    double d = bb * bb - v2 * c;
    if (!((bb < 0.0) & ((c <= 0.0) | (d > 0.0))) | (j == ps->i) | (j == ps->exclude)) return INFINITY;
    double t = c / (-bb + sqrt(d));
    t = ps->now + (c <= 0.0 ? 0.0 : t);
    return t <= ps->horizon ? t : INFINITY;
}

/* A contact at time t with j: keep it if it is a's earliest so far (and, in a
 * symmetric scan, j's). */
static inline void scan_pair_apply(grains_sim *sim, pair_scan *ps, int32_t j, double t)
{
    grains_particle *b = &sim->p[j];
    if (t < ps->best) { ps->best = t; ps->best_j = j; ps->best_count = b->count; }
    if (ps->symmetric && t < b->pair_time) {
        b->pair_time = t;
        b->partner = ps->i;
        b->partner_count = ps->acount;
    }
}

/* The second pass of the two-pass kernel (scan_avx2.c): for each
 * candidate whose bit is set in `meets` (the pairs that meet), in candidate order, the
 * rest of pair_contact_time_branchless from the first pass's b, c and d, then
 * scan_pair_time's horizon (beyond it: INFINITY, which changes nothing). */
static inline void scan_apply_meeting(grains_sim *sim, pair_scan *ps, const int32_t *cand, uint64_t meets,
                                      const double *qb, const double *qc, const double *qd)
{
    for (; meets; meets &= meets - 1) {
        const int l = __builtin_ctzll(meets);
        const double c = qc[l];
        double t = c / (-qb[l] + sqrt(qd[l]));
        t = ps->now + (c <= 0.0 ? 0.0 : t);
        if (t <= ps->horizon) scan_pair_apply(sim, ps, cand[l], t);
    }
}

/* a's earliest pair event, if it found one, becomes its prediction */
static inline void scan_keep(grains_sim *sim, const pair_scan *ps)
{
    if (ps->best_j >= 0) {
        grains_particle *a = &sim->p[ps->i];
        a->pair_time = ps->best;
        a->partner = ps->best_j;
        a->partner_count = ps->best_count;
    }
}

static inline pair_scan scan_start(const grains_sim *sim, int32_t i, int32_t exclude, int symmetric)
{
    const grains_particle *a = &sim->p[i];
    const double dta = sim->time - a->t;
    return (pair_scan){.ax = a->x + a->vx * dta, .ay = a->y + a->vy * dta, .avx = a->vx, .avy = a->vy,
                       .now = sim->time, .horizon = sim->horizon, .s = sim->diameter,
                       .i = i, .exclude = exclude, .symmetric = symmetric, .acount = a->count,
                       .best = a->pair_time, .best_j = -1, .best_count = 0};
}

/* The disks of the cells of a's 3x3 block (a in cell (cx, cy)) whose bits are set in
 * `mask` (bit 3 (dy + 1) + dx + 1: increasing cell index), one by one with
 * scan_pair_time_early, in the order of the cells and their slots, then their overflow
 * lists (cells on the grid's edge wrapped, their images shifted); a's earliest kept.
 * For sparse cells, where a four-lane gather costs per cell whether it holds a disk or
 * not. An inner block's occupied cells are read without a branch (their addresses do
 * not wait for a's position, so the loop's branches resolve early: measured faster in
 * time than a branch on each cell's count). */
static inline __attribute__((always_inline)) void scan_block_cells(grains_sim *sim, pair_scan *ps, int32_t cx,
                                                                   int32_t cy, unsigned mask)
{
    static const uint8_t kdx[9] = {0, 1, 2, 0, 1, 2, 0, 1, 2}, kdy[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    const int32_t m = sim->cells_per_side, i = ps->i;
    if ((uint32_t)(cx - 1) < (uint32_t)(m - 2) && (uint32_t)(cy - 1) < (uint32_t)(m - 2)) {
        const grains_cell *r0 = &sim->cells[(cy - 1) * m + cx - 1], *r1 = r0 + m, *r2 = r1 + m;
        const unsigned occupied = (unsigned)(r0[0].count > 0) | (unsigned)(r0[1].count > 0) << 1 |
                                  (unsigned)(r0[2].count > 0) << 2 | (unsigned)(r1[0].count > 0) << 3 |
                                  (unsigned)(r1[1].count > 0) << 4 | (unsigned)(r1[2].count > 0) << 5 |
                                  (unsigned)(r2[0].count > 0) << 6 | (unsigned)(r2[1].count > 0) << 7 |
                                  (unsigned)(r2[2].count > 0) << 8;
        for (mask &= occupied; mask; mask &= mask - 1) {
            const int k = __builtin_ctz(mask);
            const grains_cell *c = r0 + kdy[k] * m + kdx[k];
            const int32_t in_slots = c->count < GRAINS_CELL_SLOTS ? c->count : GRAINS_CELL_SLOTS;
            for (int32_t q = 0; q < in_slots; ++q)
                if (c->slot[q] != i) scan_pair_apply(sim, ps, c->slot[q], scan_pair_time_early(sim, ps, c->slot[q], 0.0, 0.0));
            for (int32_t j = c->overflow; j >= 0; j = sim->p[j].cell_next)
                if (j != i) scan_pair_apply(sim, ps, j, scan_pair_time_early(sim, ps, j, 0.0, 0.0));
        }
    } else
        for (; mask; mask &= mask - 1) {
            const int k = __builtin_ctz(mask);
            double sx, sy;
            int32_t cur, c = wrap_cell(sim, cx + kdx[k] - 1, cy + kdy[k] - 1, &sx, &sy);
            if (c < 0 || sim->cells[c].count == 0) continue;
            for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur))
                scan_pair_apply(sim, ps, j, scan_pair_time_early(sim, ps, j, sx, sy));
        }
    scan_keep(sim, ps);
}

/* Test cand[0 .. nc-1] (images shifted by csx[q], csy[q]). nc is a multiple of 4 (the
 * caller pads with a itself, which never hits). */
static inline void scan_candidates_scalar(grains_sim *sim, pair_scan *ps, const int32_t *cand,
                                          const double *csx, const double *csy, int nc)
{
    for (int q = 0; q < nc; ++q) scan_pair_apply(sim, ps, cand[q], scan_pair_time(sim, ps, cand[q], csx[q], csy[q]));
}

/* 1 if this machine runs scan_candidates_avx2: decided once, at start-up (libgcc's CPU
 * model, filled by its constructor; a load and a test here). */
static inline int grains_cpu_avx2(void)
{
#if defined(__x86_64__) && defined(__GNUC__)
    return __builtin_cpu_supports("avx2");
#else
    return 0;
#endif
}

/* The four-lane kernel (scan_avx2.c) in two passes: the pair quantities of every
 * candidate, then the square root and the division for the pairs that meet only, in
 * candidate order; the same bits as scan_candidates_scalar. nc a multiple of 4. */
void scan_candidates_avx2(grains_sim *sim, pair_scan *ps, const int32_t *cand, const double *csx,
                          const double *csy, int nc);

/* The kernel this machine runs. nc a multiple of 4. */
static inline void scan_kernel(grains_sim *sim, pair_scan *ps, const int32_t *cand, const double *csx,
                               const double *csy, int nc)
{
    if (grains_cpu_avx2()) scan_candidates_avx2(sim, ps, cand, csx, csy, nc);
    else scan_candidates_scalar(sim, ps, cand, csx, csy, nc);
}

#endif
