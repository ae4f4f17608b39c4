/* Predictions: a disk's next cell crossing or wall contact, and its pair events
 * through the cell scans (scan.h's kernels) or the neighbour lists; every prediction at
 * once. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"
#include "grains/kinematics.h"
#include "neighbour.h"
#include "scan.h"

#if defined(__SSE2__)
#include <emmintrin.h>
/* predict_local's cell crossing without a branch on the velocity's signs (a disk's
 * direction is a coin flip for the branch predictor), both axes in the two lanes of
 * SSE2 vectors: the wall ahead selected by masks ((lo + w) for v > 0, lo for v < 0),
 * t = (wall - x) / v per lane (the same IEEE operations on the same values as the
 * branching form), +inf where there is no wall ahead (v = 0, or the circle box's grid
 * edge: open_up / open_down say whether the cell above / below exists). Then y only if
 * strictly earlier than x (min_sd(ty, tx) is ty < tx ? ty : tx), and the kind from a
 * table indexed by the lanes' signs, finiteness and that choice (a time of +inf, from a
 * speed so small that it overflows, leaves NONE, as in the branching form). */
static inline double crossing_branch_free(grains_vec2 x, const grains_particle *p, double lo_x, double lo_y, double w,
                                          int periodic, int32_t cx, int32_t cy, int32_t m, int *kind)
{
    const __m128d v = _mm_set_pd(p->vy, p->vx), pos = _mm_set_pd(x.y, x.x), lo = _mm_set_pd(lo_y, lo_x);
    const __m128d up = _mm_cmpgt_pd(v, _mm_setzero_pd()), down = _mm_cmplt_pd(v, _mm_setzero_pd());
    const __m128d hi = _mm_add_pd(lo, _mm_set1_pd(w));
    const __m128d wall = _mm_or_pd(_mm_and_pd(up, hi), _mm_andnot_pd(up, lo));
    const __m128d t = _mm_div_pd(_mm_sub_pd(wall, pos), v);
    const __m128d open_up = _mm_castsi128_pd(_mm_set_epi64x((periodic | (cy + 1 < m)) ? -1 : 0, (periodic | (cx + 1 < m)) ? -1 : 0));
    const __m128d open_down = _mm_castsi128_pd(_mm_set_epi64x((periodic | (cy > 0)) ? -1 : 0, (periodic | (cx > 0)) ? -1 : 0));
    const __m128d ahead = _mm_or_pd(_mm_and_pd(up, open_up), _mm_and_pd(down, open_down));
    const __m128d inf = _mm_set1_pd(INFINITY);
    const __m128d tt = _mm_or_pd(_mm_and_pd(ahead, t), _mm_andnot_pd(ahead, inf)); /* [tx, ty] */
    const __m128d ty = _mm_unpackhi_pd(tt, tt);
    const __m128d best = _mm_min_sd(ty, tt); /* ty < tx ? ty : tx */
    const int up_bits = _mm_movemask_pd(up), finite_bits = _mm_movemask_pd(_mm_cmplt_pd(tt, inf));
    const int y_first = _mm_movemask_pd(_mm_cmplt_sd(ty, tt)) & 1;
    /* index: bit 0 x up, bit 1 y up, bit 2 x finite, bit 3 y finite, bit 4 y first */
    static const signed char kinds[32] = {
        GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,
        GRAINS_LOCAL_XMINUS, GRAINS_LOCAL_XPLUS,  GRAINS_LOCAL_XMINUS, GRAINS_LOCAL_XPLUS,
        GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,
        GRAINS_LOCAL_XMINUS, GRAINS_LOCAL_XPLUS,  GRAINS_LOCAL_XMINUS, GRAINS_LOCAL_XPLUS,
        GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,
        GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,   GRAINS_LOCAL_NONE,
        GRAINS_LOCAL_YMINUS, GRAINS_LOCAL_YMINUS, GRAINS_LOCAL_YPLUS,  GRAINS_LOCAL_YPLUS,
        GRAINS_LOCAL_YMINUS, GRAINS_LOCAL_YMINUS, GRAINS_LOCAL_YPLUS,  GRAINS_LOCAL_YPLUS};
    *kind = kinds[up_bits | finite_bits << 2 | y_first << 4];
    return _mm_cvtsd_f64(best);
}
#endif

/* Next cell crossing (and, in the circle box, wall contact) of disk i, in cell (cx, cy),
 * from the current time. */
