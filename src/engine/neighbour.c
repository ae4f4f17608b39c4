/* Neighbour lists for heating steps: see neighbour.h.
 *
 * Why no collision is missed. Each disk i has a build position b_i (bx, by: where it
 * was when last listed) and the lists hold exactly the pairs with |b_i - b_j| < d + skin
 * (minimum image): a full build lists every disk at once; re-listing disk i moves b_i,
 * drops i's pairs and lists i against every b_j in the 3x3 bins (width >= d + skin)
 * around b_i. With e_i(t) = |r_i(t) - b_i|, a pair not listed has
 *   |r_i(t) - r_j(t)| >= |b_i - b_j| - e_i(t) - e_j(t) >= d + skin - e_i(t) - e_j(t),
 * so it stays farther apart than d while the two largest e's sum below the skin
 * (drift1 + drift2 < skin). e_i is convex along a straight segment, so it is largest at
 * the segment's ends (the step start, a collision, the horizon), and those ends are
 * measured: at the step in grains_nbr_step_fused, at each collision for the new
 * segments in grains_nbr_collided. Listed pairs are tested at the step for [t, horizon]
 * and again whenever one of the two changes velocity: the scan invariant of scan_cells
 * (predict.c) with the list for the 3x3 cells, so the calendar always holds a key no
 * later than the next collision. Crossings stay events (the cell list stays exact) but
 * scan nothing. Turning the lists off within a step is safe: until then every pair that
 * can meet before the horizon was tested, and from then on the cell path scans the 3x3
 * cells at every velocity change and the new row at every crossing.
 *
 * The same bits as the cell scans: a pair is tested with scan_pair_time_early from the
 * same state, the image the minimum image of the difference (for a pair in neighbouring
 * cells the shift the cell wrap gives). Which path a step takes depends only on the
 * speeds (the two largest |v| dt against the skin), never on when the lists were
 * built. At a collision the two largest speeds are a bound (the two at the step and
 * every velocity a collision gave since), checked by test_neighbour_lists.c.
 *
 * Re-listing: the first pass of a step puts on the list every disk whose e (now or at
 * the horizon) reached skin / 2 (NBR_RELIST); relist gives each a new b_i NBR_AHEAD
 * skin / 2 ahead along its velocity (so it moves about 1.9 skin / 2 before the next
 * re-listing), measures its e from there and keeps the two largest with the others'
 * (all below skin / 2); if they reach the skin, a full build. The lists hold a superset
 * of the pairs that can meet, so every prediction is the same (only exact ties of two
 * contact times could see the order of the tests); uniform_phi re-lists 19 disks a step
 * instead of building 125. */
#include "neighbour.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"
#include "scan.h"

/* skin in diameters, at most the cell width less a diameter (the build scans 3x3 cells).
 * Per step the pair tests grow as (d + skin)^2, the builds fall as 1/skin; the builds
 * cost more (uniform_phi, callgrind: 424M, 405M, 398M instructions at skin 1.5, 2, 2.4),
 * so the skin is as large as the cells allow. */
#define NBR_SKIN 4.0
/* below this fraction of a diameter the lists would be rebuilt at nearly every step */
#define NBR_SKIN_MIN 0.05

int grains_nbr_wanted(const grains_sim *sim)
{
    return sim->box == GRAINS_BOX_PERIODIC;
}

void grains_nbr_free(grains_sim *sim)
{
    grains_neighbours *nb = sim->nbr;
    if (!nb) return;
    free(nb->bx);
    free(nb->by);
    free(nb->pi);
    free(nb->pj);
    free(nb->sorted);
    free(nb->cell_start);
    free(nb->cursor);
    free(nb->sx);
    free(nb->sy);
    free(nb->bin_count);
    free(nb->bin_id);
    free(nb->bin_x);
    free(nb->bin_y);
    free(nb->bin_of);
    free(nb->slot_of);
    free(nb->relist);
    free(nb->marked);
    free(nb);
    sim->nbr = NULL;
}

