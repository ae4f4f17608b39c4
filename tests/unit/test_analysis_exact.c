/* Analysis against exact values: normalisation, scaling by sigma_x, error
 * propagation, the peak estimate, noiseless fits, and N_6r statistics with
 * a unimodal and a bimodal distribution told apart. */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analysis.h"
#include "grains/histogram.h"

/* Bins of width 1 centred on -2 ... 2 with counts 1, 4, 9, 4, 1, entered at the
 * bin centres so that sigma_x^2 = (4 + 4 + 4 + 4)/19 exactly. */
static void scaled_small_histogram(grains_histogram *h, int scale)
{
    assert_int_equal(grains_histogram_init(h, -2.5, 2.5, 5), 0);
    const int counts[5] = {1, 4, 9, 4, 1};
    for (int k = 0; k < 5; ++k)
        for (int i = 0; i < counts[k] * scale; ++i) grains_histogram_add(h, (double)(k - 2));
}

static void small_histogram(grains_histogram *h)
{
    scaled_small_histogram(h, 1);
}

/* Checks pdf normalisation, density, scaling by sigma_x and the Poisson errors. */
static void test_small_histogram_distribution(void **state)
{
    (void)state;
    grains_histogram h;
    small_histogram(&h);
    grains_vdist d;
    assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
    double sigma = sqrt(16.0 / 19.0);
    assert_float_equal(d.sigma_x, sigma, 1e-12);
    /* kurtosis = <v^4>/<v^2>^2 = (2*16 + 8)/19 / (16/19)^2 */
    assert_float_equal(d.kurtosis_x, (40.0 / 19.0) / ((16.0 / 19.0) * (16.0 / 19.0)), 1e-12);
    /* Only one bin lies within 80% of the fullest, so the peak is that bin. */
    assert_float_equal(d.peak, 9.0, 1e-12);
    assert_float_equal(d.peak_rel_err, 1.0 / 3.0, 1e-12);
    const double c[5] = {1, 4, 9, 4, 1};
    for (int k = 0; k < 5; ++k) {
        assert_float_equal(d.u[k], (k - 2) / sigma, 1e-12);
        assert_float_equal(d.p[k], c[k] / 9.0, 1e-12);
        assert_float_equal(d.p_err[k], sqrt(c[k]) / 9.0, 1e-12);
        /* density in u: count/(n du) with du = 1/sigma; integrates to 1 */
        assert_float_equal(d.density[k], c[k] * sigma / 19.0, 1e-12);
        assert_float_equal(d.density_err[k], sqrt(c[k]) * sigma / 19.0, 1e-12);
    }
    double integral = 0.0;
    for (int k = 0; k < 5; ++k) integral += d.density[k] * d.bin_width_u;
    assert_float_equal(integral, 1.0, 1e-12);
    grains_vdist_free(&d);
    grains_histogram_free(&h);
}

/* Checks y = -ln(-ln P), its propagated error, and folding with the mirror bin, on the
 * small histogram with every count times 10^4 (so that both bins pass the
 * linearisation cut, next test). */
