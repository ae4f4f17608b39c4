/* Observers recorded during a run: each one concept, each a grains_observer (the
 * engine's hooks) and a grains_observer_kind (its lifecycle in a run: create, checkpoint
 * save/load, data.h5 write, destroy; observer_kind.h), registered in the run's table
 * (src/run/run.c). They only read the simulation, so adding or removing one never
 * changes the trajectory. */
#ifndef GRAINS_OBSERVERS_H
#define GRAINS_OBSERVERS_H

#include <stddef.h>
#include <stdint.h>

#include "grains/blocking.h"
#include "grains/histogram.h"
#include "grains/observer_kind.h"
#include "grains/pair_grid.h"
#include "grains/sample_view.h"
#include "grains/thinning.h"
#include "grains/sim.h"

/* Velocity components v_x and v_y pooled (the gas is isotropic), in the
 * centre-of-mass frame, at every sample. The histogram's mean square is the
 * temperature T = <v^2>/2 = <v_x^2> averaged over samples. */
typedef struct grains_velocity_obs {
    grains_histogram hist;
    grains_sample_view *view; /* shared with the run's other observers, or NULL (sample_view.h) */
    /* With a view (a run's observer): the components scaled by the sample's own
     * temperature, c = v / sqrt(T(t)) with T(t) = sum |v - v_cm|^2 / 2N at the sample (so
     * <c_x^2> = 1 in every sample; bins of bin_sigma over +-range_sigma): the distribution
     * of a cooling gas measured as such (the homogeneous cooling state's scaled
     * distribution), the same as hist's shape in a steady state up to the temperature's
     * fluctuations. And per sample the series blocked for honest errors (blocking.h):
     * [0] <v_x^2>, [1] <v_x^4> (components pooled, centre-of-mass frame),
     * [2] a2 = <|c|^4> / 2 - 1 (the Sonine coefficient of the sample, 2D),
     * [3] <c_x^4> (the scaled kurtosis). */
    grains_histogram scaled;
    /* With a view: the scaled speed c = |v - v_cm| / sqrt(2 T(t)) of every disk at every
     * sample, bins of 0.01 over [0, 10) (a Maxwellian: P(c) = 2 c exp(-c^2)) */
    grains_histogram speed;
    grains_blocking moments;
    double *c;                /* [3n] workspace: the scaled components of a sample, then the speeds */
} grains_velocity_obs;
/* the series of grains_velocity_obs.moments */
enum { GRAINS_VM_V2 = 0, GRAINS_VM_V4 = 1, GRAINS_VM_A2 = 2, GRAINS_VM_C4 = 3 };

/* Bins of width bin_sigma * sigma over +-range_sigma * sigma (sigma: the current
 * velocity scale, e.g. sqrt(T) at the start of the measurement). */
int grains_velocity_obs_init(grains_velocity_obs *o, double sigma, double range_sigma, double bin_sigma);
void grains_velocity_obs_free(grains_velocity_obs *o);
/* Var(kurtosis) from blocking over Var(kurtosis) of as many independent values (NaN:
 * too few samples); written as velocity/histogram's statistical_inefficiency. */
double grains_velocity_obs_inefficiency(const grains_velocity_obs *o);
/* That value as the attribute statistical_inefficiency of the histogram at path (every
 * velocity histogram of a run: the whole, the scaled, the rings'). 0 or -1. */
int grains_velocity_set_inefficiency_attr(hid_t file, const char *path, double g);
grains_observer grains_velocity_observer(grains_velocity_obs *o);
extern const grains_observer_kind grains_velocity_observer_kind;   /* data.h5: velocity/histogram */

/* The species of a mixture (src/observers/species.c): per species s (0, 1) the velocity
 * components in the centre-of-mass frame at every sample, raw (hist, bins of 0.01
 * sigma/sqrt(m_s) over +-40 of them) and scaled by the sample's own <v_x^2>_s (scaled),
 * and per sample the blocked series [0] <v_x^2>_s, [1] <v_x^4>_s, [2] <c_x^4>_s; ratio:
 * T_1/T_2 of each sample, T_s = m_s <v_x^2>_s. Inactive (nothing observed, nothing
 * written to data.h5) for one species. */
