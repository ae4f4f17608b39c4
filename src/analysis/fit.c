/* Stretched-exponential fits in the transformed variables, one regime and two. */
#include "grains/analysis.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_vector.h>

int grains_fit_stretched(const double *x, const double *y, const double *y_err, size_t n,
                         grains_stretched_fit *fit)
{
    memset(fit, 0, sizeof *fit);
    fit->alpha = fit->alpha_err = fit->beta = fit->beta_err = NAN;
    fit->npoints = n;
    if (n < 3) return -1;
    double *w = malloc(n * sizeof *w);
    if (!w) return -1;
    fit->x_min = x[0];
    fit->x_max = x[0];
    for (size_t i = 0; i < n; ++i) {
        w[i] = 1.0 / (y_err[i] * y_err[i]);
        fit->x_min = fmin(fit->x_min, x[i]);
        fit->x_max = fmax(fit->x_max, x[i]);
    }
    double c0, c1, cov00, cov01, cov11, chi2;
    int rc = gsl_fit_wlinear(x, 1, w, 1, y, 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chi2);
    free(w);
    if (rc != 0) return -1;
    fit->dof = (double)n - 2.0;
    fit->chi2 = chi2;
    /* Scale the errors up when the line does not describe the points (PDG). */
    double scale = fmax(1.0, sqrt(chi2 / fit->dof));
    fit->alpha = -c1;
    fit->alpha_err_stat = sqrt(cov11);
    fit->alpha_err = fit->alpha_err_stat * scale;
    fit->ln_beta = -c0;
    fit->ln_beta_err = sqrt(cov00) * scale;
    fit->beta = exp(fit->ln_beta);
    fit->beta_err = fit->beta * fit->ln_beta_err;
    fit->ok = 1;
    return 0;
}

double grains_stretched_fit_eval(const grains_stretched_fit *fit, double x)
{
    return -fit->ln_beta - fit->alpha * x;
}

/* Weighted least squares of y = c0 + c1 x + c2 (x - x_c)_+ at fixed x_c.
 * alpha_1 = -c1, alpha_2 = -(c1 + c2). Returns chi2 (or INFINITY). */
/* Suffix sums from one point to the last, in x' = x - x_mean and y' = y - y_mean. */
typedef struct piecewise_sums {
    double w, wx, wxx, wy, wxy;
} piecewise_sums;

typedef struct piecewise_work {
    gsl_matrix *X, *cov;
    gsl_vector *y, *w, *c;
    gsl_multifit_linear_workspace *ws;
    /* the scan's normal equations: origins, suffix sums (n + 1, the last zero), sum w y'^2 */
    double x_mean, y_mean, wyy;
    piecewise_sums *suffix;
} piecewise_work;

/* The weighted linear least-squares problem of a piecewise-linear fit with p
 * coefficients to n points (weights 1/err^2). */
static void piecewise_work_alloc(piecewise_work *k, const double *x, const double *y, const double *y_err, size_t n,
                                 size_t p)
{
    k->x_mean = k->y_mean = k->wyy = 0.0;
    for (size_t i = 0; i < n; ++i) {
        k->x_mean += x[i] / (double)n;
        k->y_mean += y[i] / (double)n;
    }
    k->suffix = calloc(n + 1, sizeof *k->suffix);
    if (k->suffix)
        for (size_t i = n; i-- > 0;) {
            const double w = 1.0 / (y_err[i] * y_err[i]), xp = x[i] - k->x_mean, yp = y[i] - k->y_mean;
            k->suffix[i] = (piecewise_sums){k->suffix[i + 1].w + w, k->suffix[i + 1].wx + w * xp,
                                            k->suffix[i + 1].wxx + w * xp * xp, k->suffix[i + 1].wy + w * yp,
                                            k->suffix[i + 1].wxy + w * xp * yp};
            k->wyy += w * yp * yp;
        }
    k->X = gsl_matrix_alloc(n, p);
    k->cov = gsl_matrix_alloc(p, p);
    k->y = gsl_vector_alloc(n);
    k->w = gsl_vector_alloc(n);
    k->c = gsl_vector_alloc(p);
    k->ws = gsl_multifit_linear_alloc(n, p);
    for (size_t i = 0; i < n; ++i) {
        gsl_vector_set(k->y, i, y[i]);
        gsl_vector_set(k->w, i, 1.0 / (y_err[i] * y_err[i]));
    }
}

