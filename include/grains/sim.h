/* The event-driven simulation of N inelastic hard disks: its state and the
 * operations plugged into it.
 *
 * Event kinds (after DynamO's split):
 *   - pair interactions: inelastic hard-disk collisions (kinematics.h);
 *   - local objects: the circular wall, whose contacts go through the
 *     wall rule (elastic reflection by default);
 *   - global helpers: the cell list, whose crossings are internal events;
 *   - timed system events: the driver's heating steps and the samples.
 * A simulation is this state plus a timed driver, a wall rule and a list of observers;
 * the driver and the wall rule are independent slots (a run may have one of each).
 *
 * Lazy clocks: particle i stores its position at its own time t_i; it is
 * brought up to date only when it takes part in an event, so an event costs
 * O(1) particles plus the neighbours it is predicted against.
 * Predictions: each particle keeps one pair prediction (time, partner and
 * the partner's event counter when predicted) and one local prediction (cell
 * crossing or wall). A pair prediction is stale when the partner's counter
 * has moved on; stale ones are detected when they reach the top of the
 * calendar and are then recomputed (classic one-event-per-particle scheme).
 */
#ifndef GRAINS_SIM_H
#define GRAINS_SIM_H

#include <stddef.h>
#include <stdint.h>

#include "grains/calendar.h"
#include "grains/rng.h"
#include "grains/vec2.h"

typedef enum grains_box_kind { GRAINS_BOX_PERIODIC = 0, GRAINS_BOX_CIRCLE = 1 } grains_box_kind;

typedef struct grains_sim_config {
    int32_t n;               /* number of disks, >= 2 */
    double phi;              /* area fraction */
    double eta;              /* coefficient of normal restitution, [0, 1] */
    grains_box_kind box;
    double size;             /* periodic: side L; circle: radius R */
    double tc;               /* TC model (Luding & McNamara): a collision is elastic if either
                                partner collided less than tc ago; 0 = off */
    double init_temperature; /* initial <v^2>/2 */
    double sample_dt;        /* time between samples (ignored when the driver samples at its events) */
    uint64_t seed;
    double cell_occupancy;   /* target mean number of disks per cell (0: default) */
    int zero_angular_momentum; /* circle box: remove the rigid rotation of the initial
                                  velocities (angular momentum about the centre 0) */
    /* Rough disks (collision.h, collision_rule_rough): rough = 0 is the smooth disk of the
     * paper (no spins, today's code path); 1 gives every disk a spin, tangential
     * restitution beta (-1 < beta <= 1) and inertia I / (m r^2). Initial spins: uniform,
     * zero mean, scaled so that T_rot = I <w^2> = init_rotational_temperature (stream
     * "init-spins"; 0: at rest). */
    int rough;
    double beta, inertia, init_rotational_temperature;
    /* Viscoelastic restitution (collision.h, viscoelastic_restitution): 0 = eta for every
     * collision; 1 = e(g) with delta viscoelastic_delta, g the normal impact speed in units
     * of sqrt(init_temperature) (eta unused) */
    int viscoelastic;
    double viscoelastic_delta;
    /* A second species (docs/engine.md, "Mixtures"): disks [n - n2, n) have mass mass2 and
     * radius size2 times the first species' (mass 1); phi is the area fraction of all
     * disks. n2 = 0 (mass2, size2 unused): one species, today's bits. */
    int32_t n2;
    double mass2, size2;
} grains_sim_config;

struct grains_sim;

/* A driver: timed global events (heating steps). */
typedef struct grains_driver_ops {
    const char *name;
    /* Time of the next timed event after the current one (INFINITY: none). Called once at
     * start and after every apply. */
    double (*next_time)(void *self, const struct grains_sim *sim);
    /* Carry out the event at sim->time, changing velocities only through grains_sim_set_velocity. */
    void (*apply)(void *self, struct grains_sim *sim);
    /* 1 if apply changes every velocity: the engine then rebuilds all predictions at once and
     * predicts no further than the next event (all later predictions would be thrown away).
     * 0 for drivers that change some velocities and shift the rest (grains_sim_shift_velocity):
     * the shifted disks keep their predictions, so none may be cut at a horizon. */
    int changes_all;
    /* 1 if samples are taken at the driver's events (after apply) instead of every sample_dt. */
    int samples_at_events;
    /* Optional (NULL: none), for changes_all drivers whose event gives every disk i the
     * velocity w_i - mean (uniform heating): the event as apply carries it out, except that
     * instead of calling grains_sim_set_velocity for every disk it returns w (2 n values,
     * disk i's at 2 i, 2 i + 1, valid until the next call) and sets *mean. The engine then
     * sets the velocities in one pass with the step's predictions (the neighbour lists'
     * fused step), the same bits as apply's grains_sim_set_velocity calls in index order. */
    const double *(*new_velocities)(void *self, struct grains_sim *sim, grains_vec2 *mean);
} grains_driver_ops;