typedef struct grains_species_obs {
    int active;
    int64_t n[2];
    double mass[2];
    grains_histogram hist[2], scaled[2];
    grains_blocking moments[2];
    grains_blocking ratio;
} grains_species_obs;
extern const grains_observer_kind grains_species_observer_kind; /* data.h5: species/<k>/histogram */
void grains_species_obs_free(grains_species_obs *o);
/* T_s = m_s <v_x^2>_s averaged over samples, T_1/T_2 averaged over samples and the
 * scaled kurtosis <c_x^4>_s; *err (may be NULL): the blocking error (NaN: too few samples). */
double grains_species_obs_temperature(const grains_species_obs *o, int s, double *err);
double grains_species_obs_ratio(const grains_species_obs *o, double *err);
double grains_species_obs_scaled_kurtosis(const grains_species_obs *o, int s, double *err);

/* Centre-of-mass velocity at the current time (mass-weighted in a mixture). */
grains_vec2 grains_sim_cm_velocity(const grains_sim *sim);

/* Time series of time, kinetic energy, collisions and heatings at samples, thinned
 * by factors of two when the buffer fills so memory stays bounded on long runs. */
typedef struct grains_timeseries_obs {
    grains_thinning thin;  /* thin.len points kept */
    double *time, *energy;
    uint64_t *collisions, *heatings;
} grains_timeseries_obs;

int grains_timeseries_obs_init(grains_timeseries_obs *o, size_t cap);
void grains_timeseries_obs_free(grains_timeseries_obs *o);
grains_observer grains_timeseries_observer(grains_timeseries_obs *o);
extern const grains_observer_kind grains_timeseries_observer_kind; /* data.h5: timeseries/ */

/* Spatial measurements about the box centre (circle: the origin; periodic: (L/2, L/2)),
 * out to r_max (circle: R; periodic: L/2, the inscribed circle):
 *   - velocity histograms (v_x, v_y pooled, centre-of-mass frame) in GRAINS_RINGS
 *     concentric rings of width r_max / GRAINS_RINGS (the paper's rings 0-0.2, ..., 0.8-1);
 *   - radial profiles in profile_bins annuli: number of disks per sample (density =
 *     count / annulus area) and the sum of v^2;
 *   - per ring: collisions (at the contact point) and heatings (wall contacts and drive
 *     kicks are counted by the disk's position).
 * Disks beyond r_max (periodic corners) are in no ring. */
#define GRAINS_RINGS 5
typedef struct grains_spatial_obs {
    double cx, cy, r_max;
    int periodic;
    double L;
    grains_histogram ring_hist[GRAINS_RINGS];
    int64_t profile_bins;
    double *profile_count;   /* sum over samples of disks in annulus k */
    double *profile_v2;      /* sum over samples of v^2 of those disks */
    uint64_t samples;
    uint64_t ring_collisions[GRAINS_RINGS];
    uint64_t ring_wall_heatings[GRAINS_RINGS];
    grains_sample_view *view; /* shared, or NULL (sample_view.h) */
    /* workspace of a sample through the view: each disk's ring (-1: none) and the
     * velocity components grouped by ring, in disk order within a ring */
    int8_t *ring_of;          /* [n] */
    double *by_ring;          /* [2n] */
} grains_spatial_obs;

int grains_spatial_obs_init(grains_spatial_obs *o, const grains_sim *sim, double sigma, double range_sigma,
                            double bin_sigma, int64_t profile_bins);
void grains_spatial_obs_free(grains_spatial_obs *o);
grains_observer grains_spatial_observer(grains_spatial_obs *o);
extern const grains_observer_kind grains_spatial_observer_kind;    /* data.h5: velocity/rings/, profiles/ */
/* Ring index of a position, or -1 beyond r_max. */
int grains_spatial_ring_of(const grains_spatial_obs *o, grains_vec2 x);