static void piecewise_work_free(piecewise_work *k)
{
    free(k->suffix);
    gsl_multifit_linear_free(k->ws);
    gsl_vector_free(k->c);
    gsl_vector_free(k->w);
    gsl_vector_free(k->y);
    gsl_matrix_free(k->cov);
    gsl_matrix_free(k->X);
}

/* The reference solve: GSL's SVD least squares of the design matrix (basis 1, x and
 * (x - knot)_+ per knot), chi2 returned, coefficients and covariance in k. */
static double piecewise_svd_at(piecewise_work *k, const double *x, size_t n, const double *knots, size_t nknots)
{
    for (size_t i = 0; i < n; ++i) {
        gsl_matrix_set(k->X, i, 0, 1.0);
        gsl_matrix_set(k->X, i, 1, x[i]);
        for (size_t j = 0; j < nknots; ++j)
            gsl_matrix_set(k->X, i, 2 + j, x[i] > knots[j] ? x[i] - knots[j] : 0.0);
    }
    double chi2;
    if (gsl_multifit_wlinear(k->X, k->w, k->y, k->c, k->cov, &chi2, k->ws) != 0) return INFINITY;
    return chi2;
}

/* The scan's solve: the same least squares by its normal equations A c = r, over the
 * basis (1, x', (x' - k'_j)_+) with x' = x - x_mean, y' = y - y_mean (k' the knot less
 * x_mean; the origins keep A and the chi2 sum well conditioned). x is sorted, so every
 * entry is a few suffix sums S_f(J) = sum_{i >= J} w f_i with J the first point above a
 * knot, e.g.
 *   sum w (x' - k')_+^2 = S_xx(J) - 2 k' S_x(J) + k'^2 S_1(J),
 *   sum w (x' - k1')_+ (x' - k2')_+ = S_xx(J2) - (k1' + k2') S_x(J2) + k1' k2' S_1(J2),
 * and chi2 = sum w y'^2 - c.r at the solution: O(1) per grid point (after a binary
 * search), against GSL's SVD of the n x p design matrix (~80% of a run's analysis
 * before). The slopes and chi2 are those of the SVD to round-off
 * (tests/unit/test_fit_scan.c); only the chosen grid point is refitted by the SVD, so
 * every reported number and error comes from it. The 4 x 4 Cholesky is written here
 * rather than taken from GSL because GSL's calls its error handler (abort by default) on
 * a matrix that is not positive definite, where the scan must only skip the point.
 * Returns chi2 (INFINITY if A is singular); slopes[j] = coefficient 1 + j (the x slope,
 * then one per knot). */
static size_t first_above(const double *x, size_t n, double v)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (x[mid] <= v) lo = mid + 1; else hi = mid;
    }
    return lo;
}

