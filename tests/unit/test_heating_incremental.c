/* The incremental central-disc heating step (only the kicked disks re-predicted; the
 * others get the centre-of-mass shift through grains_sim_shift_velocity and keep their
 * pair predictions, a Galilean shift) against the simple references:
 *   - the O(N^2) brute-force event finder, from the same state, before every collision
 *     or wall contact that comes before the next heating step (no collision missed,
 *     none early), over many heating steps;
 *   - the full-rebuild step (grains_drive_driver_full_rebuild: every prediction rebuilt
 *     at every heating step), run beside it: the same velocities to the bit at the
 *     first step (the arithmetic of the kicks and of the shift is the same), then the
 *     same event sequence (pairs and heatings) with times and states agreeing to
 *     round-off (the kept pair times and the recomputed ones differ in their last bits). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>

#include "grains/drivers.h"
#include "grains/sim.h"

static void init_central(grains_sim *sim, grains_drive_state *d, grains_box_kind box, int full_rebuild, uint64_t seed)
{
    grains_sim_config cfg = {.n = 350, .phi = 0.05, .eta = 0.8, .box = box, .size = 2.0, .tc = 1e-5,
                             .init_temperature = 0.05, .sample_dt = 0.0, .seed = seed, .cell_occupancy = 0.3};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &cfg, err, sizeof err), 0);
    sim->neighbour_lists = 0; /* the cell path (the lists: test_neighbour_lists.c) */
    sim->comoving_frame = 0;  /* the shift path (the co-moving frame: test_comoving_frame.c) */
    assert_int_equal(grains_drive_init(d, GRAINS_DRIVE_CENTRAL_DISC, 1.0, 1e-3, 0.5, seed, sim->n), 0);
    grains_sim_set_driver(sim, full_rebuild ? grains_drive_driver_full_rebuild(d) : grains_drive_driver(d));
}

static void matches_brute_force_finder(void **state)
{
    (void)state;
    grains_sim sim;
    grains_drive_state d;
    /* the first 100 steps with the full rebuild (predictions cut at the next step), then
     * the incremental driver swapped in as a resumed run does: its first step must
     * rebuild what was cut */
    init_central(&sim, &d, GRAINS_BOX_PERIODIC, 1, 7);
    grains_sim_advance(&sim, UINT64_MAX, 100.5 * d.dt);
    assert_true(sim.horizon < INFINITY);
    sim.driver = grains_drive_driver(&d);
    assert_false(sim.driver.ops->changes_all);
    int checked = 0;
    while (sim.driver_events < 2000) {
        int32_t fi, fj;
        if (ts_step_against_reference(&sim, checked, &fi, &fj)) ++checked;
        /* a heating step comes first: do it (and nothing after it) */
        else grains_sim_advance(&sim, UINT64_MAX, sim.next_driver_time);
    }
    printf("incremental central-disc: %d events checked against the brute-force finder over %llu heating steps "
           "(%llu stale events)\n", checked, (unsigned long long)sim.driver_events, (unsigned long long)sim.stale_events);
    assert_true(checked > 500);
    assert_true(sim.horizon == INFINITY);
    assert_true(sim.heatings > 0);
    assert_int_equal(grains_sim_count_overlaps(&sim), 0);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

/* A test driver that makes the shift large: every step kicks every 7th disk (a rotating
 * subset) and shifts all the others by one random u of the order of the thermal speed,
 * so that a shifted disk's cell crossings and wall contacts move far from where they
 * were predicted (the heating drivers' shift, the mean of the kicks, is tiny). Leaving
 * out the re-prediction of the shifted disks' local events fails the circle case within
 * ten events (checked by hand); in the periodic box a wrong crossing mostly corrects
 * itself at once (the next crossing is predicted "now"), so that case is the weaker. */
typedef struct shifter { double dt; uint64_t steps; grains_rng rng; } shifter;
static double shifter_next(void *self, const grains_sim *sim) { (void)sim; shifter *s = self; return (double)(s->steps + 1) * s->dt; }
static void shifter_apply(void *self, grains_sim *sim)
{
    shifter *s = self;
    double ux = 0.6 * grains_rng_centered(&s->rng), uy = 0.6 * grains_rng_centered(&s->rng);
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 v = grains_sim_velocity(sim, i);
        if ((uint64_t)i % 7 == s->steps % 7)
            grains_sim_set_velocity(sim, i, vec2(v.x + 0.3 * grains_rng_centered(&s->rng) - ux,
                                                 v.y + 0.3 * grains_rng_centered(&s->rng) - uy));
        else grains_sim_shift_velocity(sim, i, vec2(v.x - ux, v.y - uy));
    }
    s->steps++;
}

