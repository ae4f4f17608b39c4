/* The incremental heating step against the O(N^2) brute-force event finder, from the
 * same state, before every collision or wall contact that comes before the next heating
 * step (no collision missed, none early), over many heating steps:
 *   - central-disc (only the kicked disks re-predicted, the centre-of-mass removal a
 *     change of the co-moving frame);
 *   - a driver that kicks one disk and shifts every other by large random velocities
 *     (grains_sim_shift_velocity: the shifted disks keep their pair predictions, a
 *     Galilean shift), in both boxes.
 * The trajectory of central-disc against its full-rebuild form: test_comoving_frame.c. */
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
    assert_int_equal(ts_count_overlaps(&sim), 0);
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
    assert_int_equal(ts_count_overlaps(&sim), 0);
    grains_sim_free(&sim);
}
static void large_shifts_periodic(void **state) { (void)state; large_shifts_match_brute_force_finder(GRAINS_BOX_PERIODIC, 1500); }
static void large_shifts_circle(void **state) { (void)state; large_shifts_match_brute_force_finder(GRAINS_BOX_CIRCLE, 250); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(matches_brute_force_finder),
        cmocka_unit_test(large_shifts_periodic),
        cmocka_unit_test(large_shifts_circle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