typedef struct grains_driver {
    const grains_driver_ops *ops;
    void *self;
} grains_driver;

/* A wall rule: what happens at a contact of a disk with the circle box's wall. */
typedef struct grains_wall_rule_ops {
    const char *name;
    /* Replace *v (incoming, v.n > 0) by the outgoing velocity; n is the outward unit normal.
     * Count heatings in sim->heatings; the engine counts the energy change. */
    void (*contact)(void *self, struct grains_sim *sim, int32_t i, grains_vec2 n, grains_vec2 *v);
} grains_wall_rule_ops;

typedef struct grains_wall_rule {
    const grains_wall_rule_ops *ops; /* NULL: elastic reflection */
    void *self;
} grains_wall_rule;

/* An observer: called on every collision, wall contact and sample. Any hook may be NULL. */
typedef struct grains_observer_ops {
    void (*on_collision)(void *self, const struct grains_sim *sim, int32_t i, int32_t j, double energy_lost);
    void (*on_wall)(void *self, const struct grains_sim *sim, int32_t i, double energy_in);
    void (*on_sample)(void *self, const struct grains_sim *sim);
} grains_observer_ops;

typedef struct grains_observer {
    const grains_observer_ops *ops;
    void *self;
} grains_observer;

#define GRAINS_MAX_OBSERVERS 16

/* Local event kinds of a particle. */
enum { GRAINS_LOCAL_NONE = 0, GRAINS_LOCAL_XPLUS, GRAINS_LOCAL_XMINUS, GRAINS_LOCAL_YPLUS,
       GRAINS_LOCAL_YMINUS, GRAINS_LOCAL_WALL };

/* One disk: what a neighbour scan reads of a neighbour (position, velocity, clock,
 * counter) and the disk's own pair prediction, in exactly one 64-byte cache line (the
 * array is 64-byte aligned): a neighbour costs one line fetch. What only the disk's own
 * events read is in grains_particle_local. */
typedef struct grains_particle {
    double x, y;          /* position at local time t (periodic: in [0, L); circle: centre at origin) */
    double vx, vy;
    double t;             /* local clock */
    double pair_time;     /* predicted pair event (absolute time) */
    uint32_t count;       /* velocity changes so far: invalidates predictions made with the old one */
    int32_t cell_next;    /* cell list link */
    int32_t partner;      /* -1 if none */
    uint32_t partner_count;
} grains_particle;
_Static_assert(sizeof(grains_particle) == 64, "grains_particle must fill one cache line");

/* The rest of a disk's state, read only at its own events. */
typedef struct grains_particle_local {
    double local_time;    /* predicted cell crossing or wall contact */
    double last_collision;/* for the TC model */
    int32_t cell;
    int32_t local_kind;
} grains_particle_local;

/* A cell of the cell list. Its first GRAINS_CELL_SLOTS disks sit in `slot`, so that a
 * neighbour scan gathers the disks of 9 cells with fixed-size copies and no branch per
 * cell (list walks end at unpredictable points: a mispredicted branch per cell); the
 * rest, present only in crowded cells, are on a list through grains_particle.cell_next. */
#define GRAINS_CELL_SLOTS 4
typedef struct grains_cell {
    int32_t slot[GRAINS_CELL_SLOTS]; /* slot[0 .. min(count, SLOTS) - 1]; the rest -1 */
    int32_t count;                   /* disks in the cell */
    int32_t overflow;                /* disks beyond the slots, -1 if none */
} grains_cell;

