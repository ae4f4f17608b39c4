/* Conservation laws of the engine.
 * - Momentum: every collision conserves it exactly (eq. (1) of the paper), so in the
 *   periodic box the total stays at its initial zero to round-off.
 * - Energy: with eta = 1 it is conserved (relative drift below 1e-12 over 10^6 events);
 *   with eta < 1 the kinetic energy falls by exactly the sum of the per-collision losses
 *   (1 - eta^2)/4 [(v_i - v_j).n]^2.
 * - The TC model makes collisions within tc of a previous one elastic.
 * - Inelastic collapse ends a run with GRAINS_COLLAPSE instead of a hang. */
#include "test_support.h"

#include <math.h>

#include "grains/sim.h"

static grains_sim_config config(grains_box_kind box, int32_t n, double phi, double eta, uint64_t seed)
{
    grains_sim_config c = {.n = n, .phi = phi, .eta = eta, .box = box,
                           .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .init_temperature = 1.0,
                           .sample_dt = 0.0, .seed = seed};
    return c;
}

typedef struct loss_log {
    double sum;
    uint64_t count;
} loss_log;

static void log_loss(void *self, const grains_sim *sim, int32_t i, int32_t j, double lost)
{
    (void)sim; (void)i; (void)j;
    loss_log *l = self;
    l->sum += lost;
    l->count++;
}

static void elastic_energy_and_momentum(grains_box_kind box)
{
    grains_sim_config c = config(box, 500, 0.1, 1.0, 11);
    grains_sim sim;
    char err[256];
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    double e0 = grains_sim_kinetic_energy_exact(&sim);
    while (sim.events < 1000000) assert_int_equal(grains_sim_advance(&sim, sim.collisions + 10000, INFINITY), GRAINS_DONE);
    double e1 = grains_sim_kinetic_energy_exact(&sim);
    assert_true(fabs(e1 - e0) < 1e-12 * e0);
    if (box == GRAINS_BOX_PERIODIC) {
        grains_vec2 p = grains_sim_momentum(&sim);
        /* sum of 500 velocities of order 1: round-off ~ 1e-13 */
        assert_true(fabs(p.x) < 1e-10 && fabs(p.y) < 1e-10);
    } else {
        assert_true(sim.wall_contacts > 0);
    }
    assert_int_equal(sim.overlaps, 0);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    grains_sim_free(&sim);
}

static void elastic_periodic(void **state) { (void)state; elastic_energy_and_momentum(GRAINS_BOX_PERIODIC); }
static void elastic_circle(void **state) { (void)state; elastic_energy_and_momentum(GRAINS_BOX_CIRCLE); }

static void inelastic_losses_account_for_the_energy(void **state)
{
    (void)state;
    for (int b = 0; b < 2; ++b) {
        grains_sim_config c = config(b ? GRAINS_BOX_CIRCLE : GRAINS_BOX_PERIODIC, 400, 0.05, 0.9, 12);
        grains_sim sim;
        char err[256];
        assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
        loss_log log = {0, 0};
        static const grains_observer_ops ops = {.on_collision = log_loss};
        grains_observer obs = {&ops, &log};
        grains_sim_add_observer(&sim, obs);
        double e0 = grains_sim_kinetic_energy_exact(&sim);
        assert_int_equal(grains_sim_advance(&sim, 10000, INFINITY), GRAINS_DONE);
        double e1 = grains_sim_kinetic_energy_exact(&sim);
        assert_int_equal(log.count, 10000);
        assert_true(e1 < 0.5 * e0); /* it did cool */
        assert_true(fabs((e0 - e1) - log.sum) < 1e-12 * e0);
        assert_true(fabs(sim.energy_lost - log.sum) < 1e-12 * e0);
        /* the running total the engine keeps agrees with the exact sum */
        assert_true(fabs(sim.kinetic_energy - e1) < 1e-10 * e0);
        if (!b) {
            grains_vec2 p = grains_sim_momentum(&sim);
            assert_true(fabs(p.x) < 1e-10 && fabs(p.y) < 1e-10);
        }
        assert_int_equal(ts_count_overlaps(&sim), 0);
        grains_sim_free(&sim);
    }
}

static void tc_model_makes_repeated_collisions_elastic(void **state)
{
    (void)state;
    /* tc longer than the whole run: after its first collision every disk collides
     * elastically, so only first collisions lose energy. */
    grains_sim_config c = config(GRAINS_BOX_PERIODIC, 300, 0.1, 0.5, 13);
    c.tc = 1e9;
    grains_sim sim;
    char err[256];
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    assert_int_equal(grains_sim_advance(&sim, 1000, INFINITY), GRAINS_DONE);
    double lost_early = sim.energy_lost;
    uint64_t c0 = sim.collisions;
    assert_int_equal(grains_sim_advance(&sim, 30000, INFINITY), GRAINS_DONE);
    /* at most one lossy collision per disk in all, and all of them long done */
    int32_t virgin = 0;
    for (int32_t i = 0; i < sim.n; ++i) virgin += sim.loc[i].last_collision == -INFINITY;
    assert_int_equal(virgin, 0);
    assert_true(sim.collisions - c0 > 20000);
    assert_true(sim.energy_lost >= lost_early);
    assert_true(sim.energy_lost - lost_early < 0.1 * grains_sim_kinetic_energy_exact(&sim) + 1e-12 ||
                sim.energy_lost - lost_early == 0.0);
    grains_sim_free(&sim);
}

static void collapse_is_detected_not_a_hang(void **state)
{
    (void)state;
    /* Nearly perfectly inelastic disks in a dense box collapse in finite time
     * (McNamara & Young 1994): the guard must stop the run. */
    grains_sim_config c = config(GRAINS_BOX_PERIODIC, 400, 0.4, 0.05, 14);
    grains_sim sim;
    char err[256];
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    grains_status st = grains_sim_advance(&sim, UINT64_MAX, INFINITY);
    assert_int_equal(st, GRAINS_COLLAPSE);
    grains_sim_free(&sim);
    /* with the TC model the same state runs on */
    c.tc = 1e-4;
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    assert_int_equal(grains_sim_advance(&sim, 200000, INFINITY), GRAINS_DONE);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    grains_sim_free(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(elastic_periodic),
        cmocka_unit_test(elastic_circle),
        cmocka_unit_test(inelastic_losses_account_for_the_energy),
        cmocka_unit_test(tc_model_makes_repeated_collisions_elastic),
        cmocka_unit_test(collapse_is_detected_not_a_hang),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