void grains_engine_predict_local(grains_sim *sim, int32_t i, int32_t cx, int32_t cy)
{
    grains_particle *p = &sim->p[i];
    grains_vec2 x = position_at(p, sim->time);
    int32_t m = sim->cells_per_side;
    double w = sim->cell_width;
    double best = INFINITY;
    int kind = GRAINS_LOCAL_NONE;
    if (m > 1) {
        double lo_x = sim->cell_origin + cx * w, lo_y = sim->cell_origin + cy * w;
        /* In the circle box the outer cells have no outer neighbour: the wall comes first. */
        int periodic = sim->box == GRAINS_BOX_PERIODIC;
#if defined(__SSE2__)
        best = crossing_branch_free(x, p, lo_x, lo_y, w, periodic, cx, cy, m, &kind);
#else
        { /* the branching form (machines without SSE2): the same divisions and choices */
            double t;
            if (p->vx > 0.0 && (periodic || cx + 1 < m)) {
                t = (lo_x + w - x.x) / p->vx;
                if (t < best) { best = t; kind = GRAINS_LOCAL_XPLUS; }
            } else if (p->vx < 0.0 && (periodic || cx > 0)) {
                t = (lo_x - x.x) / p->vx;
                if (t < best) { best = t; kind = GRAINS_LOCAL_XMINUS; }
            }
            if (p->vy > 0.0 && (periodic || cy + 1 < m)) {
                t = (lo_y + w - x.y) / p->vy;
                if (t < best) { best = t; kind = GRAINS_LOCAL_YPLUS; }
            } else if (p->vy < 0.0 && (periodic || cy > 0)) {
                t = (lo_y - x.y) / p->vy;
                if (t < best) { best = t; kind = GRAINS_LOCAL_YMINUS; }
            }
        }
#endif
        if (best < 0.0) best = 0.0; /* round-off: already on the boundary */
    }
    if (sim->box == GRAINS_BOX_CIRCLE) {
        /* (a mixture's disk: its own R - r_i) */
        double rw = sim->mixture ? sim->size - grains_sim_disk_radius(sim, i) : sim->wall_radius;
        double t = circle_wall_contact_time(x, vec2(p->vx, p->vy), rw);
        if (t <= best) { best = t; kind = GRAINS_LOCAL_WALL; }
    }
    double at = sim->time + best;
    if (at > sim->horizon) { at = INFINITY; kind = GRAINS_LOCAL_NONE; }
    sim->loc[i].local_time = at;
    sim->loc[i].local_kind = kind;
}


/* A scan's candidates: the slots of up to 9 cells, then the overflow disks of crowded
 * cells in the same buffer, flushed through the kernel when it fills (a state with many
 * disks in a cell). */
enum { INNER_BUF = 9 * GRAINS_CELL_SLOTS + 64 };

/* image shifts of cells that need no wrap: +0.0, as wrap_cell gives them */
static const double no_shift[INNER_BUF + 4];

/* The disks' states fit in L1 (32 KB): prefetching a scan's candidates gains nothing
 * and costs an instruction per candidate (N = 350: 22 KB). */
static inline int state_in_l1(const grains_sim *sim) { return (size_t)sim->n * sizeof(grains_particle) <= 32768u; }

/* Disk a (ps) against the disks of the cells col[k] + row[r] (k < ncol, r < nrow): the
 * cells' slots row by row (fixed-size copies, the count advanced by the slots in use:
 * no branch per cell), then their overflow lists in that order, all through the kernel
 * (the overflow disks tested one by one were 24% of a wall-0.02 run, whose dense centre
 * holds ~7 disks a cell), padded to a multiple of 4 with a itself (never a hit); a's
 * earliest kept. `wrapped`: each candidate's image shift (sx[k], sy[r]) stored, two
 * lanes at a time; else none is (no_shift: the +0.0 wrap_cell gives cells that do not
 * wrap). Inlined with constant shapes (the 3x3 block, a crossing's new row or column).
 * The same pairs in the same order and the same IEEE operations (scan.h), so the same
 * bits whatever the shape: test_engine_scan compares the scans with the reference
 * prediction (a 3x3 scan by the scalar pair test) event by event, in crowded cells of
 * both boxes. (Testing a crossing's ~3 candidates one by one with scan_pair_time_early
 * instead of the kernel was no faster: docs/performance.md.) */