static void test_small_histogram_transform(void **state)
{
    (void)state;
    const int S = 10000;
    grains_histogram h;
    scaled_small_histogram(&h, S);
    grains_vdist d;
    assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
    double sigma = d.sigma_x;
    for (int side = 0; side < 2; ++side) {
        grains_transformed t;
        assert_int_equal(grains_transform(&d, side ? GRAINS_SIDE_FOLDED : GRAINS_SIDE_POSITIVE, 1, &t), 0);
        assert_int_equal(t.n, 2); /* the bins at +1 and +2 */
        assert_int_equal(t.nvalid, 2);
        assert_float_equal(t.norm, 9.0 * S, 1e-9);
        for (int i = 0; i < 2; ++i) {
            double cnt = (i == 0 ? 4.0 : 1.0) * S;
            double total = side ? 2.0 * cnt : cnt; /* folded: both sides summed */
            double P = cnt / (9.0 * S);
            double L = -log(P);
            assert_float_equal(t.u[i], (i + 1) / sigma, 1e-12);
            assert_float_equal(t.x[i], log((i + 1) / sigma), 1e-12);
            assert_int_equal(t.count[i], (uint64_t)total);
            assert_float_equal(t.p[i], P, 1e-12);
            assert_float_equal(t.p_err[i], P / sqrt(total), 1e-12);
            assert_float_equal(t.y[i], -log(L), 1e-12);
            /* dy = dP / (P ln(1/P)) */
            assert_float_equal(t.y_err[i], (P / sqrt(total)) / (P * L), 1e-12);
        }
        /* min_count removes the bin with the fewest counts */
        grains_transform_free(&t);
        assert_int_equal(grains_transform(&d, side ? GRAINS_SIDE_FOLDED : GRAINS_SIDE_POSITIVE, 3 * S, &t), 0);
        assert_int_equal(t.nvalid, 1);
        assert_true(t.valid[0] && !t.valid[1]);
        grains_transform_free(&t);
    }
    grains_vdist_free(&d);
    grains_histogram_free(&h);
}

/* Checks the linearisation cut (GRAINS_TRANSFORM_MIN_LNP_SIGMA): with the unscaled
 * counts the folded bin at u = 1/sigma = 1.09 holds 8 counts against a peak of 9 (its
 * own mirror, relative error 1/3), so P's relative error is sqrt(1/8 + 1/9) = 0.49
 * against u^2/2 = 0.59: dropped (3 x 0.49 > 0.59); the bin at u = 2.18 (u^2/2 = 2.38,
 * relative error sqrt(1/2 + 1/9) = 0.78, 3 x 0.78 = 2.35) is kept. */
static void test_transform_drops_bins_near_the_peak(void **state)
{
    (void)state;
    grains_histogram h;
    small_histogram(&h);
    grains_vdist d;
    assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
    grains_transformed t;
    assert_int_equal(grains_transform(&d, GRAINS_SIDE_FOLDED, 1, &t), 0);
    assert_int_equal(t.n, 2);
    assert_float_equal(t.norm_rel_err, 1.0 / 3.0, 1e-12);
    assert_false(t.valid[0]);
    assert_true(t.valid[1]);
    assert_int_equal(t.nvalid, 1);
    grains_transform_free(&t);
    grains_vdist_free(&d);
    grains_histogram_free(&h);
}

/* A histogram holding the expected Gaussian counts A exp(-u^2/2) (rounded),
 * with moments set so that sigma_x = 1 exactly. */
static void gaussian_counts(grains_histogram *h, double A, double hi, int64_t nbins)
{
    assert_int_equal(grains_histogram_init(h, -hi, hi, nbins), 0);
    for (int64_t k = 0; k < nbins; ++k) {
        double u = grains_histogram_bin_centre(h, k);
        h->counts[k] = (uint64_t)llround(A * exp(-0.5 * u * u));
        h->n += h->counts[k];
    }
    h->sum2 = (double)h->n;
    h->sum4 = 3.0 * (double)h->n;
}

/* Checks that the peak estimate recovers the height at u = 0 between bins. */
static void test_peak_height_between_bins(void **state)
{
    (void)state;
    grains_histogram h;
    gaussian_counts(&h, 1e6, 6.0, 240); /* even: no bin centred on 0 */
    grains_vdist d;
    assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
    /* The fullest bins sit at u = +-0.025, below the peak by exp(-0.025^2/2). */
    assert_true((double)d.count_max < 1e6);
    assert_float_equal(d.peak / 1e6, 1.0, 2e-5);
    assert_true(d.peak_rel_err > 0.0 && d.peak_rel_err < 1e-3);
    grains_vdist_free(&d);
    grains_histogram_free(&h);
}

