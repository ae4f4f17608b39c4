/* What the engine's own files share and nobody else calls (private: not under
 * include/). sim.c owns the cell list; init.c places the disks into it. */
#ifndef GRAINS_ENGINE_INTERNAL_H
#define GRAINS_ENGINE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "grains/sim.h"

/* ---- the cell list (sim.c) ---- */

/* Cell index of a position (used when placing disks; afterwards cells change only at
 * crossing events, so round-off can never put a disk in two cells). */
int32_t grains_sim_cell_of(const grains_sim *sim, double x, double y);
/* Put disk i into cell c (a free slot, else the cell's overflow list). */
void grains_sim_cell_insert(grains_sim *sim, int32_t i, int32_t c);
/* Empty every cell. */
void grains_sim_clear_cells(grains_sim *sim);

/* d wrapped to its minimum image in a periodic length L: into [-L/2, L/2] for |d| < L
 * (the neighbour lists' pair separations, the heated disc's cells about its centre). */
static inline double grains_minimum_image(double d, double L)
{
    if (d > 0.5 * L) d -= L;
    else if (d < -0.5 * L) d += L;
    return d;
}

/* The forward cells of an inner cell own (no wrap: 0 < cx < m - 1, cy < m - 1): next[]
 * gets own + 1, + m - 1, + m, + m + 1 and cand[] (4 GRAINS_CELL_SLOTS long) their slots,
 * gathered without a branch per cell (an empty cell's count is 0: a branch on it is
 * mispredicted a third of the time at occupancy 0.3). Returns how many were gathered;
 * *crowded is 1 when one of the cells has overflow disks (not in cand). Used by the
 * sparse half scan (sim.c) and the neighbour-list build (neighbour.c). */
static inline int grains_forward_slots(const grains_sim *sim, int32_t own, int32_t next[4], int32_t *cand,
                                       int *crowded)
{
    const int32_t m = sim->cells_per_side;
    next[0] = own + 1;
    next[1] = own + m - 1;
    next[2] = own + m;
    next[3] = own + m + 1;
    int nc = 0;
    *crowded = 0;
    for (int k = 0; k < 4; ++k) {
        const grains_cell *cell = &sim->cells[next[k]];
        memcpy(cand + nc, cell->slot, sizeof cell->slot);
        nc += cell->count < GRAINS_CELL_SLOTS ? cell->count : GRAINS_CELL_SLOTS;
        *crowded |= cell->overflow >= 0;
    }
    return nc;
}

/* ---- initial placement (init.c) ---- */

/* Place sim->n disks without overlap: random sequential insertion, or a triangular
 * lattice when that cannot find room. Returns 0, or -1 with a message naming phi. */
int grains_place_disks(grains_sim *sim, char *err, size_t errlen);

#endif