static double piecewise_normal_at(const piecewise_work *k, const double *x, size_t n, const double *knots,
                                  size_t nknots, double *slopes)
{
    enum { PMAX = 4 };
    const size_t p = 2 + nknots;
    const piecewise_sums *S = k->suffix;
    double A[PMAX][PMAX], r[PMAX];
    A[0][0] = S[0].w;
    A[1][0] = S[0].wx;
    A[1][1] = S[0].wxx;
    r[0] = S[0].wy;
    r[1] = S[0].wxy;
    for (size_t j = 0; j < nknots; ++j) {
        const double kj = knots[j] - k->x_mean;
        const piecewise_sums *s = &S[first_above(x, n, knots[j])];
        const size_t a = 2 + j;
        A[a][0] = s->wx - kj * s->w;
        A[a][1] = s->wxx - kj * s->wx;
        for (size_t i = 0; i < j; ++i) { /* knots ascending: the later knot's suffix is inside */
            const double ki = knots[i] - k->x_mean;
            A[a][2 + i] = s->wxx - (ki + kj) * s->wx + ki * kj * s->w;
        }
        A[a][a] = s->wxx - 2.0 * kj * s->wx + kj * kj * s->w;
        r[a] = s->wxy - kj * s->wy;
    }
    /* A = L L^T in place (lower triangle) */
    for (size_t a = 0; a < p; ++a) {
        for (size_t c = 0; c <= a; ++c) {
            double sum = A[a][c];
            for (size_t q = 0; q < c; ++q) sum -= A[a][q] * A[c][q];
            if (a == c) {
                if (!(sum > 0.0)) return INFINITY;
                A[a][a] = sqrt(sum);
            } else {
                A[a][c] = sum / A[c][c];
            }
        }
    }
    double coef[PMAX];
    for (size_t a = 0; a < p; ++a) { /* L z = r */
        double sum = r[a];
        for (size_t q = 0; q < a; ++q) sum -= A[a][q] * coef[q];
        coef[a] = sum / A[a][a];
    }
    for (size_t a = p; a-- > 0;) { /* L^T c = z */
        double sum = coef[a];
        for (size_t q = a + 1; q < p; ++q) sum -= A[q][a] * coef[q];
        coef[a] = sum / A[a][a];
    }
    double chi2 = k->wyy;
    for (size_t a = 0; a < p; ++a) chi2 -= coef[a] * r[a];
    for (size_t a = 1; a < p; ++a) slopes[a - 1] = coef[a];
    if (!isfinite(chi2)) return INFINITY;
    return fmax(chi2, 0.0);
}

/* One grid point of a scan: chi2 and the slope coefficients (c1, c2[, c3]). */
static double piecewise_scan_at(piecewise_work *k, const double *x, size_t n,
                                const double *knots, size_t nknots, int reference, double *slopes)
{
    if (!reference && k->suffix)
        return piecewise_normal_at(k, x, n, knots, nknots, slopes);
    double chi2 = piecewise_svd_at(k, x, n, knots, nknots);
    for (size_t j = 0; j < 1 + nknots; ++j) slopes[j] = gsl_vector_get(k->c, 1 + j);
    return chi2;
}

static double two_regime_at(piecewise_work *k, const double *x, size_t n, double x_c)
{
    return piecewise_svd_at(k, x, n, &x_c, 1);
}