/* Neighbour counts N_6r: for every disk at a sample, the number of other centres within
 * 6r (a hexagonal close packed state has 32; a uniform gas n pi (6r)^2 = 36 phi on
 * average). Histogram of integers: bin k holds N_6r = k (lo = -0.5, width 1). */
typedef struct grains_neighbour_obs {
    grains_histogram hist;
    uint64_t every, seen;    /* count at every `every`-th sample */
    int reference;           /* 1: count disk by disk through the engine's cells (the old path) */
    grains_pair_grid grid;   /* each pair once, from sorted positions (pair_grid.h) */
    int32_t *counts;         /* [n] N_6r by disk at the last sample */
    double *values;          /* [n] the same as doubles, entered in one run (grains_histogram_add_array) */
    grains_sample_view *view; /* shared positions, or NULL (sample_view.h) */
    grains_blocking mean;    /* the mean N_6r of each sample, blocked (its error: blocking.h) */
} grains_neighbour_obs;

int grains_neighbour_obs_init(grains_neighbour_obs *o, const grains_sim *sim, uint64_t every);
void grains_neighbour_obs_free(grains_neighbour_obs *o);
grains_observer grains_neighbour_observer(grains_neighbour_obs *o);
extern const grains_observer_kind grains_neighbour_observer_kind;  /* data.h5: neighbours/n6r */
/* N_6r of disk i at the current time (exposed for tests). */
int32_t grains_neighbour_count(const grains_sim *sim, int32_t i, double range);

/* The largest cluster of near neighbours at every `every`-th sample: connected
 * components of the graph linking centres at most link_radii * r apart (union-find over
 * the cell list). Histogram of integers: bin k holds samples whose largest cluster has k
 * disks (lo = -0.5, width 1, n + 1 bins). */
typedef struct grains_cluster_obs {
    grains_histogram hist;
    double link_radii;
    int32_t n;
    int32_t *parent, *size;  /* union-find workspace, allocated once */
    uint64_t every, seen;
    int reference;           /* 1: grains_largest_cluster through the engine's cells (the old path) */
    grains_pair_grid grid;   /* the pairs from sorted positions (pair_grid.h) */
    grains_sample_view *view; /* shared positions, or NULL (sample_view.h) */
} grains_cluster_obs;

int grains_cluster_obs_init(grains_cluster_obs *o, const grains_sim *sim, double link_radii, uint64_t every);
void grains_cluster_obs_free(grains_cluster_obs *o);
grains_observer grains_cluster_observer(grains_cluster_obs *o);
extern const grains_observer_kind grains_cluster_observer_kind;    /* data.h5: neighbours/largest_cluster */
/* Size of the largest cluster at the current time, linking centres at most `link`
 * apart, through the cell list (grains_largest_cluster_positions is the O(N^2)
 * reference). parent, size: workspace of sim->n each. */
int32_t grains_largest_cluster(const grains_sim *sim, double link, int32_t *parent, int32_t *size);

/* Snapshots: positions and velocities of every disk at the first sample at or after
 * each multiple of `every` (time, counted from the start of the measurement), at most
 * `max_frames` of them, thinned evenly beyond (every 2^k-th occasion kept, k the
 * smallest for which they fit); the caller adds the final state with grains_snapshot_take. */
typedef struct grains_snapshot_obs {
    double every, next;
    size_t frames, max_frames;
    int32_t n;
    double *time;           /* [max_frames + 1] */
    double *state;          /* [(max_frames + 1) * 4n]: x, y, vx, vy blocks per frame */
    int32_t *image;         /* [(max_frames + 1) * 2n]: image_x, image_y blocks per frame
                             * (grains_sim_image: x + L image_x is the unwrapped position) */
    uint64_t *counters;     /* [(max_frames + 1) * 2]: sim->collisions, sim->heatings at each frame
                             * (the step and the log of the GSD and H5MD trajectories) */
    uint64_t skipped;       /* occasions not kept (thinned: more than max_frames of them) */
    double *spin;           /* rough disks (sim->w): [(max_frames + 1) * n] spins per frame; else NULL */
} grains_snapshot_obs;

