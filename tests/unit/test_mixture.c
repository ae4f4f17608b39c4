/* Two species in the engine (n2, mass2, size2; docs/engine.md, "Mixtures").
 * - Two equal species (mass2 = size2 = 1) are one species: the same trajectory, bit for
 *   bit, as n2 = 0 (the mixture's collision rule, placement and scans give the one-species
 *   expressions' values when the masses are 1 and the radii equal).
 * - Unequal species against the O(N^2) reference finder (each pair at r_i + r_j, each
 *   disk's wall at R - r_i), event after event, in both boxes: no collision is missed,
 *   none is early, no overlap.
 * - Conservation with masses: sum m_i v_i stays 0 in the periodic box, and with e = 1 the
 *   kinetic energy sum m_i v_i^2 / 2 stays; with e < 1 it falls by exactly the sum of
 *   the losses mu (1 - e^2) g_n^2 / 2 (collision.h).
 * - phi is the area fraction of all disks: pi (n1 r1^2 + n2 r2^2) / A.
 * - The uniform drive's kicks: equal in velocity, each species gains m_i h dt / 12 per
 *   disk and step (<|f|^2> = 2/12), equal in momentum h dt / (12 m_i) (Barrat & Trizac,
 *   Granular Matter 4, 57 (2002); the rule in drivers.h). */
#include "test_support.h"

#include <math.h>
#include <string.h>

#include "grains/drivers.h"
#include "grains/sim.h"

static grains_sim_config config(grains_box_kind box, int32_t n, int32_t n2, double mass2, double size2, double phi,
                                double eta, uint64_t seed)
{
    grains_sim_config c = {.n = n, .phi = phi, .eta = eta, .box = box,
                           .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .init_temperature = 1.0,
                           .sample_dt = 0.0, .seed = seed, .n2 = n2, .mass2 = mass2, .size2 = size2};
    return c;
}

static void equal_species_are_one(grains_box_kind box)
{
    char err[256];
    grains_sim a, b;
    grains_sim_config ca = config(box, 400, 0, 1.0, 1.0, 0.2, 0.8, 5), cb = config(box, 400, 150, 1.0, 1.0, 0.2, 0.8, 5);
    assert_int_equal(grains_sim_init(&a, &ca, err, sizeof err), 0);
    assert_int_equal(grains_sim_init(&b, &cb, err, sizeof err), 0);
    assert_true(b.mixture && !a.mixture);
    assert_int_equal(grains_sim_advance(&a, 20000, INFINITY), GRAINS_DONE);
    assert_int_equal(grains_sim_advance(&b, 20000, INFINITY), GRAINS_DONE);
    assert_true(a.time == b.time);
    assert_true(a.events == b.events && a.wall_contacts == b.wall_contacts);
    assert_true(a.energy_lost == b.energy_lost && a.virial == b.virial);
    for (int32_t i = 0; i < a.n; ++i) {
        grains_vec2 xa = grains_sim_position(&a, i), xb = grains_sim_position(&b, i);
        grains_vec2 va = grains_sim_velocity(&a, i), vb = grains_sim_velocity(&b, i);
        assert_true(memcmp(&xa, &xb, sizeof xa) == 0 && memcmp(&va, &vb, sizeof va) == 0);
    }
    grains_sim_free(&a);
    grains_sim_free(&b);
}
static void equal_species_periodic(void **state) { (void)state; equal_species_are_one(GRAINS_BOX_PERIODIC); }
static void equal_species_circle(void **state) { (void)state; equal_species_are_one(GRAINS_BOX_CIRCLE); }