static int fit_two_regime(const double *x, const double *y, const double *y_err, size_t n,
                          grains_two_regime_fit *fit, int reference)
{
    memset(fit, 0, sizeof *fit);
    fit->alpha_1 = fit->alpha_2 = fit->x_c = fit->v_c = NAN;
    fit->alpha_1_err = fit->alpha_2_err = fit->x_c_err = fit->v_c_err = NAN;
    fit->npoints = n;
    const size_t m = GRAINS_TWO_REGIME_MIN_POINTS;
    if (n < 2 * m + 1) return -1;
    /* x must be sorted for the scan range; the transform delivers it so. */
    for (size_t i = 1; i < n; ++i)
        if (!(x[i] > x[i - 1])) return -1;

    piecewise_work k;
    piecewise_work_alloc(&k, x, y, y_err, n, 3);

    /* Scan x_c from the m-th point to the (n-m)-th so both regimes keep at
     * least m points; chi2(x_c) is smooth between points, so a grid much
     * finer than the spacing of the points finds the minimum. */
    const size_t ngrid = 800;
    double lo = fmax(fmax(x[m - 1], log(GRAINS_CROSSOVER_MIN_U)), x[0] + GRAINS_REGIME_MIN_SPAN);
    double hi = fmin(x[n - m], x[n - 1] - GRAINS_REGIME_MIN_SPAN);
    if (!(lo < hi)) {
        piecewise_work_free(&k);
        return -1;
    }
    double *chi2 = malloc(ngrid * sizeof *chi2);
    double *a1 = malloc(ngrid * sizeof *a1);
    double *a2 = malloc(ngrid * sizeof *a2);
    int rc = -1;
    if (!chi2 || !a1 || !a2) goto done;
    size_t best = 0;
    for (size_t g = 0; g < ngrid; ++g) {
        double xc = lo + (hi - lo) * (double)g / (double)(ngrid - 1);
        double slopes[2] = {NAN, NAN}; /* left unset where the normal equations fail (chi2 = inf) */
        chi2[g] = piecewise_scan_at(&k, x, n, &xc, 1, reference, slopes);
        a1[g] = -slopes[0];
        a2[g] = -(slopes[0] + slopes[1]);
        if (chi2[g] < chi2[best]) best = g;
    }
    if (!isfinite(chi2[best])) goto done;

    double xc = lo + (hi - lo) * (double)best / (double)(ngrid - 1);
    fit->chi2 = two_regime_at(&k, x, n, xc);
    fit->dof = (double)n - 4.0;
    double scale2 = fmax(1.0, fit->chi2 / fit->dof);
    fit->x_c = xc;
    fit->c0 = gsl_vector_get(k.c, 0);
    fit->alpha_1 = -gsl_vector_get(k.c, 1);
    fit->alpha_2 = -(gsl_vector_get(k.c, 1) + gsl_vector_get(k.c, 2));
    double v11 = gsl_matrix_get(k.cov, 1, 1), v22 = gsl_matrix_get(k.cov, 2, 2);
    double v12 = gsl_matrix_get(k.cov, 1, 2);
    /* Errors at fixed x_c ... */
    double e1 = sqrt(v11 * scale2);
    double e2 = sqrt((v11 + v22 + 2.0 * v12) * scale2);

    /* ... plus the spread over the x_c interval where chi2 <= min + scale2
     * (the profile-likelihood interval of x_c). */
    double a1_lo = fit->alpha_1, a1_hi = fit->alpha_1, a2_lo = fit->alpha_2, a2_hi = fit->alpha_2;
    double xc_lo = xc, xc_hi = xc;
    for (size_t g = 0; g < ngrid; ++g) {
        if (chi2[g] > fit->chi2 + scale2) continue;
        double xg = lo + (hi - lo) * (double)g / (double)(ngrid - 1);
        xc_lo = fmin(xc_lo, xg);
        xc_hi = fmax(xc_hi, xg);
        a1_lo = fmin(a1_lo, a1[g]);
        a1_hi = fmax(a1_hi, a1[g]);
        a2_lo = fmin(a2_lo, a2[g]);
        a2_hi = fmax(a2_hi, a2[g]);
    }
    double step = (hi - lo) / (double)(ngrid - 1);
    fit->x_c_err = fmax(0.5 * (xc_hi - xc_lo), step);
    fit->alpha_1_err = hypot(e1, 0.5 * (a1_hi - a1_lo));
    fit->alpha_2_err = hypot(e2, 0.5 * (a2_hi - a2_lo));
    fit->v_c = exp(fit->x_c);
    fit->v_c_err = fit->v_c * fit->x_c_err;
    fit->ok = 1;
    rc = 0;
done:
    free(chi2);
    free(a1);
    free(a2);
    piecewise_work_free(&k);
    return rc;
}

int grains_fit_two_regime(const double *x, const double *y, const double *y_err, size_t n,
                          grains_two_regime_fit *fit)
{
    return fit_two_regime(x, y, y_err, n, fit, 0);
}

int grains_fit_two_regime_reference(const double *x, const double *y, const double *y_err, size_t n,
                                    grains_two_regime_fit *fit)
{
    return fit_two_regime(x, y, y_err, n, fit, 1);
}

double grains_two_regime_fit_eval(const grains_two_regime_fit *fit, double x)
{
    if (x < fit->x_c) return fit->c0 - fit->alpha_1 * x;
    return fit->c0 - fit->alpha_1 * fit->x_c - fit->alpha_2 * (x - fit->x_c);
}

