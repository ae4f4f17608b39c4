/* cell_occupancy: the automatic value (grains_run_params_resolve) and what the cell size
 * does to a trajectory.
 *   - auto is the drive's default (1; 0.3 for uniform and central-disc) down to
 *     phi = pi / 3200, and pi / (3200 phi) below (cells a twentieth of the mean free path
 *     wide), at most 10, and in the periodic box at most N / 20; a given value is kept.
 *   - The cells decide which pairs are tested and when (crossings), not the physics: the
 *     placement of the disks tests overlaps against every disk within a diameter, so the
 *     initial state is the same to the bit for any cell size, and the events that follow
 *     are the same, with positions that differ by round-off (a crossing brings the
 *     disk's clock up to date, x += v (t - t_i), and so rounds x at other times), which
 *     then grows as any perturbation of a hard-disk gas does. */
#include "test_support.h"

#include <math.h>
#include <string.h>

#include "grains/run.h"
#include "grains/sim.h"

static double auto_occupancy(const char *const *sets)
{
    grains_run_params p;
    char err[GRAINS_ERR_LEN];
    grains_run_params_defaults(&p);
    for (int k = 0; sets[k]; ++k) assert_int_equal(grains_params_set(grains_run_param_table, &p, sets[k], err, sizeof err), 0);
    if (grains_run_params_resolve(&p, err, sizeof err) != 0) fail_msg("%s", err);
    return p.cell_occupancy;
}

static void auto_value(void **state)
{
    (void)state;
    const double pi = 3.14159265358979323846;
    /* the densities of every preset but collapse/q1's two dilute points: the default */
    const char *wall_1e3[] = {"box=circle", "drive=wall", "n=800", "phi=1e-3", NULL};
    assert_true(auto_occupancy(wall_1e3) == 1.0);
    const char *wall_05[] = {"box=circle", "drive=wall", "n=350", "phi=0.05", NULL};
    assert_true(auto_occupancy(wall_05) == 1.0);
    const char *uniform[] = {"drive=uniform", "phi=0.01", NULL};
    assert_true(auto_occupancy(uniform) == 0.3);
    /* the dilute wall runs of collapse/q1 */
    const char *q1_800[] = {"box=circle", "drive=wall", "n=800", "phi=1.25e-4", NULL};
    assert_true(fabs(auto_occupancy(q1_800) - pi / (3200.0 * 1.25e-4)) < 1e-12);
    const char *q1_200[] = {"box=circle", "drive=wall", "n=200", "phi=5e-4", NULL};
    assert_true(fabs(auto_occupancy(q1_200) - pi / (3200.0 * 5e-4)) < 1e-12);
    /* uniform keeps 0.3 until pi / (3200 phi) exceeds it, below phi = 3.3e-3 */
    const char *uniform_dilute[] = {"drive=uniform", "phi=4e-3", NULL};
    assert_true(auto_occupancy(uniform_dilute) == 0.3);
    const char *uniform_very[] = {"drive=uniform", "phi=1e-3", NULL};
    assert_true(fabs(auto_occupancy(uniform_very) - pi / 3.2) < 1e-12);
    /* the caps */
    const char *tiny[] = {"box=circle", "n=800", "phi=1e-7", NULL};
    assert_true(auto_occupancy(tiny) == 10.0);
    const char *small_periodic[] = {"n=100", "phi=1e-6", NULL};
    assert_true(auto_occupancy(small_periodic) == 5.0);
    /* given: kept */
    const char *given[] = {"box=circle", "n=800", "phi=1.25e-4", "cell_occupancy=1", NULL};
    assert_true(auto_occupancy(given) == 1.0);
}

