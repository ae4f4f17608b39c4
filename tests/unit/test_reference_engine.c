/* The engine against the reference engine of the tests (tests/support/reference.c: plain
 * arrays, the O(N^2) event finder, a plain event loop; the same kinematics, collision
 * rule and drive kicks), which shares none of the engine's machinery (cells, calendar,
 * lazy clocks, cached predictions, neighbour lists, co-moving frame).
 *
 * 1. The same events in the same order: from the same initial state, every collision
 *    and wall contact of the two in turn has the same partners and kind, and times equal
 *    to 1e-9 (relative to 1 + t), up to the horizon where the round-off of the two
 *    algorithms (the engine moves a disk at its own events, the reference every disk at
 *    every event) has been amplified beyond that. Hard disks are chaotic: an error grows
 *    by ~ l/d per collision (l the mean free path, l/d ~ 0.28 / phi), so from ~1e-16 the
 *    horizon is a few collisions per disk, shorter in a dilute gas, counted over the
 *    whole gas's events up to the first that differs. Measured at N = 100 (seeds 1-4,
 *    GRAINS_REF_PRINT=1 prints them, GRAINS_REF_TOL sets the tolerance): 4-6.5 collisions
 *    per disk at phi = 0.05 (periodic and circle, elastic, cooling, a mixture of two
 *    species, rough disks), 3.5 under the uniform drive (phi = 0.02), 1-2 at phi = 0.005;
 *    with partners and kinds alone 6-11 (the table at `cases`). Tens of collisions per
 *    disk would need the two to round alike, i.e. the same algorithm. The horizons are
 *    asserted with a margin; a rule off by 1e-6 fails within one collision per disk.
 * 2. The same statistics over long runs, 8 replicas of each (independent seeds), each
 *    replica one number: the collision rate of an elastic gas over 60 collisions per disk
 *    (both within 5% of Enskog's, theory.h, the engine asserted) with the energy
 *    conserved to 1e-12, the temperature of a freely cooling gas at Haff's time t0
 *    (Haff's law: T0 / 4, the engine within 10%), the wall contact and collision rates in
 *    the circle, the temperature ratio of a cooling mixture and T_rot / T_tr of rough
 *    disks after 30 collisions per disk, the kurtosis and temperature of a uniformly
 *    heated gas. Means agree
 *    within 4 standard errors of their difference (errors from the spread over
 *    replicas). A rule off by 10% in eta fails both parts; a contact distance 2% too
 *    large fails the first (the rates move by 2 standard errors). */
#include "test_support.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/drivers.h"
#include "grains/sim.h"
#include "grains/theory.h"

typedef struct ref_case {
    const char *name;
    grains_box_kind box;
    int32_t n;
    double phi, eta, tc;
    int uniform;
    double h, dt;
    double horizon; /* asserted: collisions per disk with the same events (measured above it) */
    int32_t n2;     /* a mixture: disks [n - n2, n) of mass mass2, radius size2 times */
    double mass2, size2;
    int rough;      /* rough disks: tangential restitution beta, inertia 1/2, T_rot = 1 */
    double beta;
} ref_case;

static double ref_tol = 1e-9;

static void start(grains_sim *sim, grains_drive_state *d, const ref_case *c, uint64_t seed)
{
    grains_sim_config cfg = {.n = c->n, .phi = c->phi, .eta = c->eta, .box = c->box,
                             .size = c->box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .tc = c->tc,
                             .init_temperature = 1.0, .seed = seed, .n2 = c->n2, .mass2 = c->mass2,
                             .size2 = c->size2, .rough = c->rough, .beta = c->beta, .inertia = 0.5,
                             .init_rotational_temperature = c->rough ? 1.0 : 0.0};
    char err[256];
    if (grains_sim_init(sim, &cfg, err, sizeof err) != 0) fail_msg("%s", err);
    if (c->uniform) {
        assert_int_equal(grains_drive_init(d, GRAINS_DRIVE_UNIFORM, c->h, c->dt, 0.0, seed, sim->n), 0);
        grains_sim_set_driver(sim, grains_drive_driver(d));
    }
}

/* Events of the engine and the reference in turn until the first that differs (or
 * `limit`); returns how many were the same. */
