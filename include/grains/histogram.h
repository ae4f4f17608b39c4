/* Integer-count histograms of a scalar (velocity components, N_6r, ...).
 * Counts are integers so that the error of every bin is exact Poisson
 * (sqrt(count)); moments of all entered values (in range or not) are kept
 * beside them so sigma_x and the kurtosis do not depend on the binning. */
#ifndef GRAINS_HISTOGRAM_H
#define GRAINS_HISTOGRAM_H

#include <stddef.h>
#include <stdint.h>

typedef struct grains_histogram {
    double lo, hi;        /* range [lo, hi), nbins equal bins */
    int64_t nbins;
    uint64_t *counts;
    uint64_t underflow, overflow;
    uint64_t n;           /* all values entered */
    double sum1, sum2, sum4; /* sums of x, x^2 and x^4 over all values entered */
} grains_histogram;

/* Allocates counts. Returns 0 or -1 (out of memory / bad range). */
int grains_histogram_init(grains_histogram *h, double lo, double hi, int64_t nbins);
void grains_histogram_free(grains_histogram *h);
void grains_histogram_clear(grains_histogram *h);

/* Bins per unit of x, nbins / (hi - lo): the factor of every add. Loops over many values
 * compute it once and call grains_histogram_add_scaled (the same bits as
 * grains_histogram_add: the same product, without the division per value). */
static inline double grains_histogram_scale(const grains_histogram *h)
{
    return (double)h->nbins / (h->hi - h->lo);
}

static inline void grains_histogram_add_scaled(grains_histogram *h, double x, double scale)
{
    h->n++;
    double x2 = x * x;
    h->sum1 += x;
    h->sum2 += x2;
    h->sum4 += x2 * x2;
    if (x < h->lo) { h->underflow++; return; }
    int64_t k = (int64_t)((x - h->lo) * scale);
    if (k >= h->nbins) { h->overflow++; return; }
    h->counts[k]++;
}

static inline void grains_histogram_add(grains_histogram *h, double x)
{
    grains_histogram_add_scaled(h, x, grains_histogram_scale(h));
}

/* Enter x[0], ..., x[count - 1] in that order: the same counts and the same bits of the
 * moments as count calls of grains_histogram_add (the sums are carried in locals, not
 * through memory, so each addition waits only on the one before; the reference the
 * tests compare it with: tests/unit/test_sample_view.c). */
void grains_histogram_add_array(grains_histogram *h, const double *x, size_t count);

static inline double grains_histogram_bin_width(const grains_histogram *h)
{
    return (h->hi - h->lo) / (double)h->nbins;
}

/* Centre of bin k. */
static inline double grains_histogram_bin_centre(const grains_histogram *h, int64_t k)
{
    return h->lo + ((double)k + 0.5) * grains_histogram_bin_width(h);
}

/* <x^2>, and <x^4>/<x^2>^2 (3 for a Gaussian) over all values entered. */
double grains_histogram_mean_square(const grains_histogram *h);
double grains_histogram_mean(const grains_histogram *h);
double grains_histogram_kurtosis(const grains_histogram *h);

/* Add the counts and moments of src into dst (same binning required; returns -1 otherwise). */
int grains_histogram_merge(grains_histogram *dst, const grains_histogram *src);

#endif
