/* Neighbour lists for heating steps (private to the engine; neighbour.c).
 *
 * A driver that changes every velocity every dt (changes_all with new_velocities:
 * uniform heating) makes every prediction stale at every step, and only pairs that can
 * meet before the next step matter. The lists hold every pair closer than d + skin
 * (Verlet's skin; as in the EDMD of De Michele, Comput. Phys. Commun. 2011, or Isobe,
 * Int. J. Mod. Phys. C 1999), kept while the two disks farthest from their build
 * positions have moved less than the skin together. A step (grains_nbr_step_fused) sets
 * the velocities in a first pass with the energy sums, the two largest speeds and
 * drifts and the crossing tests (exact crossings only for disks that can leave their
 * cell before the next step); a second tests the listed pairs for [t, t + dt]; a third
 * updates the calendar keys that changed. The lists are only an index: every prediction
 * is computed by the same expressions from the same state as the cell scans compute it,
 * so whether or when a list was built never changes a trajectory (a checkpoint need not
 * hold them). A changes_all driver without new_velocities (central-disc's reference
 * form, in the tests) has every prediction rebuilt from the cells instead. */
#ifndef GRAINS_ENGINE_NEIGHBOUR_H
#define GRAINS_ENGINE_NEIGHBOUR_H

#include <stddef.h>
#include <stdint.h>

#include "grains/sim.h"

typedef struct grains_neighbours {
    int32_t n;
    double skin;          /* listed: pairs closer than diameter + skin at the build */
    double *bx, *by;      /* every disk's position at the build */
    int32_t *pi, *pj;     /* the pairs found at the build, each once (cap) */
    size_t cap;
    /* the build's disks in cell order (a counting sort by cell, index order within a
     * cell): cell c's are sorted[cell_start[c] .. cell_start[c + 1] - 1], their build
     * positions sx, sy beside them, so an inner cell's forward neighbours are two
     * contiguous ranges; cursor is the sort's scratch (m^2 each) */
    int32_t *sorted, *cell_start, *cursor;
    double *sx, *sy;
    int valid;            /* 0: to be built before use */
    double drift1, drift2; /* the two largest distances a disk may reach from its build
                              position by the horizon (a bound): while drift1 + drift2 < skin,
                              no pair outside the list comes within d */
    /* a bound on the two largest |v|^2 since the step's start (the largest at the step
     * and every velocity a collision gave since: the other disks' are unchanged), so that
     * a collision need not scan every speed; speeds_known = 0 (fresh lists, e.g. after a
     * resumed checkpoint): not known, found by a scan */
    double speed2_1, speed2_2;
    int speeds_known;
    size_t np;            /* the pairs in pi, pj */
    /* Re-listing (neighbour.c, "Re-listing"): the build positions
     * binned in mb x mb bins of width >= d + skin, NBR_BIN_SLOTS slots a bin (bin_count,
     * and per slot bin_id and the position bin_x, bin_y; bin_of and slot_of each disk's),
     * so the disks listed with disk i are found in the 3x3 bins around its build
     * position; relist holds the disks to re-list at a step and marked flags them.
     * grains_nbr_predict_pairs asks the bins too. bins_valid = 0: not binned (a bin
     * was full, or mb = 0): full builds only, and a collision turns the lists off. */
    int32_t mb;
    double bin_inv;       /* mb / L */
    int32_t *bin_count, *bin_id, *bin_of, *slot_of, *relist;
    double *bin_x, *bin_y;
    unsigned char *marked;
    int bins_valid;
    uint64_t relisted;    /* statistics: disks re-listed one by one (tests, bench) */
    uint64_t builds;      /* statistics (tests, bench) */
    uint64_t fused_steps; /* steps taken through grains_nbr_step_fused's lists (tests) */
} grains_neighbours;

/* 1 if heating steps of this simulation use the lists (the periodic box). */
int grains_nbr_wanted(const grains_sim *sim);

/* A heating step (driver op new_velocities), with every disk's clock brought to
 * sim->time in its first pass and sim->horizon the next step: v_i = w_i - mean, count++
 * and the energy sums in index order, the same bits as grains_sim_set_velocity for each
 * disk in turn; then every prediction for [time, horizon] through the lists. Returns 1
 * (sim->nbr_active = 1), or 0 when this step must take the cell path
 * (grains_sim_repredict_all): a disk fast enough to cross its skin within one step,
 * cells too small for a skin, or out of memory; which path a step takes depends only on
 * the physical state, never on the lists' history. The velocities are set even when it
 * returns 0. */
int grains_nbr_step_fused(grains_sim *sim, const double *w, grains_vec2 mean);

