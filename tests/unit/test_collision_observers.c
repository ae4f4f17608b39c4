/* The free-flight and collision-loss observers against exact bookkeeping and kinetic
 * theory of hard disks (unit masses, 2D, T = <v^2>/2).
 * - Every collision gives each partner a free-flight interval once its clock has started,
 *   so the histogram holds 2C - (disks that collided) intervals, whose sum is
 *   sum_i (last_i - first_i) (exact), and the sum of the losses histogram is the energy
 *   lost in those collisions (exact: the same values, summed in the same order).
 * - Enskog collision frequency per disk, omega = 2 n s g(s) sqrt(pi T) (Chapman &
 *   Cowling; exact in equilibrium given the contact value), with Henderson's g(s) =
 *   (1 - 7 phi/16)/(1 - phi)^2 (Henderson, Mol. Phys. 30, 971 (1975)): the mean free time
 *   of an elastic gas is 1/omega.
 * - Energy lost in a collision: (1 - eta^2)/4 (g.n)^2 (the normal relative velocity
 *   g.n becomes -eta g.n, the relative motion has reduced mass 1/2). In a Maxwellian gas
 *   g.n along a fixed normal is Gaussian of variance 2T; collisions weight it by |g.n|
 *   (the flux through the contact), so u = (g.n)^2 / 4T has density
 *   ∝ |x| e^{-x^2/4T} dx ∝ e^{-u} du: exponential of mean 1. Hence the mean loss per
 *   collision is (1 - eta^2) T (<(g.n)^2>_coll = 4T) and <dE^2> / <dE>^2 = 2. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/observers.h"
#include "grains/run.h"
#include "grains/sim.h"

/* A reference observer for the exact checks: first and last collision of each disk, and
 * the temperature at each collision (for <T>_coll). */
typedef struct reference {
    double *first, *last;
    uint64_t collisions;
    double sum_T, sum_T2;
} reference;

static void reference_on_collision(void *self, const grains_sim *sim, int32_t i, int32_t j, double lost)
{
    (void)lost;
    reference *r = self;
    int32_t d[2] = {i, j};
    for (int k = 0; k < 2; ++k) {
        if (r->first[d[k]] < 0) r->first[d[k]] = sim->time;
        r->last[d[k]] = sim->time;
    }
    r->collisions++;
    double T = sim->kinetic_energy / sim->n;
    r->sum_T += T;
    r->sum_T2 += T * T;
}

static const grains_observer_ops reference_ops = {.on_collision = reference_on_collision};

typedef struct measured {
    grains_sim sim;
    grains_free_flight_obs ff;
    grains_collision_loss_obs loss;
    reference ref;
    double t0, energy_lost0, omega_enskog;
} measured;

/* n disks at phi in a periodic box, equilibrated elastically, then measured for
 * `per_disk` collisions per disk at restitution eta. */
static void measure(measured *m, int32_t n, double phi, double eta, double per_disk, uint64_t seed)
{
    grains_sim_config c = {.n = n, .phi = phi, .eta = 1.0, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                           .init_temperature = 1.0, .sample_dt = 0.0, .seed = seed};
    char err[256];
    assert_int_equal(grains_sim_init(&m->sim, &c, err, sizeof err), 0);
    grains_sim *sim = &m->sim;
    assert_int_equal(grains_sim_advance(sim, 5 * (uint64_t)n, INFINITY), GRAINS_DONE);
    sim->eta = eta;
    double T = sim->kinetic_energy / n;
    double density = n / 4.0, g = (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi));
    m->omega_enskog = 2.0 * density * sim->diameter * g * sqrt(GRAINS_PI * T);
    assert_int_equal(grains_free_flight_obs_init(&m->ff, sim, 1.0 / m->omega_enskog), 0);
    assert_int_equal(grains_collision_loss_obs_init(&m->loss, eta, T), 0);
    m->ref.first = malloc((size_t)n * sizeof(double));
    m->ref.last = malloc((size_t)n * sizeof(double));
    for (int32_t i = 0; i < n; ++i) m->ref.first[i] = m->ref.last[i] = -1.0;
    m->ref.collisions = 0;
    m->ref.sum_T = m->ref.sum_T2 = 0.0;
    grains_sim_add_observer(sim, grains_free_flight_observer(&m->ff));
    grains_sim_add_observer(sim, grains_collision_loss_observer(&m->loss));
    grains_sim_add_observer(sim, (grains_observer){&reference_ops, &m->ref});
    m->t0 = sim->time;
    m->energy_lost0 = sim->energy_lost;
    uint64_t target = sim->collisions + (uint64_t)(per_disk * n / 2.0);
    assert_int_equal(grains_sim_advance(sim, target, INFINITY), GRAINS_DONE);
}

