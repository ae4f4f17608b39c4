/* What the engine's own files share and nobody else calls (private: not under
 * include/). sim.c owns the cell list; init.c places the disks into it. */
#ifndef GRAINS_ENGINE_INTERNAL_H
#define GRAINS_ENGINE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "grains/sim.h"

/* ---- the cell list (sim.c) ---- */

/* Cell index of a position (used when placing disks; afterwards cells change only at
 * crossing events, so round-off can never put a disk in two cells). */
int32_t grains_sim_cell_of(const grains_sim *sim, double x, double y);
/* Put disk i into cell c (a free slot, else the cell's overflow list). */
void grains_sim_cell_insert(grains_sim *sim, int32_t i, int32_t c);
/* Empty every cell. */
void grains_sim_clear_cells(grains_sim *sim);

/* ---- initial placement (init.c) ---- */

/* Place sim->n disks without overlap: random sequential insertion, or a triangular
 * lattice when that cannot find room. Returns 0, or -1 with a message naming phi. */
int grains_place_disks(grains_sim *sim, char *err, size_t errlen);

#endif
