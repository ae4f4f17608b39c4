/* central-disc with the co-moving frame (the centre-of-mass removal is a change of the
 * engine's frame, grains_sim_remove_cm_velocity, and a step touches only the kicked
 * disks) against its references:
 *   - the O(N^2) brute-force event finder (lab positions and velocities) before every
 *     collision between heating steps, over many steps, after a start from the full
 *     rebuild (predictions cut at a horizon, rebuilt once at the first step);
 *   - the kicked set: at every step exactly the disks whose lab position is in the disc
 *     (an O(N) test here) get a kick;
 *   - the drive's reference form (ops_full_rebuild: every lab velocity set to v + kick -
 *     mean, the mean over all disks, and every prediction rebuilt at every step), run
 *     beside it: the same kicks (the same disks, the same draws), then the same
 *     collisions in the same order with times and lab states agreeing to round-off (the
 *     arithmetic differs: stored velocities are lab - U, and the mean removed is the
 *     kicks' mean instead of the sum over all disks, whose other part is round-off);
 *   - in steady state, independent of the trajectories: temperature, collisions per disk
 *     and time (and its ratio to Enskog's at that temperature) and the kurtosis of the
 *     velocity components, block averages of each path agreeing within 4 errors;
 *   - the lab momentum stays zero and the running kinetic energy equals the exact sum. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/drivers.h"
#include "grains/sim.h"

static void init_central(grains_sim *sim, grains_drive_state *d, int full_rebuild, uint64_t seed)
{
    grains_sim_config cfg = {.n = 350, .phi = 0.05, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0, .tc = 1e-5,
                             .init_temperature = 0.05, .sample_dt = 0.0, .seed = seed, .cell_occupancy = 0.3};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &cfg, err, sizeof err), 0);
    assert_int_equal(grains_drive_init(d, GRAINS_DRIVE_CENTRAL_DISC, 1.0, 1e-3, 0.5, seed, sim->n), 0);
    grains_sim_set_driver(sim, full_rebuild ? grains_drive_driver_full_rebuild(d) : grains_drive_driver(d));
}

static int in_disc(const grains_sim *sim, const grains_drive_state *d, int32_t i)
{
    grains_vec2 x = grains_sim_position(sim, i);
    double dx = x.x - 0.5 * sim->size, dy = x.y - 0.5 * sim->size;
    return dx * dx + dy * dy < d->heat_radius * d->heat_radius;
}

static void matches_brute_force_finder(void **state)
{
    (void)state;
    grains_sim sim;
    grains_drive_state d;
    init_central(&sim, &d, 1, 7);
    grains_sim_advance(&sim, UINT64_MAX, 100.5 * d.dt);
    assert_true(sim.horizon < INFINITY);
    sim.driver = grains_drive_driver(&d); /* as a resumed run would: the cut predictions rebuilt once */
    uint32_t *count = malloc((size_t)sim.n * sizeof *count);
    uint8_t *inside = malloc((size_t)sim.n);
    int checked = 0;
    uint64_t kicked = 0;
    double worst_p = 0.0, worst_e = 0.0;
    while (sim.driver_events < 2000) {
        int32_t fi, fj;
        if (ts_step_against_reference(&sim, checked, &fi, &fj)) {
            ++checked;
            continue;
        }
        /* a heating step comes first: bring the time to it, then check who it kicks */
        grains_sim_advance(&sim, UINT64_MAX, nextafter(sim.next_driver_time, 0.0));
        double t_step = sim.next_driver_time;
        sim.time = t_step; /* (nothing else happens before it: the finder said so) */
        for (int32_t i = 0; i < sim.n; ++i) {
            count[i] = sim.p[i].count;
            inside[i] = (uint8_t)in_disc(&sim, &d, i);
        }
        uint64_t h0 = sim.heatings, c0 = sim.collisions;
        grains_sim_advance(&sim, UINT64_MAX, t_step);
        assert_int_equal(sim.collisions, c0);
        for (int32_t i = 0; i < sim.n; ++i)
            if ((sim.p[i].count != count[i]) != inside[i])
                fail_msg("step %llu: disk %d %s the disc but %s kicked", (unsigned long long)sim.driver_events, i,
                         inside[i] ? "in" : "outside", inside[i] ? "not" : "");
        kicked += sim.heatings - h0;
        grains_vec2 P = grains_sim_momentum(&sim);
        worst_p = fmax(worst_p, hypot(P.x, P.y));
        worst_e = fmax(worst_e, fabs(sim.kinetic_energy - grains_sim_kinetic_energy_exact(&sim)) / sim.kinetic_energy);
    }
    printf("co-moving central-disc: %d events checked against the brute-force finder over %llu heating steps, "
           "%.1f disks kicked per step; |frame velocity| %.3g; worst |momentum| %.3g, worst relative energy "
           "drift %.3g\n", checked, (unsigned long long)sim.driver_events, (double)kicked / 1900.0,
           hypot(sim.frame_u.x, sim.frame_u.y), worst_p, worst_e);
    assert_true(checked > 500);
    assert_true(sim.frame_moved && sim.frame_u.x != 0.0);
    assert_true(kicked > 1900 * 10);
    assert_true(worst_p < 1e-12);
    assert_true(worst_e < 1e-10);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    char err[256];
    assert_int_equal(grains_sim_check_state(&sim, err, sizeof err), 0);
    free(count);
    free(inside);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static double max_lab_difference(const grains_sim *a, const grains_sim *b)
{
    double m = 0.0;
    for (int32_t i = 0; i < a->n; ++i) {
        grains_vec2 dr = grains_sim_separation(a, i, 0), ds = grains_sim_separation(b, i, 0);
        grains_vec2 xa = grains_sim_position(a, i), xb = grains_sim_position(b, i);
        grains_vec2 va = grains_sim_velocity(a, i), vb = grains_sim_velocity(b, i);
        double ex = fabs(xa.x - xb.x), ey = fabs(xa.y - xb.y);
        /* (a disk at the box edge may be wrapped in one and not the other) */
        ex = fmin(ex, fabs(ex - a->size));
        ey = fmin(ey, fabs(ey - a->size));
        m = fmax(m, fmax(ex, ey));
        m = fmax(m, fmax(fabs(dr.x - ds.x), fabs(dr.y - ds.y)));
        m = fmax(m, fmax(fabs(va.x - vb.x), fabs(va.y - vb.y)));
    }
    return m;
}