size_t grains_nbr_bytes(const grains_sim *sim)
{
    const grains_neighbours *nb = sim->nbr;
    if (!nb) return 0;
    const size_t cells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    return sizeof *nb + (size_t)nb->n * 4 * sizeof(double) + (size_t)nb->n * sizeof(int32_t) +
           nb->cap * 2 * sizeof(int32_t) + (2 * cells + 1) * sizeof(int32_t) +
           (size_t)nb->mb * (size_t)nb->mb * (sizeof(int32_t) + NBR_BIN_SLOTS * (sizeof(int32_t) + 2 * sizeof(double))) +
           (size_t)nb->n * (4 * sizeof(int32_t) + 1);
}

/* Allocated once, at the first step that uses it (never in a hot path after). */
static grains_neighbours *nbr_get(grains_sim *sim)
{
    if (sim->nbr) return sim->nbr;
    grains_neighbours *nb = calloc(1, sizeof *nb);
    if (!nb) return NULL;
    sim->nbr = nb;
    nb->n = sim->n;
    double room = (sim->cell_width - sim->diameter) * (1.0 - 1e-6);
    nb->skin = fmin(NBR_SKIN * sim->diameter, room);
    nb->cap = (size_t)sim->n + 16;
    nb->bx = malloc((size_t)sim->n * sizeof *nb->bx);
    nb->by = malloc((size_t)sim->n * sizeof *nb->by);
    nb->pi = malloc(nb->cap * sizeof *nb->pi);
    nb->pj = malloc(nb->cap * sizeof *nb->pj);
    const size_t cells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    nb->sorted = malloc((size_t)sim->n * sizeof *nb->sorted);
    nb->cell_start = malloc((cells + 1) * sizeof *nb->cell_start);
    nb->cursor = malloc((cells + 1) * sizeof *nb->cursor);
    nb->sx = malloc((size_t)sim->n * sizeof *nb->sx);
    nb->sy = malloc((size_t)sim->n * sizeof *nb->sy);
    /* the bins of the build positions, width L / mb >= (d + skin)(1 + 1e-6) (a margin
     * for the bin index's rounding); at least 3 per side (3x3 distinct bins) */
    double mb = floor(sim->size / ((sim->diameter + nb->skin) * (1.0 + 1e-6)));
    /* (no bins, so no re-listing, where they would outnumber the disks 8 to 1: a
     * dilute gas; their memory, 84 bytes a bin, stays below 700 bytes a disk) */
    nb->mb = mb >= 3.0 && mb <= 4096.0 && mb * mb <= 8.0 * sim->n + 64.0 ? (int32_t)mb : 0;
    nb->bin_inv = nb->mb / sim->size;
    const size_t bins = (size_t)nb->mb * (size_t)nb->mb + 1, slots = bins * NBR_BIN_SLOTS;
    nb->bin_count = malloc(bins * sizeof *nb->bin_count);
    nb->bin_id = malloc(slots * sizeof *nb->bin_id);
    nb->bin_x = malloc(slots * sizeof *nb->bin_x);
    nb->bin_y = malloc(slots * sizeof *nb->bin_y);
    nb->bin_of = malloc((size_t)sim->n * sizeof *nb->bin_of);
    nb->slot_of = malloc((size_t)sim->n * sizeof *nb->slot_of);
    nb->relist = malloc(((size_t)sim->n + 4) * sizeof *nb->relist); /* (+4: fused_pass_avx2 stores four at once) */
    nb->marked = calloc((size_t)sim->n, 1);
    if (!nb->bx || !nb->by || !nb->pi || !nb->pj || !nb->sorted || !nb->cell_start ||
        !nb->cursor || !nb->sx || !nb->sy || !nb->bin_count || !nb->bin_id || !nb->bin_x || !nb->bin_y ||
        !nb->bin_of || !nb->slot_of || !nb->relist || !nb->marked) {
        grains_nbr_free(sim);
        return NULL;
    }
    return nb;
}

