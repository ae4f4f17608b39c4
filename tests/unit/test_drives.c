/* Every driving mechanism: exact energy bookkeeping, steady state, momentum, the
 * white-noise limit, and a dense strongly inelastic boundary-heated state.
 * Energy bookkeeping is exact: every velocity change goes through the engine, which
 * adds the change of v^2/2 to energy_in (drives) or energy_lost (collisions), so
 * E_end - E_start = energy_in - energy_lost up to round-off. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/drivers.h"
#include "grains/output.h"
#include "grains/run.h"
#include "grains/sim.h"

/* mean and standard deviation of the energy time series, and the means of its halves */
static void energy_series(const char *dir, double *sd, double *first, double *second)
{
    char path[600];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    double *e;
    size_t n;
    assert_int_equal(grains_h5_read_doubles(f, "timeseries/energy", &e, &n), 0);
    H5Fclose(f);
    assert_true(n >= 20);
    double s1 = 0, s2 = 0, m = 0, v = 0;
    for (size_t k = 0; k < n; ++k) m += e[k] / n;
    for (size_t k = 0; k < n; ++k) v += (e[k] - m) * (e[k] - m) / n;
    for (size_t k = 0; k < n / 2; ++k) s1 += e[k] / (n / 2);
    for (size_t k = n / 2; k < n / 2 * 2; ++k) s2 += e[k] / (n / 2);
    *sd = sqrt(v);
    *first = s1;
    *second = s2;
    free(e);
}