static void large_shifts_match_brute_force_finder(grains_box_kind box, uint64_t steps)
{
    grains_sim_config cfg = {.n = 200, .phi = 0.1, .eta = 0.9, .box = box, .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0,
                             .init_temperature = 0.1, .sample_dt = 0.0, .seed = 5};
    char err[256];
    grains_sim sim;
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    sim.neighbour_lists = 0; /* the shifted disks' kept predictions (the lists rebuild them all) */
    static const grains_driver_ops ops = {.name = "shifter", .next_time = shifter_next, .apply = shifter_apply};
    shifter sh = {.dt = 0.01, .steps = 0};
    grains_rng_init(&sh.rng, 5, "shifter");
    grains_sim_set_driver(&sim, (grains_driver){&ops, &sh});
    int checked = 0;
    while (sim.driver_events < steps) {
        int32_t fi, fj;
        if (ts_step_against_reference(&sim, checked, &fi, &fj)) ++checked;
        else grains_sim_advance(&sim, UINT64_MAX, sim.next_driver_time);
    }
    printf("large Galilean shifts (%s box): %d events checked against the brute-force finder, %llu cell crossings\n",
           box == GRAINS_BOX_PERIODIC ? "periodic" : "circle", checked, (unsigned long long)sim.cell_crossings);
    assert_true(checked > 1000);
    assert_true(box == GRAINS_BOX_PERIODIC || sim.wall_contacts > 100);
    assert_int_equal(grains_sim_count_overlaps(&sim), 0);
    grains_sim_free(&sim);
}
static void large_shifts_periodic(void **state) { (void)state; large_shifts_match_brute_force_finder(GRAINS_BOX_PERIODIC, 1500); }
static void large_shifts_circle(void **state) { (void)state; large_shifts_match_brute_force_finder(GRAINS_BOX_CIRCLE, 250); }

static double max_state_difference(const grains_sim *a, const grains_sim *b)
{
    double m = 0.0;
    for (int32_t i = 0; i < a->n; ++i) {
        grains_vec2 dr = grains_sim_position(a, i), ds = grains_sim_position(b, i);
        m = fmax(m, fmax(fabs(dr.x - ds.x), fabs(dr.y - ds.y)));
        m = fmax(m, fmax(fabs(a->p[i].vx - b->p[i].vx), fabs(a->p[i].vy - b->p[i].vy)));
    }
    return m;
}

static void same_trajectory_as_full_rebuild(void **state)
{
    (void)state;
    grains_sim fast, full;
    grains_drive_state df, dr;
    init_central(&fast, &df, GRAINS_BOX_PERIODIC, 0, 11);
    init_central(&full, &dr, GRAINS_BOX_PERIODIC, 1, 11);
    assert_true(full.driver.ops->changes_all);
    /* the first heating step: the same velocities and energies to the bit */
    grains_sim_advance(&fast, UINT64_MAX, fast.next_driver_time);
    grains_sim_advance(&full, UINT64_MAX, full.next_driver_time);
    assert_int_equal(fast.driver_events, 1);
    assert_int_equal(full.driver_events, 1);
    assert_int_equal(fast.collisions, 0); /* (none before it, so every state is the same bits) */
    {
        for (int32_t i = 0; i < fast.n; ++i) {
            assert_true(fast.p[i].vx == full.p[i].vx && fast.p[i].vy == full.p[i].vy);
            assert_true(fast.p[i].x == full.p[i].x && fast.p[i].y == full.p[i].y);
        }
        assert_true(fast.energy_in == full.energy_in && fast.kinetic_energy == full.kinetic_energy);
    }
    /* then event by event: the same collisions in the same order, over many steps */
    double worst_time = 0.0;
    int collisions = 0;
    while (fast.driver_events < 1500) {
        int32_t ai, aj, bi, bj;
        assert_int_equal(grains_sim_step_physical(&fast, &ai, &aj), GRAINS_RUNNING);
        assert_int_equal(grains_sim_step_physical(&full, &bi, &bj), GRAINS_RUNNING);
        /* (which disk of the pair held the prediction may differ) */
        if (aj >= 0 && ai > aj) { int32_t t = ai; ai = aj; aj = t; }
        if (bj >= 0 && bi > bj) { int32_t t = bi; bi = bj; bj = t; }
        if (ai != bi || aj != bj || fast.driver_events != full.driver_events)
            fail_msg("collision %d differs: (%d,%d) after %llu steps vs (%d,%d) after %llu", collisions, ai, aj,
                     (unsigned long long)fast.driver_events, bi, bj, (unsigned long long)full.driver_events);
        worst_time = fmax(worst_time, fabs(fast.time - full.time));
        ++collisions;
    }
    double worst_state = max_state_difference(&fast, &full);
    printf("central-disc incremental vs full rebuild: %d collisions, %llu heating steps, worst time difference "
           "%.3g, final state difference %.3g, energy_in %.17g vs %.17g\n", collisions,
           (unsigned long long)fast.driver_events, worst_time, worst_state, fast.energy_in, full.energy_in);
    assert_true(collisions > 300);
    assert_int_equal(fast.heatings, full.heatings);
    /* round-off, amplified by the collisions since (a factor of order l/d per collision
     * along a chain), far below any physical scale */
    assert_true(worst_time < 1e-9);
    assert_true(worst_state < 1e-9);
    assert_true(fabs(fast.energy_in - full.energy_in) < 1e-9 * full.energy_in);
    grains_drive_free(&df);
    grains_drive_free(&dr);
    grains_sim_free(&fast);
    grains_sim_free(&full);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(matches_brute_force_finder),
        cmocka_unit_test(large_shifts_periodic),
        cmocka_unit_test(large_shifts_circle),
        cmocka_unit_test(same_trajectory_as_full_rebuild),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