/* room for `need` pairs */
int grains_nbr_reserve_pairs(grains_neighbours *nb, size_t need)
{
    if (need <= nb->cap) return 0;
    size_t cap = 2 * nb->cap > need ? 2 * nb->cap : need;
    int32_t *pi = realloc(nb->pi, cap * sizeof *pi);
    if (pi) nb->pi = pi;
    int32_t *pj = realloc(nb->pj, cap * sizeof *pj);
    if (pj) nb->pj = pj;
    if (!pi || !pj) return -1;
    nb->cap = cap;
    return 0;
}

static int push_pair(grains_neighbours *nb, size_t *np, int32_t i, int32_t j)
{
    if (grains_nbr_reserve_pairs(nb, *np + 1) != 0) return -1;
    nb->pi[*np] = i;
    nb->pj[*np] = j;
    ++*np;
    return 0;
}


/* The two largest distances any disk can move before the horizon on its current path:
 * the bound on the two largest speeds (nb->speed2_*: the step's and every collision's
 * since; a scan of every speed when not known) times the time left. A function of the
 * state and the speeds since the step only, so the choice of path it decides never
 * depends on the lists' history (and either path gives the same bits). */
static void reach_to_horizon(const grains_sim *sim, grains_neighbours *nb, double *r1, double *r2)
{
    if (!nb->speeds_known) {
        double s1 = 0.0, s2 = 0.0;
        for (int32_t i = 0; i < sim->n; ++i) {
            double v2 = sim->p[i].vx * sim->p[i].vx + sim->p[i].vy * sim->p[i].vy;
            keep_two_largest(v2, &s1, &s2);
        }
        nb->speed2_1 = s1;
        nb->speed2_2 = s2;
        nb->speeds_known = 1;
    }
    double left = sim->horizon - sim->time;
    *r1 = sqrt(nb->speed2_1) * left;
    *r2 = sqrt(nb->speed2_2) * left;
}

static inline void speeds_at_step(grains_neighbours *nb, double v1, double v2)
{
    nb->speed2_1 = v1;
    nb->speed2_2 = v2;
    nb->speeds_known = 1;
}


/* Every pair closer than d + skin at sim->time, from the cells: each disk against the
 * later disks of its own cell and every disk of the forward half of its neighbour cells
 * (each pair once; skin <= cell width - d). The state is not changed. */