/* Checks the transform and both fits on noiseless Gaussian counts: y = -ln(u^2/2). */
static void test_noiseless_gaussian(void **state)
{
    (void)state;
    grains_histogram h;
    gaussian_counts(&h, 1e9, 6.0, 241);
    grains_vdist d;
    assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
    grains_transformed t;
    assert_int_equal(grains_transform(&d, GRAINS_SIDE_FOLDED, 10, &t), 0);
    assert_true(t.nvalid > 50);
    for (size_t i = 0; i < t.n; ++i) {
        if (!t.valid[i]) continue;
        double expect = -log(0.5 * t.u[i] * t.u[i]);
        /* rounding of the counts: each side is off by <= 0.5, so |dP/P| <= 1/count
         * for the two sides summed, and dy = (dP/P)/(-ln P) */
        double tol = (1.0 / (double)t.count[i] + 1e-6) / (-log(t.p[i]));
        assert_true(fabs(t.y[i] - expect) <= tol);
    }
    grains_stretched_fit one;
    grains_two_regime_fit two;
    assert_int_equal(grains_fit_transform(&t, 0.0, INFINITY, &one, &two, NULL), 0);
    assert_float_equal(one.alpha, 2.0, 1e-3);
    assert_float_equal(one.beta, 0.5, 1e-3);
    assert_true(one.chi2 / one.dof < 0.01); /* noiseless */
    grains_regime_comparison cmp;
    assert_int_equal(grains_compare_regimes(&one, &two, GRAINS_REGIME_P_THRESHOLD, &cmp), 0);
    assert_true(cmp.one_exponent_enough);
    grains_transform_free(&t);
    grains_vdist_free(&d);
    grains_histogram_free(&h);
}

/* Checks the two-regime fit on exact piecewise-linear points: both slopes and
 * the crossover come back (to the scan's grid resolution), and the comparison
 * prefers two regimes while a straight line is left with one. */
static void test_noiseless_two_regime(void **state)
{
    (void)state;
    enum { N = 60 };
    double x[N], y[N], e[N], ys[N];
    const double a1 = 1.7, a2 = 1.0, xc = 0.4, c0 = 0.3;
    for (int i = 0; i < N; ++i) {
        x[i] = -1.5 + 3.0 * i / (N - 1.0);
        y[i] = x[i] < xc ? c0 - a1 * x[i] : c0 - a1 * xc - a2 * (x[i] - xc);
        ys[i] = c0 - a1 * x[i] + (i % 2 ? 0.005 : -0.005); /* a line with scatter */
        e[i] = 0.01;
    }
    grains_stretched_fit one;
    grains_two_regime_fit two;
    assert_int_equal(grains_fit_stretched(x, y, e, N, &one), 0);
    assert_int_equal(grains_fit_two_regime(x, y, e, N, &two), 0);
    double grid = 3.0 / 800.0;
    assert_float_equal(two.x_c, xc, 2.0 * grid);
    assert_float_equal(two.alpha_1, a1, 5e-3);
    assert_float_equal(two.alpha_2, a2, 5e-3);
    assert_float_equal(two.v_c, exp(xc), 3.0 * grid);
    assert_true(one.alpha < a1 && one.alpha > a2);
    assert_float_equal(grains_two_regime_fit_eval(&two, 1.0), c0 - a1 * xc - a2 * (1.0 - xc), 1e-2);
    grains_regime_comparison cmp;
    assert_int_equal(grains_compare_regimes(&one, &two, GRAINS_REGIME_P_THRESHOLD, &cmp), 0);
    assert_false(cmp.one_exponent_enough);
    assert_true(cmp.delta_aic > 0.0 && cmp.p_value < 1e-6);

    assert_int_equal(grains_fit_stretched(x, ys, e, N, &one), 0);
    assert_int_equal(grains_fit_two_regime(x, ys, e, N, &two), 0);
    assert_float_equal(one.alpha, a1, 3.0 * one.alpha_err);
    assert_float_equal(one.ln_beta, -c0, 3.0 * one.ln_beta_err);
    assert_int_equal(grains_compare_regimes(&one, &two, GRAINS_REGIME_P_THRESHOLD, &cmp), 0);
    assert_true(cmp.one_exponent_enough);
}