int grains_fit_transform(const grains_transformed *t, double fit_min, double fit_max,
                         grains_stretched_fit *one, grains_two_regime_fit *two, grains_three_regime_fit *three)
{
    double *x, *y, *e;
    size_t n = grains_transform_select(t, fit_min, fit_max, &x, &y, &e);
    grains_fit_stretched(x, y, e, n, one);
    grains_fit_two_regime(x, y, e, n, two);
    if (three) grains_fit_three_regime(x, y, e, n, three);
    free(x); free(y); free(e);
    /* the normalisation refits: of the one- and two-regime fits if the one-regime fit
     * succeeded, of the three-regime fit if it did */
    int refit = one->ok, refit_three = three && three->ok;
    if (!(t->norm_rel_err > 0.0) || !(refit || refit_three)) return one->ok ? 0 : -1;

    grains_stretched_fit one_s[2];
    grains_two_regime_fit two_s[2];
    grains_three_regime_fit three_s[2];
    for (int s = 0; s < 2; ++s) {
        double shift = (s ? 1.0 : -1.0) * t->norm_rel_err;
        n = grains_transform_select_shifted(t, fit_min, fit_max, shift, &x, &y, &e);
        if (refit) {
            grains_fit_stretched(x, y, e, n, &one_s[s]);
            grains_fit_two_regime(x, y, e, n, &two_s[s]);
        }
        if (refit_three) grains_fit_three_regime(x, y, e, n, &three_s[s]);
        free(x); free(y); free(e);
    }
    if (refit_three && three_s[0].ok && three_s[1].ok) {
        three->alpha_1_err = hypot(three->alpha_1_err, 0.5 * fabs(three_s[1].alpha_1 - three_s[0].alpha_1));
        three->alpha_2_err = hypot(three->alpha_2_err, 0.5 * fabs(three_s[1].alpha_2 - three_s[0].alpha_2));
        three->alpha_3_err = hypot(three->alpha_3_err, 0.5 * fabs(three_s[1].alpha_3 - three_s[0].alpha_3));
    }
    if (!refit) return -1;
    if (one_s[0].ok && one_s[1].ok) {
        one->alpha_err_norm = 0.5 * fabs(one_s[1].alpha - one_s[0].alpha);
        one->alpha_err = hypot(one->alpha_err, one->alpha_err_norm);
        one->ln_beta_err = hypot(one->ln_beta_err, 0.5 * fabs(one_s[1].ln_beta - one_s[0].ln_beta));
        one->beta_err = one->beta * one->ln_beta_err;
    }
    if (two->ok && two_s[0].ok && two_s[1].ok) {
        two->alpha_1_err = hypot(two->alpha_1_err, 0.5 * fabs(two_s[1].alpha_1 - two_s[0].alpha_1));
        two->alpha_2_err = hypot(two->alpha_2_err, 0.5 * fabs(two_s[1].alpha_2 - two_s[0].alpha_2));
        two->x_c_err = hypot(two->x_c_err, 0.5 * fabs(two_s[1].x_c - two_s[0].x_c));
        two->v_c_err = two->v_c * two->x_c_err;
    }
    return 0;
}