/* After the collision of i and j in a step taken through the lists (before their new
 * predictions): keeps the lists valid for their new paths to the horizon (rebuilt if
 * needed; non-destructive), or, if one of them now moves too fast for a skin, turns
 * the lists off for the rest of the step (the cell path takes over: every
 * collision still to come is predicted, argument in neighbour.c). */
void grains_nbr_collided(grains_sim *sim, int32_t i, int32_t j);

/* Disk i's pair prediction (its pair_time must be +inf on entry) against its listed
 * neighbours except `exclude`, up to the horizon, as scan_cells computes it. Returns 0
 * (and turns the lists off) if the lists cannot be built (out of memory): the caller
 * then scans the cells. */
int grains_nbr_predict_pairs(grains_sim *sim, int32_t i, int32_t exclude);

void grains_nbr_free(grains_sim *sim);
size_t grains_nbr_bytes(const grains_sim *sim);


/* ---- shared by neighbour.c and its four-lane passes (neighbour_avx2.c) ---- */

/* a bin's slots (a bin is about a list's reach wide: ~0.3 disks in uniform_phi); a bin
 * found full turns re-listing off until the next full build */
#define NBR_BIN_SLOTS 4
/* re-listing: a disk is re-listed when its drift reaches this fraction of the skin
 * (at most 1/2: two disks just short of it must not reach the skin together) */
#define NBR_RELIST 0.5
/* a re-listed disk's build position is this fraction of that drift ahead of it along its
 * velocity, so that it moves about (1 + NBR_AHEAD) NBR_RELIST skin before the next */
#define NBR_AHEAD 0.9

/* the skin less a margin for round-off (the positions at the ends are computed) */
static inline double grains_nbr_usable_skin(const grains_neighbours *nb) { return nb->skin * (1.0 - 1e-9); }

/* room for `need` pairs (the pair and list arrays grown together); 0 or -1 */
int grains_nbr_reserve_pairs(grains_neighbours *nb, size_t need);
/* every disk into the bin of its build position (after a full build; neighbour_bins.c) */
void grains_nbr_bins_rebuild(const grains_sim *sim, grains_neighbours *nb);
/* the disks listed with disk i by its bins (its build position's 3x3 bins), into out */
int32_t grains_nbr_bins_query(const grains_sim *sim, const grains_neighbours *nb, int32_t i, double reach2,
                              int32_t *out);
/* re-list the disks nb->relist[0 .. k - 1]; 0, or -1 (a bin full, out of memory: build all) */
int grains_nbr_relist(grains_sim *sim, grains_neighbours *nb, int32_t k);

/* (without branches: maxsd, minsd; a branch on v > a2 is mispredicted often) */
static inline void keep_two_largest(double v, double *a1, double *a2)
{
    double lo = v < *a1 ? v : *a1;
    *a1 = v > *a1 ? v : *a1;
    *a2 = lo > *a2 ? lo : *a2;
}

/* What the fused step's first pass reads of sim, in locals: the stores to the disks
 * (doubles) could alias sim's doubles, so the compiler would load them again for
 * every disk. */
typedef struct fused_step {
    grains_particle *P;
    grains_particle_local *loc;
    const double *w, *bx, *by;
    double mx, my;           /* the mean removed */
    double now, dt, L;
    double origin, cw, lo_margin, hi_margin, dt_far;
    int32_t m;
    double ke, ein, v1, v2, a1, a2; /* the sums and the two largest speeds^2, drifts^2 */
    double relist2;          /* re-listing: a drift^2 from here on re-lists the disk */
    int32_t *relist, n_relist; /* the disks to re-list, in index order */
} fused_step;


/* The listed disks of a build position (xi, yi): every disk j != i in the bins
 * `around` whose build position is within reach (|d|^2 < reach2, with the minimum image
 * when `wrap`), in the order of the bins and their slots, into out (9 NBR_BIN_SLOTS at
 * most); their number returned. The scalar form and its four-lane twin. */
int32_t grains_nbr_bins_query_scalar(const grains_neighbours *nb, const int32_t around[9], int wrap, int32_t i,
                                     double xi, double yi, double L, double reach2, int32_t *out);
int32_t grains_nbr_bins_query_avx2(const grains_neighbours *nb, const int32_t around[9], int wrap, int32_t i,
                                   double xi, double yi, double L, double reach2, int32_t *out);
/* The fused step's first pass on disks 0 .. 4 floor(n / 4) - 1; returns the disks done. */
int32_t grains_nbr_fused_pass_avx2(grains_sim *sim, fused_step *f, int32_t n, int with_drift);
/* The fused step's pair pass, four pairs at a time; returns the pairs done. */
size_t grains_nbr_pair_pass_avx2(grains_particle *P, const int32_t *pi, const int32_t *pj, size_t np, double s,
                                 double Lsize, double now_s, double horizon_s);

#endif