typedef enum grains_status { GRAINS_RUNNING = 0, GRAINS_DONE = 1, GRAINS_COLLAPSE = 2, GRAINS_STOPPED = 3 } grains_status;

struct grains_neighbours; /* the engine's neighbour lists for heating steps (src/engine/neighbour.h) */

typedef struct grains_sim {
    /* geometry and material */
    int32_t n;
    double radius, diameter, eta, tc; /* radius, diameter: the largest disk's (cells, lists, guards) */
    /* Species (grains_sim_species): disks [0, n1) are species 1 (mass 1, radius radius1),
     * [n1, n) species 2 (mass mass2, radius radius2). One species: n1 = n, radius1 =
     * radius, mixture = 0, and the engine takes its single-species paths. */
    int32_t n1;
    int mixture;          /* n1 < n: masses and per-pair contact distances are used */
    double radius1, radius2, mass2;
    grains_box_kind box;
    double size;          /* L or R */
    double wall_radius;   /* circle: R - r, the largest distance of a centre from the origin */
    double cell_width;    /* square cells */
    int32_t cells_per_side;
    double cell_origin;   /* periodic: 0; circle: -R */
    grains_cell *cells;   /* cells_per_side^2, row by row */

    grains_particle *p;        /* 64-byte aligned */
    grains_particle_local *loc;
    /* periodic box: how often disk i's stored position was wrapped, image[2 i] (x) and
     * image[2 i + 1] (y), +1 for each -L at a cell crossing through the box's edge
     * (stored x + L image is continuous); grains_sim_image gives the lab counts. An array
     * of its own, written at those crossings only (in grains_particle_local it made the
     * cache footprint of large runs larger: 0.9 of the speed at N = 1e5, measured) */
    int32_t *image;
    grains_calendar calendar;

    double time;
    double horizon;       /* predictions later than this are dropped (next full rebuild) */
    double sample_dt, next_sample_time, next_driver_time;

    grains_driver driver;
    grains_wall_rule wall_rule;
    grains_observer observers[GRAINS_MAX_OBSERVERS];
    int n_observers;

    /* set by drivers for the sake of their own bookkeeping */
    int32_t *dirty;       /* particles whose velocity a driver changed, to re-predict */
    uint8_t *is_dirty;
    int32_t n_dirty;
    int galilean_shift;   /* the driver's apply shifted every other disk (grains_sim_shift_velocity) */

    /* counters since the start */
    uint64_t events, collisions, wall_contacts, cell_crossings, stale_events, driver_events, samples;
    uint64_t overlaps;
    uint64_t tc_elastic;   /* collisions made elastic by the TC model */
    uint64_t heatings;     /* counted by drivers: one per kicked particle */
    double energy_lost, energy_in;
    double virial;         /* sum over collisions of |r_ij| * impulse (for the pressure) */
    double kinetic_energy; /* running sum of m v^2/2 (m = 1: one species), updated at every velocity change */

    /* collapse guard */
    uint64_t guard_window, guard_events;
    double guard_time;

    uint64_t next_progress_work;
    /* progress callback, every 2^16 units of work (an event: 1; a sample or a heating step of
     * every disk: N) (may be NULL); a non-zero return stops
     * grains_sim_advance with GRAINS_STOPPED (for checkpoints and signals). Stopping and
     * continuing never changes the trajectory. */
    int (*progress)(void *ctx, const struct grains_sim *sim);
    void *progress_ctx;

    grains_rng rng_init;   /* initial state */
    /* Heating steps that change every velocity (driver changes_all) in the periodic box
     * predict through neighbour lists with a skin (src/engine/neighbour.h): */
    int nbr_active;       /* the current step's predictions were made through the lists */
    struct grains_neighbours *nbr; /* built when first needed (NULL until then) */

    /* The co-moving frame (periodic box only; the argument: "the co-moving frame" in
     * src/engine/velocity.c). The engine's own state (p[i].x, y, vx, vy, the cells, every
     * prediction) is in a frame moving with velocity frame_u relative to the lab:
     *   lab velocity = stored + frame_u,
     *   lab position = stored + frame_x + frame_u (t - frame_t), wrapped into [0, L).
     * grains_sim_remove_cm_velocity changes frame_u only: a removal of the centre-of-mass
     * velocity costs O(1) instead of a shift of every disk. Readers outside the engine use
     * grains_sim_position / grains_sim_velocity (lab values); drivers give lab velocities
     * to grains_sim_set_velocity. Both 0 until the first such removal. */
    grains_vec2 frame_u;
    grains_vec2 frame_x;  /* in [0, L) */
    int32_t frame_image_x, frame_image_y; /* the wraps of frame_x: frame_x + L frame_image is continuous */
    double frame_t;
    int frame_moved;      /* 1 once frame_u or frame_x has been non-zero */
    struct grains_disc_cells *disc_cells; /* made when first needed (NULL until then) */
    /* A bound on every disk's stored |v|^2 while speed_bound_known, where it is used
     * (the predictions after a driver event that kicks some disks, src/engine/predict.c,
     * "Predictions within reach"): raised at every
     * collision, wall contact and grains_sim_shift_velocity, and for the driver's dirty
     * disks (grains_sim_set_velocity) before their predictions; forgotten (known = 0)
     * where velocities change otherwise (steps that change every velocity, repredict_all
     * after a state set by hand, init, a load) and every 64 driver events,
     * then found again by an O(N) pass when next needed (so it stays near the largest
     * speed). */
    double speed2_bound;
    int speed_bound_known;
    /* The first dirty disks (dirty[0 .. n_dirty_bound_raised - 1]) whose new speeds
     * grains_sim_kick_velocities has already raised speed2_bound for (the driver event's
     * own pass then starts after them); 0 at every driver event's start. */
    int32_t n_dirty_bound_raised;
    uint64_t kick_reach_scans; /* statistics (tests, bench): scans through the cells in reach */

    /* Rough disks (grains_sim_config.rough): w[i] the spin of disk i (z component of its
     * angular velocity, lab frame = engine frame), NULL for smooth disks; beta, inertia as
     * in the config (smooth: -1 and 0.5). Walls and drivers leave spins alone (kicks are
     * translational; the walls are smooth). kinetic_energy stays translational; the running
     * sum of I w^2 / 2 (I = inertia r^2, unit masses) is rotational_energy, and energy_lost
     * counts both parts of a collision's loss. */
    double *w;
    double beta, inertia, rotational_energy;
    /* Viscoelastic restitution: viscoelastic = 1 makes a collision's e =
     * viscoelastic_restitution(visco_delta, |g_n| visco_scale), visco_scale =
     * 1/sqrt(init_temperature) (tc still makes a collision elastic) */
    int viscoelastic;
    double visco_delta, visco_scale;
} grains_sim;