/* The fit-range systematic. On noiseless Gaussian counts every neighbouring range gives
 * alpha = 2 again (systematic ~ 0); on exact two-regime points (slopes 1.7 then 1.0)
 * the single exponent depends on where the range ends, and the systematic is the
 * largest change over the four neighbouring ranges, refitted here by hand, while the
 * two-regime exponents stay put. */
static void test_fit_range_systematic(void **state)
{
    (void)state;
    grains_histogram h;
    gaussian_counts(&h, 1e9, 6.0, 241);
    grains_vdist d;
    assert_int_equal(grains_vdist_from_histogram(&h, &d), 0);
    grains_transformed t;
    assert_int_equal(grains_transform(&d, GRAINS_SIDE_FOLDED, 10, &t), 0);
    grains_stretched_fit one;
    grains_two_regime_fit two;
    assert_int_equal(grains_fit_transform(&t, 0.0, INFINITY, &one, &two, NULL), 0);
    grains_fit_range_sys sys;
    assert_int_equal(grains_fit_range_systematic(&t, exp(one.x_min), exp(one.x_max), 0.15, &one, &two, &sys), 0);
    assert_true(sys.variants >= 2); /* at least the two ends moved inwards */
    assert_true(sys.alpha < 2e-3);
    grains_transform_free(&t);
    grains_vdist_free(&d);
    grains_histogram_free(&h);

    /* exact two-regime points: y = c0 - 1.7 x below x_c = 0.4, slope 1.0 above */
    enum { N = 80 };
    double u[N], x[N], p[N];
    uint64_t count[N];
    int nsides[N], valid[N];
    for (int i = 0; i < N; ++i) {
        u[i] = 0.05 * (i + 1);
        x[i] = log(u[i]);
        double y = x[i] < 0.4 ? 0.3 - 1.7 * x[i] : 0.3 - 1.7 * 0.4 - 1.0 * (x[i] - 0.4);
        p[i] = exp(-exp(-y));
        count[i] = 100000000;
        nsides[i] = 2;
        valid[i] = 1;
    }
    grains_transformed tt = {.n = N, .bin_width_u = 0.05, .norm = 1, .u = u, .x = x, .count = count,
                             .nsides = nsides, .p = p, .valid = valid, .nvalid = N};
    assert_int_equal(grains_fit_transform(&tt, 0.0, INFINITY, &one, &two, NULL), 0);
    assert_int_equal(grains_fit_range_systematic(&tt, u[0], u[N - 1], 0.15, &one, &two, &sys), 0);
    assert_int_equal(sys.variants, 2); /* moving an end outwards adds no point */
    double expect = 0;
    double ranges[2][2] = {{u[0] * 1.15, u[N - 1]}, {u[0], u[N - 1] * 0.85}};
    for (int k = 0; k < 2; ++k) {
        double *xs, *ys, *es;
        size_t n = grains_transform_select(&tt, ranges[k][0], ranges[k][1], &xs, &ys, &es);
        grains_stretched_fit v;
        assert_int_equal(grains_fit_stretched(xs, ys, es, n, &v), 0);
        expect = fmax(expect, fabs(v.alpha - one.alpha));
        free(xs); free(ys); free(es);
    }
    assert_true(expect > 0.02); /* the range matters for a single exponent here */
    assert_float_equal(sys.alpha, expect, 1e-12);
    assert_true(sys.alpha_1 < 0.01 && sys.alpha_2 < 0.01);
}

/* The three-regime fit on exact piecewise-linear points with the paper's outer-ring
 * shape (alpha 1.7, then 1.0, then 1.5): the slopes and both crossovers come back to
 * the refined grid's resolution, and the comparison asks for the second crossover;
 * on two-regime points with scatter it does not. */
