/* Pair searches at a sample through a grid of sorted positions (pair_grid.h). */
#include "grains/pair_grid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analysis.h"

int grains_pair_grid_init(grains_pair_grid *g, int32_t n)
{
    memset(g, 0, sizeof *g);
    if (n < 0 || n > (INT32_MAX - 16) / 4) return -1;
    g->n = n;
    g->cells_cap = 4 * n + 16;
    size_t k = (size_t)(n > 0 ? n : 1);
    g->x = malloc(k * sizeof *g->x);
    g->bx = malloc(k * sizeof *g->bx);
    g->by = malloc(k * sizeof *g->by);
    g->y = malloc(k * sizeof *g->y);
    g->disk = malloc(k * sizeof *g->disk);
    g->cell = malloc(k * sizeof *g->cell);
    g->count = malloc(k * sizeof *g->count);
    g->parent = malloc(k * sizeof *g->parent);
    g->size = malloc(k * sizeof *g->size);
    g->start = malloc(((size_t)g->cells_cap + 1) * sizeof *g->start);
    if (!g->x || !g->y || !g->bx || !g->by || !g->disk || !g->cell || !g->count || !g->parent || !g->size || !g->start) {
        grains_pair_grid_free(g);
        return -1;
    }
    return 0;
}

void grains_pair_grid_free(grains_pair_grid *g)
{
    free(g->x); free(g->y); free(g->bx); free(g->by); free(g->disk); free(g->cell);
    free(g->count); free(g->parent); free(g->size); free(g->start);
    memset(g, 0, sizeof *g);
}

/* Cell coordinate of u = (x - lo) / width along one side: clamped into the grid in the
 * circle box (a centre sits within R - r of the middle up to round-off), wrapped in the
 * periodic one (a position may lie a round-off outside [0, L)). */
static inline int32_t coordinate(double u, int32_t m, int periodic)
{
    if (periodic) {
        if (u < 0.0) u += m;
        if (u >= m) u -= m;
    }
    if (!(u > 0.0)) return 0;
    if (!(u < m)) return m - 1;
    return (int32_t)u;
}

void grains_pair_grid_build(grains_pair_grid *g, const grains_sim *sim, double range)
{
    /* grains_sim_position's expression (sim.c position_at), inline: the same bits
     * (test_observers compares) */
    double t = sim->time;
    for (int32_t i = 0; i < g->n; ++i) {
        const grains_particle *p = &sim->p[i];
        double dt = t - p->t;
        g->bx[i] = p->x + p->vx * dt;
        g->by[i] = p->y + p->vy * dt;
    }
    grains_pair_grid_build_at(g, sim, g->bx, g->by, range);
}

void grains_pair_grid_build_at(grains_pair_grid *g, const grains_sim *sim, const double *bx, const double *by,
                               double range)
{
    int32_t n = g->n;
    g->periodic = sim->box == GRAINS_BOX_PERIODIC;
    g->side = g->periodic ? sim->size : 2.0 * sim->size;
    g->lo = g->periodic ? 0.0 : -sim->size;
    /* cells at least range (1 + 1e-9) wide, at most cells_cap of them */
    int32_t m_max = (int32_t)floor(sqrt((double)g->cells_cap));
    double q = floor(g->side / (range * (1.0 + 1e-9)));
    int32_t m = q < (double)m_max ? (int32_t)q : m_max; /* also for range 0 or NaN */
    if (m < 1) m = 1;
    /* periodic: below 3 cells a side the neighbour cells repeat; test every pair */
    if (g->periodic && m < 3) m = 0;
    g->m = m;
    int32_t cells = m ? m * m : 1;
    g->inv_width = m ? (double)m / g->side : 0.0;
    memset(g->start, 0, ((size_t)cells + 1) * sizeof *g->start);
    for (int32_t i = 0; i < n; ++i) {
        int32_t c = 0;
        if (m) {
            int32_t cx = coordinate((bx[i] - g->lo) * g->inv_width, m, g->periodic);
            int32_t cy = coordinate((by[i] - g->lo) * g->inv_width, m, g->periodic);
            c = cx + cy * m;
        }
        g->cell[i] = c;
        g->start[c]++;
    }
    /* counting sort: start[c] = the end of cell c, then filled backwards, so that the
     * disks of a cell stay in index order and start[c] ends at the cell's first slot */
    for (int32_t c = 1; c < cells; ++c) g->start[c] += g->start[c - 1];
    g->start[cells] = n;
    for (int32_t i = n - 1; i >= 0; --i) {
        int32_t s = --g->start[g->cell[i]];
        g->x[s] = bx[i];
        g->y[s] = by[i];
        g->disk[s] = i;
    }
}

/* ---- the pairs: each cell with itself, its right neighbour and the three cells above ----
 * Cells are numbered row by row and their slots follow that order, so a cell and its
 * right neighbour, or the three cells above, are one contiguous range of slots. */

enum pair_action { PAIR_COUNT, PAIR_UNITE };