static void against_reference(grains_box_kind box, double mass2, double size2, double phi)
{
    char err[256];
    grains_sim sim;
    grains_sim_config c = config(box, 300, 100, mass2, size2, phi, 0.9, 17);
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    int walls = 0, unlike = 0;
    for (int k = 0; k < 6000; ++k) {
        int32_t fi, fj;
        assert_int_equal(ts_step_against_reference(&sim, k, &fi, &fj), 1);
        if (fj < 0) ++walls;
        else unlike += grains_sim_species(&sim, fi) != grains_sim_species(&sim, fj);
    }
    assert_true(unlike > 500);
    if (box == GRAINS_BOX_CIRCLE) assert_true(walls > 0);
    assert_int_equal(sim.overlaps, 0);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    assert_int_equal(grains_sim_count_overlaps_fast(&sim), 0);
    grains_sim_free(&sim);
}
static void reference_big_periodic(void **state) { (void)state; against_reference(GRAINS_BOX_PERIODIC, 4.0, 2.5, 0.3); }
static void reference_small_periodic(void **state) { (void)state; against_reference(GRAINS_BOX_PERIODIC, 0.25, 0.4, 0.2); }
static void reference_big_circle(void **state) { (void)state; against_reference(GRAINS_BOX_CIRCLE, 4.0, 2.0, 0.3); }

typedef struct loss_log {
    double sum;
} loss_log;

static void log_loss(void *self, const grains_sim *sim, int32_t i, int32_t j, double lost)
{
    (void)sim; (void)i; (void)j;
    ((loss_log *)self)->sum += lost;
}
static const grains_observer_ops loss_ops = {.on_collision = log_loss};

static void conservation(double eta)
{
    char err[256];
    grains_sim sim;
    grains_sim_config c = config(GRAINS_BOX_PERIODIC, 500, 250, 3.0, 1.5, 0.15, eta, 3);
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    loss_log log = {0.0};
    assert_int_equal(grains_sim_add_observer(&sim, (grains_observer){&loss_ops, &log}), 0);
    double e0 = grains_sim_kinetic_energy_exact(&sim);
    /* every species starts near T0 = 1 (velocities of species 2 scaled by 1/sqrt(m2)) */
    assert_true(fabs(e0 - 500.0) < 1e-9 * 500.0);
    grains_vec2 p0 = grains_sim_momentum(&sim);
    assert_true(fabs(p0.x) < 1e-12 && fabs(p0.y) < 1e-12);
    assert_int_equal(grains_sim_advance(&sim, 50000, INFINITY), GRAINS_DONE);
    double e1 = grains_sim_kinetic_energy_exact(&sim);
    grains_vec2 p1 = grains_sim_momentum(&sim);
    assert_true(fabs(p1.x) < 1e-10 && fabs(p1.y) < 1e-10);
    if (eta == 1.0) assert_true(fabs(e1 - e0) < 1e-11 * e0);
    else assert_true(e1 < 0.5 * e0);
    assert_true(fabs(e0 - log.sum - e1) < 1e-10 * e0);
    assert_true(fabs(sim.kinetic_energy - e1) < 1e-9 * e0);
    assert_true(sim.energy_lost == log.sum);
    /* the area fraction of all disks */
    double a = GRAINS_PI * (250.0 * sim.radius1 * sim.radius1 + 250.0 * sim.radius2 * sim.radius2) / grains_sim_area(&sim);
    assert_true(fabs(a - 0.15) < 1e-12);
    assert_true(fabs(sim.radius2 / sim.radius1 - 1.5) < 1e-14 && sim.radius == sim.radius2);
    grains_sim_free(&sim);
}
static void conservation_elastic(void **state) { (void)state; conservation(1.0); }
static void conservation_inelastic(void **state) { (void)state; conservation(0.7); }

/* One uniform heating step of a gas at rest (so no collision and no cross term of kick
 * and velocity): the energy each species gained per disk, over m_i h dt / 12 (kicks equal
 * in velocity) or h dt / (12 m_i) (in momentum). */
