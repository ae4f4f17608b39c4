/* Analysis of samples drawn from known laws: the fitted exponents must come
 * back within their errors (and the errors must be small enough to matter). */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sf_gamma.h>

#include "grains/analysis.h"
#include "grains/histogram.h"
#include "grains/rng.h"

#define NSAMPLES 1000000

typedef struct fitted {
    grains_vdist dist;
    grains_transformed folded;
    grains_local_exponent_curve local;
    grains_stretched_fit one;
    grains_two_regime_fit two;
    grains_regime_comparison cmp;
} fitted;

static void analyse(const grains_histogram *h, fitted *f)
{
    assert_int_equal(grains_vdist_from_histogram(h, &f->dist), 0);
    assert_int_equal(grains_transform(&f->dist, GRAINS_SIDE_FOLDED, 10, &f->folded), 0);
    grains_local_exponent_options o = grains_local_exponent_defaults();
    assert_int_equal(grains_local_exponent(&f->folded, &o, &f->local), 0);
    assert_int_equal(grains_fit_transform(&f->folded, 0.0, INFINITY, &f->one, &f->two, NULL), 0);
    assert_int_equal(grains_compare_regimes(&f->one, &f->two, GRAINS_REGIME_P_THRESHOLD, &f->cmp), 0);
}

static void release(fitted *f)
{
    grains_vdist_free(&f->dist);
    grains_transform_free(&f->folded);
    grains_local_exponent_free(&f->local);
}

static void assert_within(double value, double expect, double err, double nsigma)
{
    if (!(fabs(value - expect) <= nsigma * err))
        print_error("%.5f differs from %.5f by more than %g x %.5f\n", value, expect, nsigma, err);
    assert_true(fabs(value - expect) <= nsigma * err);
}

/* Checks that Gaussian samples (the project's rng) give alpha = 2 and beta = 1/2
 * within error over the whole range, that one exponent is judged enough, and
 * that the local exponent stays at 2 within its errors. */
static void test_gaussian_gives_alpha_2(void **state)
{
    (void)state;
    grains_rng rng;
    grains_rng_init(&rng, 20240601, "test-analysis-gaussian");
    grains_histogram h;
    assert_int_equal(grains_histogram_init(&h, -8.0, 8.0, 321), 0);
    const double scale = 0.7; /* raw units: the analysis must scale it away */
    for (int i = 0; i < NSAMPLES; ++i) grains_histogram_add(&h, scale * grains_rng_gaussian(&rng));
    fitted f;
    analyse(&h, &f);
    assert_within(f.dist.sigma_x, scale, 5.0 * f.dist.sigma_x_err, 1.0);
    assert_within(f.dist.kurtosis_x, 3.0, 0.03, 1.0);
    assert_true(f.one.alpha_err < 0.03);
    assert_within(f.one.alpha, 2.0, f.one.alpha_err, 3.0);
    assert_within(f.one.beta, 0.5, f.one.beta_err, 3.0);
    assert_true(f.one.npoints > 40);
    assert_true(exp(f.one.x_max) > 4.0); /* the whole measured range, well into the tail */
    assert_true(f.cmp.one_exponent_enough);
    /* local exponent: consistent with 2 at (almost) every point */
    size_t n_ok = 0, n = 0;
    for (size_t k = 0; k < f.local.n; ++k) {
        if (!isfinite(f.local.alpha[k])) continue;
        n++;
        if (fabs(f.local.alpha[k] - 2.0) <= 3.0 * f.local.alpha_err[k]) n_ok++;
    }
    assert_true(n > 20);
    assert_true(n_ok >= n - n / 20);
    release(&f);
    grains_histogram_free(&h);
}

/* Checks that samples from P ~ exp(-|v|^1.5), drawn exactly as
 * |v| = G^(1/alpha), G ~ Gamma(1/alpha, 1), with a random sign, give
 * alpha = 1.5 and beta = sigma^alpha (sigma^2 = Gamma(3/alpha)/Gamma(1/alpha)). */
static void test_stretched_gives_alpha_1_5(void **state)
{
    (void)state;
    const double alpha = 1.5;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 1234567);
    grains_rng rng;
    grains_rng_init(&rng, 7, "test-analysis-sign");
    grains_histogram h;
    assert_int_equal(grains_histogram_init(&h, -12.0, 12.0, 480), 0);
    for (int i = 0; i < NSAMPLES; ++i) {
        double v = pow(gsl_ran_gamma(g, 1.0 / alpha, 1.0), 1.0 / alpha);
        grains_histogram_add(&h, grains_rng_uniform(&rng) < 0.5 ? -v : v);
    }
    gsl_rng_free(g);
    fitted f;
    analyse(&h, &f);
    double sigma = sqrt(gsl_sf_gamma(3.0 / alpha) / gsl_sf_gamma(1.0 / alpha));
    assert_within(f.dist.sigma_x, sigma, f.dist.sigma_x_err, 4.0);
    assert_true(f.one.alpha_err < 0.03);
    assert_within(f.one.alpha, alpha, f.one.alpha_err, 3.0);
    assert_within(f.one.beta, pow(sigma, alpha), f.one.beta_err, 3.0);
    assert_true(f.cmp.one_exponent_enough);
    release(&f);
    grains_histogram_free(&h);
}

