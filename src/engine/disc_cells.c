/* The occupants of a lab-fixed disc (disc_cells.h): cells classed against the disc,
 * bitsets of the disks in them kept at crossings (sim.c's process_cell_crossing).
 *
 * Why the classes are right. A disk's position at sim->time lies in its cell up to
 * round-off (its crossing would have been processed otherwise; margin = 1e-9 L, far
 * above round-off, as the cell scan of central_disc.c allows). Let the classes be made
 * for centre b and the disc now be at c, |c - b| <= slack (minimum image), radius r:
 *   - a disk within r of c is within r + slack of b, so its cell meets the disc of
 *     radius r + slack + margin around b: class MAYBE (nearest point of the cell);
 *   - a disk in a cell whose farthest corner is within r - slack - 3 margin of b (a
 *     square lies in a disc when its corners do) is within r - 2 margin of c, so the
 *     exact test (|x - c|^2 < r^2 in doubles, its round-off ~1e-16 L) says "inside":
 *     class SURELY, no test needed.
 * The nearest point and farthest corner are taken in the cell's minimum image about b
 * (|dx| and |dy| smallest: the image with the nearest point; a SURELY cell lies within
 * r < L / 2 of b in that image, which is then every one of its points' minimum image). */
#include "disc_cells.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"

void grains_disc_cells_free(grains_sim *sim)
{
    grains_disc_cells *dc = sim->disc_cells;
    if (!dc) return;
    free(dc->cell_class);
    free(dc->maybe);
    free(dc->surely);
    free(dc);
    sim->disc_cells = NULL;
}

static grains_disc_cells *disc_cells_get(grains_sim *sim)
{
    if (sim->disc_cells) return sim->disc_cells;
    grains_disc_cells *dc = calloc(1, sizeof *dc);
    if (!dc) return NULL;
    size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    dc->n = sim->n;
    dc->words = ((size_t)sim->n + 63) / 64;
    dc->cell_class = malloc(ncells);
    dc->maybe = malloc(dc->words * sizeof *dc->maybe);
    dc->surely = malloc(dc->words * sizeof *dc->surely);
    sim->disc_cells = dc;
    if (!dc->cell_class || !dc->maybe || !dc->surely) {
        grains_disc_cells_free(sim);
        return NULL;
    }
    return dc;
}

/* Class every cell against the disc (b, r), then every disk by its cell. */
static void disc_cells_make(grains_disc_cells *dc, const grains_sim *sim, grains_vec2 b, double r)
{
    const double L = sim->size, w = sim->cell_width, margin = 1e-9 * L;
    const int32_t m = sim->cells_per_side;
    dc->centre = b;
    dc->radius = r;
    dc->slack = 0.25 * w;
    const double out = r + dc->slack + margin, in = r - dc->slack - 3.0 * margin;
    for (int32_t cy = 0; cy < m; ++cy) {
        double dy = fabs(grains_minimum_image((cy + 0.5) * w - b.y, L));
        double near_y = dy > 0.5 * w ? dy - 0.5 * w : 0.0, far_y = dy + 0.5 * w;
        for (int32_t cx = 0; cx < m; ++cx) {
            double dx = fabs(grains_minimum_image((cx + 0.5) * w - b.x, L));
            double near_x = dx > 0.5 * w ? dx - 0.5 * w : 0.0, far_x = dx + 0.5 * w;
            unsigned cls = 0;
            if (near_x * near_x + near_y * near_y < out * out) cls |= GRAINS_DISC_CELL_MAYBE;
            if (in > 0.0 && far_x * far_x + far_y * far_y < in * in) cls |= GRAINS_DISC_CELL_SURELY;
            dc->cell_class[cx + cy * m] = (uint8_t)cls;
        }
    }
    memset(dc->maybe, 0, dc->words * sizeof *dc->maybe);
    memset(dc->surely, 0, dc->words * sizeof *dc->surely);
    for (int32_t i = 0; i < sim->n; ++i) grains_disc_cells_moved(dc, i, sim->loc[i].cell);
    dc->valid = 1;
    dc->builds++;
}

int grains_sim_disc_occupants(grains_sim *sim, grains_vec2 c, double r, const uint64_t **maybe,
                              const uint64_t **surely)
{
    if (sim->box != GRAINS_BOX_PERIODIC) return -1;
    grains_disc_cells *dc = disc_cells_get(sim);
    if (!dc) return -1;
    if (dc->valid && dc->radius == r) {
        double dx = grains_minimum_image(c.x - dc->centre.x, sim->size), dy = grains_minimum_image(c.y - dc->centre.y, sim->size);
        if (!(dx * dx + dy * dy <= dc->slack * dc->slack)) dc->valid = 0;
    } else
        dc->valid = 0;
    if (!dc->valid) disc_cells_make(dc, sim, c, r);
    *maybe = dc->maybe;
    *surely = dc->surely;
    return 0;
}