static void kick_gain(grains_kicks_kind kicks, grains_kicks_kind expected, double gain[2])
{
    char err[256];
    grains_sim sim;
    const int32_t n = 20000, n2 = 10000;
    const double mass2 = 4.0, h = 1.0, dt = 1e-3;
    grains_sim_config c = config(GRAINS_BOX_PERIODIC, n, n2, mass2, 1.0, 0.01, 0.9, 9);
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    for (int32_t i = 0; i < n; ++i) sim.p[i].vx = sim.p[i].vy = 0.0;
    sim.kinetic_energy = 0.0;
    grains_sim_repredict_all(&sim);
    grains_drive_state d;
    assert_int_equal(grains_drive_init(&d, GRAINS_DRIVE_UNIFORM, h, dt, 0.0, 4, n), 0);
    grains_drive_set_kicks(&d, kicks);
    grains_sim_set_driver(&sim, grains_drive_timed_driver(&d));
    assert_int_equal(grains_sim_advance(&sim, UINT64_MAX, 1.5 * dt), GRAINS_DONE);
    assert_int_equal(sim.driver_events, 1);
    double e[2] = {0, 0};
    for (int32_t i = 0; i < n; ++i)
        e[grains_sim_species(&sim, i)] += 0.5 * grains_sim_mass(&sim, i) * vec2_norm2(grains_sim_velocity(&sim, i));
    grains_vec2 p = grains_sim_momentum(&sim);
    assert_true(fabs(p.x) < 1e-12 && fabs(p.y) < 1e-12); /* the mass-weighted mean removed */
    assert_true(fabs(sim.kinetic_energy - (e[0] + e[1])) < 1e-9 * (e[0] + e[1]));
    for (int s = 0; s < 2; ++s) {
        double m = s ? mass2 : 1.0, count = s ? n2 : n - n2;
        gain[s] = e[s] / count / ((expected == GRAINS_KICKS_VELOCITY ? m : 1.0 / m) * h * dt / 12.0);
    }
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static void kicks_rule(void **state)
{
    (void)state;
    double g[2];
    /* 10^4 disks a species: |f|^2's relative spread 0.63, so 0.6% a species; 3% is 5 sigma */
    kick_gain(GRAINS_KICKS_VELOCITY, GRAINS_KICKS_VELOCITY, g);
    assert_true(fabs(g[0] - 1.0) < 0.03 && fabs(g[1] - 1.0) < 0.03);
    kick_gain(GRAINS_KICKS_MOMENTUM, GRAINS_KICKS_MOMENTUM, g);
    assert_true(fabs(g[0] - 1.0) < 0.03 && fabs(g[1] - 1.0) < 0.03);
    /* the two rules differ for the heavy species by m2^2 = 16 */
    kick_gain(GRAINS_KICKS_MOMENTUM, GRAINS_KICKS_VELOCITY, g);
    assert_true(fabs(g[0] - 1.0) < 0.03 && fabs(g[1] - 1.0 / 16.0) < 0.03 / 16.0);
}

/* summary.json and analysis.json of a mixture run: one object per species, the ratio and
 * its theory; a one-species run has none of them. */
static const cJSON *species_item(const cJSON *root, int k)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, "species");
    assert_true(cJSON_IsArray(a) && cJSON_GetArraySize(a) == 2);
    return cJSON_GetArrayItem(a, k);
}

