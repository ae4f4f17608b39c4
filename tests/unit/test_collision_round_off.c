/* A collision's overlap check against the clock's round-off. Contact times are absolute
 * times, exact only to ulp(t): at t = 1e4 (1.8e-12) a closing speed of 10 moves the pair
 * 1.8e-11 in one ulp, 2.9e-9 of the diameter 0.0063 used here (the size of a disk at
 * n = 100, phi = 1e-3 in the unit circle, where a 3000-collision run met it). Such a
 * shortfall is no overlap: the engine must neither count it nor assert (the sanitizer
 * build runs with asserts live). A real overlap is still counted. */
#include "test_support.h"

#include <math.h>

#include "grains/sim.h"

/* Two disks of diameter ~0.0063 in a periodic unit box (14 x 14 cells), every clock set to t0, sent at
 * each other head-on at closing speed 10; the first collision processed. */
static uint64_t overlaps_of_one_collision(uint64_t seed, double t0)
{
    grains_sim_config cfg = {.n = 2, .phi = 6.2832e-5, .eta = 0.9, .box = GRAINS_BOX_PERIODIC, .size = 1.0,
                             .init_temperature = 1.0, .seed = seed, .cell_occupancy = 0.01};
    grains_sim sim;
    char err[512];
    if (grains_sim_init(&sim, &cfg, err, sizeof err) != 0) fail_msg("%s", err);
    grains_vec2 dr = grains_sim_separation(&sim, 1, 0); /* from disk 0 to disk 1, minimum image */
    double dist = sqrt(vec2_norm2(dr));
    grains_vec2 u = vec2_scale(dr, 5.0 / dist);
    sim.time = t0;
    for (int32_t i = 0; i < 2; ++i) sim.p[i].t = t0;
    sim.p[0].vx = u.x, sim.p[0].vy = u.y;
    sim.p[1].vx = -u.x, sim.p[1].vy = -u.y;
    sim.p[0].count++, sim.p[1].count++;
    sim.speed2_bound = 25.0;
    grains_sim_repredict_all(&sim);
    assert_int_equal(grains_sim_advance(&sim, 1, INFINITY), GRAINS_DONE);
    assert_int_equal(sim.collisions, 1);
    uint64_t overlaps = sim.overlaps;
    grains_sim_free(&sim);
    return overlaps;
}

static void late_collisions_are_not_overlaps(void **state)
{
    (void)state;
    uint64_t found = 0;
    for (uint64_t seed = 1; seed <= 400; ++seed) found += overlaps_of_one_collision(seed, 1e4 + 0.37 * seed);
    assert_int_equal(found, 0);
}

/* The same pair at t0 = 0, stopped 1e-7 before its contact, with disk 1 then moved
 * 1e-6 diameters into disk 0: the collision finds the pair 1e-6 d deep and counts it
 * (the slack is round-off, far below 1e-6). */
static void a_real_overlap_is_counted(void **state)
{
    (void)state;
    grains_sim_config cfg = {.n = 2, .phi = 6.2832e-5, .eta = 0.9, .box = GRAINS_BOX_PERIODIC, .size = 1.0,
                             .init_temperature = 1.0, .seed = 3, .cell_occupancy = 0.01};
    grains_sim sim;
    char err[512];
    if (grains_sim_init(&sim, &cfg, err, sizeof err) != 0) fail_msg("%s", err);
    grains_vec2 dr = grains_sim_separation(&sim, 1, 0);
    double dist = sqrt(vec2_norm2(dr));
    grains_vec2 u = vec2_scale(dr, 5.0 / dist);
    sim.p[0].vx = u.x, sim.p[0].vy = u.y;
    sim.p[1].vx = -u.x, sim.p[1].vy = -u.y;
    sim.p[0].count++, sim.p[1].count++;
    sim.speed2_bound = 25.0;
    grains_sim_repredict_all(&sim);
    /* (the pair is predicted once the disks are in neighbouring cells) */
    double contact = INFINITY;
    for (int k = 0; k < 1000 && !isfinite(contact); ++k) {
        grains_sim_advance(&sim, 1, sim.time + 1e-3);
        contact = fmin(sim.p[0].pair_time, sim.p[1].pair_time);
    }
    assert_true(isfinite(contact));
    grains_sim_advance(&sim, 1, contact - 1e-7);
    assert_int_equal(sim.collisions, 0);
    grains_vec2 dir = vec2_scale(dr, 1.0 / dist);
    sim.p[1].x -= 1e-6 * sim.diameter * dir.x;
    sim.p[1].y -= 1e-6 * sim.diameter * dir.y;
#ifdef NDEBUG
    assert_int_equal(grains_sim_advance(&sim, 1, INFINITY), GRAINS_DONE);
    assert_int_equal(sim.collisions, 1);
    assert_int_equal(sim.overlaps, 1);
    grains_sim_free(&sim);
#else
    grains_sim_free(&sim);
    skip(); /* with asserts live (the sanitizer build) the engine aborts here by design */
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(late_collisions_are_not_overlaps),
        cmocka_unit_test(a_real_overlap_is_counted),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