static void test_noiseless_three_regime(void **state)
{
    (void)state;
    enum { N = 90 };
    double x[N], y[N], e[N], y2[N];
    const double a1 = 1.7, a2 = 1.0, a3 = 1.5, x1 = -0.1, x2 = 0.7, c0 = 0.3;
    for (int i = 0; i < N; ++i) {
        x[i] = -1.5 + 3.0 * i / (N - 1.0);
        double v = c0 - a1 * x[i];
        if (x[i] > x1) v -= (a2 - a1) * (x[i] - x1);
        if (x[i] > x2) v -= (a3 - a2) * (x[i] - x2);
        y[i] = v;
        y2[i] = (x[i] < x1 ? c0 - a1 * x[i] : c0 - a1 * x1 - a2 * (x[i] - x1)) + (i % 2 ? 0.005 : -0.005);
        e[i] = 0.01;
    }
    grains_two_regime_fit two;
    grains_three_regime_fit three;
    grains_three_regime_comparison cmp;
    assert_int_equal(grains_fit_two_regime(x, y, e, N, &two), 0);
    assert_int_equal(grains_fit_three_regime(x, y, e, N, &three), 0);
    double fine = 3.0 / 63.0 / 12.0; /* the refined grid's step */
    assert_float_equal(three.x_c1, x1, 2.0 * fine);
    assert_float_equal(three.x_c2, x2, 2.0 * fine);
    assert_float_equal(three.alpha_1, a1, 1e-2);
    assert_float_equal(three.alpha_2, a2, 1e-2);
    assert_float_equal(three.alpha_3, a3, 1e-2);
    assert_float_equal(grains_three_regime_fit_eval(&three, 1.2), y[(int)((1.2 + 1.5) / 3.0 * (N - 1) + 0.5)], 2e-2);
    assert_true(three.chi2 < two.chi2);
    assert_int_equal(grains_compare_three_regimes(&two, &three, GRAINS_REGIME_P_THRESHOLD, &cmp), 0);
    assert_true(cmp.three_regimes);

    assert_int_equal(grains_fit_two_regime(x, y2, e, N, &two), 0);
    assert_int_equal(grains_fit_three_regime(x, y2, e, N, &three), 0);
    assert_int_equal(grains_compare_three_regimes(&two, &three, GRAINS_REGIME_P_THRESHOLD, &cmp), 0);
    assert_false(cmp.three_regimes);
}

/* Checks the weighted-line error against the closed form for equal errors:
 * Var(slope) = s^2 / sum (x - mean)^2. */
static void test_fit_error_closed_form(void **state)
{
    (void)state;
    double x[5] = {0, 1, 2, 3, 4}, y[5], e[5];
    for (int i = 0; i < 5; ++i) {
        y[i] = 1.0 - 1.5 * x[i] + (i % 2 ? 0.01 : -0.01);
        e[i] = 0.1;
    }
    grains_stretched_fit f;
    assert_int_equal(grains_fit_stretched(x, y, e, 5, &f), 0);
    assert_float_equal(f.alpha_err_stat, 0.1 / sqrt(10.0), 1e-12);
    assert_true(f.chi2 / f.dof < 1.0);
    assert_float_equal(f.alpha_err, f.alpha_err_stat, 1e-15); /* no inflation when chi2/dof < 1 */
}

/* N_6r histogram: bins of width 1 centred on the integers 0 ... nmax. */
static void n6r_histogram(grains_histogram *h, const double *p, int nmax, double total)
{
    assert_int_equal(grains_histogram_init(h, -0.5, nmax + 0.5, nmax + 1), 0);
    for (int k = 0; k <= nmax; ++k) {
        uint64_t c = (uint64_t)llround(total * p[k]);
        h->counts[k] = c;
        h->n += c;
        h->sum1 += (double)c * k;
        h->sum2 += (double)c * k * k;
        h->sum4 += (double)c * k * k * k * k;
    }
}