/* Build the initial state: disks placed uniformly at random without overlap (a melted
 * triangular lattice for dense states), velocities uniform with the centre-of-mass
 * velocity removed and scaled to init_temperature. Returns 0 or -1 with a message
 * (e.g. phi too high for n). */
int grains_sim_init(grains_sim *sim, const grains_sim_config *cfg, char *err, size_t errlen);
/* n zeroed particles, 64-byte aligned (free with free()). */
grains_particle *grains_particles_alloc(int32_t n);
void grains_sim_free(grains_sim *sim);

/* Plug in a driver (before the first advance), a wall rule and observers. A wall rule set
 * here takes the contacts even if the driver has a wall hook. */
void grains_sim_set_driver(grains_sim *sim, grains_driver driver);
void grains_sim_set_wall_rule(grains_sim *sim, grains_wall_rule rule);
int grains_sim_add_observer(grains_sim *sim, grains_observer obs);

/* Process events until `collisions` reaches collision_target or the time reaches
 * time_limit (INFINITY for none). Returns GRAINS_DONE or GRAINS_COLLAPSE (the event
 * rate diverged: many events without progress of simulated time). */
grains_status grains_sim_advance(grains_sim *sim, uint64_t collision_target, double time_limit);

/* Process events until one collision or wall contact has happened (for tests).
 * *i, *j: the particles (j = -1 for a wall contact). */
grains_status grains_sim_step_physical(grains_sim *sim, int32_t *i, int32_t *j);

/* Rebuild every prediction from scratch (after changing state by hand); each pair is
 * tested once. */
void grains_sim_repredict_all(grains_sim *sim);