static inline __attribute__((always_inline)) void scan_gathered(grains_sim *sim, pair_scan *ps, const int32_t *col,
                                                                const double *sx, const int32_t *row,
                                                                const double *sy, int ncol, int nrow, int wrapped,
                                                                int prefetch)
{
    int32_t cand[INNER_BUF + 4], over[9];
    double csx[INNER_BUF + 4], csy[INNER_BUF + 4], over_sx[9], over_sy[9];
    int nc = 0, no = 0;
#pragma GCC unroll 3
    for (int r = 0; r < nrow; ++r) {
#pragma GCC unroll 3
        for (int k = 0; k < ncol; ++k) {
            const grains_cell *cell = &sim->cells[col[k] + row[r]];
            memcpy(cand + nc, cell->slot, sizeof cell->slot);
            if (wrapped) {
#if defined(__SSE2__) && GRAINS_CELL_SLOTS == 4
                const __m128d vx = _mm_set1_pd(sx[k]), vy = _mm_set1_pd(sy[r]);
                _mm_storeu_pd(csx + nc, vx);
                _mm_storeu_pd(csx + nc + 2, vx);
                _mm_storeu_pd(csy + nc, vy);
                _mm_storeu_pd(csy + nc + 2, vy);
#else
                for (int q = 0; q < GRAINS_CELL_SLOTS; ++q) { csx[nc + q] = sx[k]; csy[nc + q] = sy[r]; }
#endif
                over_sx[no] = sx[k];
                over_sy[no] = sy[r];
            }
            nc += cell->count < GRAINS_CELL_SLOTS ? cell->count : GRAINS_CELL_SLOTS;
            over[no] = cell->overflow;
            no += cell->overflow >= 0;
        }
    }
    const grains_particle *P = sim->p;
    const double *xs = wrapped ? csx : no_shift, *ys = wrapped ? csy : no_shift;
    if (prefetch && !state_in_l1(sim))
        for (int q = 0; q < nc; ++q) __builtin_prefetch(&P[cand[q]]);
    for (int q = 0; q < no; ++q)
        for (int32_t j = over[q]; j >= 0; j = P[j].cell_next) {
            cand[nc] = j;
            if (wrapped) csx[nc] = over_sx[q], csy[nc] = over_sy[q];
            if (++nc == INNER_BUF) {
                scan_kernel(sim, ps, cand, xs, ys, nc); /* INNER_BUF: a multiple of 4 */
                nc = 0;
            }
        }
    /* padding to a multiple of 4: a itself (never a hit), three lanes written without a loop */
    for (int q = 0; q < 3; ++q) {
        cand[nc + q] = ps->i;
        if (wrapped) csx[nc + q] = csy[nc + q] = 0.0;
    }
    if (nc > 0) scan_kernel(sim, ps, cand, xs, ys, (nc + 3) & ~3);
    scan_keep(sim, ps);
}

/* scan_cells where some cell of the range is on the grid's edge: in the periodic box
 * the three columns' wrapped indexes and x shifts and the three rows' offsets and y
 * shifts found once per scan without a branch (only cx - 1 and cx + 1 can wrap:
 * cx - 1 < 0 gives m - 1 and the shift +L, cx + 1 >= m gives 0 and -L, else +0.0:
 * wrap_cell's values); in the circle box the columns and rows outside the grid left
 * out. */
static void scan_cells_wrapped(grains_sim *sim, pair_scan *ps, int32_t cx, int32_t cy,
                               int dx0, int dx1, int dy0, int dy1)
{
    const int32_t m = sim->cells_per_side;
    const double L = sim->size;
    const int x_low = cx == 0, x_high = cx == m - 1, y_low = cy == 0, y_high = cy == m - 1;
    int32_t col[3] = {x_low ? m - 1 : cx - 1, cx, x_high ? 0 : cx + 1};
    int32_t row[3] = {(y_low ? m - 1 : cy - 1) * m, cy * m, (y_high ? 0 : cy + 1) * m};
    double sx[3] = {x_low ? L : 0.0, 0.0, x_high ? -L : 0.0};
    double sy[3] = {y_low ? L : 0.0, 0.0, y_high ? -L : 0.0};
    if (sim->box != GRAINS_BOX_PERIODIC) {
        /* the circle box: the columns and rows outside the grid left out, no shifts */
        dx0 += x_low && dx0 < 0;
        dx1 -= x_high && dx1 > 0;
        dy0 += y_low && dy0 < 0;
        dy1 -= y_high && dy1 > 0;
        sx[0] = sx[2] = sy[0] = sy[2] = 0.0;
    }
    if (dx0 == -1 && dx1 == 1 && dy0 == -1 && dy1 == 1)
        scan_gathered(sim, ps, col, sx, row, sy, 3, 3, 1, 1);
    else if (dx0 <= dx1 && dy0 <= dy1)
        scan_gathered(sim, ps, col + (dx0 + 1), sx + (dx0 + 1), row + (dy0 + 1), sy + (dy0 + 1), dx1 - dx0 + 1,
                      dy1 - dy0 + 1, 1, 1);
}