/* -ln P of the continuous two-regime law: u^a1 below u_c, u_c^a1 (u/u_c)^a2 above. */
static double two_regime_minus_ln_p(double u, double a1, double a2, double uc)
{
    return u < uc ? pow(u, a1) : pow(uc, a1) * pow(u / uc, a2);
}

/* Checks that samples from a continuous two-regime law (rejection sampling
 * from an exponential proposal) give back alpha_1, alpha_2 and the crossover
 * v_c/sigma_x, and that two regimes are judged necessary. */
static void test_two_regime_law_recovered(void **state)
{
    (void)state;
    const double a1 = 1.8, a2 = 1.0, uc = 1.5, rate = 1.0;
    /* Envelope: M >= max_u exp(rate u - (-ln P)), found on a fine grid, with a margin. */
    double M = 0.0;
    for (double u = 0.0; u < 30.0; u += 1e-3)
        M = fmax(M, exp(rate * u - two_regime_minus_ln_p(u, a1, a2, uc)));
    M *= 1.01;
    grains_rng rng;
    grains_rng_init(&rng, 99, "test-analysis-two-regime");
    grains_histogram h;
    assert_int_equal(grains_histogram_init(&h, -20.0, 20.0, 800), 0);
    for (int i = 0; i < NSAMPLES; ++i) {
        double u;
        do u = -log1p(-grains_rng_uniform(&rng)) / rate;
        while (grains_rng_uniform(&rng) * M >= exp(rate * u - two_regime_minus_ln_p(u, a1, a2, uc)));
        grains_histogram_add(&h, grains_rng_uniform(&rng) < 0.5 ? -u : u);
    }
    fitted f;
    analyse(&h, &f);
    assert_true(f.two.ok);
    assert_true(f.two.alpha_1_err < 0.05 && f.two.alpha_2_err < 0.05);
    assert_within(f.two.alpha_1, a1, f.two.alpha_1_err, 3.0);
    assert_within(f.two.alpha_2, a2, f.two.alpha_2_err, 3.0);
    /* The law's crossover in units of the measured sigma_x. */
    assert_within(f.two.v_c, uc / f.dist.sigma_x, f.two.v_c_err, 3.0);
    assert_false(f.cmp.one_exponent_enough);
    assert_true(f.one.alpha < a1 && f.one.alpha > a2);
    /* The local exponent sees both regimes away from the crossover. */
    double xc = log(uc / f.dist.sigma_x);
    int below = 0, above = 0;
    for (size_t k = 0; k < f.local.n; ++k) {
        if (!isfinite(f.local.alpha[k]) || f.local.alpha_err[k] > 0.1) continue;
        if (f.local.x[k] < xc - 0.4 && f.local.x[k] > xc - 1.5) {
            assert_within(f.local.alpha[k], a1, f.local.alpha_err[k], 4.0);
            below++;
        }
        if (f.local.x[k] > xc + 0.4) {
            assert_within(f.local.alpha[k], a2, f.local.alpha_err[k], 4.0);
            above++;
        }
    }
    assert_true(below >= 3 && above >= 3);
    release(&f);
    grains_histogram_free(&h);
}

/* Checks the one/two-regime test's false positives on exact samples with one exponent:
 * 10 independent Gaussians and 5 of exp(-|v|^1.5), each of 1e6 values in bins of 0.01
 * sigma_x (the binning of a run's ring histogram: 8000 bins over +-40 sigma_x). Every
 * one must be "one exponent". Before the linearisation cut of the transform and the
 * bounds on the crossover (GRAINS_TRANSFORM_MIN_LNP_SIGMA, GRAINS_CROSSOVER_MIN_U,
 * GRAINS_REGIME_MIN_SPAN) the test called 36 of 100 such Gaussians "two regimes" (x_c
 * at u = 0.1-0.5 with alpha_1 = 0.2-1.6 from the bins next to the peak); with them, 0
 * of 60 Gaussians and 0 of 40 stretched exponentials (docs/analysis.md). */
