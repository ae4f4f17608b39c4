/* Standard errors of time averages of correlated samples by blocking (Flyvbjerg &
 * Petersen, J. Chem. Phys. 91, 461 (1989)), streamed: level 0 holds the samples, level
 * k + 1 the means of successive pairs of level k's values, so level k's values are means
 * of 2^k consecutive samples. Once blocks are longer than the correlation time their
 * means are independent, and the naive standard error of the level's values,
 * sqrt(c_k / (n_k - 1)) with c_k their (biased) variance, reaches a plateau: the error
 * of the mean. Memory is O(levels), whatever the number of samples.
 *
 * Samples are vectors of up to GRAINS_BLOCKING_DIM series, so that the error of a
 * smooth function of their means (a ratio such as the kurtosis <v^4>/<v^2>^2) follows
 * from the covariance of the block means (the delta method: the error of w . mean with
 * w the function's gradient at the means). */
#ifndef GRAINS_BLOCKING_H
#define GRAINS_BLOCKING_H

#include <hdf5.h>
#include <stdint.h>

#define GRAINS_BLOCKING_DIM 4
#define GRAINS_BLOCKING_LEVELS 48
/* the levels an error is taken from have at least this many blocks (the estimate at a
 * level is uncertain by a factor 1 +- 1/sqrt(2 (n_k - 1)): 13% at 32 blocks) */
#define GRAINS_BLOCKING_MIN_BLOCKS 32

typedef struct grains_blocking {
    int32_t dim;
    double shift[GRAINS_BLOCKING_DIM]; /* the first sample: values are stored minus it (round-off) */
    uint64_t count[GRAINS_BLOCKING_LEVELS];                 /* values entered at each level */
    double sum[GRAINS_BLOCKING_LEVELS][GRAINS_BLOCKING_DIM];  /* their sums */
    double cross[GRAINS_BLOCKING_LEVELS][GRAINS_BLOCKING_DIM][GRAINS_BLOCKING_DIM]; /* sums of products */
    double pending[GRAINS_BLOCKING_LEVELS][GRAINS_BLOCKING_DIM]; /* the first of a pair, waiting */
} grains_blocking;

void grains_blocking_init(grains_blocking *b, int dim);
/* One sample: x[0 .. dim - 1]. */
void grains_blocking_add(grains_blocking *b, const double *x);
uint64_t grains_blocking_samples(const grains_blocking *b);
/* The mean of series c over every sample (NaN before the first). */
double grains_blocking_mean(const grains_blocking *b, int c);
/* The standard error of w . (the means): the largest of the levels' estimates over the
 * levels with at least GRAINS_BLOCKING_MIN_BLOCKS blocks (the plateau, or the level
 * nearest it when the run is too short to reach it). NaN with fewer than
 * GRAINS_BLOCKING_MIN_BLOCKS samples. *blocks (may be NULL): the samples per block of
 * the level chosen. */
double grains_blocking_error(const grains_blocking *b, const double *w, uint64_t *block_samples);
/* The same at level k alone (NaN with fewer than 2 blocks): for tests and diagnostics. */
double grains_blocking_level_error(const grains_blocking *b, const double *w, int k);

/* As checkpoint fields in group (ckpt_fields.h's typed datasets). 0 or -1. */
int grains_blocking_save(const grains_blocking *b, hid_t file, const char *group);
int grains_blocking_load(grains_blocking *b, hid_t file, const char *group);

#endif