static uint64_t same_events(const ref_case *c, uint64_t seed, uint64_t limit)
{
    grains_sim sim;
    grains_drive_state d;
    start(&sim, &d, c, seed);
    ts_ref r;
    assert_int_equal(ts_ref_init(&r, &sim, c->uniform, c->h, c->dt, seed), 0);
    uint64_t k = 0;
    for (; k < limit; ++k) {
        int32_t i, j;
        assert_int_equal(grains_sim_step_physical(&sim, &i, &j), GRAINS_RUNNING);
        if (j >= 0 && i > j) { int32_t t = i; i = j; j = t; }
        ts_ref_event e = ts_ref_step(&r, INFINITY);
        if (e.i != i || e.j != j || fabs(e.t - sim.time) > ref_tol * (1.0 + sim.time)) break;
    }
    ts_ref_free(&r);
    if (c->uniform) grains_drive_free(&d);
    grains_sim_free(&sim);
    return k;
}

/* one species of smooth disks */
#define ONE_SPECIES 0, 1.0, 1.0, 0, 0.0
static const ref_case cases[] = {
    /* measured (seeds 1-4) at 1e-9 | 1e-6 | partners and kinds only */
    {"elastic gas", GRAINS_BOX_PERIODIC, 100, 0.05, 1.0, 0.0, 0, 0.0, 0.0, 3.5, ONE_SPECIES},  /* 4.1-4.4 | 5.1-6.1 | 6.3-7.7 */
    {"cooling", GRAINS_BOX_PERIODIC, 100, 0.05, 0.8, 1e-5, 0, 0.0, 0.0, 3.5, ONE_SPECIES},     /* 4.0-4.7 | 4.9-6.9 | 7.3-8.1 */
    {"circle", GRAINS_BOX_CIRCLE, 100, 0.05, 0.8, 1e-5, 0, 0.0, 0.0, 4.5, ONE_SPECIES},        /* 5.1-6.5 | 7.9-8.8 | 10.2-11.2 */
    {"uniform", GRAINS_BOX_PERIODIC, 100, 0.02, 0.4, 1e-5, 1, 1.0, 0.0044, 3.0, ONE_SPECIES},  /* 3.5-3.7 | 4.7-5.5 | 5.6-7.0 */
    {"dilute", GRAINS_BOX_PERIODIC, 100, 0.005, 0.8, 0.0, 0, 0.0, 0.0, 1.0, ONE_SPECIES},      /* 1.1-2.1 | 2.0-2.9 | 2.7-3.4 */
    {"mixture", GRAINS_BOX_PERIODIC, 100, 0.05, 0.9, 0.0, 0, 0.0, 0.0, 3.0, 50, 2.0, 1.4, 0, 0.0}, /* 3.7-4.4 | 5.5-5.8 | 6.7-7.5 */
    {"rough", GRAINS_BOX_PERIODIC, 100, 0.05, 0.9, 0.0, 0, 0.0, 0.0, 3.5, 0, 1.0, 1.0, 1, 0.0},    /* 4.4-4.8 | 6.0-7.1 | 7.9-9.2 */
    {"mixture circle", GRAINS_BOX_CIRCLE, 100, 0.05, 0.9, 0.0, 0, 0.0, 0.0, 4.0, 30, 0.5, 0.7, 0, 0.0}, /* 4.6-5.6 | 6.9-8.3 | 8.9-10.0 */
};

static void same_events_to_the_horizon(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k) {
        const ref_case *c = &cases[k];
        double least = INFINITY;
        if (getenv("GRAINS_REF_TOL")) ref_tol = atof(getenv("GRAINS_REF_TOL"));
        for (uint64_t seed = 1; seed <= 4; ++seed) {
            const uint64_t limit = 200 * (uint64_t)c->n;
            double per_disk = 2.0 * (double)same_events(c, seed, limit) / c->n;
            if (getenv("GRAINS_REF_PRINT")) printf("%-12s seed %llu: %.2f collisions per disk the same\n", c->name,
                                                   (unsigned long long)seed, per_disk);
            least = fmin(least, per_disk);
        }
        if (!(least >= c->horizon)) fail_msg("%s: the same events for only %.2f collisions per disk (%g asserted)",
                                             c->name, least, c->horizon);
    }
}

