/* The fast engine (cells, calendar, lazy clocks, cached predictions) against the
 * O(N^2) brute-force event finder: from the same state both must name the same next
 * collision or wall contact at the same time, event after event. Comparing at every
 * step (rather than two independent runs) avoids the exponential divergence of
 * hard-disk trajectories, so the comparison can run for many events. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>

#include "grains/sim.h"

static void compare_engines_in_cells(grains_box_kind box, int32_t n, double phi, double eta, uint64_t seed, int events,
                                     double occupancy)
{
    grains_sim_config cfg = {.n = n, .phi = phi, .eta = eta, .box = box,
                             .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .tc = 0.0,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = seed,
                             .cell_occupancy = occupancy};
    grains_sim sim;
    char err[512];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    int walls = 0, pairs = 0, crowded = 0;
    for (int k = 0; k < events; ++k) {
        int32_t fi, fj;
        /* no driver: every event is a physical one */
        assert_int_equal(ts_step_against_reference(&sim, k, &fi, &fj), 1);
        if (fj < 0) ++walls; else ++pairs;
        if (occupancy > GRAINS_CELL_SLOTS && k % 100 == 0)
            for (int32_t c = 0; c < sim.cells_per_side * sim.cells_per_side; ++c)
                crowded += sim.cells[c].count > GRAINS_CELL_SLOTS;
    }
    /* crowded cells: disks beyond the slots are on the overflow lists, which must be used */
    if (occupancy > GRAINS_CELL_SLOTS) assert_true(crowded > 0);
    assert_true(pairs > events / 4);
    if (box == GRAINS_BOX_CIRCLE) assert_true(walls > 0);
    assert_int_equal(sim.overlaps, 0);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    grains_sim_free(&sim);
}

static void compare_engines(grains_box_kind box, int32_t n, double phi, double eta, uint64_t seed, int events)
{
    compare_engines_in_cells(box, n, phi, eta, seed, events, 0.0);
}

static void periodic_dilute_elastic(void **state) { (void)state; compare_engines(GRAINS_BOX_PERIODIC, 60, 0.05, 1.0, 1, 20000); }
static void periodic_dense_inelastic(void **state) { (void)state; compare_engines(GRAINS_BOX_PERIODIC, 80, 0.3, 0.8, 2, 20000); }
static void circle_dilute(void **state) { (void)state; compare_engines(GRAINS_BOX_CIRCLE, 60, 0.05, 0.9, 3, 20000); }
static void circle_dense(void **state) { (void)state; compare_engines(GRAINS_BOX_CIRCLE, 100, 0.35, 1.0, 4, 20000); }
/* about 8 disks per cell: every cell's slots full, the rest on overflow lists */
static void periodic_crowded_cells(void **state) { (void)state; compare_engines_in_cells(GRAINS_BOX_PERIODIC, 300, 0.2, 0.9, 5, 8000, 8.0); }
static void circle_crowded_cells(void **state) { (void)state; compare_engines_in_cells(GRAINS_BOX_CIRCLE, 200, 0.2, 0.9, 6, 8000, 8.0); }

/* The O(N) overlap count (run at the end of every run) finds what the O(N^2) one does,
 * in both boxes: a disk pushed into its nearest neighbour is counted by both. */
static void overlap_counts_agree(grains_box_kind box)
{
    grains_sim_config cfg = {.n = 300, .phi = 0.4, .eta = 1.0, .box = box,
                             .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .init_temperature = 1.0, .seed = 9};
    grains_sim sim;
    char err[512];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    assert_int_equal(grains_sim_count_overlaps_fast(&sim), 0);
    /* disk 0's nearest neighbour, closer than a cell width (so in an adjacent cell) */
    int32_t near = -1;
    double best = INFINITY;
    for (int32_t j = 1; j < sim.n; ++j) {
        double d = sqrt(vec2_norm2(grains_sim_separation(&sim, j, 0)));
        if (d < best) { best = d; near = j; }
    }
    assert_true(near > 0 && best < sim.cell_width);
    grains_vec2 dr = grains_sim_separation(&sim, near, 0);
    double shrink = 0.9 * sim.diameter / best; /* now 0.9 diameters from disk 0 */
    sim.p[near].x -= dr.x * (1.0 - shrink);
    sim.p[near].y -= dr.y * (1.0 - shrink);
    uint64_t slow = ts_count_overlaps(&sim);
    assert_true(slow >= 1);
    assert_int_equal(grains_sim_count_overlaps_fast(&sim), slow);
    grains_sim_free(&sim);
}

static void overlap_counts_periodic(void **state) { (void)state; overlap_counts_agree(GRAINS_BOX_PERIODIC); }
static void overlap_counts_circle(void **state) { (void)state; overlap_counts_agree(GRAINS_BOX_CIRCLE); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(periodic_dilute_elastic),
        cmocka_unit_test(periodic_dense_inelastic),
        cmocka_unit_test(circle_dilute),
        cmocka_unit_test(circle_dense),
        cmocka_unit_test(periodic_crowded_cells),
        cmocka_unit_test(circle_crowded_cells),
        cmocka_unit_test(overlap_counts_periodic),
        cmocka_unit_test(overlap_counts_circle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