static void measured_free(measured *m)
{
    grains_free_flight_obs_free(&m->ff);
    grains_collision_loss_obs_free(&m->loss);
    free(m->ref.first);
    free(m->ref.last);
    grains_sim_free(&m->sim);
}

static void bookkeeping_is_exact(void **state)
{
    (void)state;
    measured m;
    measure(&m, 200, 0.05, 0.8, 20.0, 5);
    uint64_t started = 0;
    double span = 0.0;
    for (int32_t i = 0; i < m.sim.n; ++i)
        if (m.ref.first[i] >= 0) {
            started++;
            span += m.ref.last[i] - m.ref.first[i];
        }
    /* intervals: one per disk collision after each disk's first */
    assert_int_equal(m.ff.disk_collisions, 2 * m.ref.collisions);
    assert_int_equal(m.ff.hist.n, 2 * m.ref.collisions - started);
    double sum = m.ff.hist.sum1;
    printf("free flight: %llu intervals, sum %.15g, sum_i (last - first) %.15g\n",
           (unsigned long long)m.ff.hist.n, sum, span);
    assert_true(fabs(sum - span) <= 1e-9 * span);
    /* energy: every loss counted once */
    double lost = m.sim.energy_lost - m.energy_lost0;
    printf("collision loss: %llu collisions, sum %.15g, energy_lost %.15g\n", (unsigned long long)m.loss.hist.n,
           m.loss.hist.sum1, lost);
    assert_int_equal(m.loss.hist.n, m.ref.collisions);
    assert_true(lost > 0.0);
    assert_true(fabs(m.loss.hist.sum1 - lost) <= 1e-12 * lost);
    measured_free(&m);
}

static void elastic_mean_free_time_is_enskog(void **state)
{
    (void)state;
    measured m;
    const int32_t n = 500;
    const double per_disk = 60.0;
    measure(&m, n, 0.05, 1.0, per_disk, 11);
    double duration = m.sim.time - m.t0;
    /* from the counters: per-disk frequency omega = 2C / (N t), mean free time 1/omega */
    double tau_counters = (double)n * duration / (double)m.ff.disk_collisions;
    /* the histogram's mean misses each disk's first (censored) interval: for Poisson
     * collisions of k per disk its expectation is tau k/(k+1) */
    double tau_hist = grains_histogram_mean(&m.ff.hist) * (per_disk + 1.0) / per_disk;
    double tau_enskog = 1.0 / m.omega_enskog;
    printf("mean free time: counters %.5g, histogram %.5g, Enskog %.5g (%+.2f%%, %+.2f%%)\n", tau_counters,
           tau_hist, tau_enskog, 100 * (tau_counters / tau_enskog - 1), 100 * (tau_hist / tau_enskog - 1));
    /* 2C = 30000 collisions per disk counted: a relative error near 0.6% (Poisson);
     * Henderson's g is exact to about 0.1% at phi = 0.05 */
    assert_true(fabs(tau_counters / tau_enskog - 1.0) < 0.03);
    assert_true(fabs(tau_hist / tau_enskog - 1.0) < 0.03);
    /* nothing lost at eta = 1 */
    assert_true(m.loss.hist.sum1 == 0.0);
    measured_free(&m);
}