/* A mixture's scan (grains_sim_sizes_differ): disk i against every disk of the cells [cx+dx0,
 * cx+dx1] x [cy+dy0, cy+dy1] except i and `exclude`, each pair at its own contact distance
 * r_i + r_j (the cells are at least the largest diameter wide, so every partner is in
 * them), one by one through pair_contact_time_branchless; the earliest kept if earlier
 * than i's prediction. The single-species scans keep one contact distance. */
static void scan_cells_mixture(grains_sim *sim, int32_t i, int32_t exclude, int32_t cx, int32_t cy, int dx0, int dx1,
                               int dy0, int dy1)
{
    pair_scan ps = scan_start(sim, i, exclude, 0);
    const double ri = grains_sim_disk_radius(sim, i);
    for (int dy = dy0; dy <= dy1; ++dy)
        for (int dx = dx0; dx <= dx1; ++dx) {
            double sx, sy;
            int32_t cur, c = wrap_cell(sim, cx + dx, cy + dy, &sx, &sy);
            if (c < 0 || sim->cells[c].count == 0) continue;
            for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur)) {
                if (j == i || j == exclude) continue;
                const grains_particle *b = &sim->p[j];
                double dtb = ps.now - b->t;
                grains_vec2 dr = vec2((ps.ax - (b->x + b->vx * dtb)) + sx, (ps.ay - (b->y + b->vy * dtb)) + sy);
                grains_vec2 dv = vec2(ps.avx - b->vx, ps.avy - b->vy);
                double t = ps.now + pair_contact_time_branchless(dr, dv, ri + grains_sim_disk_radius(sim, j));
                if (t <= ps.horizon) scan_pair_apply(sim, &ps, j, t);
            }
        }
    scan_keep(sim, &ps);
}

/* Pair predictions of disk i (in cell (cx, cy)) against every disk in the cells
 * [cx+dx0, cx+dx1] x [cy+dy0, cy+dy1] except i and `exclude`. The earliest is kept as
 * i's prediction if earlier than its current one. Nothing is written to the other
 * disks ("cross-registration" is not needed, and leaving it out saves a calendar
 * update per registration and the stale events it creates): take the earliest future
 * collision, of a and b at T. The last time either of them changed velocity, or one
 * came within the other's 3x3 cells by a crossing, that one scanned the other and
 * found T; its own prediction has been <= T since, unless its partner changed velocity
 * first, and then the stale event (<= T) rescans it and finds T again. So the calendar
 * always holds a key <= T, and no collision is missed (test_engine_reference).
 * Periodic images: a disk's position at sim->time lies in its own cell (its crossing
 * would otherwise have been processed), so the image of a neighbour found through a
 * wrapped cell index is shifted by exactly +-L, the minimum image for >= 4 cells a side
 * (same arithmetic, d = (x_i - x_j) -+ L, without the four comparisons per pair).
 * Candidates are first gathered from the cells' slots (fixed-size copies, the count
 * advanced by the slots in use: no branch per cell), then tested in one loop whose
 * only data-dependent branches are the rare "earlier than" updates. */