/* Position of disk i at sim->time (does not change the state). */
/* (lab frame: with a moving co-moving frame, its displacement added and the result
 * wrapped into [0, L)) */
grains_vec2 grains_sim_position(const grains_sim *sim, int32_t i);
/* Image counts of disk i at sim->time (lab frame): grains_sim_position + L image is
 * continuous in time, the unwrapped position (periodic box; circle box: 0). */
void grains_sim_image(const grains_sim *sim, int32_t i, int32_t image[2]);
/* Velocity of disk i in the lab frame (the stored one plus the frame's). */
static inline grains_vec2 grains_sim_velocity(const grains_sim *sim, int32_t i)
{
    return vec2(sim->p[i].vx + sim->frame_u.x, sim->p[i].vy + sim->frame_u.y);
}

/* For drivers: give disk i a new (lab) velocity at sim->time. Its clock is brought up to
 * date, the energy change is added to energy_in, and it is re-predicted after the
 * driver's apply returns. */
void grains_sim_set_velocity(grains_sim *sim, int32_t i, grains_vec2 v);
/* For drivers: for q = 0 .. n - 1 in turn, disk i = idx[q] given the lab velocity
 * v_i + amp (kick[2 q], kick[2 q + 1]), v_i its lab velocity now: the same bits as
 * grains_sim_set_velocity for each in turn (the same operations in the same order), in
 * one pass that also raises the speed bound for them (sim->speed2_bound). Returns the
 * sum of the kicks amp kick[.], in that order. Energies of one species (m = 1): the
 * drive using it (central-disc) is not offered for mixtures. */
grains_vec2 grains_sim_kick_velocities(grains_sim *sim, const int32_t *idx, size_t n, const double *kick, double amp);

/* For drivers, periodic box: remove the centre-of-mass velocity u of all disks, every
 * lab velocity v -> v - u, in O(1): the co-moving frame's velocity changes by -u and no
 * disk is touched (a Galilean shift: no pair's contact time changes, and the cells move
 * with the frame, so no prediction does). u must be the centre-of-mass velocity at this
 * moment: the kinetic energy and energy_in change by -N |u|^2 / 2, which is exact then
 * (sum_i |v_i - u|^2 = sum_i |v_i|^2 - N |u|^2 when sum_i v_i = N u). In a circle box
 * (no frame: the wall is fixed in the lab) every disk is shifted instead. */
void grains_sim_remove_cm_velocity(grains_sim *sim, grains_vec2 u);
/* A lab position expressed in the engine's frame (stored coordinates), wrapped into
 * [0, L): where a lab-fixed region (central-disc's heated disc) sits among the cells. */
grains_vec2 grains_sim_lab_to_frame(const grains_sim *sim, grains_vec2 x);

/* For drivers that act on a lab-fixed disc (central-disc), periodic box: the disks that
 * may lie within radius r of the point c (in the engine's frame: grains_sim_lab_to_frame)
 * at sim->time, kept up to date at cell crossings, so that finding them costs in
 * proportion to them, not to the cells the disc covers (src/engine/disc_cells.h).
 * *maybe: a bitset (disk i: bit i % 64 of word i / 64, (n + 63) / 64 words) holding
 * every disk within r of c (and some near it: they need an exact test); *surely: those
 * of them that are within r of c by a margin (no test needed). Valid until the next
 * event. Returns 0, or -1 (out of memory, not the periodic box): the caller then scans
 * the cells. */
int grains_sim_disc_occupants(grains_sim *sim, grains_vec2 c, double r, const uint64_t **maybe,
                              const uint64_t **surely);

/* For drivers, after grains_sim_set_velocity(sim, i, ...) in apply: disk i will surely be
 * given a new velocity at the driver's next event (sim->next_driver_time as next_time
 * returns it) unless an event of its own changes it first (central-disc: a disk that
 * will still be in the disc then). Its new predictions then need not reach past that
 * event: a collision or crossing after it is not predicted, nor
 * scheduled. Why nothing is missed: until the next driver event every event of i that
 * can happen is predicted; a collision before it predicts i again in full, and at it i
 * is given a new velocity and predicted again. So the driver must stay plugged in until
 * then (or the caller rebuild every prediction: grains_sim_repredict_all). */