int grains_fit_range_systematic(const grains_transformed *t, double u_lo, double u_hi, double shift,
                                const grains_stretched_fit *one, const grains_two_regime_fit *two,
                                grains_fit_range_sys *sys)
{
    sys->variants = 0;
    sys->alpha = one->ok ? 0.0 : NAN;
    sys->alpha_1 = sys->alpha_2 = sys->v_c = two->ok ? 0.0 : NAN;
    if (!one->ok && !two->ok) return -1;
    double *x, *y, *e;
    size_t nominal = grains_transform_select(t, u_lo, u_hi, &x, &y, &e);
    free(x); free(y); free(e);
    for (int k = 0; k < 4; ++k) {
        double factor = k % 2 ? 1.0 + shift : 1.0 - shift;
        double lo = k < 2 ? u_lo * factor : u_lo, hi = k < 2 ? u_hi : u_hi * factor;
        size_t n = grains_transform_select(t, lo, hi, &x, &y, &e);
        /* a neighbouring range that selects the same points changes nothing; the
         * selection only grows (lo down, hi up) or shrinks (lo up, hi down) */
        if (n != nominal) {
            ++sys->variants;
            grains_stretched_fit one_v;
            grains_two_regime_fit two_v;
            grains_fit_stretched(x, y, e, n, &one_v);
            grains_fit_two_regime(x, y, e, n, &two_v);
            if (one->ok && one_v.ok) sys->alpha = fmax(sys->alpha, fabs(one_v.alpha - one->alpha));
            if (two->ok && two_v.ok) {
                sys->alpha_1 = fmax(sys->alpha_1, fabs(two_v.alpha_1 - two->alpha_1));
                sys->alpha_2 = fmax(sys->alpha_2, fabs(two_v.alpha_2 - two->alpha_2));
                sys->v_c = fmax(sys->v_c, fabs(two_v.v_c - two->v_c));
            }
        }
        free(x); free(y); free(e);
    }
    return 0;
}

int grains_compare_regimes(const grains_stretched_fit *one, const grains_two_regime_fit *two,
                           double p_threshold, grains_regime_comparison *cmp)
{
    memset(cmp, 0, sizeof *cmp);
    cmp->f_stat = cmp->p_value = cmp->aic_one = cmp->aic_two = cmp->delta_aic = NAN;
    cmp->difference_sigma = NAN;
    cmp->one_exponent_enough = 1;
    if (!one->ok) return -1;
    cmp->aic_one = one->chi2 + 2.0 * 2.0;
    if (!two->ok || two->dof < 1.0) {
        /* Too few points to resolve a crossover: one exponent is all the data support. */
        return 0;
    }
    cmp->aic_two = two->chi2 + 2.0 * 4.0;
    cmp->delta_aic = cmp->aic_one - cmp->aic_two;
    double gain = fmax(one->chi2 - two->chi2, 0.0);
    if (two->chi2 > 0.0) {
        cmp->f_stat = (gain / 2.0) / (two->chi2 / two->dof);
        cmp->p_value = gsl_cdf_fdist_Q(cmp->f_stat, 2.0, two->dof);
    } else { /* a perfect two-regime fit */
        cmp->f_stat = INFINITY;
        cmp->p_value = gain > 0.0 ? 0.0 : 1.0;
    }
    cmp->difference_sigma = fabs(two->alpha_1 - two->alpha_2) / hypot(two->alpha_1_err, two->alpha_2_err);
    cmp->one_exponent_enough = !(cmp->p_value < p_threshold && cmp->delta_aic > 0.0 &&
                                 cmp->difference_sigma > GRAINS_REGIME_MIN_SIGMA);
    cmp->ok = 1;
    return 0;
}

/* ---- three regimes ---------------------------------------------------------- */

static double three_regime_at(piecewise_work *k, const double *x, size_t n, double x1, double x2)
{
    const double knots[2] = {x1, x2};
    return piecewise_svd_at(k, x, n, knots, 2);
}

/* the breakpoints leave every regime at least m points */
static int three_regime_allowed(const double *x, size_t n, size_t m, double x1, double x2)
{
    if (!(x1 < x2)) return 0;
    size_t n1 = first_above(x, n, x1), n2 = first_above(x, n, x2);
    return n1 >= m && n2 - n1 >= m && n - n2 >= m;
}

typedef struct three_regime_point {
    double x1, x2, chi2, a1, a2, a3;
} three_regime_point;

/* One grid point (x1, x2) of the three-regime scan into *pt: 0 if the breakpoints leave a
 * regime fewer than m points or the solve fails. */