static void same_trajectory_as_full_rebuild(void **state)
{
    (void)state;
    grains_sim lazy, shift; /* (shift: the reference form) */
    grains_drive_state dl, ds;
    init_central(&lazy, &dl, 0, 11);
    init_central(&shift, &ds, 1, 11);
    /* the first step: the same disks get the same kicks */
    grains_sim_advance(&lazy, UINT64_MAX, lazy.next_driver_time);
    grains_sim_advance(&shift, UINT64_MAX, shift.next_driver_time);
    assert_int_equal(lazy.collisions, 0);
    assert_int_equal(lazy.heatings, shift.heatings);
    /* (the counters differ: the reference sets every disk's velocity, the frame only the kicked ones') */
    double first = max_lab_difference(&lazy, &shift);
    double worst_time = 0.0;
    int collisions = 0;
    while (lazy.driver_events < 1500) {
        int32_t ai, aj, bi, bj;
        assert_int_equal(grains_sim_step_physical(&lazy, &ai, &aj), GRAINS_RUNNING);
        assert_int_equal(grains_sim_step_physical(&shift, &bi, &bj), GRAINS_RUNNING);
        if (aj >= 0 && ai > aj) { int32_t t = ai; ai = aj; aj = t; }
        if (bj >= 0 && bi > bj) { int32_t t = bi; bi = bj; bj = t; }
        if (ai != bi || aj != bj || lazy.driver_events != shift.driver_events)
            fail_msg("collision %d differs: (%d,%d) after %llu steps vs (%d,%d) after %llu", collisions, ai, aj,
                     (unsigned long long)lazy.driver_events, bi, bj, (unsigned long long)shift.driver_events);
        worst_time = fmax(worst_time, fabs(lazy.time - shift.time));
        ++collisions;
    }
    double worst_state = max_lab_difference(&lazy, &shift);
    printf("co-moving vs full rebuild: first step lab difference %.3g; %d collisions, %llu heating steps, worst time "
           "difference %.3g, final lab state difference %.3g; energy_in %.17g vs %.17g, %llu vs %llu events\n", first,
           collisions, (unsigned long long)lazy.driver_events, worst_time, worst_state, lazy.energy_in, shift.energy_in,
           (unsigned long long)lazy.events, (unsigned long long)shift.events);
    assert_true(first < 1e-15);
    assert_true(collisions > 300);
    assert_int_equal(lazy.heatings, shift.heatings);
    /* the first step differs by ~1e-17 (round-off of the mean); collisions amplify it
     * (a factor of order l/d each along a chain; measured: 4e-10 in times, 2e-9 in the
     * final state after ~490 collisions), still far below any physical scale */
    assert_true(worst_time < 1e-8);
    assert_true(worst_state < 1e-8);
    assert_true(fabs(lazy.energy_in - shift.energy_in) < 1e-9 * shift.energy_in);
    assert_true(fabs(lazy.energy_lost - shift.energy_lost) < 1e-9 * shift.energy_lost);
    grains_drive_free(&dl);
    grains_drive_free(&ds);
    grains_sim_free(&lazy);
    grains_sim_free(&shift);
}