static int build(grains_sim *sim, grains_neighbours *nb)
{
    const int32_t n = sim->n, m = sim->cells_per_side;
    const double L = sim->size, now = sim->time;
    const double reach = sim->diameter + nb->skin, reach2 = reach * reach;
    const grains_particle *P = sim->p;
    nb->valid = 0;
    for (int32_t i = 0; i < n; ++i) {
        double dt = now - P[i].t;
        nb->bx[i] = P[i].x + P[i].vx * dt;
        nb->by[i] = P[i].y + P[i].vy * dt;
    }
    static const int forward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    const double *bx = nb->bx, *by = nb->by;
    /* the disks in cell order (cells' counts are exact: slots and overflow) */
    const int32_t cells = m * m;
    int32_t *cell_start = nb->cell_start, *cursor = nb->cursor, *sorted = nb->sorted;
    cell_start[0] = 0;
    for (int32_t c = 0; c < cells; ++c) cell_start[c + 1] = cell_start[c] + sim->cells[c].count;
    memcpy(cursor, cell_start, (size_t)cells * sizeof *cursor);
    for (int32_t i = 0; i < n; ++i) {
        int32_t k = cursor[sim->loc[i].cell]++;
        sorted[k] = i;
        nb->sx[k] = bx[i];
        nb->sy[k] = by[i];
    }
    const double *sx = nb->sx, *sy = nb->sy;
    size_t np = 0;
    for (int32_t k = 0; k < n; ++k) {
        const int32_t i = sorted[k];
        int32_t c = sim->loc[i].cell, cy = c / m, cx = c - cy * m, cur;
        double xi = bx[i], yi = by[i];
        if (cx > 0 && cx + 1 < m && cy + 1 < m) {
            /* an inner cell: the later disks of its own cell and the disks of cell c + 1
             * are sorted[k + 1 .. cell_start[c + 2] - 1], those of the three cells above
             * sorted[cell_start[c + m - 1] .. cell_start[c + m + 2] - 1]; no image (a
             * difference within 2 x 2 cells is below 2 w <= L / 2, m >= 4); the pairs
             * kept without a branch per candidate */
            const int32_t a_end = cell_start[c + 2], b0 = cell_start[c + m - 1], b_end = cell_start[c + m + 2];
            const size_t need = np + (size_t)(a_end - k - 1) + (size_t)(b_end - b0);
            if (need > nb->cap && grains_nbr_reserve_pairs(nb, need) != 0) return -1; /* (the test inline: rarely true) */
            int32_t *pi = nb->pi, *pj = nb->pj;
            for (int32_t q = k + 1; q < a_end; ++q) {
                double dx = xi - sx[q], dy = yi - sy[q];
                pi[np] = i;
                pj[np] = sorted[q];
                np += dx * dx + dy * dy < reach2;
            }
            for (int32_t q = b0; q < b_end; ++q) {
                double dx = xi - sx[q], dy = yi - sy[q];
                pi[np] = i;
                pj[np] = sorted[q];
                np += dx * dx + dy * dy < reach2;
            }
            continue;
        }
        /* a cell on the box's edge: its own cell's later disks, then the four forward
         * cells through the periodic wrap, with the minimum image */
        if (sim->cells[c].count > 1)
            for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur)) {
                if (j <= i) continue;
                double dx = xi - bx[j], dy = yi - by[j];
                if (dx * dx + dy * dy < reach2 && push_pair(nb, &np, i, j) != 0) return -1;
            }
        for (int k4 = 0; k4 < 4; ++k4) {
            int32_t x = cx + forward[k4][0], y = cy + forward[k4][1];
            x = x < 0 ? x + m : x >= m ? x - m : x;
            y = y >= m ? y - m : y;
            int32_t cell = x + y * m;
            if (sim->cells[cell].count == 0) continue;
            for (int32_t j = grains_cell_first(sim, cell, &cur); j >= 0; j = grains_cell_next(sim, cell, j, &cur)) {
                double dx = grains_minimum_image(xi - bx[j], L), dy = grains_minimum_image(yi - by[j], L);
                if (dx * dx + dy * dy < reach2 && push_pair(nb, &np, i, j) != 0) return -1;
            }
        }
    }
    nb->np = np;
    nb->bins_valid = 0;
    if (nb->mb) grains_nbr_bins_rebuild(sim, nb);
    reach_to_horizon(sim, nb, &nb->drift1, &nb->drift2);
    nb->valid = 1;
    nb->builds++;
    return 0;
}

/* a's contact time with j, the image chosen as scan_cells' cell wrap chooses it */
static inline double pair_time(const grains_sim *sim, const pair_scan *ps, int32_t j)
{
    const grains_particle *b = &sim->p[j];
    const double L = sim->size, dtb = ps->now - b->t;
    double rx = ps->ax - (b->x + b->vx * dtb), ry = ps->ay - (b->y + b->vy * dtb);
    double sx = rx > 0.5 * L ? -L : rx < -0.5 * L ? L : 0.0;
    double sy = ry > 0.5 * L ? -L : ry < -0.5 * L ? L : 0.0;
    return scan_pair_time_early(sim, ps, j, sx, sy);
}

/* pair_time when every clock is at `now` (the fused step after its first pass): the
 * same bits. There a disk's position x + v (now - t) is x + v 0, which is x except
 * for x = -0 (then +0); the difference and its image choice do not see that, and the
 * shift added, +-L or +0, turns a -0 into +0: dr is the same bits, and the rest is
 * scan_pair_time's expressions (a pair of two different disks, no exclusion), which
 * give the same bits as scan_pair_time_early's for a hit. */
