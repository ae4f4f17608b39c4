/* A grid of the disks' positions at one instant, built for the pair searches of the
 * sampling observers (N_6r, the largest cluster): every pair of centres closer than
 * `range` is tested once, from sorted position arrays, instead of each disk walking the
 * engine's cell list and recomputing both positions for every candidate.
 *
 * The grid's cells are at least range (1 + 1e-9) wide, so two centres within range lie
 * in the same or adjacent cells even after the round-off of the binning (which uses a
 * multiplication by the inverse width, no division). A pair's test is the engine's:
 * d = grains_sim_position(i) - grains_sim_position(j), its minimum image in the periodic
 * box (sim.c's minimum_image), d.x^2 + d.y^2 <= range^2. The test is symmetric to the bit
 * (a - b = -(b - a) in IEEE arithmetic, and the minimum image commutes with negation),
 * so counting a pair once for both disks gives the per-disk counts of the references
 * (grains_neighbour_count, grains_largest_cluster in observers.h), which tests compare. */
#ifndef GRAINS_PAIR_GRID_H
#define GRAINS_PAIR_GRID_H

#include <stdint.h>

#include "grains/sim.h"

typedef struct grains_pair_grid {
    int32_t n;           /* disks (the size of every per-disk array) */
    int32_t cells_cap;   /* cells allocated: at most 4 n + 16 */
    int32_t m;           /* cells per side of the last build; 0: every pair is tested */
    int periodic;
    double side;         /* periodic: L; circle: 2R (the grid spans [-R, R]^2) */
    double lo, inv_width;
    double *bx, *by;     /* [n] positions by disk */
    double *x, *y;       /* [n] positions in cell order */
    int32_t *disk;       /* [n] the disk in each slot */
    int32_t *cell;       /* [n] workspace: the cell of each disk */
    int32_t *start;      /* [cells_cap + 1] first slot of each cell */
    int32_t *count;      /* [n] per slot: neighbours within range */
    int32_t *parent, *size; /* [n] union-find over slots */
} grains_pair_grid;

/* Allocates every array once (for n disks). Returns 0 or -1 (out of memory). */
int grains_pair_grid_init(grains_pair_grid *g, int32_t n);
void grains_pair_grid_free(grains_pair_grid *g);

/* Bins the positions of every disk at sim->time (sim->n must equal g->n) into cells at
 * least range wide. O(N). */
void grains_pair_grid_build(grains_pair_grid *g, const grains_sim *sim, double range);
/* The same from positions already at sim->time (bx[i], by[i] of disk i, engine frame:
 * e.g. a grains_sample_view's x, y): what grains_pair_grid_build computes into g->bx, g->by
 * and then bins. */
void grains_pair_grid_build_at(grains_pair_grid *g, const grains_sim *sim, const double *bx, const double *by,
                               double range);

/* For every disk i, counts[i] = the number of other centres j with |x_i - x_j| <= range
 * (the test above): N_6r for range = 6r. range must not exceed the build's. */
void grains_pair_grid_neighbour_counts(grains_pair_grid *g, double range, int32_t *counts);

/* The size of the largest connected component of the graph linking centres at most
 * `link` apart (1 for a single disk, 0 for none). link must not exceed the build's range. */
int32_t grains_pair_grid_largest_cluster(grains_pair_grid *g, double link);

#endif