static void maxwellian_losses_are_exponential(void **state)
{
    (void)state;
    measured m;
    const double eta = 0.995;
    /* near-elastic: the velocities stay close to a Maxwellian (HCS Sonine a2 ~ 1e-4) while
     * T falls by about (1 - eta^2)/2 per collision per disk: 100 per disk, 40% */
    measure(&m, 1000, 0.05, eta, 100.0, 3);
    double mean_T = m.ref.sum_T / (double)m.ref.collisions; /* <T> over the collisions */
    double mean_loss = grains_histogram_mean(&m.loss.hist);
    double theory = (1.0 - eta * eta) * mean_T;
    double ratio2 = (m.loss.hist.sum2 / (double)m.loss.hist.n) / (mean_loss * mean_loss);
    /* exponential at the temperature of each collision: <dE^2>/<dE>^2 = 2 <T^2>/<T>^2 */
    double mean_T2 = m.ref.sum_T2 / (double)m.ref.collisions, ratio2_theory = 2.0 * mean_T2 / (mean_T * mean_T);
    printf("loss per collision: %.6g, (1 - eta^2) <T>_coll %.6g (%+.2f%%); <dE^2>/<dE>^2 = %.4f, exponential "
           "%.4f\n", mean_loss, theory, 100 * (mean_loss / theory - 1), ratio2, ratio2_theory);
    /* 5 10^4 collisions, each loss of relative spread 1: 0.45% error; 2% is 4 of them.
     * The mean of u^2 has a relative error sqrt(20 / 5 10^4) = 2%: 0.1 is 2.5 of them */
    assert_true(fabs(mean_loss / theory - 1.0) < 0.02);
    assert_true(fabs(ratio2 - ratio2_theory) < 0.1);
    measured_free(&m);
}

/* The value after `key` in text. */
static double number_after(const char *text, const char *key)
{
    const char *at = strstr(text, key);
    if (!at) fail_msg("no '%s' in the table header", key);
    return strtod(at + strlen(key), NULL);
}

/* grains run + grains analyze: data.h5's groups become free_flight.tsv and
 * collision_loss.tsv, whose totals agree with summary.json's counters. */
static void run_and_analyze_write_the_tables(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("colltables");
    char dir[1200], cmd[2048], err[4096], path[1300];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' --set n=200 --set eta=0.9 --set measure=20", dir);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    snprintf(cmd, sizeof cmd, "analyze --quiet '%s'", dir);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    cJSON *s = ts_read_json(dir, "summary.json");
    double rate = ts_json_number(s, "collision_rate"), lost = ts_json_number(s, "energy_lost");
    double collisions = ts_json_number(s, "collisions");
    cJSON_Delete(s);
    size_t len;
    snprintf(path, sizeof path, "%s/free_flight.tsv", dir);
    char *ff = ts_read_file(path, &len);
    assert_non_null(ff);
    double omega = number_after(ff, "(omega = ");
    printf("free_flight.tsv: omega %.10g, summary collision_rate %.10g\n", omega, rate);
    assert_true(fabs(omega / rate - 1.0) < 1e-8);
    /* rows: one per bin; counts in range + beyond = intervals */
    double intervals = number_after(ff, "collisions of a disk: ");
    uint64_t rows = 0, counted = 0;
    for (const char *line = strchr(ff, '\n'); line && line[1]; line = strchr(line + 1, '\n')) {
        if (line[1] == '#') continue;
        double lo, hi, mid;
        unsigned long long count;
        assert_int_equal(sscanf(line + 1, "%lf %lf %lf %llu", &lo, &hi, &mid, &count), 4);
        rows++;
        counted += count;
    }
    assert_int_equal(rows, 2000);
    assert_true((double)counted <= intervals && (double)counted > 0.9 * intervals);
    /* every disk collided: intervals = 2C - N */
    assert_true(intervals == 2.0 * collisions - 200.0);
    free(ff);
    snprintf(path, sizeof path, "%s/collision_loss.tsv", dir);
    char *cl = ts_read_file(path, &len);
    assert_non_null(cl);
    double total = number_after(cl, "total ");
    printf("collision_loss.tsv: total %.10g, summary energy_lost %.10g\n", total, lost);
    assert_true(fabs(total / lost - 1.0) < 1e-8);
    assert_true(number_after(cl, "per collision: ") == collisions);
    free(cl);
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bookkeeping_is_exact),
        cmocka_unit_test(elastic_mean_free_time_is_enskog),
        cmocka_unit_test(maxwellian_losses_are_exponential),
        cmocka_unit_test(run_and_analyze_write_the_tables),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