void grains_engine_scan_cells(grains_sim *sim, int32_t i, int32_t exclude, int32_t cx, int32_t cy,
                       int dx0, int dx1, int dy0, int dy1)
{
    if (grains_sim_sizes_differ(sim)) {
        scan_cells_mixture(sim, i, exclude, cx, cy, dx0, dx1, dy0, dy1);
        return;
    }
    pair_scan ps = scan_start(sim, i, exclude, 0);
    const int32_t m = sim->cells_per_side;
    if (cx + dx0 >= 0 && cx + dx1 < m && cy + dy0 >= 0 && cy + dy1 < m) {
        /* no cell wraps: no shifts (a crossing's new column or row of three, or the block) */
        const int32_t col[3] = {cx - 1, cx, cx + 1}, row[3] = {(cy - 1) * m, cy * m, (cy + 1) * m};
        if (dx0 == dx1) scan_gathered(sim, &ps, col + (dx0 + 1), no_shift, row, no_shift, 1, 3, 0, 0);
        else if (dy0 == dy1) scan_gathered(sim, &ps, col, no_shift, row + (dy0 + 1), no_shift, 3, 1, 0, 0);
        else scan_gathered(sim, &ps, col, no_shift, row, no_shift, 3, 3, 0, 1);
        return;
    }
    scan_cells_wrapped(sim, &ps, cx, cy, dx0, dx1, dy0, dy1);
}

/* For a prediction of every disk at once: disk i against the disks after it (by index)
 * in its own cell and every disk in the forward half of its neighbour cells, (x+1, y)
 * and the row above (scan_block_cells' bits 5 to 8), each pair once, tested one by one
 * with scan_pair_time_early (the kernel's bits for a hit). The result goes to both disks
 * of a pair (pair times are symmetric to the bit: dr and dv only change sign, exactly),
 * so every disk ends with the earliest over its 3x3 cells, as with a full scan each, at
 * half the pair tests. */
static void scan_half(grains_sim *sim, int32_t i, int32_t cx, int32_t cy)
{
    pair_scan ps = scan_start(sim, i, -1, 1);
    int32_t own = cx + cy * sim->cells_per_side, cur;
    if (sim->cells[own].count > 1)
        for (int32_t j = grains_cell_first(sim, own, &cur); j >= 0; j = grains_cell_next(sim, own, j, &cur))
            if (j > i) scan_pair_apply(sim, &ps, j, scan_pair_time_early(sim, &ps, j, 0.0, 0.0));
    scan_block_cells(sim, &ps, cx, cy, 0x1e0);
}

/* Full prediction of disk i: pair events with every disk in the 3x3 cells around it
 * (except `exclude`, its partner of a collision just processed, which is receding) and
 * its local event. */
void grains_engine_predict_full(grains_sim *sim, int32_t i, int32_t exclude)
{
    grains_particle *p = &sim->p[i];
    int32_t cx, cy;
    cell_xy(sim, sim->loc[i].cell, &cx, &cy);
    p->pair_time = INFINITY;
    p->partner = -1;
    if (!(sim->nbr_active && grains_nbr_predict_pairs(sim, i, exclude))) {
        size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
        if (grains_sim_sizes_differ(sim))
            scan_cells_mixture(sim, i, exclude, cx, cy, -1, 1, -1, 1);
        else if (2 * (size_t)sim->n < ncells) {
            /* most cells empty (mean occupancy below one half: the heating drivers' 0.3) */
            pair_scan ps = scan_start(sim, i, exclude, 0);
            scan_block_cells(sim, &ps, cx, cy, 0x1ff);
        } else
            grains_engine_scan_cells(sim, i, exclude, cx, cy, -1, 1, -1, 1);
    }
    grains_engine_predict_local(sim, i, cx, cy);
    schedule(sim, i);
}


/* Every prediction from scratch, each pair tested once (scan_half: both disks keep the
 * result). */
void grains_sim_repredict_all(grains_sim *sim)
{
    const int sizes_differ = grains_sim_sizes_differ(sim);
    sim->nbr_active = 0;
    sim->speed_bound_known = 0; /* (velocities may have been set by hand) */
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_particle *p = &sim->p[i];
        p->pair_time = INFINITY;
        p->partner = -1;
    }
    for (int32_t i = 0; i < sim->n; ++i) {
        int32_t cx, cy;
        cell_xy(sim, sim->loc[i].cell, &cx, &cy);
        if (sizes_differ) scan_cells_mixture(sim, i, -1, cx, cy, -1, 1, -1, 1); /* (every pair from both ends) */
        else scan_half(sim, i, cx, cy);
    }
    /* keys only now: a disk's prediction is final after all scans */
    for (int32_t i = 0; i < sim->n; ++i) {
        int32_t cx, cy;
        cell_xy(sim, sim->loc[i].cell, &cx, &cy);
        grains_engine_predict_local(sim, i, cx, cy);
        sim->calendar.key[i] = particle_key(sim, i);
    }
    grains_calendar_rebuild(&sim->calendar);
}