static inline double pair_time_at_step(const grains_particle *P, int32_t i, int32_t j, double s, double L,
                                       double now, double horizon)
{
    const grains_particle *a = &P[i], *b = &P[j];
    double rx = a->x - b->x, ry = a->y - b->y;
    double sx = rx > 0.5 * L ? -L : rx < -0.5 * L ? L : 0.0;
    double sy = ry > 0.5 * L ? -L : ry < -0.5 * L ? L : 0.0;
    grains_vec2 dr = vec2(rx + sx, ry + sy);
    grains_vec2 dv = vec2(a->vx - b->vx, a->vy - b->vy);
    double t = now + pair_contact_time_branchless(dr, dv, s);
    return t <= horizon ? t : INFINITY;
}

/* Distance^2 of disk i from its build position at time `at` on its current path. */
static inline double drift_sq(const grains_sim *sim, const grains_neighbours *nb, int32_t i, double at)
{
    const grains_particle *p = &sim->p[i];
    double dt = at - p->t;
    double ex = grains_minimum_image(p->x + p->vx * dt - nb->bx[i], sim->size);
    double ey = grains_minimum_image(p->y + p->vy * dt - nb->by[i], sim->size);
    return ex * ex + ey * ey;
}



/* The fused step's first pass over disk i: its clock brought to now (as
 * process_driver_event's advance), its velocity set (as grains_sim_set_velocity: that
 * call's own advance is by 0, no change), its energy terms added in index order, its
 * speed and (with_drift) its drift from the build position now and at the horizon
 * kept; its pair prediction reset and its next cell crossing predicted up to the
 * horizon (predict_local only where the straight path to the horizon leaves the
 * cell's interior less a margin, a conservative test: any other disk's crossing is
 * beyond the horizon, where predict_local finds none). Inlined
 * into three loops (with and without the drift: the build positions are not read before
 * the first build; with_drift = 2, re-listing: a disk whose drift reached f->relist2 is
 * put on f->relist and no drift kept for it: relist measures it from its new build
 * position). */
static inline __attribute__((always_inline)) void fused_disk(grains_sim *sim, fused_step *f, int32_t i, int with_drift)
{
    grains_particle *p = &f->P[i];
    grains_particle_local *l = &f->loc[i];
    double dtp = f->now - p->t;
    double x = p->x + p->vx * dtp, y = p->y + p->vy * dtp;
    double old_v2 = p->vx * p->vx + p->vy * p->vy;
    double vx = f->w[2 * i] - f->mx, vy = f->w[2 * i + 1] - f->my;
    p->x = x;
    p->y = y;
    p->t = f->now;
    p->vx = vx;
    p->vy = vy;
    p->count++;
    p->pair_time = INFINITY;
    p->partner = -1;
    double new_v2 = vx * vx + vy * vy;
    f->ke += 0.5 * (new_v2 - old_v2);
    f->ein += 0.5 * (new_v2 - old_v2);
    keep_two_largest(new_v2, &f->v1, &f->v2);
    if (with_drift) {
        double ex = grains_minimum_image(x - f->bx[i], f->L), ey = grains_minimum_image(y - f->by[i], f->L);
        double s0 = ex * ex + ey * ey;
        ex += vx * f->dt;
        ey += vy * f->dt;
        double s1 = ex * ex + ey * ey;
        double drift = s0 > s1 ? s0 : s1;
        if (with_drift == 2) {
            const int again = drift >= f->relist2;
            f->relist[f->n_relist] = i;
            f->n_relist += again;
            drift = again ? 0.0 : drift; /* (its drift from the new build position: relist) */
        }
        keep_two_largest(drift, &f->a1, &f->a2);
    }
    int32_t c = l->cell, cy = c / f->m, cx = c - cy * f->m;
    double lo_x = f->origin + cx * f->cw, lo_y = f->origin + cy * f->cw;
    double x1 = x + vx * f->dt_far, y1 = y + vy * f->dt_far;
    /* both ends inside (min > lo and max < hi, without the selections' branches) */
    double xl = lo_x + f->lo_margin, xh = lo_x + f->hi_margin, yl = lo_y + f->lo_margin, yh = lo_y + f->hi_margin;
    int inside = (x > xl) & (x1 > xl) & (x < xh) & (x1 < xh) & (y > yl) & (y1 > yl) & (y < yh) & (y1 < yh);
    if (inside) {
        l->local_time = INFINITY;
        l->local_kind = GRAINS_LOCAL_NONE;
    } else grains_engine_predict_local(sim, i, cx, cy);
}