static int three_regime_point_at(piecewise_work *k, const double *x, size_t n, size_t m, double x1, double x2,
                                 int reference, three_regime_point *pt)
{
    if (!three_regime_allowed(x, n, m, x1, x2)) return 0;
    const double knots[2] = {x1, x2};
    double sl[3];
    double c2 = piecewise_scan_at(k, x, n, knots, 2, reference, sl);
    if (!isfinite(c2)) return 0;
    *pt = (three_regime_point){x1, x2, c2, -sl[0], -(sl[0] + sl[1]), -(sl[0] + sl[1] + sl[2])};
    return 1;
}

static int fit_three_regime(const double *x, const double *y, const double *y_err, size_t n,
                            grains_three_regime_fit *fit, int reference)
{
    memset(fit, 0, sizeof *fit);
    fit->alpha_1 = fit->alpha_2 = fit->alpha_3 = fit->x_c1 = fit->x_c2 = fit->v_c1 = fit->v_c2 = NAN;
    fit->alpha_1_err = fit->alpha_2_err = fit->alpha_3_err = NAN;
    fit->npoints = n;
    const size_t m = GRAINS_TWO_REGIME_MIN_POINTS;
    if (n < 3 * m + 3) return -1;
    for (size_t i = 1; i < n; ++i)
        if (!(x[i] > x[i - 1])) return -1;

    piecewise_work k;
    piecewise_work_alloc(&k, x, y, y_err, n, 4);
    /* a coarse grid of pairs, then a finer one about the best: chi2 is smooth between
     * points, and a full fine grid in two dimensions would cost G^2 fits */
    enum { COARSE = 64, FINE = 25 };
    const double lo = fmax(fmax(x[m - 1], log(GRAINS_CROSSOVER_MIN_U)), x[0] + GRAINS_REGIME_MIN_SPAN);
    const double hi = fmin(x[n - m], x[n - 1] - GRAINS_REGIME_MIN_SPAN), step = (hi - lo) / (COARSE - 1);
    if (!(lo < hi)) {
        piecewise_work_free(&k);
        return -1;
    }
    size_t cap = COARSE * COARSE / 2 + FINE * FINE + 1, np = 0;
    three_regime_point *pts = malloc(cap * sizeof *pts);
    int rc = -1;
    if (!pts) goto done;
    size_t best = SIZE_MAX;
    for (int g1 = 0; g1 < COARSE; ++g1)
        for (int g2 = g1 + 1; g2 < COARSE; ++g2) {
            double x1 = lo + step * g1, x2 = lo + step * g2;
            if (!three_regime_point_at(&k, x, n, m, x1, x2, reference, &pts[np])) continue;
            if (best == SIZE_MAX || pts[np].chi2 < pts[best].chi2) best = np;
            ++np;
        }
    if (best == SIZE_MAX) goto done;
    double bx1 = pts[best].x1, bx2 = pts[best].x2;
    for (int f1 = 0; f1 < FINE; ++f1)
        for (int f2 = 0; f2 < FINE; ++f2) {
            double x1 = bx1 + step * (f1 - (FINE - 1) / 2) / ((FINE - 1) / 2);
            double x2 = bx2 + step * (f2 - (FINE - 1) / 2) / ((FINE - 1) / 2);
            if (x1 < lo || x2 > hi || !three_regime_point_at(&k, x, n, m, x1, x2, reference, &pts[np])) continue;
            if (pts[np].chi2 < pts[best].chi2) best = np;
            ++np;
        }
    fit->x_c1 = pts[best].x1;
    fit->x_c2 = pts[best].x2;
    fit->chi2 = three_regime_at(&k, x, n, fit->x_c1, fit->x_c2);
    fit->dof = (double)n - 6.0;
    double scale2 = fmax(1.0, fit->chi2 / fit->dof);
    fit->c0 = gsl_vector_get(k.c, 0);
    double c1 = gsl_vector_get(k.c, 1), c2 = gsl_vector_get(k.c, 2), c3 = gsl_vector_get(k.c, 3);
    fit->alpha_1 = -c1;
    fit->alpha_2 = -(c1 + c2);
    fit->alpha_3 = -(c1 + c2 + c3);
    /* variances of sums of coefficients 1..r: the sum of that block of the covariance */
    double var[3] = {0.0, 0.0, 0.0};
    for (int r = 0; r < 3; ++r)
        for (int a = 1; a <= r + 1; ++a)
            for (int b = 1; b <= r + 1; ++b) var[r] += gsl_matrix_get(k.cov, (size_t)a, (size_t)b);
    double lo1 = fit->alpha_1, hi1 = lo1, lo2 = fit->alpha_2, hi2 = lo2, lo3 = fit->alpha_3, hi3 = lo3;
    for (size_t q = 0; q < np; ++q) {
        if (pts[q].chi2 > fit->chi2 + scale2) continue;
        lo1 = fmin(lo1, pts[q].a1); hi1 = fmax(hi1, pts[q].a1);
        lo2 = fmin(lo2, pts[q].a2); hi2 = fmax(hi2, pts[q].a2);
        lo3 = fmin(lo3, pts[q].a3); hi3 = fmax(hi3, pts[q].a3);
    }
    fit->alpha_1_err = hypot(sqrt(var[0] * scale2), 0.5 * (hi1 - lo1));
    fit->alpha_2_err = hypot(sqrt(var[1] * scale2), 0.5 * (hi2 - lo2));
    fit->alpha_3_err = hypot(sqrt(var[2] * scale2), 0.5 * (hi3 - lo3));
    fit->v_c1 = exp(fit->x_c1);
    fit->v_c2 = exp(fit->x_c2);
    fit->ok = 1;
    rc = 0;
done:
    free(pts);
    piecewise_work_free(&k);
    return rc;
}

