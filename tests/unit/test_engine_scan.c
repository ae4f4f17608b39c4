/* The neighbour scan's kernels and the prediction of every disk at once.
 *   - The four-lane AVX2 kernel against its scalar twin (scan.h), call by call on the
 *     same candidates: the 1 .. 40 nearest disks of many disks of a dense gas whose
 *     clocks differ, symmetric or not, with and without an excluded partner and a
 *     horizon: the same best time, partner and count, and the same writes, to the bit.
 *   - grains_sim_repredict_all (each pair tested once, both disks keep the result)
 *     against the reference: every disk tested against every disk of its 3x3 cells by
 *     the scalar pair test (scan_pair_time, the image shift the cell wrap gives), in
 *     both boxes, dilute, dense, crowded (overflow lists), sparse and with a horizon.
 * The engine's trajectories against the O(N^2) event finder: test_engine_reference.c;
 * against today's recorded event logs: test_event_log.c. */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/sim.h"

#include "../../src/engine/scan.h" /* the kernels and the scalar pair test */

/* One call of a kernel and of the scalar one on the same candidates: cand[0 .. nc-1]
 * are the 40 disks nearest to disk i (minimum images, so many pairs meet), for nc =
 * 1 ... 40 (the four-lane kernels: padded with a itself to a multiple of 4, as the
 * callers do). Not symmetric: the same best time, partner and count, to the bit.
 * Symmetric: the same writes to every candidate (the particle arrays byte for byte).
 * With and without an excluded partner (one that meets) and a horizon. */
typedef void kernel_fn(grains_sim *, pair_scan *, const int32_t *, const double *, const double *, int);