static void test_one_exponent_is_not_called_two_regimes(void **state)
{
    (void)state;
    const int ngauss = 10, nstretched = 5, n = 1000000;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int s = 0; s < ngauss + nstretched; ++s) {
        const int gauss = s < ngauss;
        const double alpha = gauss ? 2.0 : 1.5;
        /* sigma_x of exp(-|v|^alpha): sqrt(Gamma(3/alpha)/Gamma(1/alpha)) */
        const double sigma = gauss ? 1.0 : sqrt(gsl_sf_gamma(3.0 / alpha) / gsl_sf_gamma(1.0 / alpha));
        gsl_rng_set(g, 1000 + (unsigned long)s);
        grains_histogram h;
        assert_int_equal(grains_histogram_init(&h, -40.0 * sigma, 40.0 * sigma, 8000), 0);
        for (int i = 0; i < n; ++i) {
            double v = gauss ? gsl_ran_gaussian_ziggurat(g, 1.0)
                             : pow(gsl_ran_gamma(g, 1.0 / alpha, 1.0), 1.0 / alpha) * (gsl_rng_uniform(g) < 0.5 ? -1 : 1);
            grains_histogram_add(&h, v);
        }
        fitted f;
        analyse(&h, &f);
        if (!f.cmp.one_exponent_enough)
            print_error("sample %d (alpha = %g): two regimes, alpha_1 = %.3f +- %.3f, alpha_2 = %.3f +- %.3f, "
                        "v_c = %.3f\n", s, alpha, f.two.alpha_1, f.two.alpha_1_err, f.two.alpha_2,
                        f.two.alpha_2_err, f.two.v_c);
        assert_true(f.cmp.one_exponent_enough);
        assert_within(f.one.alpha, alpha, f.one.alpha_err, 4.0);
        release(&f);
        grains_histogram_free(&h);
    }
    gsl_rng_free(g);
}

/* Checks that the fit of a sparse tail is not biased by the binning: exact samples of
 * exp(-|u|) (alpha = 1; 3e6 values in 8000 bins over +-40 sigma_x, a run's ring
 * histogram), fitted over u >= 4 where most bins hold fewer than 30 counts. Fitted bin
 * by bin (bins with count >= 10, each weighted by its own count) the four seeds gave
 * alpha = 0.936, 0.974, 0.936, 0.984 +- 0.014, mean 0.958, 6 sigma of the mean low (and
 * the fit ended at u = 6.2-6.4); with the sparse bins merged to
 * GRAINS_FIT_MIN_POINT_COUNT counts 0.991, 1.012, 0.984, 1.009 +- 0.010 (to u = 8). */
static void test_sparse_tail_fit_is_unbiased(void **state)
{
    (void)state;
    const double alpha = 1.0, u_min = 4.0;
    const int nseeds = 4, n = 3000000;
    const double sigma = sqrt(gsl_sf_gamma(3.0 / alpha) / gsl_sf_gamma(1.0 / alpha));
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    double sum = 0.0, err2 = 0.0;
    for (int s = 0; s < nseeds; ++s) {
        gsl_rng_set(g, 100 + (unsigned long)s);
        grains_histogram h;
        assert_int_equal(grains_histogram_init(&h, -40.0 * sigma, 40.0 * sigma, 8000), 0);
        for (int i = 0; i < n; ++i) {
            double v = pow(gsl_ran_gamma(g, 1.0 / alpha, 1.0), 1.0 / alpha);
            grains_histogram_add(&h, gsl_rng_uniform(g) < 0.5 ? -v : v);
        }
        grains_vdist d;
        grains_transformed t;
        grains_stretched_fit one;
        grains_two_regime_fit two;
        assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
        assert_int_equal(grains_transform(&d, GRAINS_SIDE_FOLDED, 10, &t), 0);
        assert_int_equal(grains_fit_transform(&t, u_min, INFINITY, &one, &two, NULL), 0);
        assert_true(one.alpha_err < 0.02);
        assert_within(one.alpha, alpha, one.alpha_err, 4.0);
        assert_true(exp(one.x_max) > 7.0); /* merged points reach further than single bins */
        sum += one.alpha;
        err2 += one.alpha_err * one.alpha_err;
        grains_vdist_free(&d);
        grains_transform_free(&t);
        grains_histogram_free(&h);
    }
    gsl_rng_free(g);
    assert_within(sum / nseeds, alpha, sqrt(err2) / nseeds, 3.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gaussian_gives_alpha_2),
        cmocka_unit_test(test_stretched_gives_alpha_1_5),
        cmocka_unit_test(test_two_regime_law_recovered),
        cmocka_unit_test(test_one_exponent_is_not_called_two_regimes),
        cmocka_unit_test(test_sparse_tail_fit_is_unbiased),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