typedef struct stat { double mean, se; } stat;

static stat block_stat(const double *x, int n)
{
    double m = 0.0, v = 0.0;
    for (int k = 0; k < n; ++k) m += x[k];
    m /= n;
    for (int k = 0; k < n; ++k) v += (x[k] - m) * (x[k] - m);
    return (stat){m, sqrt(v / (n - 1) / n)};
}

/* Steady-state block averages (blocks of 2000 steps = 2 time units, long against the
 * energy's relaxation, a few hundred steps): T = <v^2>/2 per disk, collisions per disk
 * and time, its ratio to Enskog's omega = 2 n s g(s) sqrt(pi T) (2D, Henderson's g(s) =
 * (1 - 7 phi / 16) / (1 - phi)^2; the gas is not homogeneous, so the ratio is not 1, but
 * it must be the same in both paths), and the kurtosis <v_x^4> / <v_x^2>^2 over the
 * steps of a block (both components, lab frame, centre-of-mass removed). */
static void block_statistics(int full_rebuild, stat *T, stat *rate, stat *ratio, stat *kurt)
{
    grains_sim sim;
    grains_drive_state d;
    init_central(&sim, &d, full_rebuild, 31);
    grains_sim_advance(&sim, UINT64_MAX, 3000.5 * d.dt);
    enum { BLOCKS = 16, STEPS = 2000 };
    double t[BLOCKS], r[BLOCKS], q[BLOCKS], k4[BLOCKS];
    double phi = 0.05, nd = sim.n / grains_sim_area(&sim), g = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    for (int b = 0; b < BLOCKS; ++b) {
        double e = 0.0, m2 = 0.0, m4 = 0.0;
        uint64_t c0 = sim.collisions;
        double t0 = sim.time;
        for (int s = 0; s < STEPS; ++s) {
            grains_sim_advance(&sim, UINT64_MAX, ((double)sim.driver_events + 1.5) * d.dt);
            e += sim.kinetic_energy / sim.n;
            grains_vec2 P = grains_sim_momentum(&sim);
            for (int32_t i = 0; i < sim.n; ++i) {
                grains_vec2 v = grains_sim_velocity(&sim, i);
                double vx = v.x - P.x / sim.n, vy = v.y - P.y / sim.n;
                m2 += vx * vx + vy * vy;
                m4 += vx * vx * vx * vx + vy * vy * vy * vy;
            }
        }
        t[b] = e / STEPS;
        r[b] = 2.0 * (double)(sim.collisions - c0) / sim.n / (sim.time - t0);
        q[b] = r[b] / (2.0 * nd * sim.diameter * g * sqrt(GRAINS_PI * t[b]));
        double n2 = 2.0 * sim.n * STEPS;
        k4[b] = (m4 / n2) / ((m2 / n2) * (m2 / n2));
    }
    *T = block_stat(t, BLOCKS);
    *rate = block_stat(r, BLOCKS);
    *ratio = block_stat(q, BLOCKS);
    *kurt = block_stat(k4, BLOCKS);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static void agree(const char *what, stat a, stat b)
{
    double z = fabs(a.mean - b.mean) / sqrt(a.se * a.se + b.se * b.se);
    printf("  %-22s %.6g +- %.2g (co-moving) vs %.6g +- %.2g (full rebuild): %.2f errors\n", what, a.mean, a.se, b.mean,
           b.se, z);
    assert_true(a.se > 0.0 && b.se > 0.0);
    assert_true(z < 4.0);
}

static void same_statistics(void **state)
{
    (void)state;
    stat T1, r1, q1, k1, T0, r0, q0, k0;
    block_statistics(0, &T1, &r1, &q1, &k1);
    block_statistics(1, &T0, &r0, &q0, &k0);
    printf("central-disc steady state, 16 blocks of 2000 steps each path:\n");
    agree("T = <v^2>/2", T1, T0);
    agree("collisions/disk/time", r1, r0);
    agree("rate / Enskog(T)", q1, q0);
    agree("kurtosis of v_x", k1, k0);
    assert_true(k1.mean > 3.0); /* not Gaussian: heated inside, cooling outside (the paper) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(matches_brute_force_finder),
        cmocka_unit_test(same_trajectory_as_full_rebuild),
        cmocka_unit_test(same_statistics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