static void kernel_counts(kernel_fn *kernel, int lanes_padded)
{
    enum { NC = 40 };
    const int32_t n = 600;
    grains_sim_config cfg = {.n = n, .phi = 0.3, .eta = 0.9, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = 47, .cell_occupancy = 0.0};
    grains_sim sim;
    char err[512];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    grains_sim_advance(&sim, (uint64_t)n * 2, INFINITY); /* clocks differ: lazy positions */
    const size_t bytes = (size_t)n * sizeof *sim.p;
    grains_particle *saved = malloc(bytes), *after_scalar = malloc(bytes);
    assert_non_null(saved);
    assert_non_null(after_scalar);
    memcpy(saved, sim.p, bytes);
    const double L = sim.size;
    int found = 0, compared = 0, symmetric_writes = 0;
    for (int32_t i = 0; i < n; i += 7) {
        grains_vec2 pi = grains_sim_position(&sim, i);
        /* the NC nearest disks by minimum image (insertion into a sorted list), with the
         * image shift the kernel adds to (a - b) */
        int32_t cand[NC + 4];
        double dist[NC], csx[NC + 4], csy[NC + 4];
        int have = 0;
        for (int32_t j = 0; j < n; ++j) {
            if (j == i) continue;
            grains_vec2 pj = grains_sim_position(&sim, j);
            double dx = pi.x - pj.x, dy = pi.y - pj.y;
            double sx = dx > 0.5 * L ? -L : dx < -0.5 * L ? L : 0.0, sy = dy > 0.5 * L ? -L : dy < -0.5 * L ? L : 0.0;
            double r2 = (dx + sx) * (dx + sx) + (dy + sy) * (dy + sy);
            int at = have < NC ? have++ : NC;
            while (at > 0 && dist[at - 1] > r2) {
                if (at < NC) { dist[at] = dist[at - 1]; cand[at] = cand[at - 1]; csx[at] = csx[at - 1]; csy[at] = csy[at - 1]; }
                --at;
            }
            if (at < NC) { dist[at] = r2; cand[at] = j; csx[at] = sx; csy[at] = sy; }
        }
        cand[i % NC] = i; /* a itself among them, as the callers' padding */
        double csx_all[NC + 4], csy_all[NC + 4];
        memcpy(csx_all, csx, sizeof csx);
        memcpy(csy_all, csy, sizeof csy);
        for (int variant = 0; variant < 4; ++variant) {
            const int symmetric = variant & 1, limited = variant & 2;
            const grains_particle *a = &sim.p[i];
            const double dta = sim.time - a->t;
            pair_scan ps0 = {.ax = a->x + a->vx * dta, .ay = a->y + a->vy * dta, .avx = a->vx, .avy = a->vy,
                             .now = sim.time, .horizon = limited ? sim.time + 0.002 : INFINITY, .s = sim.diameter,
                             .i = i, .exclude = limited ? cand[(i + 3) % NC] : -1, .symmetric = symmetric,
                             .acount = a->count, .best = INFINITY, .best_j = -1, .best_count = 0};
            for (int nc = 1; nc <= NC; ++nc) {
                pair_scan ps_scalar = ps0, ps_fast = ps0;
                memcpy(sim.p, saved, bytes);
                scan_candidates_scalar(&sim, &ps_scalar, cand, csx, csy, nc);
                memcpy(after_scalar, sim.p, bytes);
                memcpy(sim.p, saved, bytes);
                int padded = nc;
                int32_t kept[4];
                if (lanes_padded)
                    for (; padded & 3; ++padded) {
                        kept[padded - nc] = cand[padded];
                        cand[padded] = i;
                        csx[padded] = csy[padded] = 0.0;
                    }
                kernel(&sim, &ps_fast, cand, csx, csy, padded);
                for (int q = nc; q < padded; ++q) { /* the nearest-disk list back */
                    cand[q] = kept[q - nc];
                    csx[q] = csx_all[q];
                    csy[q] = csy_all[q];
                }
                if (ps_scalar.best_j != ps_fast.best_j || memcmp(&ps_scalar.best, &ps_fast.best, sizeof(double)) ||
                    ps_scalar.best_count != ps_fast.best_count)
                    fail_msg("disk %d, %d candidates, variant %d: scalar (%d at %.17g), kernel (%d at %.17g)", i, nc,
                             variant, ps_scalar.best_j, ps_scalar.best, ps_fast.best_j, ps_fast.best);
                assert_memory_equal(after_scalar, sim.p, bytes);
                symmetric_writes += symmetric && memcmp(after_scalar, saved, bytes) != 0;
                found += ps_scalar.best_j >= 0;
                ++compared;
            }
        }
    }
    memcpy(sim.p, saved, bytes);
    /* the comparisons are not between empty results */
    assert_true(found > compared / 4);
    assert_true(symmetric_writes > compared / 8);
    free(saved);
    free(after_scalar);
    grains_sim_free(&sim);
}

static void avx2_kernel_counts(void **state)
{
    (void)state;
    if (!grains_cpu_avx2()) skip(); /* no AVX2 on this machine */
    kernel_counts(scan_candidates_avx2, 1);
}

/* 1 if cells a and b are neighbours (or the same) in the 3x3 sense the scans use */
static int neighbour_cells(const grains_sim *sim, int32_t a, int32_t b)
{
    const int32_t m = sim->cells_per_side;
    int32_t dx = a % m - b % m, dy = a / m - b / m;
    if (sim->box == GRAINS_BOX_PERIODIC) {
        dx = (dx + m + 1) % m - 1; /* -1, 0, 1 when neighbours (m >= 4) */
        dy = (dy + m + 1) % m - 1;
    }
    return dx >= -1 && dx <= 1 && dy >= -1 && dy <= 1;
}

/* The reference prediction of disk i: the earliest contact with a disk of its 3x3
 * cells, each tested by the scalar pair test in index order. */