typedef struct pair_walk {
    grains_pair_grid *g;
    double r2, L, half;
    int32_t largest;
} pair_walk;

#define GRAINS_ALWAYS_INLINE static inline __attribute__((always_inline))

/* d = x_a - x_b, its minimum image (as sim.c's minimum_image), d^2 <= r2 */
GRAINS_ALWAYS_INLINE int within(const pair_walk *w, int periodic, double xa, double ya, double xb, double yb)
{
    double dx = xa - xb, dy = ya - yb;
    if (periodic) {
        if (dx > w->half) dx -= w->L; else if (dx < -w->half) dx += w->L;
        if (dy > w->half) dy -= w->L; else if (dy < -w->half) dy += w->L;
    }
    return dx * dx + dy * dy <= w->r2;
}

/* Two pairs at once (GCC/Clang vector extensions: two IEEE lanes doing within()'s
 * operations in its order, so the same bits). The minimum image as masks: d - L where
 * d > L/2, d + L where d < -L/2 (and not > L/2), d - 0 = d elsewhere. */
typedef double grains_v2d __attribute__((vector_size(16)));
typedef int64_t grains_v2l __attribute__((vector_size(16)));

GRAINS_ALWAYS_INLINE grains_v2d image2(grains_v2d d, grains_v2d half, grains_v2d L)
{
    grains_v2l gt = d > half, lt = (d < -half) & ~gt;
    d -= (grains_v2d)(gt & (grains_v2l)L);
    d += (grains_v2d)(lt & (grains_v2l)L);
    return d;
}

/* slot a against slots [b0, b1), counting */
GRAINS_ALWAYS_INLINE int32_t count_row(const pair_walk *w, int periodic, int32_t a, int32_t b0, int32_t b1)
{
    grains_pair_grid *g = w->g;
    const double *x = g->x, *y = g->y;
    int32_t *count = g->count;
    double xa = x[a], ya = y[a];
    grains_v2d xa2 = {xa, xa}, ya2 = {ya, ya}, r2 = {w->r2, w->r2}, half = {w->half, w->half}, L = {w->L, w->L};
    grains_v2l hits2 = {0, 0};
    int32_t b = b0;
    for (; b + 2 <= b1; b += 2) {
        grains_v2d xb, yb;
        memcpy(&xb, x + b, sizeof xb);
        memcpy(&yb, y + b, sizeof yb);
        grains_v2d dx = xa2 - xb, dy = ya2 - yb;
        if (periodic) {
            dx = image2(dx, half, L);
            dy = image2(dy, half, L);
        }
        grains_v2l hit = dx * dx + dy * dy <= r2; /* -1 or 0 per lane */
        hits2 -= hit;
        count[b] -= (int32_t)hit[0];
        count[b + 1] -= (int32_t)hit[1];
    }
    int32_t hits = (int32_t)(hits2[0] + hits2[1]);
    for (; b < b1; ++b) {
        int32_t hit = within(w, periodic, xa, ya, x[b], y[b]);
        hits += hit;
        count[b] += hit;
    }
    return hits;
}

/* slot a against slots [b0, b1), uniting */
GRAINS_ALWAYS_INLINE void unite_row(pair_walk *w, int periodic, int32_t a, int32_t b0, int32_t b1)
{
    grains_pair_grid *g = w->g;
    for (int32_t b = b0; b < b1; ++b)
        if (within(w, periodic, g->x[a], g->y[a], g->x[b], g->y[b])) {
            int32_t s = grains_union_find_unite(g->parent, g->size, a, b);
            if (s > w->largest) w->largest = s;
        }
}

/* slot a against slots [b0, b1) without minimum image, counting: one pair at a time
 * (within()'s operations), as the rows of a cell and its neighbours hold a few disks,
 * too few to pay for setting up the two-lane loop */
GRAINS_ALWAYS_INLINE int32_t count_row_plain(const pair_walk *w, int32_t a, int32_t b0, int32_t b1)
{
    const double *x = w->g->x, *y = w->g->y;
    int32_t *count = w->g->count;
    double xa = x[a], ya = y[a], r2 = w->r2;
    int32_t hits = 0;
    for (int32_t b = b0; b < b1; ++b) {
        double dx = xa - x[b], dy = ya - y[b];
        int32_t hit = dx * dx + dy * dy <= r2;
        hits += hit;
        count[b] += hit;
    }
    return hits;
}

/* slot a against slots [b0, b1), the minimum image taken when image */
GRAINS_ALWAYS_INLINE void pair_row(pair_walk *w, enum pair_action act, int image, int32_t a, int32_t b0, int32_t b1)
{
    if (act == PAIR_COUNT) w->g->count[a] += count_row(w, image, a, b0, b1);
    else unite_row(w, image, a, b0, b1);
}

