/* Blocking analysis of correlated samples, streamed (blocking.h). */
#include "grains/blocking.h"

#include <math.h>
#include <string.h>

#include "grains/ckpt_fields.h"

void grains_blocking_init(grains_blocking *b, int dim)
{
    memset(b, 0, sizeof *b);
    b->dim = dim < 1 ? 1 : dim > GRAINS_BLOCKING_DIM ? GRAINS_BLOCKING_DIM : dim;
}

static void add_at(grains_blocking *b, int k, const double *x)
{
    for (; k < GRAINS_BLOCKING_LEVELS; ++k) {
        int d = b->dim;
        for (int c = 0; c < d; ++c) {
            b->sum[k][c] += x[c];
            for (int e = 0; e < d; ++e) b->cross[k][c][e] += x[c] * x[e];
        }
        if (b->count[k]++ % 2 == 0) { /* the first of a pair: wait for its partner */
            memcpy(b->pending[k], x, (size_t)d * sizeof *x);
            return;
        }
        double m[GRAINS_BLOCKING_DIM];
        for (int c = 0; c < d; ++c) m[c] = 0.5 * (b->pending[k][c] + x[c]);
        memcpy(b->pending[k], m, (size_t)d * sizeof *m); /* (x is the caller's: carry m up) */
        x = b->pending[k];
    }
}

void grains_blocking_add(grains_blocking *b, const double *x)
{
    double y[GRAINS_BLOCKING_DIM];
    if (b->count[0] == 0) memcpy(b->shift, x, (size_t)b->dim * sizeof *x);
    for (int c = 0; c < b->dim; ++c) y[c] = x[c] - b->shift[c];
    add_at(b, 0, y);
}

uint64_t grains_blocking_samples(const grains_blocking *b) { return b->count[0]; }

double grains_blocking_mean(const grains_blocking *b, int c)
{
    if (c < 0 || c >= b->dim || b->count[0] == 0) return NAN;
    return b->shift[c] + b->sum[0][c] / (double)b->count[0];
}

double grains_blocking_level_error(const grains_blocking *b, const double *w, int k)
{
    if (k < 0 || k >= GRAINS_BLOCKING_LEVELS) return NAN;
    /* level k holds count[k] values; the last one of an odd count is still pending at
     * k + 1 but is in the sums of k: every value counts */
    double n = (double)b->count[k];
    if (n < 2) return NAN;
    double var = 0.0;
    for (int c = 0; c < b->dim; ++c)
        for (int e = 0; e < b->dim; ++e) {
            double cov = b->cross[k][c][e] / n - (b->sum[k][c] / n) * (b->sum[k][e] / n);
            var += w[c] * w[e] * cov;
        }
    return var > 0.0 ? sqrt(var / (n - 1.0)) : 0.0;
}

double grains_blocking_error(const grains_blocking *b, const double *w, uint64_t *block_samples)
{
    double best = NAN;
    uint64_t at = 0;
    for (int k = 0; k < GRAINS_BLOCKING_LEVELS && b->count[k] >= GRAINS_BLOCKING_MIN_BLOCKS; ++k) {
        double e = grains_blocking_level_error(b, w, k);
        if (isnan(best) || e > best) {
            best = e;
            at = (uint64_t)1 << k;
        }
    }
    if (block_samples) *block_samples = at;
    return best;
}

int grains_blocking_save(const grains_blocking *b, hid_t file, const char *group)
{
    int rc = grains_ckpt_put_u64(file, group, "dim", (uint64_t)b->dim);
    rc |= grains_ckpt_put_doubles(file, group, "shift", b->shift, GRAINS_BLOCKING_DIM);
    rc |= grains_ckpt_put_u64s(file, group, "count", b->count, GRAINS_BLOCKING_LEVELS);
    rc |= grains_ckpt_put_doubles(file, group, "sum", &b->sum[0][0], sizeof b->sum / sizeof(double));
    rc |= grains_ckpt_put_doubles(file, group, "cross", &b->cross[0][0][0], sizeof b->cross / sizeof(double));
    rc |= grains_ckpt_put_doubles(file, group, "pending", &b->pending[0][0], sizeof b->pending / sizeof(double));
    return rc ? -1 : 0;
}

int grains_blocking_load(grains_blocking *b, hid_t file, const char *group)
{
    uint64_t dim = 0;
    int rc = grains_ckpt_get_u64(file, group, "dim", &dim);
    if (rc || dim != (uint64_t)b->dim) return -1;
    rc |= grains_ckpt_get_doubles(file, group, "shift", b->shift, GRAINS_BLOCKING_DIM);
    rc |= grains_ckpt_get_u64s(file, group, "count", b->count, GRAINS_BLOCKING_LEVELS);
    rc |= grains_ckpt_get_doubles(file, group, "sum", &b->sum[0][0], sizeof b->sum / sizeof(double));
    rc |= grains_ckpt_get_doubles(file, group, "cross", &b->cross[0][0][0], sizeof b->cross / sizeof(double));
    rc |= grains_ckpt_get_doubles(file, group, "pending", &b->pending[0][0], sizeof b->pending / sizeof(double));
    return rc ? -1 : 0;
}
