/* The driving mechanisms of the paper, each a grains_driver and/or a wall rule
 * (wall_rules.h), each described once: its row of GRAINS_DRIVES below and its
 * grains_drive_desc in its own file under src/drivers/ (docs/extending.md).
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
 *     normal-reheat v' = R(v) + s f_n n, f_n uniform on [-1/2, 1/2]; while v'.n >= 0 (it
 *                   still moves outward, so it meets the wall again at once): v' = R(v') +
 *                   s f_n n with a new f_n. Each pass is one heating. The equation's
 *                   "v - 2 v_perp" then the text's "adding a random amount of velocity to
 *                   v_perp" (the centred f's normal component); it ends as vector-reheat does.
 *                   The wall presets' reading: the only one with a steady state whose q is
 *                   within 12% of the paper's three quoted values (docs/reproduce.md).
 *                 Every reading leaves the disk moving inward (v'.n < 0). normal,
 *                 normal-before and normal-reheat kick along n: with the central collisions and the
 *                 specular wall they conserve the angular momentum about the centre. The
 *                 vector readings' tangential part random-walks it, without bound: the gas
 *                 spins up and has no steady state (measured: docs/reproduce.md).
 *   wall-gaussian circle box: a thermal wall at temperature h: the disk leaves with a
 *                 Gaussian tangential component (variance h) and an inward normal
 *                 component from the flux-weighted (Rayleigh) law p(v) ~ v exp(-v^2/2h).
 *   poisson       each disk is kicked at its own Poisson times of rate 1/dt with the uniform
 *                 kick v += sqrt(h dt) f, the continuous-time counterpart of uniform heating
 *                 (no global step). The N processes superpose to one of rate N/dt whose
 *                 events pick a disk uniformly: one timed event, next at t + Exp(mean dt/N).
 *                 The centre-of-mass momentum is not removed (a kick is one disk's; removing
 *                 it would touch all N): it random-walks, <|P|^2> = N h t / 6, so the
 *                 centre of mass takes the fraction 1/N of the power in, h t / 12 in all,
 *                 never dissipated (collisions conserve P). The observers measure in the
 *                 centre-of-mass frame, where the power in is h/12 (1 - 1/N) per disk, the
 *                 same as uniform heating's after its removal. Periodic or circle box.
 *   none          free cooling.
 * Heatings are counted per disk kicked (a two-point event counts two); at the wall one per
 * kick, so a vector-reheat or normal-reheat contact with k re-heats counts 1 + k heatings
 * (the engine's wall_contacts counts it once; summary.json gives q_per_kick and
 * q_per_contact). */
#ifndef GRAINS_DRIVERS_H
#define GRAINS_DRIVERS_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <hdf5.h>

#include "grains/checkpoint.h"
#include "grains/rng.h"
#include "grains/sim.h"
#include "grains/wall_rules.h"

/* The drives: one row each, X(KIND, "name", descriptor). The order is the `drive`
 * parameter's (a contract: indices are stored in checkpoints); a new drive goes at the end.
 * From this list come grains_drive_kind, grains_drive_names and grains_drive_table. */
#define GRAINS_DRIVES(X)                                         \
    X(NONE, "none", grains_drive_none_desc)                      \
    X(UNIFORM, "uniform", grains_drive_uniform_desc)             \
    X(WALL, "wall", grains_drive_wall_desc)                      \
    X(WALL_GAUSSIAN, "wall-gaussian", grains_drive_wall_gaussian_desc) \
    X(CENTRAL_DISC, "central-disc", grains_drive_central_disc_desc) \
    X(TWO_POINT, "two-point", grains_drive_two_point_desc)       \
    X(POISSON, "poisson", grains_drive_poisson_desc)

typedef enum grains_drive_kind {
#define GRAINS_DRIVE_ENUM(kind, name, desc) GRAINS_DRIVE_##kind,
    GRAINS_DRIVES(GRAINS_DRIVE_ENUM)
#undef GRAINS_DRIVE_ENUM
    GRAINS_DRIVE_COUNT
} grains_drive_kind;

/* "none", "uniform", ..., NULL: the `drive` parameter's choices. */
extern const char *const grains_drive_names[GRAINS_DRIVE_COUNT + 1];

/* How the white-noise drives (uniform, poisson) kick a mixture's species (Barrat &
 * Trizac, Granular Matter 4, 57 (2002); docs/theory.md, "Mixtures"): equal in velocity,
 * v += sqrt(h dt) f for every disk (heating power m_i h/12 per disk of mass m_i), or
 * equal in momentum, m_i v += sqrt(h dt) f (power h/(12 m_i)). One species (m = 1): the
 * same kicks. */
typedef enum grains_kicks_kind { GRAINS_KICKS_VELOCITY = 0, GRAINS_KICKS_MOMENTUM = 1 } grains_kicks_kind;