/* slots [a0, a1) against [b0, b1); the same cell when same (each pair once) */
GRAINS_ALWAYS_INLINE void pair_block(pair_walk *w, enum pair_action act, int periodic, int32_t a0, int32_t a1,
                                     int32_t b0, int32_t b1, int same)
{
    for (int32_t a = a0; a < a1; ++a) {
        int32_t from = same ? a + 1 : b0;
        if (act == PAIR_COUNT) w->g->count[a] += count_row(w, periodic, a, from, b1);
        else unite_row(w, periodic, a, from, b1);
    }
}

GRAINS_ALWAYS_INLINE void walk_pairs(pair_walk *w, enum pair_action act, int periodic)
{
    grains_pair_grid *g = w->g;
    int32_t m = g->m;
    const int32_t *st = g->start;
    if (!m) { /* every pair */
        pair_block(w, act, periodic, 0, g->n, 0, g->n, 1);
        return;
    }
    for (int32_t cy = 0; cy < m; ++cy) {
        /* the row above (wrapped in the periodic box; none above the top row of the circle's grid) */
        int32_t up = cy + 1 < m ? cy + 1 : periodic ? 0 : -1;
        /* Periodic: pairs whose cells all lie in rows and columns 1 .. m - 2 need no minimum
         * image. Such disks sit inside [w, L - w) (up to round-off; only an edge cell takes a
         * disk a round-off outside [0, L), wrapped by coordinate()), so two of them in
         * adjacent cells are less than 2 w <= 2 L / 5 < L / 2 apart along each axis, where
         * the image changes nothing: the same bits with or without it. */
        int plain_row = cy >= 1 && cy + 3 <= m;
        for (int32_t cx = 0; cx < m; ++cx) {
            int32_t c = cx + cy * m, a0 = st[c], a1 = st[c + 1];
            if (a0 == a1) continue;
            int interior = cx > 0 && cx + 1 < m;
            if (!periodic || interior) {
                /* contiguous: the rest of the cell and its right neighbour (one range of
                 * slots), the three cells above (another) */
                int32_t right_end = cx + 1 < m ? st[c + 2] : a1, b0 = 0, b1 = 0;
                if (up >= 0) {
                    int32_t lo = (cx > 0 ? cx - 1 : 0) + up * m, hi = (cx + 1 < m ? cx + 1 : cx) + up * m;
                    b0 = st[lo];
                    b1 = st[hi + 1];
                }
                if (periodic && !(plain_row && cx >= 2 && cx + 3 <= m))
                    for (int32_t a = a0; a < a1; ++a) {
                        pair_row(w, act, 1, a, a + 1, right_end);
                        pair_row(w, act, 1, a, b0, b1);
                    }
                else if (act == PAIR_COUNT)
                    for (int32_t a = a0; a < a1; ++a)
                        g->count[a] += count_row_plain(w, a, a + 1, right_end) + count_row_plain(w, a, b0, b1);
                else
                    for (int32_t a = a0; a < a1; ++a) {
                        pair_row(w, act, 0, a, a + 1, right_end);
                        pair_row(w, act, 0, a, b0, b1);
                    }
                continue;
            }
            pair_block(w, act, periodic, a0, a1, a0, a1, 1);
            /* periodic edge columns: the four forward cells one by one, wrapped (m >= 3, so
             * they are four different cells) */
            static const int32_t fx[4] = {1, -1, 0, 1}, fy[4] = {0, 1, 1, 1};
            for (int k = 0; k < 4; ++k) {
                int32_t x = cx + fx[k], y = cy + fy[k];
                x = x < 0 ? x + m : x >= m ? x - m : x;
                y = y >= m ? y - m : y;
                int32_t d = x + y * m;
                pair_block(w, act, periodic, a0, a1, st[d], st[d + 1], 0);
            }
        }
    }
}

static void walk_count_periodic(pair_walk *w) { walk_pairs(w, PAIR_COUNT, 1); }
static void walk_count_circle(pair_walk *w) { walk_pairs(w, PAIR_COUNT, 0); }
static void walk_unite_periodic(pair_walk *w) { walk_pairs(w, PAIR_UNITE, 1); }
static void walk_unite_circle(pair_walk *w) { walk_pairs(w, PAIR_UNITE, 0); }

static pair_walk walk_of(grains_pair_grid *g, double range)
{
    pair_walk w = {.g = g, .r2 = range * range, .L = g->side, .half = 0.5 * g->side, .largest = 1};
    return w;
}

void grains_pair_grid_neighbour_counts(grains_pair_grid *g, double range, int32_t *counts)
{
    memset(g->count, 0, (size_t)g->n * sizeof *g->count);
    pair_walk w = walk_of(g, range);
    if (g->periodic) walk_count_periodic(&w);
    else walk_count_circle(&w);
    for (int32_t s = 0; s < g->n; ++s) counts[g->disk[s]] = g->count[s];
}

int32_t grains_pair_grid_largest_cluster(grains_pair_grid *g, double link)
{
    if (g->n <= 0) return 0;
    grains_union_find_init(g->parent, g->size, g->n);
    pair_walk w = walk_of(g, link);
    if (g->periodic) walk_unite_periodic(&w);
    else walk_unite_circle(&w);
    return w.largest;
}