static void species_outputs(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("mixture-outputs");
    char dir[600], one[600], cmd[2048], err[4096];
    snprintf(dir, sizeof dir, "%s/mix", base);
    snprintf(one, sizeof one, "%s/one", base);
    snprintf(cmd, sizeof cmd, "run --quiet --set n=300 --set n2=100 --set mass2=4 --set size2=1.5 --set phi=0.1 "
             "--set drive=uniform --set equilibrate=5 --set measure=40 --set outputs=h5 --out '%s'", dir);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    snprintf(cmd, sizeof cmd, "analyze '%s' >/dev/null", dir);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    cJSON *s = ts_read_json(dir, "summary.json"), *a = ts_read_json(dir, "analysis.json");
    assert_non_null(s);
    assert_non_null(a);
    const cJSON *s1 = species_item(s, 0), *s2 = species_item(s, 1);
    assert_true(ts_json_number(s1, "species") == 1 && ts_json_number(s2, "species") == 2);
    assert_true(ts_json_number(s1, "n") == 200 && ts_json_number(s2, "n") == 100);
    assert_true(ts_json_number(s1, "mass") == 1 && ts_json_number(s2, "mass") == 4);
    assert_true(fabs(ts_json_number(s2, "radius") / ts_json_number(s1, "radius") - 1.5) < 1e-12);
    double t1 = ts_json_number(s1, "temperature"), t2 = ts_json_number(s2, "temperature");
    double ratio = ts_json_number(s, "temperature_ratio");
    assert_true(t1 > 0 && t2 > 0 && fabs(ratio / (t1 / t2) - 1.0) < 0.05); /* mean of ratios ~ ratio of means */
    assert_true(ts_json_number(s, "temperature_ratio_theory") > 0.5 && ts_json_number(s, "temperature_ratio_theory") < 1);
    const cJSON *kind = cJSON_GetObjectItemCaseSensitive(s, "temperature_ratio_theory_kind");
    assert_true(cJSON_IsString(kind) && !strcmp(kind->valuestring, "white-noise-velocity"));
    /* q per species: every collision counted once for each partner's species, so the
     * species' collisions add up to 2 x the events; heatings per particle are H/n for
     * both (every disk kicked at each step), so q_s = (H/n) / (collisions per particle)_s
     * and the whole gas's q is their harmonic mean weighted by the number fractions */
    double c1 = ts_json_number(s1, "collisions_per_particle"), c2 = ts_json_number(s2, "collisions_per_particle");
    assert_true(fabs(200 * c1 + 100 * c2 - 2.0 * ts_json_number(s, "collisions")) < 0.5);
    double hpp = ts_json_number(s, "heatings") / 300.0;
    assert_true(fabs(ts_json_number(s1, "q") - hpp / c1) < 1e-9 * hpp / c1);
    assert_true(fabs(ts_json_number(s2, "q") - hpp / c2) < 1e-9 * hpp / c2);
    double q = ts_json_number(s, "q"), inv = (200.0 / ts_json_number(s1, "q") + 100.0 / ts_json_number(s2, "q")) / 300.0;
    assert_true(fabs(q * inv - 1.0) < 1e-9);
    for (int k = 0; k < 2; ++k) {
        const cJSON *o = species_item(a, k);
        assert_true(isfinite(ts_json_number(o, "alpha")) && isfinite(ts_json_number(o, "scaled.kurtosis_x")));
        assert_true(ts_json_number(o, "statistical_inefficiency") >= 1.0);
    }
    cJSON_Delete(s);
    cJSON_Delete(a);
    snprintf(cmd, sizeof cmd, "run --quiet --set n=100 --set measure=5 --set outputs=h5 --out '%s'", one);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    snprintf(cmd, sizeof cmd, "analyze '%s' >/dev/null", one);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    s = ts_read_json(one, "summary.json");
    a = ts_read_json(one, "analysis.json");
    assert_null(cJSON_GetObjectItemCaseSensitive(s, "species"));
    assert_null(cJSON_GetObjectItemCaseSensitive(s, "temperature_ratio"));
    assert_null(cJSON_GetObjectItemCaseSensitive(a, "species"));
    cJSON_Delete(s);
    cJSON_Delete(a);
    /* bad input: one line naming the parameter, exit 2, nothing written */
    snprintf(cmd, sizeof cmd, "run --quiet --set n=100 --set n2=100 --out '%s/bad'", base);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 2);
    assert_non_null(strstr(err, "'n2'"));
    snprintf(cmd, sizeof cmd, "run --quiet --set n=100 --set n2=10 --set box=circle --set drive=wall --out '%s/bad'", base);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 2);
    assert_non_null(strstr(err, "'n2'"));
    snprintf(cmd, sizeof cmd, "%s/bad", base);
    assert_false(ts_exists(cmd));
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(equal_species_periodic), cmocka_unit_test(equal_species_circle),
        cmocka_unit_test(reference_big_periodic), cmocka_unit_test(reference_small_periodic),
        cmocka_unit_test(reference_big_circle),   cmocka_unit_test(conservation_elastic),
        cmocka_unit_test(conservation_inelastic), cmocka_unit_test(kicks_rule),
        cmocka_unit_test(species_outputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