typedef struct grains_drive_state {
    grains_drive_kind kind;
    grains_wall_kick wall_kick; /* the wall drive's reading (ignored by the others) */
    double h, dt, heat_radius;
    uint64_t steps;      /* timed events done */
    double next_event;   /* poisson: the time of the next kick */
    grains_rng rng;
    double *kick;        /* 2N scratch for the kicks of one step (allocated once) */
    uint64_t *marked;    /* with kick: one bit per disk (central-disc: the disks in its disc), all 0 between steps */
    int32_t *kicked;     /* with kick: N scratch indices (central-disc: the disks of one step) */
    grains_kicks_kind kicks; /* a mixture's kicks (default velocity; set from the run's parameters,
                                not a checkpoint field) */
} grains_drive_state;

/* What a drive's parameter check sees (resolved values). */
typedef struct grains_drive_check {
    grains_box_kind box;
    double size, h, dt, heat_radius;
} grains_drive_check;

/* One drive, described once (the run's resolve, its help and the docs read these). */
typedef struct grains_drive_desc {
    const char *doc;          /* one line: `grains run --help` and the README's drive list */
    unsigned boxes;           /* the boxes it runs in: GRAINS_BOXES_PERIODIC | GRAINS_BOXES_CIRCLE */
    grains_wall_kind wall;    /* the wall rule it is (ELASTIC: none, the `wall` parameter decides) */
    int uses_dt;              /* timed events every dt (on average): dt auto is resolved for it */
    int samples_at_steps;     /* samples at its heating steps instead of every sample_dt */
    int random_heatings;      /* its number of heatings in a time is random (a wall rule's always is):
                                 the error of q counts it as a Poisson number */
    double cell_occupancy;    /* default of cell_occupancy (auto raises it below phi = 9.8e-4: run.c) */
    int kick_scratch;         /* needs 2N doubles of scratch (grains_drive_state.kick) */
    const grains_driver_ops *ops;              /* NULL: none (the wall drives: their wall rule only) */
    const grains_driver_ops *ops_full_rebuild; /* the simple reference form (NULL: ops) */
    void (*init)(grains_drive_state *d, int32_t n); /* set-up after the common one (NULL: none) */
    /* checks of its own parameters (NULL: none): 0, or -1 with a one-line message */
    int (*check)(const grains_drive_check *c, char *err, size_t errlen);
    /* Its restart data beyond the fields every drive saves (kind, wall_kick, h, dt,
     * heat_radius, steps, rng: grains_drive_save): the members of grains_drive_state its
     * events change and nothing else restores (poisson: next_event), as checkpoint
     * fields (GRAINS_CKPT_FIELD(grains_drive_state, member)); NULL, 0: none. */
    const grains_ckpt_field *state_fields;
    size_t n_state_fields;
} grains_drive_desc;

#define GRAINS_BOXES_PERIODIC (1u << GRAINS_BOX_PERIODIC)
#define GRAINS_BOXES_CIRCLE (1u << GRAINS_BOX_CIRCLE)

#define GRAINS_DRIVE_DECLARE(kind, name, desc) extern const grains_drive_desc desc;
GRAINS_DRIVES(GRAINS_DRIVE_DECLARE)
#undef GRAINS_DRIVE_DECLARE

/* Indexed by grains_drive_kind. */
extern const grains_drive_desc *const grains_drive_table[GRAINS_DRIVE_COUNT];

/* One line per drive, "  name  (boxes) doc", for help texts. */
void grains_drives_print_help(FILE *stream);

int grains_drive_init(grains_drive_state *d, grains_drive_kind kind, double h, double dt,
                      double heat_radius, uint64_t seed, int32_t n);
/* A mixture's kicks (default after init: GRAINS_KICKS_VELOCITY). */
void grains_drive_set_kicks(grains_drive_state *d, grains_kicks_kind kicks);
/* The wall drive's reading (default after init: GRAINS_WALL_KICK_NORMAL). */
void grains_drive_set_wall_kick(grains_drive_state *d, grains_wall_kick kick);
/* One wall contact under d's reading: *v incoming, n the outward unit normal; returns the
 * number of heatings (kicks) made and leaves the outgoing velocity in *v. The wall driver
 * calls this; exposed for tests. */
int grains_drive_wall_kick(grains_drive_state *d, grains_vec2 n, grains_vec2 *v);
void grains_drive_free(grains_drive_state *d);

/* A drive writes and reads its own restart data: the fields every drive has and those of
 * its descriptor's state_fields, as checkpoint fields in group (checkpoint.h). Load
 * re-initialises d as a drive of kind (the run's, from its parameters) for n disks and
 * restores the saved fields; the group must hold exactly those fields, of that kind.
 * 0, or -1 (load: with a message naming the field). */
int grains_drive_save(const grains_drive_state *d, hid_t file, const char *group);
int grains_drive_load(grains_drive_state *d, grains_drive_kind kind, int32_t n, hid_t file, const char *group,
                      char *err, size_t errlen);
/* The timed driver to plug into a simulation ({NULL, NULL} for none, wall and
 * wall-gaussian: those drives are their wall rule, plugged into the wall slot,
 * wall_rules.h). grains_drive_timed_driver is the same (the name a run uses). */
grains_driver grains_drive_driver(grains_drive_state *d);
grains_driver grains_drive_timed_driver(grains_drive_state *d);
/* The same drive with every prediction rebuilt at every heating step (central-disc: the
 * unkicked disks too): the simple reference the incremental step is tested against. */
grains_driver grains_drive_driver_full_rebuild(grains_drive_state *d);

#endif