int grains_snapshot_obs_init(grains_snapshot_obs *o, const grains_sim *sim, double every, size_t max_frames);
void grains_snapshot_obs_free(grains_snapshot_obs *o);
grains_observer grains_snapshot_observer(grains_snapshot_obs *o);
extern const grains_observer_kind grains_snapshot_observer_kind;   /* data.h5: snapshots/, snapshot/ */
/* Record the current state as a frame (the final one; room for it is reserved). */
void grains_snapshot_take(grains_snapshot_obs *o, const grains_sim *sim);

/* Free-flight times: the time between successive collisions of a disk, for both
 * partners of every collision (the first collision of a disk in the measurement only
 * starts its clock). Histogram over [0, 20 time_scale) in 2000 bins; its moments cover
 * every interval. Per disk the mean free time is 1/omega, omega = disk_collisions /
 * (disks x duration) the per-disk collision frequency. */
typedef struct grains_free_flight_obs {
    grains_histogram hist;
    double time_scale;        /* the bins' unit (the Enskog mean free time at the start) */
    double t_start;           /* time of the start of the observation */
    int32_t n;
    double *last;             /* [n]: time of disk i's last collision, < 0 before its first */
    uint64_t disk_collisions; /* 2 per collision */
} grains_free_flight_obs;

int grains_free_flight_obs_init(grains_free_flight_obs *o, const grains_sim *sim, double time_scale);
void grains_free_flight_obs_free(grains_free_flight_obs *o);
grains_observer grains_free_flight_observer(grains_free_flight_obs *o);
extern const grains_observer_kind grains_free_flight_observer_kind; /* data.h5: free_flight/ */

/* Energy lost per collision, (1 - eta^2)/4 (g.n)^2 for unit masses (0 for a collision
 * the TC model makes elastic). Histogram over [0, 20 energy_scale) in 2000 bins, with
 * energy_scale = (1 - eta^2) T at the start (T if eta = 1): the mean loss of a Maxwellian
 * gas at T, whose losses are exponentially distributed (docs/analysis.md). The sum of
 * its values is the energy lost in the collisions observed. */
typedef struct grains_collision_loss_obs {
    grains_histogram hist;
    double energy_scale, temperature_start;
} grains_collision_loss_obs;

int grains_collision_loss_obs_init(grains_collision_loss_obs *o, double eta, double temperature);
void grains_collision_loss_obs_free(grains_collision_loss_obs *o);
grains_observer grains_collision_loss_observer(grains_collision_loss_obs *o);
extern const grains_observer_kind grains_collision_loss_observer_kind; /* data.h5: collision_loss/ */

/* Rough disks (sim->w): per velocity sample T_tr = <|v - v_cm|^2>/2, T_rot = I <w^2> (I =
 * inertia r^2) and T_rot / T_tr (blocking: means and honest errors), their time series
 * (at most 2^16 points, every other one dropped and the stride doubled when full), and
 * the histogram of c_w = w sqrt(I / T_rot(t)) over [-8, 8) in 1600 bins, each sample
 * scaled by its own T_rot. Inactive (records and writes nothing) for smooth disks. */
enum { GRAINS_ROT_TR = 0, GRAINS_ROT_ROT = 1, GRAINS_ROT_RATIO = 2, GRAINS_ROT_DIM = 3 };
typedef struct grains_rotation_obs {
    int active;
    double inertia;            /* I = inertia r^2 */
    grains_sample_view *view;  /* shared view (NULL: T_tr computed here) */
    grains_blocking ratios;    /* GRAINS_ROT_* per sample */
    grains_histogram scaled;
    grains_thinning thin;      /* thin.len points of the series kept */
    double *time, *t_tr, *t_rot;
} grains_rotation_obs;

int grains_rotation_obs_init(grains_rotation_obs *o, const grains_sim *sim, grains_sample_view *view);
void grains_rotation_obs_free(grains_rotation_obs *o);
grains_observer grains_rotation_observer(grains_rotation_obs *o);
extern const grains_observer_kind grains_rotation_observer_kind; /* data.h5: rotation/ */

#endif
