/* The crossover scans of the two- and three-regime fits (src/analysis/fit.c) solve each
 * grid point by normal equations from suffix sums; the reference solves every grid point
 * by GSL's SVD least squares. Both must choose the same crossover(s) and give the same
 * exponents and errors to round-off, on noisy piecewise-linear data of the size and
 * spread of a run's transformed distribution (x = ln u from -3 to 1.6, ~100-400 points,
 * errors growing into the tail), and on data with no crossover at all (a flat chi2
 * landscape, where only ties could differ). */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "grains/analysis.h"

typedef struct fit_data {
    size_t n;
    double *x, *y, *e;
} fit_data;

/* y = -ln beta - a1 x, bending to a2 at x1 and a3 at x2 (a2 = a3 for one crossover,
 * a1 = a2 = a3 for none), plus Gaussian noise of sd e growing as exp(x). */
static fit_data make_data(gsl_rng *rng, size_t n, double a1, double a2, double a3, double x1, double x2)
{
    fit_data d = {n, malloc(n * sizeof(double)), malloc(n * sizeof(double)), malloc(n * sizeof(double))};
    assert_non_null(d.x);
    assert_non_null(d.y);
    assert_non_null(d.e);
    for (size_t i = 0; i < n; ++i) {
        double x = -3.0 + 4.6 * (double)i / (double)(n - 1);
        double y = 0.3 - a1 * x;
        if (x > x1) y -= (a2 - a1) * (x - x1);
        if (x > x2) y -= (a3 - a2) * (x - x2);
        d.x[i] = x;
        d.e[i] = 0.002 * exp(x);
        d.y[i] = y + gsl_ran_gaussian(rng, d.e[i]);
    }
    return d;
}

static void free_data(fit_data *d)
{
    free(d->x);
    free(d->y);
    free(d->e);
}

/* relative agreement to round-off (absolute near zero) */
static void assert_close(double a, double b, double tol)
{
    assert_true(isfinite(a) && isfinite(b));
    if (!(fabs(a - b) <= tol * fmax(1.0, fmax(fabs(a), fabs(b))))) {
        print_error("%.17g vs %.17g\n", a, b);
        fail();
    }
}

static void compare_two(const fit_data *d)
{
    grains_two_regime_fit fast, ref;
    assert_int_equal(grains_fit_two_regime(d->x, d->y, d->e, d->n, &fast), 0);
    assert_int_equal(grains_fit_two_regime_reference(d->x, d->y, d->e, d->n, &ref), 0);
    assert_true(fast.ok && ref.ok);
    assert_close(fast.x_c, ref.x_c, 1e-12); /* the same grid point */
    assert_close(fast.chi2, ref.chi2, 1e-12);
    assert_close(fast.alpha_1, ref.alpha_1, 1e-12);
    assert_close(fast.alpha_2, ref.alpha_2, 1e-12);
    /* the errors include the spread of the slopes over the profile interval: scan values */
    assert_close(fast.alpha_1_err, ref.alpha_1_err, 1e-7);
    assert_close(fast.alpha_2_err, ref.alpha_2_err, 1e-7);
    assert_close(fast.x_c_err, ref.x_c_err, 1e-12);
}

static void compare_three(const fit_data *d)
{
    grains_three_regime_fit fast, ref;
    assert_int_equal(grains_fit_three_regime(d->x, d->y, d->e, d->n, &fast), 0);
    assert_int_equal(grains_fit_three_regime_reference(d->x, d->y, d->e, d->n, &ref), 0);
    assert_true(fast.ok && ref.ok);
    assert_close(fast.x_c1, ref.x_c1, 1e-12);
    assert_close(fast.x_c2, ref.x_c2, 1e-12);
    assert_close(fast.chi2, ref.chi2, 1e-12);
    assert_close(fast.alpha_1, ref.alpha_1, 1e-12);
    assert_close(fast.alpha_2, ref.alpha_2, 1e-12);
    assert_close(fast.alpha_3, ref.alpha_3, 1e-12);
    assert_close(fast.alpha_1_err, ref.alpha_1_err, 1e-7);
    assert_close(fast.alpha_2_err, ref.alpha_2_err, 1e-7);
    assert_close(fast.alpha_3_err, ref.alpha_3_err, 1e-7);
}

/* Wall heating's outer rings: 1.5, then ~1.0 at x1 = 0.2, then 1.5 at x2 = 1.0. */
static void test_scans_match_reference_with_crossovers(void **state)
{
    (void)state;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 20261215);
    const size_t sizes[] = {40, 101, 257, 400};
    for (size_t s = 0; s < sizeof sizes / sizeof *sizes; ++s)
        for (int rep = 0; rep < 3; ++rep) {
            fit_data d = make_data(rng, sizes[s], 1.5, 1.0, 1.5, 0.2, 1.0);
            compare_two(&d);
            compare_three(&d);
            free_data(&d);
        }
    gsl_rng_free(rng);
}

/* One exponent throughout (a Gaussian's alpha = 2): chi2 is nearly flat in x_c. */
static void test_scans_match_reference_without_crossover(void **state)
{
    (void)state;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 7);
    for (int rep = 0; rep < 4; ++rep) {
        fit_data d = make_data(rng, 150, 2.0, 2.0, 2.0, 0.0, 1.0);
        compare_two(&d);
        compare_three(&d);
        free_data(&d);
    }
    gsl_rng_free(rng);
}

/* Noiseless data bending once, at x_c = 0.4: chi2 at the true crossover is zero, and
 * the scan must find it to within its grid step (the grid has 800 points over the
 * allowed range), with the exact exponents. */
static void test_noiseless_crossover_found(void **state)
{
    (void)state;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    fit_data d = make_data(rng, 200, 1.2, 1.8, 1.8, 0.4, 9.0);
    for (size_t i = 0; i < d.n; ++i) d.y[i] = 0.3 - 1.2 * d.x[i] - (d.x[i] > 0.4 ? 0.6 * (d.x[i] - 0.4) : 0.0);
    grains_two_regime_fit two;
    assert_int_equal(grains_fit_two_regime(d.x, d.y, d.e, d.n, &two), 0);
    assert_float_equal(two.x_c, 0.4, 0.005);
    assert_float_equal(two.alpha_1, 1.2, 1e-3);
    assert_float_equal(two.alpha_2, 1.8, 1e-3);
    free_data(&d);
    gsl_rng_free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scans_match_reference_with_crossovers),
        cmocka_unit_test(test_scans_match_reference_without_crossover),
        cmocka_unit_test(test_noiseless_crossover_found),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