static pair_scan reference_prediction(grains_sim *sim, int32_t i)
{
    const grains_particle *a = &sim->p[i];
    const double dta = sim->time - a->t, L = sim->size;
    pair_scan ps = {.ax = a->x + a->vx * dta, .ay = a->y + a->vy * dta, .avx = a->vx, .avy = a->vy,
                    .now = sim->time, .horizon = sim->horizon, .s = sim->diameter, .i = i, .exclude = -1,
                    .symmetric = 0, .acount = a->count, .best = INFINITY, .best_j = -1, .best_count = 0};
    for (int32_t j = 0; j < sim->n; ++j) {
        if (j == i || !neighbour_cells(sim, sim->loc[i].cell, sim->loc[j].cell)) continue;
        double sx = 0.0, sy = 0.0;
        if (sim->box == GRAINS_BOX_PERIODIC) {
            /* the image the cell wrap gives: +-L where the raw difference exceeds L/2 */
            const grains_particle *b = &sim->p[j];
            double dx = ps.ax - (b->x + b->vx * (sim->time - b->t)), dy = ps.ay - (b->y + b->vy * (sim->time - b->t));
            sx = dx > 0.5 * L ? -L : dx < -0.5 * L ? L : 0.0;
            sy = dy > 0.5 * L ? -L : dy < -0.5 * L ? L : 0.0;
        }
        scan_pair_apply(sim, &ps, j, scan_pair_time(sim, &ps, j, sx, sy));
    }
    return ps;
}

static void compare_repredictions(grains_box_kind box, int32_t n, double phi, double occupancy, double horizon,
                                  uint64_t seed)
{
    grains_sim_config cfg = {.n = n, .phi = phi, .eta = 0.9, .box = box,
                             .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = seed,
                             .cell_occupancy = occupancy};
    grains_sim sim;
    char err[512];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    /* move on so that clocks differ (lazy positions) and cells have been crossed */
    grains_sim_advance(&sim, (uint64_t)n * 3, INFINITY);
    sim.horizon = sim.time + horizon;
    grains_sim_repredict_all(&sim);
    int32_t predicted = 0;
    for (int32_t i = 0; i < n; ++i) {
        pair_scan ref = reference_prediction(&sim, i);
        const grains_particle *p = &sim.p[i];
        if (memcmp(&p->pair_time, &ref.best, sizeof ref.best) || p->partner != ref.best_j)
            fail_msg("disk %d: engine (%d at %.17g), reference (%d at %.17g)", i, p->partner, p->pair_time, ref.best_j,
                     ref.best);
        if (p->partner >= 0) {
            assert_int_equal(p->partner_count, ref.best_count);
            ++predicted;
        }
    }
    assert_true(predicted > n / 10); /* the comparison is not between empty predictions */
    grains_sim_free(&sim);
}

static void repredict_periodic(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 3000, 0.05, 0.0, INFINITY, 7); }
static void repredict_dense(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 1000, 0.4, 0.0, INFINITY, 8); }
static void repredict_circle(void **state) { (void)state; compare_repredictions(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.0, INFINITY, 9); }
static void repredict_crowded(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 1000, 0.2, 9.0, INFINITY, 10); }
static void repredict_crowded_circle(void **state) { (void)state; compare_repredictions(GRAINS_BOX_CIRCLE, 1000, 0.2, 7.0, INFINITY, 15); }
static void repredict_small_box(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 40, 0.3, 0.0, INFINITY, 11); }
/* sparse cells (occupancy 0.3, the heating drivers' default): scan_half and scan_block_cells */
static void repredict_sparse_periodic(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 2000, 0.05, 0.3, INFINITY, 13); }
static void repredict_sparse_circle(void **state) { (void)state; compare_repredictions(GRAINS_BOX_CIRCLE, 1000, 0.1, 0.3, INFINITY, 14); }
static void repredict_horizon(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 2000, 0.1, 0.3, 0.2, 12); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(avx2_kernel_counts),
        cmocka_unit_test(repredict_periodic),
        cmocka_unit_test(repredict_dense),
        cmocka_unit_test(repredict_circle),
        cmocka_unit_test(repredict_crowded),
        cmocka_unit_test(repredict_crowded_circle),
        cmocka_unit_test(repredict_small_box),
        cmocka_unit_test(repredict_sparse_periodic),
        cmocka_unit_test(repredict_sparse_circle),
        cmocka_unit_test(repredict_horizon),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