/* A wrong rule is seen at once: the reference with eta 1e-6 off (a collision's outgoing
 * velocities off by ~1e-7) leaves the engine's events within a collision per disk. */
static void a_wrong_rule_is_seen(void **state)
{
    (void)state;
    ref_case c = cases[1];
    c.eta *= 1.0 + 1e-6;
    grains_sim sim;
    grains_drive_state d;
    start(&sim, &d, &cases[1], 1);
    ts_ref r;
    assert_int_equal(ts_ref_init(&r, &sim, 0, 0.0, 0.0, 1), 0);
    r.eta = c.eta;
    uint64_t k = 0;
    for (; k < 100 * (uint64_t)c.n; ++k) {
        int32_t i, j;
        assert_int_equal(grains_sim_step_physical(&sim, &i, &j), GRAINS_RUNNING);
        if (j >= 0 && i > j) { int32_t t = i; i = j; j = t; }
        ts_ref_event e = ts_ref_step(&r, INFINITY);
        if (e.i != i || e.j != j || fabs(e.t - sim.time) > ref_tol * (1.0 + sim.time)) break;
    }
    assert_true(2.0 * (double)k / c.n < 1.0);
    ts_ref_free(&r);
    grains_sim_free(&sim);
}

/* ---- statistics over long runs: replicas of both ---- */

enum { REPLICAS = 8 };

typedef struct measured {
    double rate, energy_drift, wall_rate, temperature, kurtosis;
    double species_ratio, spin_ratio; /* T1 / T2 (a mixture), T_rot / T_tr (rough disks) at the end */
} measured;

/* One replica of case c: its collision rate per disk over `per_disk` collisions per disk
 * (or up to time t_end if finite: the temperature there), the drift of the energy
 * relative to its start, the wall contacts per unit time, and (n_samples > 0) the
 * kurtosis <v_x^4> / <v_x^2>^2 of both components over samples every `every` after
 * `skip` such intervals. The engine's (reference = 0) or the reference's. */
static measured replica(const ref_case *c, uint64_t seed, int reference, double per_disk, double t_end, int n_samples,
                        double every, int skip)
{
    grains_sim sim;
    grains_drive_state d;
    start(&sim, &d, c, seed);
    ts_ref r;
    if (reference) assert_int_equal(ts_ref_init(&r, &sim, c->uniform, c->h, c->dt, seed), 0);
    const double e0 = grains_sim_kinetic_energy_exact(&sim);
    double m2 = 0.0, m4 = 0.0;
    const uint64_t target = (uint64_t)(per_disk * c->n / 2.0);
    /* the run: to t_end, or to the collisions (samples at k every, k = 1 .. n_samples) */
    for (int k = -skip; k <= n_samples; ++k) {
        const double until = n_samples > 0 ? (k + skip) * every : t_end;
        if (reference) {
            while (r.collisions < target || n_samples > 0 || t_end < INFINITY)
                if (ts_ref_step(&r, until).i < 0) break;
        } else
            assert_int_equal(grains_sim_advance(&sim, n_samples > 0 || t_end < INFINITY ? UINT64_MAX : target, until),
                             GRAINS_DONE);
        if (k <= 0) continue; /* (the first `skip` intervals: the approach to the steady state) */
        for (int32_t i = 0; i < c->n; ++i) {
            grains_vec2 v = reference ? vec2(r.vx[i], r.vy[i]) : grains_sim_velocity(&sim, i);
            m2 += v.x * v.x + v.y * v.y;
            m4 += v.x * v.x * v.x * v.x + v.y * v.y * v.y * v.y;
        }
    }
    measured m;
    const double t = reference ? r.t : sim.time, e = reference ? ts_ref_kinetic_energy(&r) : grains_sim_kinetic_energy_exact(&sim);
    const double collisions = (double)(reference ? r.collisions : sim.collisions);
    m.rate = 2.0 * collisions / (c->n * t);
    m.energy_drift = fabs(e - e0) / e0;
    m.wall_rate = (double)(reference ? r.wall_contacts : sim.wall_contacts) / t;
    m.temperature = e / c->n;
    double e1 = 0.0, e2 = 0.0, rot = 0.0;
    for (int32_t i = 0; i < c->n; ++i) {
        grains_vec2 v = reference ? vec2(r.vx[i], r.vy[i]) : grains_sim_velocity(&sim, i);
        const double mi = grains_sim_mass(&sim, i), ki = 0.5 * mi * (v.x * v.x + v.y * v.y);
        if (i < c->n - c->n2) e1 += ki; else e2 += ki;
        if (c->rough) {
            const double wi = reference ? r.w[i] : sim.w[i], a = grains_sim_disk_radius(&sim, i);
            rot += 0.5 * sim.inertia * a * a * wi * wi;
        }
    }
    m.species_ratio = c->n2 > 0 ? (e1 / (c->n - c->n2)) / (e2 / c->n2) : 0.0;
    m.spin_ratio = rot / (e1 + e2);
    const double samples = 2.0 * c->n * n_samples;
    m.kurtosis = n_samples > 0 ? (m4 / samples) / ((m2 / samples) * (m2 / samples)) : 0.0;
    if (reference) ts_ref_free(&r);
    if (c->uniform) grains_drive_free(&d);
    grains_sim_free(&sim);
    return m;
}