/* Checks mean, variance and skewness of a tiny hand histogram against the sample formulas. */
static void test_n6r_moments(void **state)
{
    (void)state;
    const double values[4] = {1, 1, 2, 3};
    const double p[5] = {0, 0.5, 0.25, 0.25, 0};
    grains_histogram h;
    n6r_histogram(&h, p, 4, 4.0);
    grains_n6r_stats s;
    assert_int_equal(grains_n6r_stats_from_histogram(&h, 3.0, &s), 0);
    double m = 0, m2 = 0, m3 = 0;
    for (int i = 0; i < 4; ++i) m += values[i] / 4.0;
    for (int i = 0; i < 4; ++i) {
        m2 += pow(values[i] - m, 2) / 4.0;
        m3 += pow(values[i] - m, 3) / 4.0;
    }
    assert_int_equal(s.n, 4);
    assert_float_equal(s.mean, m, 1e-12);
    assert_float_equal(s.variance, m2 * 4.0 / 3.0, 1e-12);
    assert_float_equal(s.skewness, m3 / pow(m2, 1.5), 1e-12);
    assert_float_equal(s.cluster_fraction, 0.25, 1e-12); /* one value >= 3 */
    grains_histogram_free(&h);
}

/* Checks that a uniform gas (Poisson N_6r, mean 3.6 as at phi = 0.1) and a
 * gas with a cluster (a dilute peak at 1 plus a broad dense peak) are told apart. */
static void test_n6r_bimodality(void **state)
{
    (void)state;
    enum { NMAX = 40 };
    double uni[NMAX + 1], bi[NMAX + 1];
    double lambda = 3.6;
    for (int k = 0; k <= NMAX; ++k) {
        uni[k] = exp(k * log(lambda) - lambda - lgamma(k + 1.0));
        double gas = exp(k * log(1.0) - 1.0 - lgamma(k + 1.0));
        double cluster = exp(-0.5 * pow((k - 24.0) / 4.0, 2)) / (4.0 * sqrt(2.0 * M_PI));
        bi[k] = 0.6 * gas + 0.4 * cluster;
    }
    grains_histogram hu, hb;
    n6r_histogram(&hu, uni, NMAX, 1e6);
    n6r_histogram(&hb, bi, NMAX, 1e6);
    grains_n6r_stats su, sb;
    assert_int_equal(grains_n6r_stats_from_histogram(&hu, GRAINS_N6R_CLUSTER_THRESHOLD, &su), 0);
    assert_int_equal(grains_n6r_stats_from_histogram(&hb, GRAINS_N6R_CLUSTER_THRESHOLD, &sb), 0);
    assert_float_equal(su.mean, lambda, 1e-3);
    assert_float_equal(su.dispersion_index, 1.0, 1e-2); /* Poisson */
    assert_true(su.bimodality_coefficient < GRAINS_BIMODALITY_UNIFORM);
    assert_true(su.cluster_fraction < 1e-3);
    assert_false(su.bimodal);
    assert_true(sb.bimodality_coefficient > GRAINS_BIMODALITY_UNIFORM);
    assert_float_equal(sb.cluster_fraction, 0.4 * 0.977, 0.02); /* P(cluster >= 16) = Phi(2) */
    assert_true(sb.dispersion_index > 10.0);
    assert_true(sb.bimodal);
    grains_histogram_free(&hu);
    grains_histogram_free(&hb);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_small_histogram_distribution),
        cmocka_unit_test(test_small_histogram_transform),
        cmocka_unit_test(test_transform_drops_bins_near_the_peak),
        cmocka_unit_test(test_peak_height_between_bins),
        cmocka_unit_test(test_noiseless_gaussian),
        cmocka_unit_test(test_noiseless_two_regime),
        cmocka_unit_test(test_noiseless_three_regime),
        cmocka_unit_test(test_fit_range_systematic),
        cmocka_unit_test(test_fit_error_closed_form),
        cmocka_unit_test(test_n6r_moments),
        cmocka_unit_test(test_n6r_bimodality),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
