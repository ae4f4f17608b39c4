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
 *   wall          circle box, the paper's eq. (3), v' = v - 2 v_perp + sqrt(h) f(t), with
 *                 its text "Heating occurs by adding a random amount of velocity to v_perp".
 *                 The two do not say the same, so the kick is a named reading (wall_kick,
 *                 grains_wall_kick). n is the outward unit normal at the contact, v the
 *                 incoming velocity (v.n > 0), R(v) = v - 2 (v.n) n its elastic reflection,
 *                 s = sqrt(h), f a fresh lab-frame kick (f_x, f_y uniform on [-1/2, 1/2]).
 *     normal        v' = R(v) - s u n, u uniform on [0, 1): an inward normal push only
 *                   (the text's reading; grains' behaviour before wall_kick existed).
 *     vector-abs    v' = R(v) + s f~, f~ = f with an outward normal part turned inward
 *                   (f~ = f - 2 (f.n) n when f.n > 0): the equation, with f's normal part
 *                   taken by magnitude inward; the tangential part f.t is kept.
 *     vector-reheat v' = R(v) + s f; while v'.n >= 0 (the disk still moves outward, so it
 *                   meets the wall again at once): v' = R(v') + s f with a new f. Each
 *                   pass is one heating. It ends: after R the normal part is -a <= 0 and
 *                   P(s f.n >= a) <= 1/2, so k extra passes have probability <= 2^-k (after
 *                   64 passes the normal part is taken by magnitude, never seen).
 *     normal-before v' = v + s f_n n with f_n uniform on [-1/2, 1/2], then the wall reflects
 *                   it: the normal part leaves inward with speed |v.n + s f_n|, the
 *                   tangential part is unchanged (the text's "adding ... to v_perp" with the
 *                   equation's centred f, the kick taken before the reflection; a kick that
 *                   reverses the disk means it turns back before reaching the wall).
 *     vector-before w = v + s f, then the wall reflects w: v' = w - 2 (w.n) n if w.n > 0,
 *                   else v' = w (the kick turned the disk back before the wall): normal
 *                   part -|w.n|, tangential part w.t. The equation with the kick taken
 *                   before the reflection, like normal-before with f's both components.
 *                 Every reading leaves the disk moving inward (v'.n < 0). normal and
 *                 normal-before kick along n: with the central collisions and the
 *                 specular wall they conserve the angular momentum about the centre. The
 *                 vector readings' tangential part random-walks it, without bound: the gas
 *                 spins up and has no steady state (measured: docs/reproduce.md).
 *   wall-gaussian circle box: a thermal wall at temperature h: the disk leaves with a
 *                 Gaussian tangential component (variance h) and an inward normal
 *                 component from the flux-weighted (Rayleigh) law p(v) ~ v exp(-v^2/2h).
 *   none          free cooling.
 * Heatings are counted per disk kicked (a two-point event counts two); at the wall one per
 * kick, so a vector-reheat contact with k re-heats counts 1 + k heatings (the engine's
 * wall_contacts counts it once). */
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

/* The wall drive's kick (see above); order = grains_wall_kick_names of the run. */
typedef enum grains_wall_kick {
    GRAINS_WALL_KICK_NORMAL = 0,
    GRAINS_WALL_KICK_VECTOR_ABS,
    GRAINS_WALL_KICK_VECTOR_REHEAT,
    GRAINS_WALL_KICK_NORMAL_BEFORE,
    GRAINS_WALL_KICK_VECTOR_BEFORE
} grains_wall_kick;

typedef struct grains_drive_state {
    grains_drive_kind kind;
    grains_wall_kick wall_kick; /* the wall drive's reading (ignored by the others) */
    double h, dt, heat_radius;
    uint64_t steps;      /* timed events done */
    grains_rng rng;
    double *kick;        /* 2N scratch for the kicks of one step (allocated once) */
} grains_drive_state;

int grains_drive_init(grains_drive_state *d, grains_drive_kind kind, double h, double dt,
                      double heat_radius, uint64_t seed, int32_t n);
/* The wall drive's reading (default after init: GRAINS_WALL_KICK_NORMAL). */
void grains_drive_set_wall_kick(grains_drive_state *d, grains_wall_kick kick);
/* One wall contact under d's reading: *v incoming, n the outward unit normal; returns the
 * number of heatings (kicks) made and leaves the outgoing velocity in *v. The wall driver
 * calls this; exposed for tests. */
int grains_drive_wall_kick(grains_drive_state *d, grains_vec2 n, grains_vec2 *v);
void grains_drive_free(grains_drive_state *d);
/* The driver to plug into a simulation ({NULL, NULL} for none). */
grains_driver grains_drive_driver(grains_drive_state *d);
/* The same drive with every prediction rebuilt at every heating step (central-disc: the
 * unkicked disks too): the simple reference the incremental step is tested against. */
grains_driver grains_drive_driver_full_rebuild(grains_drive_state *d);

#endif