typedef struct mean_err {
    double mean, err;
} mean_err;

/* The mean over replicas of field `offset` of measured and its standard error. */
static mean_err over_replicas(const measured *m, size_t offset)
{
    double s = 0.0, s2 = 0.0;
    for (int k = 0; k < REPLICAS; ++k) {
        double x = *(const double *)((const char *)&m[k] + offset);
        s += x;
        s2 += x * x;
    }
    double mean = s / REPLICAS, var = (s2 - REPLICAS * mean * mean) / (REPLICAS - 1);
    return (mean_err){mean, sqrt(fmax(var, 0.0) / REPLICAS)};
}

/* Both engines' replicas of field `offset`: their means within 4 standard errors of the
 * difference; returns the engine's. */
static mean_err agree(const char *what, const measured *eng, const measured *ref, size_t offset)
{
    mean_err a = over_replicas(eng, offset), b = over_replicas(ref, offset);
    const double sigma = sqrt(a.err * a.err + b.err * b.err);
    if (getenv("GRAINS_REF_PRINT"))
        printf("%-34s engine %.5g +- %.2g, reference %.5g +- %.2g\n", what, a.mean, a.err, b.mean, b.err);
    if (!(fabs(a.mean - b.mean) <= 4.0 * sigma))
        fail_msg("%s: engine %.6g +- %.2g, reference %.6g +- %.2g", what, a.mean, a.err, b.mean, b.err);
    return a;
}

#define FIELD(f) offsetof(measured, f)