/* The periodic box's cap leaves 4 cells a side: the run starts. */
static void small_dilute_periodic_box_starts(void **state)
{
    (void)state;
    grains_sim_config cfg = {.n = 100, .phi = 1e-6, .eta = 1.0, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                             .init_temperature = 1.0, .seed = 4,
                             .cell_occupancy = auto_occupancy((const char *[]){"n=100", "phi=1e-6", NULL})};
    grains_sim sim;
    char err[512];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    assert_int_equal(sim.cells_per_side, 4);
    grains_sim_free(&sim);
}

static void same_events_to_round_off(void **state)
{
    (void)state;
    const double occupancy[] = {1.0, 7.853981633974483};
    grains_sim sim[2];
    char err[512];
    for (int k = 0; k < 2; ++k) {
        grains_sim_config cfg = {.n = 800, .phi = 1.25e-4, .eta = 0.8, .box = GRAINS_BOX_CIRCLE, .size = 1.0,
                                 .init_temperature = 1.0, .seed = 12, .cell_occupancy = occupancy[k]};
        assert_int_equal(grains_sim_init(&sim[k], &cfg, err, sizeof err), 0);
    }
    assert_true(sim[0].cells_per_side > sim[1].cells_per_side);
    for (int32_t i = 0; i < sim[0].n; ++i) {
        assert_memory_equal(&sim[0].p[i].x, &sim[1].p[i].x, sizeof(double));
        assert_memory_equal(&sim[0].p[i].y, &sim[1].p[i].y, sizeof(double));
        assert_memory_equal(&sim[0].p[i].vx, &sim[1].p[i].vx, sizeof(double));
        assert_memory_equal(&sim[0].p[i].vy, &sim[1].p[i].vy, sizeof(double));
    }
    /* 400 collisions and wall contacts: the same events, positions the same to round-off
     * at first, the differences then growing (a collision multiplies a disk's error by
     * up to ~ the mean free path over the diameter, ~4e3 here) */
    double worst = 0.0, worst_time = 0.0;
    int pairs = 0;
    for (int e = 0; e < 400; ++e) {
        int32_t i[2], j[2];
        for (int k = 0; k < 2; ++k) assert_int_equal(grains_sim_step_physical(&sim[k], &i[k], &j[k]), GRAINS_RUNNING);
        /* the same event (a pair's two disks hold the same prediction: either may come
         * first out of the calendar) */
        if (j[0] >= 0 && i[0] != i[1]) {
            int32_t t = i[1]; i[1] = j[1]; j[1] = t;
        }
        if (i[0] != i[1] || j[0] != j[1]) print_message("event %d: (%d, %d) and (%d, %d)\n", e, i[0], j[0], i[1], j[1]);
        assert_int_equal(i[0], i[1]);
        assert_int_equal(j[0], j[1]);
        pairs += j[0] >= 0;
        worst_time = fmax(worst_time, fabs(sim[0].time - sim[1].time));
        for (int32_t d = 0; d < sim[0].n; ++d) {
            grains_vec2 a = grains_sim_position(&sim[0], d), b = grains_sim_position(&sim[1], d);
            worst = fmax(worst, fmax(fabs(a.x - b.x), fabs(a.y - b.y)));
        }
        /* measured: 7e-15 after 50 events, 7e-13 after 100, 1e-10 after 150, 2e-7 after
         * 400 (127 collisions): the exponential growth of any perturbation of a hard-disk
         * gas, here from round-off */
        if (e + 1 == 50) assert_true(worst < 1e-13);
    }
    print_message("400 events (%d collisions, t = %.3g): largest difference of a position %.3g (box radius 1), "
                  "of an event time %.3g\n", pairs, sim[0].time, worst, worst_time);
    assert_true(pairs > 50);
    assert_true(worst < 1e-5);
    assert_true(worst_time < 1e-5);
    assert_true(sim[0].cell_crossings > 2 * sim[1].cell_crossings);
    for (int k = 0; k < 2; ++k) grains_sim_free(&sim[k]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(auto_value),
        cmocka_unit_test(small_dilute_periodic_box_starts),
        cmocka_unit_test(same_events_to_round_off),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
