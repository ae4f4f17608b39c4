/* The occupants of a lab-fixed disc, kept at cell crossings (private to the engine;
 * disc_cells.c; the interface is grains_sim_disc_occupants in include/grains/sim.h).
 *
 * central-disc kicks the disks within its radius of the box centre at every step. Finding
 * them through the cells that meet the disc costs ~280 cells per step at its occupancy of
 * 0.3, most of them empty; instead every cell is classed once against the disc, widened
 * and narrowed by a slack, and two bitsets over the disks follow the crossings:
 *   maybe:  the disks in cells that meet the disc widened by slack (a superset of those
 *           inside: they need the exact test);
 *   surely: those in cells inside the disc narrowed by slack (inside without a test).
 * The disc is fixed in the lab, the cells in the engine's co-moving frame, so its centre
 * moves among the cells with the frame; the classes hold while the centre is within
 * slack of where they were made, and are made again (O(cells + N)) when it is not. */
#ifndef GRAINS_ENGINE_DISC_CELLS_H
#define GRAINS_ENGINE_DISC_CELLS_H

#include <stddef.h>
#include <stdint.h>

#include "grains/sim.h"

enum { GRAINS_DISC_CELL_MAYBE = 1, GRAINS_DISC_CELL_SURELY = 2 };

typedef struct grains_disc_cells {
    int32_t n;
    size_t words;        /* (n + 63) / 64 */
    uint8_t *cell_class; /* per cell: GRAINS_DISC_CELL_MAYBE | (inside: GRAINS_DISC_CELL_SURELY), or 0 */
    uint64_t *maybe, *surely; /* bit i % 64 of word i / 64: disk i */
    grains_vec2 centre;  /* the disc's centre (engine frame) when the classes were made */
    double radius, slack;
    int valid;           /* 0: to be made at the next call */
    uint64_t builds;     /* statistics (tests, bench) */
} grains_disc_cells;

/* Disk i has just moved into cell c (a crossing): its bits follow the cell's class. */
static inline void grains_disc_cells_moved(grains_disc_cells *dc, int32_t i, int32_t c)
{
    const uint64_t bit = UINT64_C(1) << (i & 63);
    const size_t k = (size_t)i >> 6;
    const unsigned cls = dc->cell_class[c];
    dc->maybe[k] = (dc->maybe[k] & ~bit) | (cls & GRAINS_DISC_CELL_MAYBE ? bit : 0);
    dc->surely[k] = (dc->surely[k] & ~bit) | (cls & GRAINS_DISC_CELL_SURELY ? bit : 0);
}

void grains_disc_cells_free(grains_sim *sim);

#endif
