/* The driving mechanisms of the paper, each a grains_driver.
 *
 * All kicks use f: a vector whose components are independent and uniform on
 * [-1/2, 1/2], drawn from the driver's own named stream "drive".
 *   uniform       every dt every disk gets v += sqrt(h dt) f, then the centre-of-mass
 *                 velocity is removed (the paper's eq. (2)); periodic box.
 *   central-disc  the same, only for disks whose centre is within heat_radius of the
 *                 box centre; the centre-of-mass velocity of all disks is removed.
 *   two-point     every dt two distinct random disks get +sqrt(h dt) f and
 *                 -sqrt(h dt) f (Moon et al.): momentum is conserved.
 *   wall          circle box: at a wall contact the normal component is reflected and
 *                 an inward normal velocity sqrt(h) u is added, u uniform on [0, 1).
 *   wall-gaussian circle box: a thermal wall at temperature h: the disk leaves with a
 *                 Gaussian tangential component (variance h) and an inward normal
 *                 component from the flux-weighted (Rayleigh) law p(v) ~ v exp(-v^2/2h).
 *   none          free cooling.
 * Heatings are counted per disk kicked (a two-point event counts two). */
#ifndef GRAINS_DRIVERS_H
#define GRAINS_DRIVERS_H

#include <stdint.h>

#include "grains/rng.h"
#include "grains/sim.h"

typedef enum grains_drive_kind {
    GRAINS_DRIVE_NONE = 0,
    GRAINS_DRIVE_UNIFORM,
    GRAINS_DRIVE_WALL,
    GRAINS_DRIVE_WALL_GAUSSIAN,
    GRAINS_DRIVE_CENTRAL_DISC,
    GRAINS_DRIVE_TWO_POINT
} grains_drive_kind;

typedef struct grains_drive_state {
    grains_drive_kind kind;
    double h, dt, heat_radius;
    uint64_t steps;      /* timed events done */
    grains_rng rng;
    double *kick;        /* 2N scratch for the kicks of one step (allocated once) */
} grains_drive_state;

int grains_drive_init(grains_drive_state *d, grains_drive_kind kind, double h, double dt,
                      double heat_radius, uint64_t seed, int32_t n);
void grains_drive_free(grains_drive_state *d);
/* The driver to plug into a simulation ({NULL, NULL} for none). */
grains_driver grains_drive_driver(grains_drive_state *d);
/* The same drive with every prediction rebuilt at every heating step (central-disc: the
 * unkicked disks too): the simple reference the incremental step is tested against. */
grains_driver grains_drive_driver_full_rebuild(grains_drive_state *d);

#endif