int grains_fit_three_regime(const double *x, const double *y, const double *y_err, size_t n,
                            grains_three_regime_fit *fit)
{
    return fit_three_regime(x, y, y_err, n, fit, 0);
}

int grains_fit_three_regime_reference(const double *x, const double *y, const double *y_err, size_t n,
                                      grains_three_regime_fit *fit)
{
    return fit_three_regime(x, y, y_err, n, fit, 1);
}

double grains_three_regime_fit_eval(const grains_three_regime_fit *fit, double x)
{
    double y = fit->c0 - fit->alpha_1 * x;
    if (x > fit->x_c1) y -= (fit->alpha_2 - fit->alpha_1) * (x - fit->x_c1);
    if (x > fit->x_c2) y -= (fit->alpha_3 - fit->alpha_2) * (x - fit->x_c2);
    return y;
}

int grains_compare_three_regimes(const grains_two_regime_fit *two, const grains_three_regime_fit *three,
                                 double p_threshold, grains_three_regime_comparison *cmp)
{
    memset(cmp, 0, sizeof *cmp);
    cmp->f_stat = cmp->p_value = cmp->delta_aic = cmp->difference_sigma = NAN;
    if (!two->ok || !three->ok || three->dof < 1.0) return -1;
    /* AIC = chi2 + 2k: 4 parameters with one crossover, 6 with two */
    cmp->delta_aic = (two->chi2 + 8.0) - (three->chi2 + 12.0);
    double gain = fmax(two->chi2 - three->chi2, 0.0);
    if (three->chi2 > 0.0) {
        cmp->f_stat = (gain / 2.0) / (three->chi2 / three->dof);
        cmp->p_value = gsl_cdf_fdist_Q(cmp->f_stat, 2.0, three->dof);
    } else {
        cmp->f_stat = INFINITY;
        cmp->p_value = gain > 0.0 ? 0.0 : 1.0;
    }
    cmp->difference_sigma = fabs(three->alpha_2 - three->alpha_3) / hypot(three->alpha_2_err, three->alpha_3_err);
    cmp->three_regimes = cmp->p_value < p_threshold && cmp->delta_aic > 0.0 &&
                         cmp->difference_sigma > GRAINS_REGIME_MIN_SIGMA;
    cmp->ok = 1;
    return 0;
}
