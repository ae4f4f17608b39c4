/* Initial placement of the disks: uniformly at random without overlap, or, when
 * random insertion cannot find room (dense states), on a triangular lattice that the
 * dynamics then melts during equilibration. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "engine_internal.h"

/* 1 if disk i at (x, y) would overlap one already placed (3x3 cells around it; cells
 * are at least the largest diameter wide). */
static int overlaps_placed(const grains_sim *sim, int32_t i, double x, double y)
{
    int32_t cx, cy;
    cell_xy(sim, grains_sim_cell_of(sim, x, y), &cx, &cy);
    const double ri = grains_sim_disk_radius(sim, i), L = sim->size;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            double sx, sy; /* (the minimum image below instead) */
            int32_t cur, c = wrap_cell(sim, cx + dx, cy + dy, &sx, &sy);
            if (c < 0) continue;
            for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur)) {
                double ddx = x - sim->p[j].x, ddy = y - sim->p[j].y;
                if (sim->box == GRAINS_BOX_PERIODIC) ddx = grains_minimum_image(ddx, L), ddy = grains_minimum_image(ddy, L);
                const double s = ri + grains_sim_disk_radius(sim, j); /* (r + r = 2 r: the diameter's bits) */
                /* a small margin keeps round-off at first contact away */
                if (ddx * ddx + ddy * ddy < s * s * (1.0 + 1e-9)) return 1;
            }
        }
    return 0;
}

static void random_point(grains_sim *sim, int32_t i, double *x, double *y)
{
    if (sim->box == GRAINS_BOX_PERIODIC) {
        *x = grains_rng_uniform(&sim->rng_init) * sim->size;
        *y = grains_rng_uniform(&sim->rng_init) * sim->size;
        return;
    }
    /* (a mixture's disk: its own largest distance from the centre, R - r_i) */
    double rw = (sim->mixture ? sim->size - grains_sim_disk_radius(sim, i) : sim->wall_radius) * (1.0 - 1e-12);
    do {
        *x = (2.0 * grains_rng_uniform(&sim->rng_init) - 1.0) * rw;
        *y = (2.0 * grains_rng_uniform(&sim->rng_init) - 1.0) * rw;
    } while (*x * *x + *y * *y >= rw * rw);
}

/* Triangular lattice of spacing a: the sites inside the box. Returns the number of sites
 * written to xs/ys (at most cap). */
static int64_t lattice_sites(const grains_sim *sim, double a, double *xs, double *ys, int64_t cap)
{
    double dy = a * sqrt(3.0) / 2.0;
    int64_t count = 0;
    if (sim->box == GRAINS_BOX_PERIODIC) {
        /* whole rows and columns so the lattice is periodic-compatible up to a gap */
        int64_t cols = (int64_t)floor(sim->size / a);
        int64_t rows = (int64_t)floor(sim->size / dy);
        if (rows % 2) rows--; /* even rows keep the offset pattern periodic */
        for (int64_t r = 0; r < rows; ++r)
            for (int64_t c = 0; c < cols; ++c) {
                if (count < cap) {
                    xs[count] = fmod((c + 0.5 * (r % 2) + 0.25) * a, sim->size);
                    ys[count] = (r + 0.5) * dy;
                }
                ++count;
            }
        return count;
    }
    double rw = sim->wall_radius * (1.0 - 1e-9);
    int64_t half = (int64_t)ceil(rw / dy) + 1;
    for (int64_t r = -half; r <= half; ++r)
        for (int64_t c = -half - 1; c <= half + 1; ++c) {
            double x = (c + 0.5 * (llabs(r) % 2)) * a, y = r * dy;
            if (x * x + y * y < rw * rw) {
                if (count < cap) { xs[count] = x; ys[count] = y; }
                ++count;
            }
        }
    return count;
}

static int place_on_lattice(grains_sim *sim, char *err, size_t errlen)
{
    double area = grains_sim_area(sim);
    /* a triangular lattice has one site per sqrt(3)/2 a^2 */
    double a = sqrt(2.0 * area / (sqrt(3.0) * sim->n));
    double s = sim->diameter * (1.0 + 1e-6);
    for (; a >= s; a *= 0.995) {
        int64_t sites = lattice_sites(sim, a, NULL, NULL, 0);
        if (sites < sim->n) continue;
        double *xs = malloc((size_t)sites * sizeof *xs), *ys = malloc((size_t)sites * sizeof *ys);
        if (!xs || !ys) {
            free(xs); free(ys);
            snprintf(err, errlen, "out of memory placing disks on a lattice");
            return -1;
        }
        lattice_sites(sim, a, xs, ys, sites);
        /* a random subset of the sites (partial Fisher-Yates) */
        for (int32_t i = 0; i < sim->n; ++i) {
            int64_t k = i + (int64_t)grains_rng_below(&sim->rng_init, (uint64_t)(sites - i));
            double tx = xs[i], ty = ys[i];
            xs[i] = xs[k]; ys[i] = ys[k];
            xs[k] = tx; ys[k] = ty;
            sim->p[i].x = xs[i];
            sim->p[i].y = ys[i];
        }
        free(xs);
        free(ys);
        grains_sim_clear_cells(sim);
        for (int32_t i = 0; i < sim->n; ++i) {
            if (overlaps_placed(sim, i, sim->p[i].x, sim->p[i].y)) {
                snprintf(err, errlen, "internal error: lattice placement overlaps");
                return -1;
            }
            grains_sim_cell_insert(sim, i, grains_sim_cell_of(sim, sim->p[i].x, sim->p[i].y));
        }
        return 0;
    }
    snprintf(err, errlen, "parameter 'phi': %d disks at this area fraction do not fit in the box "
             "(not even on a triangular lattice); lower phi", sim->n);
    return -1;
}

int grains_place_disks(grains_sim *sim, char *err, size_t errlen)
{
    /* Random sequential insertion, a bounded number of attempts per disk; a mixture's
     * larger species first (the small ones then fill the gaps). */
    const int attempts_per_disk = 2000;
    const int big_first = sim->mixture && sim->radius2 > sim->radius1;
    for (int32_t q = 0; q < sim->n; ++q) {
        int32_t i = big_first ? (q + sim->n1) % sim->n : q;
        int placed = 0;
        for (int k = 0; k < attempts_per_disk && !placed; ++k) {
            double x, y;
            random_point(sim, i, &x, &y);
            if (!overlaps_placed(sim, i, x, y)) {
                sim->p[i].x = x;
                sim->p[i].y = y;
                grains_sim_cell_insert(sim, i, grains_sim_cell_of(sim, x, y));
                placed = 1;
            }
        }
        if (!placed) return place_on_lattice(sim, err, errlen);
    }
    return 0;
}