int grains_nbr_step_fused(grains_sim *sim, const double *w, grains_vec2 mean)
{
    sim->nbr_active = 0;
    grains_neighbours *nb = grains_nbr_wanted(sim) && sim->horizon < INFINITY ? nbr_get(sim) : NULL;
    grains_particle *P = sim->p;
    const int32_t n = sim->n;
    const double now = sim->time, dt = sim->horizon - now;
    if (!nb || !(nb->skin >= NBR_SKIN_MIN * sim->diameter)) {
        /* no lists: the velocities only, as grains_sim_set_velocity (the caller rebuilds) */
        for (int32_t i = 0; i < n; ++i) {
            grains_particle *p = &P[i];
            double dtp = now - p->t;
            p->x += p->vx * dtp;
            p->y += p->vy * dtp;
            p->t = now;
            grains_sim_set_velocity(sim, i, vec2(w[2 * i] - mean.x, w[2 * i + 1] - mean.y));
        }
        for (int32_t k = 0; k < sim->n_dirty; ++k) sim->is_dirty[sim->dirty[k]] = 0;
        sim->n_dirty = 0;
        return 0;
    }
    /* pass 1: velocities, energies, the two largest speeds and drifts, crossings */
    const double cw = sim->cell_width, margin = 1e-9 * cw;
    fused_step f = {.P = P, .loc = sim->loc, .w = w, .bx = nb->bx, .by = nb->by, .mx = mean.x, .my = mean.y,
                    .now = now, .dt = dt, .L = sim->size, .origin = sim->cell_origin, .cw = cw,
                    .lo_margin = margin, .hi_margin = cw - margin,
                    .dt_far = dt * (1.0 + 1e-9) + 4.0 * DBL_EPSILON * fabs(sim->horizon),
                    .m = sim->cells_per_side, .ke = sim->kinetic_energy, .ein = sim->energy_in};
    /* four disks at a time where the machine has AVX2 (the same bits) */
    /* re-listing (the argument at the top) where the lists and their bins are kept */
    const int relisting = nb->valid && nb->bins_valid;
    const int drift_form = relisting ? 2 : nb->valid;
    f.relist2 = NBR_RELIST * grains_nbr_usable_skin(nb);
    f.relist2 *= f.relist2;
    f.relist = nb->relist;
    f.n_relist = 0;
    int32_t done = grains_cpu_avx2() && f.m * (double)f.m < 0x1.0p51 ? grains_nbr_fused_pass_avx2(sim, &f, n, drift_form) : 0;
    if (drift_form == 2)
        for (int32_t i = done; i < n; ++i) fused_disk(sim, &f, i, 2);
    else if (drift_form == 1)
        for (int32_t i = done; i < n; ++i) fused_disk(sim, &f, i, 1);
    else
        for (int32_t i = done; i < n; ++i) fused_disk(sim, &f, i, 0);
    sim->kinetic_energy = f.ke;
    sim->energy_in = f.ein;
    double v1 = f.v1, v2 = f.v2, a1 = f.a1, a2 = f.a2;
    speeds_at_step(nb, v1, v2);
    const double skin = grains_nbr_usable_skin(nb);
    if (!((sqrt(v1) + sqrt(v2)) * dt < skin)) return 0;
    if (nb->valid) {
        nb->drift1 = sqrt(a1);
        nb->drift2 = sqrt(a2);
        if (!(nb->drift1 + nb->drift2 < skin)) nb->valid = 0;
        else if (relisting && f.n_relist > 0 &&
                 (grains_nbr_relist(sim, nb, f.n_relist) != 0 || !(nb->drift1 + nb->drift2 < skin)))
            nb->valid = 0; /* (the re-listed disks' drifts from their new build positions too large) */
    }
    if (!nb->valid && build(sim, nb) != 0) return 0;
    /* pass 2: the listed pairs, each once, in the order of the build; both disks keep
     * the result (only exact ties could tell the orders of the pair tests apart) */
    const size_t np = nb->np;
    const int32_t *pi = nb->pi, *pj = nb->pj;
    const double s = sim->diameter, horizon = sim->horizon;
    size_t q = grains_cpu_avx2() ? grains_nbr_pair_pass_avx2(P, pi, pj, np, s, sim->size, now, horizon) : 0;
    for (; q < np; ++q) {
        int32_t i = pi[q], j = pj[q];
        double t = pair_time_at_step(P, i, j, s, sim->size, now, horizon);
        if (t < P[i].pair_time) { P[i].pair_time = t; P[i].partner = j; P[i].partner_count = P[j].count; }
        if (t < P[j].pair_time) { P[j].pair_time = t; P[j].partner = i; P[j].partner_count = P[i].count; }
    }
    /* the keys, in index order */
    grains_calendar *cal = &sim->calendar;
    const grains_particle_local *loc = sim->loc;
    for (int32_t i = 0; i < n; ++i) {
        double local = loc[i].local_time;
        double key = P[i].pair_time < local ? P[i].pair_time : local;
        if (key != cal->key[i]) grains_calendar_update(cal, i, key);
    }
    nb->fused_steps++;
    sim->nbr_active = 1;
    return 1;
}

