/* The kurtosis of a stretched exponential and its inverse (include/grains/analysis.h). */
#include "grains/analysis.h"

#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_sf_gamma.h>

/* <x^(2k)> of exp(-|x|^a) is Gamma((2k+1)/a)/Gamma(1/a) (times a common
 * scale), so the kurtosis is Gamma(5/a) Gamma(1/a) / Gamma(3/a)^2; in logs
 * (lngamma) so that small alpha does not overflow. */
static double log_kurtosis(double alpha)
{
    return gsl_sf_lngamma(5.0 / alpha) + gsl_sf_lngamma(1.0 / alpha) - 2.0 * gsl_sf_lngamma(3.0 / alpha);
}

double grains_stretched_kurtosis(double alpha)
{
    if (!(alpha > 0.0) || !isfinite(alpha)) return NAN;
    return exp(log_kurtosis(alpha));
}

typedef struct target { double log_k; } target;

static double residual(double alpha, void *ctx)
{
    return log_kurtosis(alpha) - ((const target *)ctx)->log_k;
}

#define ALPHA_LO 0.02
#define ALPHA_HI 1e3

double grains_stretched_alpha_of_kurtosis(double kurtosis)
{
    if (!(kurtosis > 1.8) || !isfinite(kurtosis)) return NAN;
    target t = {log(kurtosis)};
    /* the kurtosis decreases monotonically in alpha: bracket [ALPHA_LO, ALPHA_HI] */
    if (!(residual(ALPHA_LO, &t) > 0.0) || !(residual(ALPHA_HI, &t) < 0.0)) return NAN;
    gsl_function f = {residual, &t};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s) return NAN;
    gsl_root_fsolver_set(s, &f, ALPHA_LO, ALPHA_HI);
    double alpha = NAN;
    for (int iter = 0; iter < 200; ++iter) {
        if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
        double lo = gsl_root_fsolver_x_lower(s), hi = gsl_root_fsolver_x_upper(s);
        alpha = gsl_root_fsolver_root(s);
        if (gsl_root_test_interval(lo, hi, 0.0, 1e-14) == GSL_SUCCESS) break;
    }
    gsl_root_fsolver_free(s);
    return alpha;
}
