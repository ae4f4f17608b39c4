/* The self-diffusion estimator (msd.h) on exact cases:
 *   - grains_msd_slope_d on m = 4 D tau + c: D to round-off, the early lags left out;
 *   - synthetic Brownian walks of known D (Gaussian steps of variance 2 D dt per axis,
 *     MSD = 4 D tau exactly in expectation): the segments' D within 4 of its errors
 *     of D (1 - 1/N), and that error within a factor 1.5 of the scatter of D over independent
 *     walks (the error is honest); a drift common to every disk changes nothing (the
 *     centre of mass's displacement is taken off);
 *   - a run of the uniform drive reports self_diffusion beside its Enskog value, and free
 *     cooling reports none (null: no steady state). */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "grains/msd.h"

static void slope_of_a_line(void **state)
{
    (void)state;
    double tau[12], m[12];
    for (int j = 0; j < 12; ++j) {
        tau[j] = 0.5 * (j + 1);
        m[j] = j < 4 ? 100.0 : 4.0 * 0.37 * tau[j] + 0.25; /* early lags far off the line */
    }
    assert_true(fabs(grains_msd_slope_d(tau, m, 12, 2.5) - 0.37) < 1e-12);
    assert_true(isnan(grains_msd_slope_d(tau, m, 12, 6.0))); /* one point: no slope */
}

/* D and its error from one walk of n disks over K segments, with a drift u common to all */
static double walk(gsl_rng *g, int32_t n, double D, double u, int segments, double *err)
{
    grains_sim fake;
    memset(&fake, 0, sizeof fake);
    fake.n = n, fake.box = GRAINS_BOX_PERIODIC, fake.size = 1.0;
    grains_msd_obs o;
    assert_int_equal(grains_msd_obs_init(&o, &fake, 1.0), 0);
    double *x = calloc(2 * (size_t)n, sizeof *x);
    const double dt = o.segment / GRAINS_MSD_TICKS, s = sqrt(2.0 * D * dt);
    for (int step = 0; step <= segments * GRAINS_MSD_TICKS; ++step) {
        grains_msd_obs_add(&o, step * dt, x);
        for (int32_t i = 0; i < n; ++i) x[i] += gsl_ran_gaussian(g, s) + u * dt, x[n + i] += gsl_ran_gaussian(g, s);
    }
    assert_int_equal(o.segments, (uint64_t)segments);
    double d = grains_msd_obs_d(&o, err);
    grains_msd_obs_free(&o);
    free(x);
    return d;
}

static void brownian_walks(void **state)
{
    (void)state;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 5);
    const double D = 0.8;
    enum { WALKS = 40, N = 100 };
    /* independent walks: the centre of mass's own displacement, taken off, is 1/N of the
     * MSD (a gas conserving momentum has none) */
    const double De = D * (1.0 - 1.0 / N);
    double d[WALKS], sum = 0.0, err_sum = 0.0;
    for (int w = 0; w < WALKS; ++w) {
        double err;
        d[w] = walk(g, N, D, 0.0, 16, &err);
        if (!(fabs(d[w] - De) < 4.0 * err)) fail_msg("walk %d: D = %g +- %g, exact %g", w, d[w], err, De);
        sum += d[w], err_sum += err;
    }
    double mean = sum / WALKS, var = 0.0;
    for (int w = 0; w < WALKS; ++w) var += (d[w] - mean) * (d[w] - mean);
    double scatter = sqrt(var / (WALKS - 1)), quoted = err_sum / WALKS;
    print_message("D = %.4f (exact %.4f), scatter %.4f, mean quoted error %.4f\n", mean, De, scatter, quoted);
    if (!(quoted < 1.5 * scatter && scatter < 1.5 * quoted)) fail_msg("quoted error %g, scatter %g", quoted, scatter);
    assert_true(fabs(mean - De) < 4.0 * scatter / sqrt(WALKS));
    /* a common drift: the same D to round-off (the same draws) */
    gsl_rng_set(g, 9);
    double e1, e2, d1 = walk(g, 100, D, 0.0, 4, &e1);
    gsl_rng_set(g, 9);
    double d2 = walk(g, 100, D, 3.0, 4, &e2);
    if (!(fabs(d1 - d2) < 1e-9 * d1)) fail_msg("a common drift changed D: %.12g -> %.12g", d1, d2);
    gsl_rng_free(g);
}

static void runs_report_it(void **state)
{
    (void)state;
    const char *dir;
    const char *heated[] = {"drive=uniform", "n=200", "phi=0.02", "measure=60", "equilibrate=10", NULL};
    cJSON *s = ts_run_engine(heated, "msd_uniform", &dir);
    double d = ts_json_number(s, "self_diffusion"), err = ts_json_number(s, "self_diffusion_err");
    double de = ts_json_number(s, "self_diffusion_enskog");
    print_message("uniform: D = %g +- %g, Enskog %g, %g segments\n", d, err, de,
                  ts_json_number(s, "self_diffusion_segments"));
    assert_true(d > 0.0 && err > 0.0 && de > 0.0);
    assert_true(fabs(d / de - 1.0) < 0.25); /* the validation suite tests it closely */
    cJSON_Delete(s);
    ts_rmtree(dir);
    const char *cooling[] = {"n=200", "phi=0.02", "measure=20", "equilibrate=0", NULL};
    s = ts_run_engine(cooling, "msd_cooling", &dir);
    assert_true(cJSON_IsNull(cJSON_GetObjectItem(s, "self_diffusion")));
    assert_true(cJSON_IsNull(cJSON_GetObjectItem(s, "self_diffusion_enskog")));
    cJSON_Delete(s);
    ts_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(slope_of_a_line),
        cmocka_unit_test(brownian_walks),
        cmocka_unit_test(runs_report_it),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