static void same_statistics(void **state)
{
    (void)state;
    measured eng[REPLICAS], ref[REPLICAS];
    /* an elastic gas: the collision rate over 60 collisions per disk (Enskog's, theory.h,
     * with Henderson's g(sigma), at T = 1: the energy is conserved to round-off) */
    const ref_case gas = {"elastic gas", GRAINS_BOX_PERIODIC, 64, 0.05, 1.0, 0.0, 0, 0.0, 0.0, 0, ONE_SPECIES};
    for (int k = 0; k < REPLICAS; ++k) {
        eng[k] = replica(&gas, 100 + k, 0, 60.0, INFINITY, 0, 0.0, 0);
        ref[k] = replica(&gas, 1100 + k, 1, 60.0, INFINITY, 0, 0.0, 0);
        assert_true(eng[k].energy_drift < 1e-12 && ref[k].energy_drift < 1e-12);
    }
    const double A = 4.0, nd = gas.n / A, diameter = 2.0 * sqrt(gas.phi * A / (GRAINS_PI * gas.n));
    const double enskog = grains_enskog_collision_rate(nd, diameter, gas.phi, 1.0);
    mean_err rate = agree("elastic gas: collision rate", eng, ref, FIELD(rate));
    if (getenv("GRAINS_REF_PRINT")) printf("  Enskog %.5g\n", enskog);
    assert_true(fabs(rate.mean / enskog - 1.0) < 0.05);

    /* free cooling: the temperature at Haff's t0, where Haff's law gives T0 / 4 */
    const ref_case cool = {"cooling", GRAINS_BOX_PERIODIC, 64, 0.05, 0.8, 0.0, 0, 0.0, 0.0, 0, ONE_SPECIES};
    const double t0 = grains_haff_t0(cool.eta, enskog);
    for (int k = 0; k < REPLICAS; ++k) {
        eng[k] = replica(&cool, 200 + k, 0, 0.0, t0, 0, 0.0, 0);
        ref[k] = replica(&cool, 1200 + k, 1, 0.0, t0, 0, 0.0, 0);
    }
    mean_err T = agree("cooling: T(t0)", eng, ref, FIELD(temperature));
    if (getenv("GRAINS_REF_PRINT")) printf("  Haff %.5g\n", grains_haff_temperature(t0, 1.0, t0));
    assert_true(fabs(T.mean / grains_haff_temperature(t0, 1.0, t0) - 1.0) < 0.1);

    /* the circle: wall contacts per unit time in an elastic gas */
    const ref_case circle = {"circle", GRAINS_BOX_CIRCLE, 64, 0.05, 1.0, 0.0, 0, 0.0, 0.0, 0, ONE_SPECIES};
    for (int k = 0; k < REPLICAS; ++k) {
        eng[k] = replica(&circle, 300 + k, 0, 40.0, INFINITY, 0, 0.0, 0);
        ref[k] = replica(&circle, 1300 + k, 1, 40.0, INFINITY, 0, 0.0, 0);
    }
    agree("circle: wall contacts per time", eng, ref, FIELD(wall_rate));
    agree("circle: collision rate", eng, ref, FIELD(rate));

    /* a cooling mixture (heavier, larger species 2): the temperature ratio after 30
     * collisions per disk; rough disks (beta = 0): T_rot / T_tr there */
    const ref_case mix = {"mixture", GRAINS_BOX_PERIODIC, 64, 0.05, 0.9, 0.0, 0, 0.0, 0.0, 0, 32, 2.0, 1.4, 0, 0.0};
    const ref_case rough = {"rough", GRAINS_BOX_PERIODIC, 64, 0.05, 0.9, 0.0, 0, 0.0, 0.0, 0, 0, 1.0, 1.0, 1, 0.0};
    for (int k = 0; k < REPLICAS; ++k) {
        eng[k] = replica(&mix, 500 + k, 0, 30.0, INFINITY, 0, 0.0, 0);
        ref[k] = replica(&mix, 1500 + k, 1, 30.0, INFINITY, 0, 0.0, 0);
    }
    agree("mixture: T1 / T2", eng, ref, FIELD(species_ratio));
    for (int k = 0; k < REPLICAS; ++k) {
        eng[k] = replica(&rough, 600 + k, 0, 30.0, INFINITY, 0, 0.0, 0);
        ref[k] = replica(&rough, 1600 + k, 1, 30.0, INFINITY, 0, 0.0, 0);
    }
    agree("rough: T_rot / T_tr", eng, ref, FIELD(spin_ratio));

    /* the uniform drive: the kurtosis and temperature of the steady state, samples every
     * 0.5 after 5 (~4 relaxation times 1 / ((1 - eta^2) omega), omega ~ 1 there) */
    const ref_case uni = {"uniform", GRAINS_BOX_PERIODIC, 64, 0.02, 0.4, 0.0, 1, 1.0, 0.0044, 0, ONE_SPECIES};
    for (int k = 0; k < REPLICAS; ++k) {
        eng[k] = replica(&uni, 400 + k, 0, 0.0, INFINITY, 40, 0.5, 10);
        ref[k] = replica(&uni, 1400 + k, 1, 0.0, INFINITY, 40, 0.5, 10);
    }
    agree("uniform: kurtosis", eng, ref, FIELD(kurtosis));
    agree("uniform: temperature", eng, ref, FIELD(temperature));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_events_to_the_horizon),
        cmocka_unit_test(a_wrong_rule_is_seen),
        cmocka_unit_test(same_statistics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