enum { GRAINS_DIRTY_UNTIL_NEXT_EVENT = 2 }; /* is_dirty[i]: changed, and again at the next driver event */
static inline void grains_sim_changes_again_at_next_event(grains_sim *sim, int32_t i)
{
    if (sim->is_dirty[i]) sim->is_dirty[i] = GRAINS_DIRTY_UNTIL_NEXT_EVENT;
}

/* For drivers whose event ends with a Galilean shift (the removal of the centre-of-mass
 * velocity; grains_sim_remove_cm_velocity does it in O(1) in the periodic box, this is
 * the circle box's form): disk i, not otherwise changed by this event, gets v - u (lab), where u is the same
 * for every disk of this event that is not given a velocity by grains_sim_set_velocity.
 * Every disk must get one of the two calls. Energies are counted as by
 * grains_sim_set_velocity, but the disk's pair predictions stay valid: a pair's contact
 * time depends only on the relative position and velocity, which a common shift leaves
 * unchanged (the argument: grains_engine_repredict_after_shift in src/engine/velocity.c); only its local
 * event (cell crossing, wall) is re-predicted. */
void grains_sim_shift_velocity(grains_sim *sim, int32_t i, grains_vec2 v);

/* Exact sums over all disks (lab frame): sum m v^2 / 2 and sum m v. */
double grains_sim_kinetic_energy_exact(const grains_sim *sim);
/* sum I w^2 / 2 over the disks (0 for smooth disks). */
double grains_sim_rotational_energy_exact(const grains_sim *sim);
grains_vec2 grains_sim_momentum(const grains_sim *sim);

/* Minimum-image separation r_i - r_j at sim->time. */
grains_vec2 grains_sim_separation(const grains_sim *sim, int32_t i, int32_t j);

/* Count pairs closer than their contact distance (1 - 1e-9), through the cell list, O(N):
 * checked at the end of every run (the O(N^2) count: the tests' ts_count_overlaps). */
uint64_t grains_sim_count_overlaps_fast(const grains_sim *sim);

/* Iteration over the disks of cell c:
 *   int32_t cur; for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur)) */
static inline int32_t grains_cell_next(const grains_sim *sim, int32_t c, int32_t j, int32_t *cur)
{
    const grains_cell *cell = &sim->cells[c];
    if (*cur < GRAINS_CELL_SLOTS) {
        int32_t in_slots = cell->count < GRAINS_CELL_SLOTS ? cell->count : GRAINS_CELL_SLOTS;
        if (++*cur < in_slots) return cell->slot[*cur];
        *cur = GRAINS_CELL_SLOTS;
        return cell->overflow;
    }
    return sim->p[j].cell_next;
}
static inline int32_t grains_cell_first(const grains_sim *sim, int32_t c, int32_t *cur)
{
    *cur = -1;
    return grains_cell_next(sim, c, -1, cur);
}

/* Species of disk i (0 or 1), its mass and radius. */
static inline int grains_sim_species(const grains_sim *sim, int32_t i) { return i >= sim->n1; }
static inline double grains_sim_mass(const grains_sim *sim, int32_t i) { return i >= sim->n1 ? sim->mass2 : 1.0; }
static inline double grains_sim_disk_radius(const grains_sim *sim, int32_t i)
{
    return i >= sim->n1 ? sim->radius2 : sim->radius1;
}
/* 1 if the species' radii differ: pair predictions then take each pair's contact distance
 * (a mixture of equal sizes takes the one-species scans and neighbour lists). */
static inline int grains_sim_sizes_differ(const grains_sim *sim) { return sim->radius1 != sim->radius2; }
/* The contact distance r_i + r_j of a pair. */
static inline double grains_sim_contact_distance(const grains_sim *sim, int32_t i, int32_t j)
{
    return sim->mixture ? grains_sim_disk_radius(sim, i) + grains_sim_disk_radius(sim, j) : sim->diameter;
}
/* Total mass (n in one species). */
static inline double grains_sim_total_mass(const grains_sim *sim)
{
    return sim->mixture ? (double)sim->n1 + (double)(sim->n - sim->n1) * sim->mass2 : (double)sim->n;
}

/* Box area (L^2 or pi R^2). */
double grains_sim_area(const grains_sim *sim);

#endif