static void check_drive(const char *const *sets, const char *name)
{
    const char *dir;
    cJSON *s = ts_run_engine(sets, "drives", &dir);
    double e0 = ts_json_number(s, "energy_start"), e1 = ts_json_number(s, "energy_end");
    double ein = ts_json_number(s, "energy_in"), elost = ts_json_number(s, "energy_lost");
    double pin = ts_json_number(s, "power_in"), plost = ts_json_number(s, "power_lost");
    double q = ts_json_number(s, "q"), heatings = ts_json_number(s, "heatings");
    double sd, first, second;
    energy_series(dir, &sd, &first, &second);
    printf("%-14s q %-9.4g T %-9.4g power in %-9.4g lost %-9.4g  bookkeeping %.2e  E halves %.4g %.4g (sd %.3g)\n",
           name, q, ts_json_number(s, "temperature"), pin, plost, (e1 - e0) - (ein - elost), first, second, sd);
    /* exact bookkeeping */
    assert_true(fabs((e1 - e0) - (ein - elost)) < 1e-9 * fmax(ein, e0));
    assert_true(heatings > 0);
    assert_true(fabs(q - heatings / (2.0 * ts_json_number(s, "collisions"))) < 1e-12 * q);
    /* every disk event of the measured part is a collision, a wall contact, a cell
     * crossing or a stale prediction (all counted over the measured part) */
    assert_true(ts_json_number(s, "events") == ts_json_number(s, "collisions") + ts_json_number(s, "wall_collisions") +
                                                   ts_json_number(s, "cell_crossings") + ts_json_number(s, "stale_events"));
    /* steady state: the mean power in balances the mean power lost within its error,
     * which is set by the energy fluctuations: |P_in - P_lost| time = |E_end - E_start| */
    double time = ts_json_number(s, "time");
    assert_true(fabs(pin - plost) * time < 5.0 * sd * sqrt(2.0));
    /* the temperature fluctuates around a constant: the two halves agree */
    assert_true(fabs(first - second) < 3.0 * sd);
    assert_true(ts_json_number(s, "overlaps") == 0);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

static void uniform(void **state)
{
    (void)state;
    const char *sets[] = {"drive=uniform", "n=200", "eta=0.5", "equilibrate=30", "measure=20",
                          "init_temperature=0.05", NULL};
    check_drive(sets, "uniform");
}

static void central_disc(void **state)
{
    (void)state;
    const char *sets[] = {"drive=central-disc", "n=200", "eta=0.8", "equilibrate=30", "measure=20",
                          "init_temperature=0.05", NULL};
    check_drive(sets, "central-disc");
}

static void two_point(void **state)
{
    (void)state;
    const char *sets[] = {"drive=two-point", "n=200", "eta=0.5", "dt=0.02", "equilibrate=50", "measure=200",
                          "init_temperature=0.01", NULL};
    check_drive(sets, "two-point");
}

static void wall(void **state)
{
    (void)state;
    const char *sets[] = {"box=circle", "drive=wall", "n=200", "phi=0.02", "eta=0.8", "equilibrate=50",
                          "measure=300", "init_temperature=0.3", NULL};
    check_drive(sets, "wall");
}

static void wall_gaussian(void **state)
{
    (void)state;
    const char *sets[] = {"box=circle", "drive=wall-gaussian", "n=200", "phi=0.02", "eta=0.8",
                          "equilibrate=50", "measure=300", "init_temperature=0.5", NULL};
    check_drive(sets, "wall-gaussian");
}

/* two-point heating conserves momentum exactly; uniform heating keeps it at zero */
static void momentum_under_heating(void **state)
{
    (void)state;
    grains_drive_kind kinds[] = {GRAINS_DRIVE_TWO_POINT, GRAINS_DRIVE_UNIFORM, GRAINS_DRIVE_CENTRAL_DISC};
    for (int k = 0; k < 3; ++k) {
        grains_sim_config c = {.n = 200, .phi = 0.05, .eta = 0.5, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                               .init_temperature = 1.0, .sample_dt = 0.0, .seed = 31};
        grains_sim sim;
        char err[256];
        assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
        grains_drive_state d;
        assert_int_equal(grains_drive_init(&d, kinds[k], 1.0, 0.01, 0.5, 31, sim.n), 0);
        grains_sim_set_driver(&sim, grains_drive_driver(&d));
        assert_int_equal(grains_sim_advance(&sim, 20000, INFINITY), GRAINS_DONE);
        assert_true(sim.driver_events > 100);
        grains_vec2 p = grains_sim_momentum(&sim);
        assert_true(fabs(p.x) < 1e-10 && fabs(p.y) < 1e-10);
        assert_int_equal(ts_count_overlaps(&sim), 0);
        grains_drive_free(&d);
        grains_sim_free(&sim);
    }
}

/* White-noise limit: uniform heating with many kicks per collision (q >> 1) is the
 * white-noise thermostat. First Sonine approximation (van Noije & Ernst, Granular
 * Matter 1, 57 (1998), eq. for the heated case) in d dimensions:
 *   a2 = 16 (1 - eta)(1 - 2 eta^2) / (73 + 56 d - 24 d eta - 105 eta + 30 (1 - eta) eta^2)
 * and for an isotropic distribution <v_x^4>/<v_x^2>^2 = 3 (1 + a2). */
static void white_noise_limit_matches_sonine(void **state)
{
    (void)state;
    const double eta = 0.2, d = 2.0;
    double a2 = 16.0 * (1 - eta) * (1 - 2 * eta * eta) /
                (73 + 56 * d - 24 * d * eta - 105 * eta + 30 * (1 - eta) * eta * eta);
    const char *sets[] = {"drive=uniform", "n=300", "phi=0.01", "eta=0.2", "equilibrate=10", "measure=60",
                          "init_temperature=0.05", NULL};
    const char *dir;
    cJSON *s = ts_run_engine(sets, "drives", &dir);
    double q = ts_json_number(s, "q"), kurt = ts_json_number(s, "kurtosis_x");
    printf("white noise: q %.4g, kurtosis %.4f, Sonine 3(1+a2) = %.4f (a2 = %.4f)\n", q, kurt, 3 * (1 + a2), a2);
    assert_true(q > 100);
    /* statistical error of the kurtosis ~ sqrt(24 / n_eff) with n_eff ~ 2N x collisions per
     * particle ~ 4e4 (samples within one collision time are correlated): ~0.025 */
    assert_true(fabs(kurt - 3.0 * (1.0 + a2)) < 0.06);
    /* and clearly not Gaussian (a2 = 0.076 at eta = 0.2) */
    assert_true(kurt > 3.08);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

/* Boundary heating in a dense, strongly inelastic state clusters; the run must still
 * complete, with no overlap and exact bookkeeping. */
static void dense_inelastic_wall_heating_completes(void **state)
{
    (void)state;
    const char *sets[] = {"box=circle", "drive=wall", "n=350", "phi=0.1", "eta=0.6", "equilibrate=50",
                          "measure=200", NULL};
    const char *dir;
    cJSON *s = ts_run_engine(sets, "drives", &dir);
    printf("dense wall heating: q %.4g, kurtosis %.3g, overlaps %g\n", ts_json_number(s, "q"),
           ts_json_number(s, "kurtosis_x"), ts_json_number(s, "overlaps"));
    assert_true(ts_json_number(s, "overlaps") == 0);
    assert_true(ts_json_number(s, "collisions") >= 350 * 200 / 2);
    /* dissipation-dominated: few heatings per collision, far from Gaussian */
    assert_true(ts_json_number(s, "q") < 0.1);
    assert_true(ts_json_number(s, "kurtosis_x") > 3.5);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

/* ---- The readings of the wall kick (drivers.h): single contacts, no engine. ---- */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Kolmogorov-Smirnov distance of the samples x[0..m) from the uniform law on [lo, hi]. */
static double ks_uniform(double *x, int m, double lo, double hi)
{
    qsort(x, (size_t)m, sizeof *x, cmp_double);
    double dmax = 0.0;
    for (int k = 0; k < m; ++k) {
        double F = (x[k] - lo) / (hi - lo);
        F = F < 0.0 ? 0.0 : F > 1.0 ? 1.0 : F;
        dmax = fmax(dmax, fmax(fabs(F - (double)k / m), fabs(F - (double)(k + 1) / m)));
    }
    return dmax;
}

/* 1.95 / sqrt(m) is the KS distance exceeded with probability 0.001 (asymptotic
 * Kolmogorov law); the seed is fixed, so the test is deterministic. */
#define KICKS 20000
#define KS_LIMIT (1.95 / sqrt((double)KICKS))

typedef struct kick_samples {
    double dt[KICKS], dn[KICKS]; /* tangential change, outgoing normal part + incoming normal speed */
    double kicks_mean, kicks_one; /* mean kicks per contact, fraction with one kick */
} kick_samples;

/* KICKS contacts of velocity v = vn_in n + vt_in t at the wall with outward normal n at
 * angle theta, h = 4 (s = 2); every outgoing velocity must point inward. */
static void sample_kicks(grains_wall_kick kick, double theta, double vn_in, double vt_in, kick_samples *ks)
{
    grains_drive_state d;
    assert_int_equal(grains_drive_init(&d, GRAINS_DRIVE_WALL, 4.0, 1.0, 0.0, 77, 2), 0);
    grains_drive_set_wall_kick(&d, kick);
    grains_vec2 n = vec2(cos(theta), sin(theta)), t = vec2(-n.y, n.x);
    double total = 0.0, ones = 0.0;
    for (int k = 0; k < KICKS; ++k) {
        grains_vec2 v = vec2(vn_in * n.x + vt_in * t.x, vn_in * n.y + vt_in * t.y);
        int m = grains_drive_wall_kick(&d, n, &v);
        double on = v.x * n.x + v.y * n.y, ot = v.x * t.x + v.y * t.y;
        if (!(on < 0.0)) fail_msg("reading %d: outgoing normal part %g is not inward", (int)kick, on);
        assert_true(m >= 1);
        ks->dt[k] = ot - vt_in;
        ks->dn[k] = on + vn_in; /* 0 for a bare elastic reflection */
        total += m;
        ones += m == 1;
    }
    ks->kicks_mean = total / KICKS;
    ks->kicks_one = ones / KICKS;
    grains_drive_free(&d);
}

static double variance(const double *x, int m)
{
    double mean = 0.0, v = 0.0;
    for (int k = 0; k < m; ++k) mean += x[k] / m;
    for (int k = 0; k < m; ++k) v += (x[k] - mean) * (x[k] - mean) / m;
    return v;
}

/* normal and normal-before leave the tangential part alone; the vector readings add
 * s f.t, uniform on [-s/2, s/2] when n is along an axis (s = 2: on [-1, 1]); for an
 * oblique n, f.t = (-f_x sin + f_y cos) has variance 1/12 (f_x, f_y independent, each
 * variance 1/12), so s^2/12 = 1/3. The variance estimate of a uniform law has relative
 * error sqrt(7.2 / m) (fourth moment a^4/5 against a^4/9 squared), 1.9% at m = 2e4. */
static void wall_kick_tangential_change(void **state)
{
    (void)state;
    static kick_samples ks;
    const grains_wall_kick none[] = {GRAINS_WALL_KICK_NORMAL, GRAINS_WALL_KICK_NORMAL_BEFORE,
                                     GRAINS_WALL_KICK_NORMAL_REHEAT};
    for (int r = 0; r < 3; ++r) {
        sample_kicks(none[r], 0.7, 3.0, 0.4, &ks);
        for (int k = 0; k < KICKS; ++k) assert_true(fabs(ks.dt[k]) < 1e-12);
    }
    const grains_wall_kick vector[] = {GRAINS_WALL_KICK_VECTOR_ABS, GRAINS_WALL_KICK_VECTOR_REHEAT,
                                       GRAINS_WALL_KICK_VECTOR_BEFORE};
    for (int r = 0; r < 3; ++r) {
        /* incoming 3 s: vector-reheat never re-heats (-6 + 2 f.n < 0), vector-before always reflects */
        sample_kicks(vector[r], 0.0, 6.0, 0.4, &ks);
        double D = ks_uniform(ks.dt, KICKS, -1.0, 1.0);
        printf("reading %d: KS distance of the tangential change from U[-1,1]: %.4f (limit %.4f)\n", (int)vector[r], D,
               KS_LIMIT);
        assert_true(D < KS_LIMIT);
        assert_true(ks.kicks_one == 1.0);
        sample_kicks(vector[r], 0.7, 6.0, 0.4, &ks);
        double var = variance(ks.dt, KICKS);
        assert_true(fabs(var / (1.0 / 3.0) - 1.0) < 5.0 * sqrt(7.2 / KICKS));
    }
}

/* The normal part: with s = 2 and incoming normal speed 3 (n along x):
 *   normal         out + in = -s u,            uniform on [-2, 0];
 *   vector-abs     out + in = -s |f_n|,        uniform on [-1, 0];
 *   vector-reheat  out + in = s f_n (no re-heat at this speed), uniform on [-1, 1];
 *   normal-before  out = -|3 + s f_n|, so out + in uniform on [-1, 1] too (3 - 1 > 0);
 *   vector-before  likewise;
 *   normal-reheat  out + in = s f_n (no re-heat at this speed: -3 + 1 < 0), uniform on [-1, 1]. */
static void wall_kick_normal_change(void **state)
{
    (void)state;
    static kick_samples ks;
    const struct {
        grains_wall_kick kick;
        double lo, hi;
    } cases[] = {{GRAINS_WALL_KICK_NORMAL, -2.0, 0.0},        {GRAINS_WALL_KICK_VECTOR_ABS, -1.0, 0.0},
                 {GRAINS_WALL_KICK_VECTOR_REHEAT, -1.0, 1.0}, {GRAINS_WALL_KICK_NORMAL_BEFORE, -1.0, 1.0},
                 {GRAINS_WALL_KICK_VECTOR_BEFORE, -1.0, 1.0}, {GRAINS_WALL_KICK_NORMAL_REHEAT, -1.0, 1.0}};
    for (size_t c = 0; c < sizeof cases / sizeof *cases; ++c) {
        sample_kicks(cases[c].kick, 0.0, 3.0, 0.0, &ks);
        double D = ks_uniform(ks.dn, KICKS, cases[c].lo, cases[c].hi);
        if (!(D < KS_LIMIT)) fail_msg("reading %d: normal change not uniform on [%g, %g] (KS %.4f)", (int)cases[c].kick,
                                      cases[c].lo, cases[c].hi, D);
    }
    /* a slow disk (incoming normal speed 0.1 s): normal-before leaves with |0.2 + 2 f_n|,
     * which folds the uniform law on [-0.8, 1.2] at 0; its outgoing normal speed is then
     * uniform on [0, 0.8] with probability 0.8 and on [0.8, 1.2] with density 1/2 */
    sample_kicks(GRAINS_WALL_KICK_NORMAL_BEFORE, 0.3, 0.2, 0.0, &ks);
    double below = 0.0;
    for (int k = 0; k < KICKS; ++k) below += (ks.dn[k] - 0.2) > -0.8; /* outgoing speed < 0.8 */
    below /= KICKS;
    assert_true(fabs(below - 0.8) < 5.0 * sqrt(0.8 * 0.2 / KICKS));
}

/* vector-reheat and normal-reheat: a disk grazing the wall (incoming normal speed 0)
 * leaves after the first kick only if s f_n < 0, probability 1/2 (n along x: f_n = f_x),
 * and otherwise is kicked again; each pass counts one heating. The other readings kick
 * once. For normal-reheat the mean number of kicks is exact: let g(x) be the mean number
 * of kicks of a disk leaving the reflection with normal speed a = x s (x in [0, 1/2]). The
 * kick s f_n sends it out again when s f_n > a (probability 1/2 - x), with a new x' uniform
 * on [0, 1/2 - x]: g(x) = 1 + int_0^(1/2-x) g(y) dy, so g'(x) = -g(1/2 - x), g'' = -g,
 * g(1/2) = 1, g'(0) = -1: g(x) = A cos x - sin x, A = (1 + sin 1/2) / cos 1/2. A grazing
 * disk makes g(0) = A = 1.6858 kicks on average. */
static void wall_kick_reheat_counts(void **state)
{
    (void)state;
    static kick_samples ks;
    const grains_wall_kick reheat[] = {GRAINS_WALL_KICK_VECTOR_REHEAT, GRAINS_WALL_KICK_NORMAL_REHEAT};
    for (int r = 0; r < 2; ++r) {
        sample_kicks(reheat[r], 0.0, 1e-9, 0.0, &ks);
        printf("reading %d at zero normal speed: %.4f kicks per contact, one kick in %.4f\n", (int)reheat[r],
               ks.kicks_mean, ks.kicks_one);
        assert_true(fabs(ks.kicks_one - 0.5) < 5.0 * sqrt(0.25 / KICKS));
        assert_true(ks.kicks_mean > 1.4);
    }
    /* normal-reheat's mean (the last sampled); the number of kicks has variance 0.77 */
    double exact = (1.0 + sin(0.5)) / cos(0.5);
    assert_true(fabs(ks.kicks_mean - exact) < 5.0 * sqrt(1.0 / KICKS));
    const grains_wall_kick once[] = {GRAINS_WALL_KICK_NORMAL, GRAINS_WALL_KICK_VECTOR_ABS,
                                     GRAINS_WALL_KICK_NORMAL_BEFORE, GRAINS_WALL_KICK_VECTOR_BEFORE};
    for (int r = 0; r < 4; ++r) {
        sample_kicks(once[r], 0.0, 1e-9, 0.0, &ks);
        assert_true(ks.kicks_one == 1.0);
    }
}

/* Whole runs under every reading: exact energy bookkeeping and steady state (check_drive),
 * and heatings = wall contacts except for vector-reheat, which counts its re-heats. */
static void wall_every_reading(void **state)
{
    (void)state;
    const char *kicks[] = {"normal", "vector-abs", "vector-reheat", "normal-before", "vector-before", "normal-reheat"};
    for (int r = 0; r < 6; ++r) {
        char set[64];
        snprintf(set, sizeof set, "wall_kick=%s", kicks[r]);
        const char *sets[] = {"box=circle", "drive=wall", set, "n=100", "phi=0.02", "eta=0.8", "equilibrate=50",
                              "measure=300", "init_temperature=0.3", NULL};
        check_drive(sets, kicks[r]);
        const char *dir;
        cJSON *s = ts_run_engine(sets, "drives", &dir);
        double heatings = ts_json_number(s, "heatings"), contacts = ts_json_number(s, "wall_collisions");
        double collisions = ts_json_number(s, "collisions");
        if (r == 2 || r == 5) assert_true(heatings > 1.02 * contacts);
        else assert_true(heatings == contacts);
        /* q per kick is q; q per contact counts each heated wall contact once */
        assert_true(ts_json_number(s, "q_per_kick") == ts_json_number(s, "q"));
        assert_true(fabs(ts_json_number(s, "q_per_contact") - contacts / (2.0 * collisions)) <
                    1e-12 * ts_json_number(s, "q_per_contact"));
        cJSON_Delete(s);
        ts_rmtree(dir);
    }
}

static double angular_momentum(const grains_sim *sim)
{
    double L = 0.0;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 x = grains_sim_position(sim, i), v = grains_sim_velocity(sim, i);
        L += x.x * v.y - x.y * v.x;
    }
    return L;
}

/* Angular momentum about the centre of the circle box: collisions (central impulses) and
 * specular reflections conserve it, and so do the radial kicks of normal,
 * normal-before and normal-reheat, to round-off. The vector readings' tangential kicks change it by
 * R s f.t each (variance h R^2 / 12 per kick), a random walk: after K kicks its change
 * has standard deviation sqrt(K h / 12) R, far above round-off. */
static void wall_kick_angular_momentum(void **state)
{
    (void)state;
    const grains_wall_kick kicks[] = {GRAINS_WALL_KICK_NORMAL, GRAINS_WALL_KICK_NORMAL_BEFORE,
                                      GRAINS_WALL_KICK_NORMAL_REHEAT, GRAINS_WALL_KICK_VECTOR_ABS,
                                      GRAINS_WALL_KICK_VECTOR_REHEAT, GRAINS_WALL_KICK_VECTOR_BEFORE};
    for (int k = 0; k < 6; ++k) {
        grains_sim_config c = {.n = 200, .phi = 0.02, .eta = 0.8, .box = GRAINS_BOX_CIRCLE, .size = 1.0,
                               .init_temperature = 1.0, .sample_dt = 0.0, .seed = 5};
        grains_sim sim;
        char err[256];
        assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
        grains_drive_state d;
        assert_int_equal(grains_drive_init(&d, GRAINS_DRIVE_WALL, 1.0, 1.0, 0.0, 5, sim.n), 0);
        grains_drive_set_wall_kick(&d, kicks[k]);
        grains_wall_state w; /* drive = wall: the heated wall rule, the drive's stream */
        grains_wall_init(&w, GRAINS_WALL_HEATED, kicks[k], 1.0, 5, "drive");
        grains_sim_set_wall_rule(&sim, grains_wall_rule_of(&w));
        double L0 = angular_momentum(&sim);
        assert_int_equal(grains_sim_advance(&sim, 40000, INFINITY), GRAINS_DONE);
        double L1 = angular_momentum(&sim), kicks_made = (double)sim.heatings;
        double sd = sqrt(kicks_made / 12.0) * (1.0 - sim.radius);
        printf("reading %d: L %.6g -> %.6g after %.0f kicks (random-walk sd %.3g)\n", (int)kicks[k], L0, L1, kicks_made,
               sd);
        assert_true(kicks_made > 1000);
        if (k < 3) assert_true(fabs(L1 - L0) < 1e-9 * (1.0 + fabs(L0)));
        else assert_true(fabs(L1 - L0) > 1e-3 * sd);
        grains_drive_free(&d);
        grains_sim_free(&sim);
    }
}

/* init_angular_momentum = zero (zero_angular_momentum): the initial velocities carry no
 * rigid rotation, still have <v^2>/2 = init_temperature, and under the radial kick L
 * stays 0 to round-off; a random start carries L of order sqrt(N <r^2> <v^2> / 2). */
static void zero_initial_angular_momentum(void **state)
{
    (void)state;
    for (int zero = 0; zero < 2; ++zero) {
        grains_sim_config c = {.n = 300, .phi = 0.02, .eta = 0.6, .box = GRAINS_BOX_CIRCLE, .size = 1.0,
                               .init_temperature = 2.0, .sample_dt = 0.0, .seed = 9, .zero_angular_momentum = zero};
        grains_sim sim;
        char err[256];
        assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
        double L0 = angular_momentum(&sim);
        assert_true(fabs(grains_sim_kinetic_energy_exact(&sim) / sim.n - 2.0) < 1e-12);
        grains_drive_state d;
        assert_int_equal(grains_drive_init(&d, GRAINS_DRIVE_WALL, 1.0, 1.0, 0.0, 9, sim.n), 0);
        grains_wall_state w; /* drive = wall: the heated wall rule, the drive's stream */
        grains_wall_init(&w, GRAINS_WALL_HEATED, GRAINS_WALL_KICK_NORMAL, 1.0, 9, "drive");
        grains_sim_set_wall_rule(&sim, grains_wall_rule_of(&w));
        assert_int_equal(grains_sim_advance(&sim, 20000, INFINITY), GRAINS_DONE);
        double L1 = angular_momentum(&sim);
        printf("zero_angular_momentum %d: L %.3g -> %.3g\n", zero, L0, L1);
        if (zero) {
            assert_true(fabs(L0) < 1e-12);
            assert_true(fabs(L1) < 1e-9);
        } else {
            assert_true(fabs(L0) > 0.5); /* expected size sqrt(300 x 0.5 x 4 / 2) ~ 12 */
        }
        grains_drive_free(&d);
        grains_sim_free(&sim);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(uniform),
        cmocka_unit_test(central_disc),
        cmocka_unit_test(two_point),
        cmocka_unit_test(wall),
        cmocka_unit_test(wall_gaussian),
        cmocka_unit_test(momentum_under_heating),
        cmocka_unit_test(white_noise_limit_matches_sonine),
        cmocka_unit_test(dense_inelastic_wall_heating_completes),
        cmocka_unit_test(wall_kick_tangential_change),
        cmocka_unit_test(wall_kick_normal_change),
        cmocka_unit_test(wall_kick_reheat_counts),
        cmocka_unit_test(wall_every_reading),
        cmocka_unit_test(wall_kick_angular_momentum),
        cmocka_unit_test(zero_initial_angular_momentum),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