void grains_nbr_collided(grains_sim *sim, int32_t i, int32_t j)
{
    grains_neighbours *nb = nbr_get(sim);
    double r1 = INFINITY, r2 = INFINITY;
    if (nb) {
        if (nb->speeds_known) {
            /* the bound: the two new velocities join the others, unchanged */
            const grains_particle *a = &sim->p[i], *b = &sim->p[j];
            keep_two_largest(a->vx * a->vx + a->vy * a->vy, &nb->speed2_1, &nb->speed2_2);
            keep_two_largest(b->vx * b->vx + b->vy * b->vy, &nb->speed2_1, &nb->speed2_2);
        }
        reach_to_horizon(sim, nb, &r1, &r2);
    }
    if (!nb || !(nb->skin >= NBR_SKIN_MIN * sim->diameter) || !(r1 + r2 < grains_nbr_usable_skin(nb))) {
        sim->nbr_active = 0; /* too fast for a skin: the cell path for the rest of the step */
        return;
    }
    if (nb->valid) {
        /* the new segments' ends; the old ones are in drift1, drift2 already */
        keep_two_largest(sqrt(drift_sq(sim, nb, i, sim->horizon)), &nb->drift1, &nb->drift2);
        keep_two_largest(sqrt(drift_sq(sim, nb, j, sim->horizon)), &nb->drift1, &nb->drift2);
        if (nb->drift1 + nb->drift2 < grains_nbr_usable_skin(nb)) return;
    }
    /* a fresh build lasts to the horizon: r1 + r2 < skin */
    if (build(sim, nb) != 0) sim->nbr_active = 0;
}

int grains_nbr_predict_pairs(grains_sim *sim, int32_t i, int32_t exclude)
{
    grains_neighbours *nb = nbr_get(sim);
    /* not built in this process (a resumed checkpoint): build now; it lasts to the
     * horizon (the speeds were checked at the step and at every collision since). i's
     * listed pairs are the disks of the 3x3 bins around its build position that pass
     * the listing test; without bins (a bin full, or too many bins), the cell path for
     * the rest of the step */
    if (!nb || (!nb->valid && build(sim, nb) != 0) || !nb->bins_valid) {
        sim->nbr_active = 0;
        return 0;
    }
    pair_scan ps = scan_start(sim, i, exclude, 0); /* (best: pair_time, +inf) */
    const double reach = sim->diameter + nb->skin;
    int32_t found[9 * NBR_BIN_SLOTS];
    const int32_t nf = grains_nbr_bins_query(sim, nb, i, reach * reach, found);
    for (int32_t f = 0; f < nf; ++f) scan_pair_apply(sim, &ps, found[f], pair_time(sim, &ps, found[f]));
    scan_keep(sim, &ps);
    return 1;
}
