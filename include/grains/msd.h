/* The mean-squared displacement and the self-diffusion coefficient, from the unwrapped
 * positions (grains_sim_image) of the periodic box.
 *
 * The measurement is cut into segments of GRAINS_MSD_SEGMENT time scales (the Enskog
 * mean free time at its start). Each segment starts from the disks' positions then and
 * records, at GRAINS_MSD_TICKS moments spread over it (the first sample at or after each),
 * m(tau) = <|d_i - <d>|^2>, d_i disk i's displacement since the segment's start and <d>
 * the centre of mass's (the self-diffusion of the centre-of-mass frame). In 2D
 * m(tau) -> 4 D tau + c at lags well beyond the velocity correlation time (about a mean
 * free time, 2 / (1 + eta) of one at low density): the segment's D_k is a quarter of the
 * least-squares slope of m over the lags in its second half (>= 5 mean free times: a
 * bias below e^-5 there). D is the mean of the segments' D_k and its error their
 * standard deviation over sqrt(K): segments 10 mean free times long are independent to
 * within the velocity correlation between their ends (e^-10; the long-time tail of the
 * velocity autocorrelation of a dense gas is left out). The mean m at each tick over
 * the segments is kept as the MSD curve (data.h5 msd/lag, msd/value). */
#ifndef GRAINS_MSD_H
#define GRAINS_MSD_H

#include <stddef.h>
#include <stdint.h>

#include "grains/observer_kind.h"
#include "grains/sim.h"

#define GRAINS_MSD_SEGMENT 10.0 /* segment length, in time scales */
#define GRAINS_MSD_TICKS 20     /* moments recorded per segment */

/* D from one segment's curve: a quarter of the least-squares slope of m(tau) over the
 * points with tau >= tau_from (NaN with fewer than 2 of them, or all at one lag). */
double grains_msd_slope_d(const double *tau, const double *m, size_t n, double tau_from);

typedef struct grains_msd_obs {
    int32_t n;
    int active;               /* periodic box: 1; circle box (no images): 0, nothing recorded */
    double segment;           /* segment length (time) */
    double L;
    double t0;                /* start of the current segment */
    double *x0;               /* [2n]: unwrapped positions at t0 (x, y blocks) */
    int32_t ticks;            /* moments recorded in the current segment */
    double tau[GRAINS_MSD_TICKS + 1], m[GRAINS_MSD_TICKS + 1];
    /* over the completed segments: count, sum of D_k and of D_k^2; per tick, the sums of
     * lag and m and their count (the mean curve) */
    uint64_t segments, segments_failed;
    double d_sum, d_sum2;
    double lag_sum[GRAINS_MSD_TICKS + 1], m_sum[GRAINS_MSD_TICKS + 1];
    uint64_t tick_count[GRAINS_MSD_TICKS + 1];
} grains_msd_obs;

/* time_scale: the segment's unit (the Enskog mean free time). 0 or -1 (out of memory). */
int grains_msd_obs_init(grains_msd_obs *o, const grains_sim *sim, double time_scale);
void grains_msd_obs_free(grains_msd_obs *o);
/* One moment at time t with the unwrapped positions x (x block then y block, 2n values):
 * the observer's sample, exposed for tests (synthetic trajectories). */
void grains_msd_obs_add(grains_msd_obs *o, double t, const double *x);
/* D, its error (NaN below 2 segments) and the number of segments. */
double grains_msd_obs_d(const grains_msd_obs *o, double *err);
extern const grains_observer_kind grains_msd_observer_kind; /* data.h5: msd/ */

#endif
