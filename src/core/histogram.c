#include "grains/histogram.h"

#include <stdlib.h>
#include <string.h>

int grains_histogram_init(grains_histogram *h, double lo, double hi, int64_t nbins)
{
    memset(h, 0, sizeof *h);
    if (!(hi > lo) || nbins <= 0) return -1;
    h->counts = calloc((size_t)nbins, sizeof *h->counts);
    if (!h->counts) return -1;
    h->lo = lo;
    h->hi = hi;
    h->nbins = nbins;
    return 0;
}

void grains_histogram_free(grains_histogram *h)
{
    free(h->counts);
    h->counts = NULL;
}

void grains_histogram_clear(grains_histogram *h)
{
    if (h->counts) memset(h->counts, 0, (size_t)h->nbins * sizeof *h->counts);
    h->underflow = h->overflow = h->n = 0;
    h->sum1 = h->sum2 = h->sum4 = 0.0;
}

void grains_histogram_add_array(grains_histogram *h, const double *x, size_t count)
{
    /* grains_histogram_add_scaled's operations, value by value */
    double lo = h->lo, scale = grains_histogram_scale(h), sum1 = h->sum1, sum2 = h->sum2, sum4 = h->sum4;
    int64_t nbins = h->nbins;
    uint64_t *counts = h->counts, underflow = 0, overflow = 0;
    for (size_t k = 0; k < count; ++k) {
        double v = x[k], v2 = v * v;
        sum1 += v;
        sum2 += v2;
        sum4 += v2 * v2;
        if (v < lo) { underflow++; continue; }
        int64_t b = (int64_t)((v - lo) * scale);
        if (b >= nbins) { overflow++; continue; }
        counts[b]++;
    }
    h->n += count;
    h->sum1 = sum1;
    h->sum2 = sum2;
    h->sum4 = sum4;
    h->underflow += underflow;
    h->overflow += overflow;
}

double grains_histogram_mean_square(const grains_histogram *h)
{
    return h->n ? h->sum2 / (double)h->n : 0.0;
}

double grains_histogram_mean(const grains_histogram *h)
{
    return h->n ? h->sum1 / (double)h->n : 0.0;
}

double grains_histogram_kurtosis(const grains_histogram *h)
{
    if (!h->n || h->sum2 == 0.0) return 0.0;
    double m2 = h->sum2 / (double)h->n;
    return (h->sum4 / (double)h->n) / (m2 * m2);
}

int grains_histogram_merge(grains_histogram *dst, const grains_histogram *src)
{
    if (dst->nbins != src->nbins || dst->lo != src->lo || dst->hi != src->hi) return -1;
    for (int64_t k = 0; k < dst->nbins; ++k) dst->counts[k] += src->counts[k];
    dst->underflow += src->underflow;
    dst->overflow += src->overflow;
    dst->n += src->n;
    dst->sum1 += src->sum1;
    dst->sum2 += src->sum2;
    dst->sum4 += src->sum4;
    return 0;
}
