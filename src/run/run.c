/* A whole run of the engine: parameters, equilibration, measurement, outputs. */
#include "grains/run.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <signal.h>
#include <unistd.h>

#include "grains/analysis.h"
#include "grains/checkpoint.h"
#include "grains/datafile.h"

#include "grains/drivers.h"
#include "grains/gsd.h"
#include "grains/msd.h"
#include "grains/h5md.h"
#include "grains/observer_kind.h"
#include "grains/observers.h"
#include "grains/output.h"
#include "grains/rundir.h"
#include "grains/sample_view.h"
#include "grains/sampling.h"
#include "grains/sim.h"
#include "grains/theory.h"
#include "grains/util.h"

const char *const grains_box_names[] = {"periodic", "circle", NULL};
/* the order of grains_wall_kick (drivers.h) */
const char *const grains_wall_kick_names[] = {"normal", "vector-abs", "vector-reheat", "normal-before",
                                              "vector-before", "normal-reheat", NULL};
const char *const grains_init_angular_momentum_names[] = {"random", "zero", NULL};
const char *const grains_restitution_law_names[] = {"constant", "viscoelastic", NULL};
const char *const grains_kicks_names[] = {"velocity", "momentum", NULL};
/* '+' joins the names (a ',' would make a sweep SPEC's value a list); the ',' forms,
 * first spelled, stay accepted */
const char *const grains_outputs_names[] = {"h5,gsd,xyz", "h5", "h5,gsd", "h5,xyz", "h5+gsd+xyz", "h5+gsd", "h5+xyz", NULL};

#define P(field) offsetof(grains_run_params, field)

/* the root attribute of a checkpoint holding the CRC-32 of everything else in it */
#define CHECKPOINT_CRC_ATTR GRAINS_CK_ATTR_CRC
const grains_param_spec grains_run_param_table[] = {
    {"n", GRAINS_PARAM_INT, P(n), "350", 2, 1e8, NULL, "", "number of disks", 0, NULL},
    {"phi", GRAINS_PARAM_DOUBLE, P(phi), "0.02", 1e-9, 0.9, NULL, "", "area fraction N pi r^2 / A (sets the radius r)", 0, NULL},
    {"eta", GRAINS_PARAM_DOUBLE, P(eta), "0.8", 0.0, 1.0, NULL, "", "coefficient of normal restitution", 0, NULL},
    {"box", GRAINS_PARAM_CHOICE, P(box), "periodic", 0, 0, grains_box_names, "", "periodic square box or circular box with a hard wall", 0, NULL},
    {"size", GRAINS_PARAM_DOUBLE, P(size), "auto", 1e-6, 1e9, NULL, "length", "periodic: side L (auto = 2); circle: radius R (auto = 1)", 1, NULL},
    {"drive", GRAINS_PARAM_CHOICE, P(drive), "none", 0, 0, grains_drive_names, "", "driving mechanism (none = free cooling; the drives: grains run --help, README)", 0, NULL},
    {"seed", GRAINS_PARAM_INT, P(seed), "1", 0, 9.2e18, NULL, "", "seed of every random stream of the run", 0, NULL},
    {"equilibrate", GRAINS_PARAM_DOUBLE, P(equilibrate), "10", 0, 1e12, NULL, "collisions per particle", "length of the unmeasured start", 0, NULL},
    {"measure", GRAINS_PARAM_DOUBLE, P(measure), "100", 1e-9, 1e12, NULL, "collisions per particle", "length of the measured part", 0, NULL},
    {"sample_dt", GRAINS_PARAM_DOUBLE, P(sample_dt), "auto", 1e-12, 1e12, NULL, "time", "sample_clock = time: the time between samples (given, it makes sample_clock auto the time clock; auto: sample_free_times Enskog mean free times at init_temperature, the collisions clock's first interval)", 1, NULL},
    {"tc", GRAINS_PARAM_DOUBLE, P(tc), "0", 0, 1e12, NULL, "time", "TC model: a collision is elastic if either disk collided less than tc ago (0 = off)", 0, NULL},
    {"h", GRAINS_PARAM_DOUBLE, P(h), "1", 0, 1e12, NULL, "velocity^2 / time (wall: velocity^2)", "heating strength", 0, NULL},
    {"dt", GRAINS_PARAM_DOUBLE, P(dt), "auto", 1e-12, 1e12, NULL, "time", "heating interval of uniform, central-disc and two-point, mean interval between one disk's kicks of poisson (auto: about half a collision in the whole system per step, from the Enskog rate at the expected steady temperature)", 1, NULL},
    {"wall_kick", GRAINS_PARAM_CHOICE, P(wall_kick), "normal", 0, 0, grains_wall_kick_names, "", "wall: the reading of the paper's kick v' = v - 2 v_perp + sqrt(h) f (normal: inward normal push sqrt(h) u, u in [0,1); vector-abs: + sqrt(h) f, f's outward normal part turned inward; vector-reheat: + sqrt(h) f, an outward result is reflected and kicked again, each kick a heating; normal-before: sqrt(h) f_n added to the incoming normal part, then reflected; vector-before: sqrt(h) f added to the incoming velocity, then reflected; normal-reheat: sqrt(h) f_n added along the normal after the reflection, an outward result is reflected and kicked again, each kick a heating; exact rules in docs/reproduce.md)", 0, NULL},
    {"wall", GRAINS_PARAM_CHOICE, P(wall), "auto", 0, 0, grains_wall_names, "", "circle box: the wall rule, independent of the timed drive (auto: the drive's, heated for wall, thermal for wall-gaussian, else elastic; heated: drive = wall's kick, read by wall_kick; thermal: drive = wall-gaussian's thermal wall at temperature h). E.g. drive = two-point with wall = heated", 0, NULL},
    {"heat_radius", GRAINS_PARAM_DOUBLE, P(heat_radius), "auto", 1e-9, 1e9, NULL, "length", "central-disc: radius of the heated disc (auto = L/4)", 1, NULL},
    {"init_temperature", GRAINS_PARAM_DOUBLE, P(init_temperature), "1", 1e-300, 1e300, NULL, "velocity^2", "initial <v^2>/2", 0, NULL},
    {"init_angular_momentum", GRAINS_PARAM_CHOICE, P(init_angular_momentum), "random", 0, 0, grains_init_angular_momentum_names, "", "circle box: random keeps the angular momentum about the centre that the random initial velocities carry; zero removes their rigid rotation (L = 0) before scaling to init_temperature. Collisions, walls and radial wall kicks conserve L", 0, NULL},
    {"snapshot_every", GRAINS_PARAM_DOUBLE, P(snapshot_every), "0", 0, 1e300, NULL, "time", "snapshots of positions and velocities every this much time of the measurement (0: only the final state)", 0, NULL},
    {"max_snapshots", GRAINS_PARAM_INT, P(max_snapshots), "100", 0, 1e6, NULL, "", "at most this many snapshots besides the final one", 0, NULL},
    {"cell_occupancy", GRAINS_PARAM_DOUBLE, P(cell_occupancy), "auto", 0.01, 100, NULL, "disks per cell", "target mean occupancy of the cell list, speed only: trajectories differ at round-off level, statistics do not (auto: 0.3 for uniform and central-disc, whose every heating step rebuilds all predictions, else 1; below phi = 9.8e-4 raised to pi/(3200 phi), cells 1/20 of the mean free path wide, at most 10)", 1, NULL},
    {"sample_clock", GRAINS_PARAM_CHOICE, P(sample_clock), "auto", 0, 0, grains_sample_clock_names, "", "when velocities are sampled (auto: collisions, or time if sample_dt is given): collisions, every sample_free_times mean free times at the current temperature (follows the gas as it heats or cools); time, every sample_dt; steps, every heating step of uniform and central-disc (the paper's convention). Stepping drives sample at the first heating step at or after each tick", 0, NULL},
    {"sample_free_times", GRAINS_PARAM_DOUBLE, P(sample_free_times), "1", 1e-3, 1e6, NULL, "mean free times", "sample_clock = collisions: Enskog mean free times 1/omega(T) between velocity samples, T the current temperature", 0, NULL},
    {"spatial_free_times", GRAINS_PARAM_DOUBLE, P(spatial_free_times), "auto", 0, 1e9, NULL, "mean free times", "mean free times at the current temperature between samples of N_6r and the largest cluster (taken at the first velocity sample at or after each tick); 0: at every velocity sample, the largest cluster at every 4th (auto: 4 with sample_clock = collisions, else 0)", 1, NULL},
    {"outputs", GRAINS_PARAM_CHOICE, P(outputs), "h5+gsd+xyz", 0, 0, grains_outputs_names, "", "the files of the snapshots: data.h5 always (the analysis reads it), trajectory.gsd (gsd) and snapshots.xyz, snapshot.xyz (xyz) when named, joined by + (or ,, but not in a sweep SPEC, where a comma makes a list); h5 alone stores no snapshot twice. Output only: not part of a sweep run's statepoint", 0, NULL},
    {"beta", GRAINS_PARAM_DOUBLE, P(beta), "-1", -1, 1, NULL, "", "rough disks: tangential restitution of the contact velocity, g_t' = -beta g_t (-1: smooth, the paper's disks, no spins; 1: perfectly rough). Spins start with I <w^2> = init_temperature; kicks are translational and the walls smooth (spins untouched: docs/theory.md)", 0, "beta"},
    {"inertia", GRAINS_PARAM_DOUBLE, P(inertia), "0.5", 1e-6, 1, NULL, "", "rough disks: moment of inertia I / (m r^2) (0.5: a uniform disk); used when beta > -1", 0, "inertia"},
    {"restitution_law", GRAINS_PARAM_CHOICE, P(restitution_law), "constant", 0, 0, grains_restitution_law_names, "", "constant: every collision's normal restitution is eta; viscoelastic: e(g) = 1 - delta g^(1/5) + (3/5) delta^2 g^(2/5) of the normal impact speed g in units of sqrt(init_temperature), held at 7/12 beyond delta g^(1/5) = 5/6 (eta unused; docs/theory.md)", 0, "restitution_law"},
    {"init_rotational_temperature", GRAINS_PARAM_DOUBLE, P(init_rotational_temperature), "auto", 0, 1e300, NULL, "velocity^2", "rough disks: the initial T_rot = I <w^2> of the spins (uniform, zero mean; 0: at rest; auto: init_temperature, equipartition)", 1, "beta"},
    {"viscoelastic_delta", GRAINS_PARAM_DOUBLE, P(viscoelastic_delta), "0.05", 0, 10, NULL, "", "restitution_law = viscoelastic: delta of e(g)", 0, "viscoelastic_delta"},
    {"n2", GRAINS_PARAM_INT, P(n2), "0", 0, 1e8, NULL, "", "how many of the n disks are of a second species (0: one species; docs/engine.md, \"Mixtures\"): the last n2 by index", 0, "n2"},
    {"mass2", GRAINS_PARAM_DOUBLE, P(mass2), "1", 1e-6, 1e6, NULL, "", "mass of the second species relative to the first (mass 1)", 0, "mass2"},
    {"size2", GRAINS_PARAM_DOUBLE, P(size2), "1", 1e-3, 1e3, NULL, "", "radius of the second species relative to the first; phi is the area fraction of all disks", 0, "size2"},
    {"kicks", GRAINS_PARAM_CHOICE, P(kicks), "velocity", 0, 0, grains_kicks_names, "", "a mixture under drive = uniform or poisson: kicks equal in velocity (v += sqrt(h dt) f for every disk: heating power m_i h/12) or in momentum (m_i v += sqrt(h dt) f: power h/(12 m_i)), the two white-noise heatings of Barrat & Trizac, Granular Matter 4, 57 (2002); one species: the same kicks", 0, "kicks"},
    {NULL, 0, 0, NULL, 0, 0, NULL, NULL, NULL, 0, NULL},
};
#undef P

void grains_run_params_defaults(grains_run_params *p)
{
    char err[GRAINS_ERR_LEN];
    memset(p, 0, sizeof *p);
    if (grains_params_apply_defaults(grains_run_param_table, p, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains: bad default: %s", err);
        abort();
    }
}

typedef struct geometry {
    double area, radius, density;
} geometry;

/* cell_occupancy = auto: the drive's default (1; 0.3 for uniform and central-disc, whose
 * every heating step rebuilds all predictions: bench_heating, README), raised in dilute
 * gases so that a cell is at least a twentieth of the mean free path lambda = 1 / (sqrt(8)
 * n r) wide (2D hard disks; n = N / A): n w^2 >= n lambda^2 / 400 = pi / (3200 phi), with
 * n (2r)^2 = 4 phi / pi. So phi >= pi / 3200 = 9.8e-4 keeps the drive's default (and every
 * preset above that density its runs, to the bit); below, a disk crossed a cell ~1 disk
 * spacing wide dozens of times per free flight (collapse/q1 at phi = 1.25e-4: 70 events
 * per collision; docs/performance.md, session 7). At most 10 (beyond, the 3x3 cells'
 * pair scans cost more than the crossings saved: measured there) and, in the periodic
 * box, at most N / 20 (it needs 4 cells a side). */
static double auto_cell_occupancy(const grains_run_params *p, double drive_default)
{
    double dilute = GRAINS_PI / (3200.0 * p->phi);
    if (dilute > 10.0) dilute = 10.0;
    if (p->box == GRAINS_BOX_PERIODIC && dilute > (double)p->n / 20.0) dilute = (double)p->n / 20.0;
    return dilute > drive_default ? dilute : drive_default;
}

static geometry geometry_of(const grains_run_params *p)
{
    geometry g;
    if (p->box == GRAINS_BOX_PERIODIC) {
        g.area = p->size * p->size;
        g.radius = sqrt(p->phi * g.area / (GRAINS_PI * (double)p->n));
    } else {
        g.area = GRAINS_PI * p->size * p->size;
        g.radius = p->size * sqrt(p->phi / (double)p->n);
    }
    g.density = (double)p->n / g.area;
    return g;
}

/* Samples (and heating steps, at which uniform and central-disc sample) cost O(N)
 * each: a run may take at most this many per collision per disk, checked when a run
 * starts (estimated) and while it runs. The estimate at resolve uses the Enskog
 * collision rate at init_temperature; a cooling gas collides ever more slowly, so it
 * is a lower bound of the samples of a free-cooling run. */
#define GRAINS_MAX_SAMPLES_PER_COLLISION 3000.0
#define GRAINS_SAMPLES_FREE 100000.0 /* a run may always take this many */

static int check_sampling_can_finish(const grains_run_params *p, geometry g, char *err, size_t errlen)
{
    if (p->sample_clock == GRAINS_SAMPLE_CLOCK_COLLISIONS) {
        /* it takes 1 / sample_free_times samples per mean free time, whatever the steps;
         * but heating steps (each O(N) for uniform) far more frequent than the automatic
         * dt's (about N/2 per collision per disk) would not let the run advance either */
        if (!grains_drive_table[p->drive]->samples_at_steps || isnan(p->dt)) return 0;
        double mean_free_time = 1.0 / grains_enskog_collision_rate(g.density, 2.0 * g.radius, p->phi, p->init_temperature);
        double steps = mean_free_time / p->dt, limit = fmax(GRAINS_MAX_SAMPLES_PER_COLLISION, 500.0 * (double)p->n);
        if (steps > limit && (p->equilibrate + p->measure) * steps > GRAINS_SAMPLES_FREE) {
            snprintf(err, errlen, "parameter 'dt': %g gives about %.3g heating steps per collision per disk (the mean "
                     "free time at init_temperature is %.3g), more than %g: the run would hardly advance; raise dt",
                     p->dt, steps, mean_free_time, limit);
            return -1;
        }
        return 0;
    }
    int stepping = grains_drive_table[p->drive]->samples_at_steps;
    int at_steps = stepping && p->sample_clock == GRAINS_SAMPLE_CLOCK_STEPS;
    const char *name = at_steps ? "dt" : "sample_dt";
    /* (the time clock of a stepping drive samples at most at every step) */
    double interval = at_steps ? p->dt : stepping ? fmax(p->sample_dt, p->dt) : p->sample_dt;
    if (isnan(interval)) return 0; /* dt auto: half a collision in the system per step */
    double mean_free_time =
        1.0 / grains_enskog_collision_rate(g.density, 2.0 * g.radius, p->phi, p->init_temperature);
    double per_collision = mean_free_time / interval;
    double samples = (p->equilibrate + p->measure) * per_collision;
    if (per_collision > GRAINS_MAX_SAMPLES_PER_COLLISION && samples > GRAINS_SAMPLES_FREE) {
        snprintf(err, errlen, "parameter '%s': %g gives about %.3g samples per collision per disk (the mean free "
                 "time at init_temperature is %.3g), more than %g: the run would hardly advance; raise %s",
                 name, interval, per_collision, mean_free_time, GRAINS_MAX_SAMPLES_PER_COLLISION, name);
        return -1;
    }
    return 0;
}

int grains_run_params_resolve(grains_run_params *p, char *err, size_t errlen)
{
    if (isnan(p->size)) p->size = p->box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0;
    const grains_drive_desc *drive = grains_drive_table[p->drive];
    if (!(drive->boxes & (1u << p->box))) {
        if (drive->boxes == GRAINS_BOXES_CIRCLE)
            snprintf(err, errlen, "parameter 'drive': '%s' heats at the circular wall and needs box = circle",
                     grains_drive_names[p->drive]);
        else
            snprintf(err, errlen, "parameter 'drive': '%s' needs box = %s", grains_drive_names[p->drive],
                     grains_box_names[drive->boxes == GRAINS_BOXES_PERIODIC ? GRAINS_BOX_PERIODIC : GRAINS_BOX_CIRCLE]);
        return -1;
    }
    /* the wall rule: the drive's own (wall, wall-gaussian) or the `wall` parameter's */
    if (p->wall == GRAINS_WALL_AUTO) p->wall = (int)drive->wall;
    if (drive->wall != GRAINS_WALL_ELASTIC && p->wall != (int)drive->wall) {
        snprintf(err, errlen, "parameter 'wall': '%s' contradicts drive = %s (which is the %s wall): leave wall = auto "
                 "or choose a timed drive", grains_wall_names[p->wall], grains_drive_names[p->drive],
                 grains_wall_names[drive->wall]);
        return -1;
    }
    if (p->wall != GRAINS_WALL_ELASTIC && p->box != GRAINS_BOX_CIRCLE) {
        snprintf(err, errlen, "parameter 'wall': '%s' needs box = circle (the periodic box has no wall)",
                 grains_wall_names[p->wall]);
        return -1;
    }
    if (p->wall_kick != GRAINS_WALL_KICK_NORMAL && p->wall != GRAINS_WALL_HEATED) {
        snprintf(err, errlen, "parameter 'wall_kick': '%s' is a reading of drive = wall (or wall = heated), not of "
                 "drive = %s with wall = %s", grains_wall_kick_names[p->wall_kick], grains_drive_names[p->drive],
                 grains_wall_names[p->wall]);
        return -1;
    }
    if (p->init_angular_momentum != 0 && p->box != GRAINS_BOX_CIRCLE) {
        snprintf(err, errlen, "parameter 'init_angular_momentum': 'zero' needs box = circle");
        return -1;
    }
    if (p->n2 >= p->n) {
        snprintf(err, errlen, "parameter 'n2': %lld is not below n = %lld (n2 of the n disks are of the second species)",
                 (long long)p->n2, (long long)p->n);
        return -1;
    }
    if (p->n2 > 0 && p->drive != GRAINS_DRIVE_NONE && p->drive != GRAINS_DRIVE_UNIFORM && p->drive != GRAINS_DRIVE_POISSON) {
        snprintf(err, errlen, "parameter 'n2': a mixture runs with drive = none, uniform or poisson, not %s "
                 "(docs/engine.md, \"Mixtures\")", grains_drive_names[p->drive]);
        return -1;
    }
    if (p->n2 > 0 && p->wall != GRAINS_WALL_ELASTIC) {
        snprintf(err, errlen, "parameter 'n2': a mixture's wall is elastic, not %s (docs/engine.md, \"Mixtures\")",
                 grains_wall_names[p->wall]);
        return -1;
    }
    if (p->drive != GRAINS_DRIVE_NONE && p->h <= 0.0) {
        snprintf(err, errlen, "parameter 'h': drive '%s' needs h > 0", grains_drive_names[p->drive]);
        return -1;
    }
    if (p->wall != GRAINS_WALL_ELASTIC && p->h <= 0.0) {
        snprintf(err, errlen, "parameter 'h': wall '%s' needs h > 0", grains_wall_names[p->wall]);
        return -1;
    }
    /* collision counts are 64-bit integers: n x length / 2 must fit, with room to add them */
    if (p->equilibrate * (double)p->n / 2.0 > 0x1p62 || p->measure * (double)p->n / 2.0 > 0x1p62) {
        snprintf(err, errlen, "parameter '%s': %g collisions per particle of %lld disks is more than 2^62 collisions",
                 p->equilibrate > p->measure ? "equilibrate" : "measure", fmax(p->equilibrate, p->measure),
                 (long long)p->n);
        return -1;
    }
    /* snapshots are kept in memory until the end: (max_snapshots + 1) frames of 4 n doubles */
    if (p->snapshot_every > 0.0 && ((double)p->max_snapshots + 1.0) * (double)p->n * 32.0 > 0x1p32) {
        snprintf(err, errlen, "parameter 'max_snapshots': %lld snapshots of %lld disks need %.3g GB of memory, "
                 "more than 4.3 GB", (long long)p->max_snapshots, (long long)p->n,
                 ((double)p->max_snapshots + 1.0) * (double)p->n * 32.0 / 1e9);
        return -1;
    }
    geometry g = geometry_of(p);
    if (p->box == GRAINS_BOX_CIRCLE && g.radius >= p->size) {
        snprintf(err, errlen, "parameter 'phi': disks larger than the box");
        return -1;
    }
    double s = 2.0 * g.radius;
    if (p->sample_clock == GRAINS_SAMPLE_CLOCK_AUTO)
        p->sample_clock = isnan(p->sample_dt) ? GRAINS_SAMPLE_CLOCK_COLLISIONS : GRAINS_SAMPLE_CLOCK_TIME;
    if (p->sample_clock == GRAINS_SAMPLE_CLOCK_STEPS && !drive->samples_at_steps) {
        snprintf(err, errlen, "parameter 'sample_clock': 'steps' samples at heating steps, which drive '%s' has not "
                 "(uniform and central-disc have them)", grains_drive_names[p->drive]);
        return -1;
    }
    if (isnan(p->spatial_free_times)) p->spatial_free_times = p->sample_clock == GRAINS_SAMPLE_CLOCK_COLLISIONS ? 4.0 : 0.0;
    if (isnan(p->sample_dt))
        p->sample_dt = (p->sample_clock == GRAINS_SAMPLE_CLOCK_COLLISIONS ? p->sample_free_times : 1.0) /
                       grains_enskog_collision_rate(g.density, s, p->phi, p->init_temperature);
    if (isnan(p->heat_radius)) p->heat_radius = 0.25 * p->size;
    if (isnan(p->init_rotational_temperature)) p->init_rotational_temperature = p->init_temperature;
    if (isnan(p->cell_occupancy)) p->cell_occupancy = auto_cell_occupancy(p, drive->cell_occupancy);
    if (drive->check) {
        grains_drive_check dc = {.box = (grains_box_kind)p->box, .size = p->size, .h = p->h, .dt = p->dt,
                                 .heat_radius = p->heat_radius};
        if (drive->check(&dc, err, errlen) != 0) return -1;
    }
    if (check_sampling_can_finish(p, g, err, errlen) != 0) return -1;
    if (isnan(p->dt)) {
        /* Expected steady temperature of uniform heating: power in per disk h/12
         * (<f^2> = 1/6, (1 - 1/N) neglected) balances the Haff loss (1 - eta^2) omega T / 2. */
        double T = p->init_temperature;
        if (p->eta < 1.0) {
            double w1 = grains_enskog_collision_rate(g.density, s, p->phi, 1.0);
            T = pow(p->h / (6.0 * (1.0 - p->eta * p->eta) * w1), 2.0 / 3.0);
        }
        p->dt = 1.0 / ((double)p->n * grains_enskog_collision_rate(g.density, s, p->phi, T));
        /* a heating far too weak for the initial temperature: the first step would
         * come long after the whole run (estimated at init_temperature) is over */
        double run_time =
            (p->equilibrate + p->measure) / grains_enskog_collision_rate(g.density, s, p->phi, p->init_temperature);
        if (drive->uses_dt && !(p->dt < 1e3 * run_time)) {
            snprintf(err, errlen, "parameter 'h': %g is too weak for init_temperature = %g: the automatic heating "
                     "step dt = %.3g is longer than the whole run (about %.3g); raise h or set dt", p->h,
                     p->init_temperature, p->dt, run_time);
            return -1;
        }
    }
    if (p->drive == GRAINS_DRIVE_NONE && p->wall == GRAINS_WALL_ELASTIC && p->eta == 1.0) {
        /* elastic, undriven: the temperature stays init_temperature, so the length of
         * the measurement is known (measure mean free times) */
        double run_time = p->measure / grains_enskog_collision_rate(g.density, s, p->phi, p->init_temperature);
        /* (the collisions clock samples at the measurement's start: never none) */
        if (p->sample_clock != GRAINS_SAMPLE_CLOCK_COLLISIONS && p->sample_dt > 10.0 * run_time) {
            snprintf(err, errlen, "parameter 'sample_dt': %g is longer than the whole measurement (about %.3g at "
                     "eta = 1): no sample would be taken; lower sample_dt or raise measure", p->sample_dt, run_time);
            return -1;
        }
    }
    return 0;
}

/* ---- progress ---------------------------------------------------------------- */

typedef struct progress_state {
    double start_wall, last_print;
    uint64_t start_events, target_collisions, start_collisions;
    const char *phase;
} progress_state;

static int print_progress(void *ctx, const grains_sim *sim)
{
    progress_state *ps = ctx;
    double t = grains_now_seconds();
    if (t - ps->last_print < 0.5) return 0;
    ps->last_print = t;
    double rate = (double)(sim->events - ps->start_events) / (t - ps->start_wall);
    double done = 100.0 * (double)(sim->collisions - ps->start_collisions) /
                  (double)(ps->target_collisions - ps->start_collisions);
    /* the time left at the phase's mean collision rate so far (shown once 1% is done) */
    char eta[48] = "";
    double elapsed = t - ps->start_wall;
    if (done >= 1.0 && done < 100.0 && elapsed > 0.0) {
        double left = elapsed * (100.0 - done) / done;
        if (left < 3600.0) snprintf(eta, sizeof eta, "  ETA %d:%02d", (int)(left / 60.0), (int)fmod(left, 60.0));
        else snprintf(eta, sizeof eta, "  ETA %dh%02d", (int)(left / 3600.0), (int)fmod(left / 60.0, 60.0));
    }
    fprintf(stderr, "\r%s: t = %.6g  %.3g events/s  T = %.4g  %5.1f%%%s   ", ps->phase, sim->time, rate,
            sim->kinetic_energy / sim->n, done, eta);
    fflush(stderr);
    return 0;
}

/* ---- outputs ----------------------------------------------------------------- */

/* The observer kinds of a run (observer_kind.h), one line each. The run creates,
 * attaches, checkpoints, writes and frees them through this table and knows none of
 * their fields. Their results go into data.h5 in this order, which fixes the file's
 * bytes: append new kinds at the end. */
const grains_observer_kind *const grains_run_observer_kinds[] = {
    &grains_velocity_observer_kind,
    &grains_timeseries_observer_kind,
    &grains_spatial_observer_kind,
    &grains_neighbour_observer_kind,
    &grains_cluster_observer_kind,
    &grains_snapshot_observer_kind,
    &grains_free_flight_observer_kind,
    &grains_collision_loss_observer_kind,
    &grains_msd_observer_kind,
    &grains_rotation_observer_kind,
    &grains_species_observer_kind,
    NULL,
};
#define RUN_OBSERVER_KINDS (sizeof grains_run_observer_kinds / sizeof *grains_run_observer_kinds - 1)
_Static_assert(RUN_OBSERVER_KINDS <= GRAINS_MAX_OBSERVERS, "more observer kinds than the engine takes");

/* The observers of a run: self[k] is the object of kind grains_run_observer_kinds[k];
 * view: the state at each sample, computed once for all of them (sample_view.h). */
typedef struct run_observers {
    void *self[RUN_OBSERVER_KINDS];
    grains_sample_view view;
    /* each kind's engine hooks without on_sample, which the sampler calls by its clock */
    grains_observer_ops hooks[RUN_OBSERVER_KINDS];
    grains_sampler sampler;
} run_observers;

/* The observer of a kind of the table (the summary reads a few of their results). */
static void *run_observer(const run_observers *o, const grains_observer_kind *kind)
{
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k)
        if (grains_run_observer_kinds[k] == kind) return o->self[k];
    return NULL;
}

/* Snapshots as extended XYZ (read by OVITO and ASE), one frame per snapshot: all of
 * them in snapshots.xyz, the final state alone in snapshot.xyz. Species X: ASE's
 * placeholder symbol (atomic number 0, mass 1 as the disks'); id: the disk's index.
 * The velocities twice, as each tool reads them: velo (OVITO's Velocity) and momenta
 * (ASE's, whose get_velocities() is momenta / mass, the same numbers at mass 1). */
static int write_xyz(const char *dir, const char *name, const grains_sim *sim, const grains_snapshot_obs *o,
                     size_t first, char *err, size_t errlen)
{
    grains_out out;
    if (grains_out_open(&out, dir, name, err, errlen) != 0) return -1;
    FILE *f = out.f;
    double L = sim->box == GRAINS_BOX_PERIODIC ? sim->size : 2.0 * sim->size;
    for (size_t k = first; k < o->frames; ++k) {
        const double *frame = o->state + k * 4 * (size_t)o->n;
        fprintf(f, "%d\nLattice=\"%.17g 0 0 0 %.17g 0 0 0 1\" Origin=\"%.17g %.17g 0\" "
                   "Properties=species:S:1:pos:R:3:velo:R:3:momenta:R:3:radius:R:1:id:I:1 Time=%.17g pbc=\"%s\"\n",
                sim->n, L, L, sim->cell_origin, sim->cell_origin, o->time[k],
                sim->box == GRAINS_BOX_PERIODIC ? "T T F" : "F F F");
        for (int32_t i = 0; i < sim->n; ++i) {
            double vx = frame[2 * sim->n + i], vy = frame[3 * sim->n + i];
            fprintf(f, "X %.17g %.17g 0 %.17g %.17g 0 %.17g %.17g 0 %.17g %d\n", frame[i], frame[sim->n + i], vx, vy,
                    vx, vy, grains_sim_disk_radius(sim, i), (int)i);
        }
    }
    return grains_out_commit(&out, err, errlen);
}

static int write_data_h5(const char *dir, const grains_run_params *p, const run_observers *obs,
                         const grains_sim *sim, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = grains_h5_create(path);
    if (f < 0) {
        snprintf(err, errlen, "cannot write '%.400s': HDF5 cannot create it", path);
        return -1;
    }
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    int rc = 0;
    rc |= grains_h5_write_params(root, "run", grains_run_param_table, p, (uint64_t)p->seed);
    H5Gclose(root);
    /* each observer its own groups (docs/analysis.md), in table order */
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k)
        rc |= grains_run_observer_kinds[k]->write(obs->self[k], sim, f);
    /* the rings' histograms come from the same samples: the same statistical inefficiency */
    double g = grains_velocity_obs_inefficiency(run_observer(obs, &grains_velocity_observer_kind));
    for (int k = 0; k < GRAINS_RINGS && !rc; ++k) {
        char ring[64];
        snprintf(ring, sizeof ring, GRAINS_DF_VELOCITY_RING_FMT, k);
        rc |= grains_velocity_set_inefficiency_attr(f, ring, g);
    }
    /* the same snapshots and time series as H5MD 1.1 elements (include/grains/h5md.h) */
    rc |= grains_h5md_write(f, sim, run_observer(obs, &grains_snapshot_observer_kind),
                            run_observer(obs, &grains_timeseries_observer_kind));
    return grains_h5_commit(f, rc == 0, path, err, errlen);
}

static grains_sim_config sim_config_of(const grains_run_params *p)
{
    grains_sim_config c = {
        .n = (int32_t)p->n, .phi = p->phi, .eta = p->eta, .box = (grains_box_kind)p->box, .size = p->size,
        .tc = p->tc, .init_temperature = p->init_temperature,
        /* the collisions clock starts the engine's at the measurement (sampling.h) */
        .sample_dt = p->sample_clock == GRAINS_SAMPLE_CLOCK_COLLISIONS ? 0.0 : p->sample_dt,
        .seed = (uint64_t)p->seed, .cell_occupancy = p->cell_occupancy,
        .zero_angular_momentum = p->init_angular_momentum == 1,
        .rough = p->beta > -1.0, .beta = p->beta, .inertia = p->inertia,
        .init_rotational_temperature = p->init_rotational_temperature,
        .viscoelastic = p->restitution_law == 1, .viscoelastic_delta = p->viscoelastic_delta,
        .n2 = (int32_t)p->n2, .mass2 = p->mass2, .size2 = p->size2};
    return c;
}

/* ---- the run as a resumable state machine ------------------------------------- */

/* Everything a restart needs besides the engine, the drive and the observers. */
typedef struct run_baseline {
    int phase;                  /* 0: equilibration, 1: measurement */
    uint64_t eq_target, target;
    uint64_t c0, w0, e0, h0, samples0; /* counters when the measurement started */
    uint64_t stale0, crossings0, tc0;
    double t0, ein0, elost0, vir0, energy_start, sigma;
    double wall_measured;       /* wall seconds of the measurement in earlier sessions */
    uint64_t checkpoint_sequence;
} run_baseline;

/* The baseline as checkpoint fields (run/baseline/NAME): every member. */
#define BASELINE_FIELD(m) GRAINS_CKPT_FIELD(run_baseline, m)
static const grains_ckpt_field baseline_fields[] = {
    BASELINE_FIELD(phase), BASELINE_FIELD(eq_target), BASELINE_FIELD(target), BASELINE_FIELD(c0),
    BASELINE_FIELD(w0), BASELINE_FIELD(e0), BASELINE_FIELD(h0), BASELINE_FIELD(samples0),
    BASELINE_FIELD(stale0), BASELINE_FIELD(crossings0), BASELINE_FIELD(tc0), BASELINE_FIELD(t0),
    BASELINE_FIELD(ein0), BASELINE_FIELD(elost0), BASELINE_FIELD(vir0), BASELINE_FIELD(energy_start),
    BASELINE_FIELD(sigma), BASELINE_FIELD(wall_measured), BASELINE_FIELD(checkpoint_sequence),
};
#undef BASELINE_FIELD
#define BASELINE_FIELDS (sizeof baseline_fields / sizeof *baseline_fields)

typedef struct run_context {
    grains_run_params p;
    grains_sim sim;
    grains_drive_state drive;   /* the timed driver's state (wall drives: unused but for its kind) */
    grains_wall_state wall;     /* the wall rule's */
    run_observers obs;
    run_baseline b;
    int have_sim, have_drive, have_obs;
    const char *dir;
    grains_run_options opt;
    progress_state ps;
    int show;
    double last_checkpoint_wall, session_wall0;
    char limit[GRAINS_ERR_LEN]; /* set when a bound on the run was reached */
} run_context;

/* The one piece of process-global state: set by the SIGINT/SIGTERM handler, read at
 * the next progress tick (a signal handler can do nothing else safely). */
static volatile sig_atomic_t stop_signal = 0;
static void on_stop_signal(int sig) { stop_signal = sig; }

/* The bound on samples: at most GRAINS_MAX_SAMPLES_PER_COLLISION per collision per
 * disk beyond the first GRAINS_SAMPLES_FREE. A fixed sample_dt in a cooling gas
 * otherwise makes the run exponentially slower (the collision rate falls as sqrt(T)
 * while the samples keep coming). */
static int sampling_bound_reached(run_context *c, const grains_sim *sim)
{
    if (c->p.sample_clock == GRAINS_SAMPLE_CLOCK_COLLISIONS) return 0; /* bounded by its construction */
    double samples = (double)sim->samples, per_disk = 2.0 * (double)sim->collisions / (double)sim->n;
    if (samples <= GRAINS_SAMPLES_FREE || samples <= GRAINS_MAX_SAMPLES_PER_COLLISION * (per_disk + 1.0)) return 0;
    int at_steps = sim->driver.ops && sim->driver.ops->samples_at_events && c->p.sample_clock == GRAINS_SAMPLE_CLOCK_STEPS;
    snprintf(c->limit, sizeof c->limit,
             "sample count bound reached at t = %.6g: %.0f samples for %.3g collisions per disk (more than %g per "
             "collision), T = %.3g; %s", sim->time, samples, per_disk, GRAINS_MAX_SAMPLES_PER_COLLISION,
             sim->kinetic_energy / sim->n,
             at_steps ? "heating steps of dt come far more often than collisions: raise 'dt' or use sample_clock = "
                        "collisions"
                      : "the gas has cooled and collides ever more slowly while 'sample_dt' stays fixed: raise "
                        "sample_dt or shorten measure");
    return 1;
}

static int run_progress(void *ctx, const grains_sim *sim)
{
    run_context *rc = ctx;
    if (rc->show) print_progress(&rc->ps, sim);
    if (sampling_bound_reached(rc, sim)) return 1;
    if (stop_signal) return 1;
    if (rc->opt.stop_after_events && sim->events >= rc->opt.stop_after_events) return 1;
    if (rc->opt.checkpoint_every > 0.0 && grains_now_seconds() - rc->last_checkpoint_wall >= rc->opt.checkpoint_every)
        return 1;
    return 0;
}

/* Every observer of the table, fresh, from the parameters and the state at the start of
 * the measurement (also on resume, before the checkpoint's fields are loaded into them). */
static int run_observers_init(run_observers *o, const grains_run_params *p, grains_sim *sim, double sigma)
{
    memset(o, 0, sizeof *o);
    double T = sigma * sigma;
    if (grains_sample_view_init(&o->view, sim->n) != 0) return -1;
    grains_observer_setup setup = {
        .params = p, .sim = sim, .sigma = sigma,
        .mean_free_time = 1.0 / grains_enskog_collision_rate(geometry_of(p).density, sim->diameter, p->phi, T),
        .view = &o->view};
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k)
        if (!(o->self[k] = grains_run_observer_kinds[k]->create(&setup))) return -1;
    grains_sampler_init(&o->sampler, (grains_sample_clock)p->sample_clock, p->sample_dt, p->sample_free_times,
                        p->spatial_free_times, grains_enskog_collision_rate(geometry_of(p).density, sim->diameter, p->phi, 1.0), sim,
                        &o->view);
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k) {
        const grains_observer_kind *kind = grains_run_observer_kinds[k];
        grains_observer obs = {kind->ops, o->self[k]};
        if (grains_sampler_add(&o->sampler, obs, kind->spatial_clock) != 0) return -1;
        o->hooks[k] = *kind->ops;
        o->hooks[k].on_sample = NULL;
    }
    return 0;
}

/* The engine sees each observer's collision and wall hooks, and the sampler, which
 * passes the samples on by its clocks (sampling.h). */
static void run_observers_attach(run_observers *o, grains_sim *sim)
{
    sim->n_observers = 0;
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k) {
        grains_observer obs = {&o->hooks[k], o->self[k]};
        if (obs.ops->on_collision || obs.ops->on_wall) grains_sim_add_observer(sim, obs);
    }
    grains_sim_add_observer(sim, grains_sampler_observer(&o->sampler));
}

static int observers_init(run_context *c)
{
    c->have_obs = 1;
    return run_observers_init(&c->obs, &c->p, &c->sim, c->b.sigma);
}

static void observers_attach(run_context *c) { run_observers_attach(&c->obs, &c->sim); }

static void observers_free(run_observers *o)
{
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k)
        if (o->self[k]) grains_run_observer_kinds[k]->destroy(o->self[k]);
    grains_sample_view_free(&o->view);
    memset(o, 0, sizeof *o);
}

struct grains_run_observers {
    grains_run_params p;
    run_observers o;
};

grains_run_observers *grains_run_observers_start(const grains_run_params *p, grains_sim *sim)
{
    grains_run_observers *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->p = *p;
    double sigma = sqrt(fmax(grains_sim_kinetic_energy_exact(sim) / sim->n, 1e-300));
    if (run_observers_init(&r->o, &r->p, sim, sigma) != 0) {
        grains_run_observers_destroy(r);
        return NULL;
    }
    grains_sampler_start(&r->o.sampler, sigma * sigma);
    run_observers_attach(&r->o, sim);
    return r;
}

void grains_run_observers_destroy(grains_run_observers *r)
{
    if (!r) return;
    observers_free(&r->o);
    free(r);
}

/* Checkpoint group of observer kind k: observers/<name> */
static void observer_group(char *buf, size_t len, size_t k)
{
    snprintf(buf, len, "%s/%s", GRAINS_CK_OBSERVERS, grains_run_observer_kinds[k]->name);
}

static void start_measurement(run_context *c)
{
    grains_sim *sim = &c->sim;
    run_baseline *b = &c->b;
    b->phase = 1;
    b->sigma = sqrt(fmax(grains_sim_kinetic_energy_exact(sim) / sim->n, 1e-300));
    b->c0 = sim->collisions;
    b->w0 = sim->wall_contacts;
    b->e0 = sim->events;
    b->h0 = sim->heatings;
    b->samples0 = sim->samples;
    b->stale0 = sim->stale_events;
    b->crossings0 = sim->cell_crossings;
    b->tc0 = sim->tc_elastic;
    b->t0 = sim->time;
    b->ein0 = sim->energy_in;
    b->elost0 = sim->energy_lost;
    b->vir0 = sim->virial;
    b->energy_start = grains_sim_kinetic_energy_exact(sim);
    b->target = b->c0 + (uint64_t)ceil(c->p.measure * (double)c->p.n / 2.0);
}

/* ---- checkpoints: two files written in turn, each atomically ---- */

static int save_checkpoint(run_context *c, char *err, size_t errlen)
{
    char name[64];
    uint64_t seq = c->b.checkpoint_sequence + 1;
    snprintf(name, sizeof name, "checkpoint-%d.h5", (int)(seq % 2));
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", c->dir, name);
    hid_t f = grains_h5_create_checkpoint(path);
    if (f < 0) {
        snprintf(err, errlen, "cannot write checkpoint '%.400s': HDF5 cannot create it", path);
        return -1;
    }
    run_baseline b = c->b;
    b.checkpoint_sequence = seq;
    b.wall_measured += b.phase ? grains_now_seconds() - c->session_wall0 : 0.0;
    int rc = 0;
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    rc |= grains_h5_write_params(root, "run", grains_run_param_table, &c->p, (uint64_t)c->p.seed);
    rc |= grains_h5_set_attr_double(root, GRAINS_CK_ATTR_SEQUENCE, (double)seq);
    /* the run this checkpoint belongs to (grains/rundir.h): resume uses only the
     * checkpoints of the run that owns the directory */
    char *identity = grains_run_identity("run", grains_run_param_table, &c->p);
    rc |= identity ? grains_h5_set_attr_string(root, GRAINS_CK_ATTR_RUN_IDENTITY, identity) : -1;
    free(identity);
    /* every part as named fields (checkpoint.h), each by its owner */
    rc |= grains_ckpt_save_params(f, GRAINS_CK_RUN_PARAMS, grains_run_param_table, &c->p);
    rc |= grains_ckpt_save_fields(f, GRAINS_CK_RUN_BASELINE, baseline_fields, BASELINE_FIELDS, &b, 0, 1);
    rc |= grains_sim_save(f, GRAINS_CK_ENGINE, &c->sim);
    rc |= grains_drive_save(&c->drive, f, GRAINS_CK_DRIVE_STATE);
    rc |= grains_wall_save(&c->wall, f, GRAINS_CK_DRIVE_WALL);
    rc |= grains_h5_set_attr_double(root, GRAINS_CK_ATTR_LAYOUT, GRAINS_CK_LAYOUT);
    if (b.phase) rc |= grains_sampler_save(&c->obs.sampler, f, GRAINS_CK_RUN_SAMPLER);
    if (b.phase)
        for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k) {
            char group[256];
            observer_group(group, sizeof group, k);
            rc |= grains_run_observer_kinds[k]->save(c->obs.self[k], f, group);
        }
    /* last: a CRC-32 over every byte written above (engine, drive, observers,
     * parameters, identity), checked before a resume uses the file; computed and
     * stamped on the in-memory file, before its image goes to disk */
    uint32_t crc = 0;
    if (!rc && grains_h5_state_crc32(f, CHECKPOINT_CRC_ATTR, &crc) == 0)
        rc |= grains_h5_set_attr_double(root, CHECKPOINT_CRC_ATTR, (double)crc);
    else
        rc = -1;
    if (root >= 0) H5Gclose(root);
    else rc = -1;
    if (grains_h5_commit(f, rc == 0, path, err, errlen) != 0) return -1;
    c->b.checkpoint_sequence = seq;
    c->last_checkpoint_wall = grains_now_seconds();
    return 0;
}

/* A checkpoint opened read-only, the whole file read into memory at once (HDF5's core
 * driver, no backing store: the CRC walk and the field loads visit every object, which
 * through the default driver is one pread per piece of metadata or data), with strong
 * close: a damaged file can leave objects open midway through the CRC walk; closing the
 * file must close them too (else HDF5 loops at exit). -1 if it cannot be opened. */
static hid_t open_checkpoint_file(const char *path)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0) return -1;
    hid_t f = H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG) >= 0 && H5Pset_fapl_core(fapl, (size_t)1 << 16, 0) >= 0
                  ? H5Fopen(path, H5F_ACC_RDONLY, fapl)
                  : -1;
    H5Pclose(fapl);
    return f;
}

/* Whether checkpoint path is usable: readable, intact (its CRC-32 matches every
 * byte of its state) and of the run that owns the directory. 0 with its sequence
 * number, else -1 with the reason in why. */
static int check_checkpoint(const char *path, const char *identity, int compare_crc, double *sequence, char *why,
                            size_t whylen)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) { /* a FIFO would block */
        snprintf(why, whylen, "not a regular file");
        return -1;
    }
    /* only files as grains writes them (checksummed metadata) reach HDF5's parser */
    if (!grains_h5_has_checksums(path)) {
        snprintf(why, whylen, "not an HDF5 file as grains writes it (no checksummed metadata)");
        return -1;
    }
    hid_t f = open_checkpoint_file(path);
    if (f < 0) {
        snprintf(why, whylen, "not a readable HDF5 file");
        return -1;
    }
    int rc = -1;
    double stored = -1, seq = -1, layout = -1;
    uint32_t crc = 0;
    char *owner = NULL;
    if (grains_h5_get_attr_double(f, "/", CHECKPOINT_CRC_ATTR, &stored) != 0)
        snprintf(why, whylen, "it has no checksum (written by an older grains?)");
    else if (grains_h5_state_crc32(f, CHECKPOINT_CRC_ATTR, &crc) != 0 || (compare_crc && (double)crc != stored))
        snprintf(why, whylen, "it is damaged (its CRC-32 does not match its contents)");
    else if (grains_h5_get_attr_double(f, "/", GRAINS_CK_ATTR_LAYOUT, &layout) != 0)
        snprintf(why, whylen, "it has no checkpoint_layout: written by an older grains (state saved as raw structs), "
                 "which this grains does not read; finish the run with the grains that started it, or run it again");
    else if (layout != GRAINS_CK_LAYOUT)
        snprintf(why, whylen, "it has checkpoint_layout %g of %s grains, this grains reads only layout %d (named "
                 "fields); finish the run with the grains that started it, or run it again",
                 layout, layout < GRAINS_CK_LAYOUT ? "an older" : "a newer", GRAINS_CK_LAYOUT);
    else if (!(owner = grains_h5_get_attr_string(f, GRAINS_CK_ATTR_RUN_IDENTITY, (size_t)1 << 24)) || strcmp(owner, identity))
        snprintf(why, whylen, "it belongs to another run than the one that owns the directory");
    else if (grains_h5_get_attr_double(f, "/", GRAINS_CK_ATTR_SEQUENCE, &seq) != 0)
        snprintf(why, whylen, "it has no sequence number");
    else
        rc = 0;
    free(owner);
    H5Fclose(f);
    *sequence = seq;
    return rc;
}

/* A checkpoint's parameters are read back as they were saved: each must lie in its table's range (a
 * choice a valid index; NaN only where "auto" is allowed), as a run leaves them. */
static int params_in_range(const grains_run_params *p)
{
    for (const grains_param_spec *s = grains_run_param_table; s->name; ++s) {
        const char *field = (const char *)p + s->offset;
        if (s->type == GRAINS_PARAM_INT) {
            int64_t v;
            memcpy(&v, field, sizeof v);
            if (!((double)v >= s->min && (double)v <= s->max)) return 0;
        } else if (s->type == GRAINS_PARAM_DOUBLE) {
            double v;
            memcpy(&v, field, sizeof v);
            if (!(v >= s->min && v <= s->max) && !(isnan(v) && s->allow_auto)) return 0;
        } else {
            int v, count = 0;
            memcpy(&v, field, sizeof v);
            while (s->choices[count]) ++count;
            if (v < 0 || v >= count) return 0;
        }
    }
    return 1;
}

/* An HDF5 file in memory only (core driver, no backing store), or -1. */
static hid_t memory_file(void)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    hid_t f = fapl >= 0 && H5Pset_fapl_core(fapl, (size_t)1 << 20, 0) >= 0
                  ? H5Fcreate("grains-observer-fields.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl)
                  : -1;
    if (fapl >= 0) H5Pclose(fapl);
    return f;
}

/* Restore everything from the newest usable checkpoint in dir: intact and of the
 * run recorded in dir/run_identity.json. A refused checkpoint is reported on
 * stderr when another one is used. */
static int load_checkpoint(run_context *c, char *err, size_t errlen)
{
    double best = -1;
    char best_path[4200] = "", refused[2][GRAINS_ERR_LEN] = {"", ""};
    int present = 0;
    for (int k = 0; k < 2; ++k) {
        char path[4200];
        snprintf(path, sizeof path, "%s/checkpoint-%d.h5", c->dir, k);
        struct stat st;
        if (stat(path, &st) != 0) continue;
        present = 1;
    }
    if (!present) {
        snprintf(err, errlen, "no checkpoint in '%s' (grains run --checkpoint-every T, or an interrupted run, writes one)", c->dir);
        return 2;
    }
    char *identity = grains_rundir_identity(c->dir, err, errlen);
    if (!identity) return grains_errno_is_resource(errno) ? 1 : 2;
    for (int k = 0; k < 2; ++k) {
        char path[4200], why[256];
        snprintf(path, sizeof path, "%s/checkpoint-%d.h5", c->dir, k);
        if (access(path, F_OK) != 0) continue;
        double seq;
        if (check_checkpoint(path, identity, !c->opt.fuzz_steps, &seq, why, sizeof why) != 0) {
            snprintf(refused[k], sizeof refused[k], "checkpoint-%d.h5 refused: %s", k, why);
            continue;
        }
        if (seq > best) {
            best = seq;
            snprintf(best_path, sizeof best_path, "%s", path);
        }
    }
    free(identity);
    if (best < 0) {
        snprintf(err, errlen, "no usable checkpoint in '%s': %s%s%s", c->dir, refused[0],
                 *refused[0] && *refused[1] ? "; " : "", refused[1]);
        return 2;
    }
    for (int k = 0; k < 2; ++k)
        if (*refused[k]) grains_print_line(stderr, "grains resume: %s; using '%s'", refused[k], best_path);
    hid_t f = open_checkpoint_file(best_path);
    int rc = 0;
    if (grains_ckpt_load_params(f, GRAINS_CK_RUN_PARAMS, grains_run_param_table, &c->p, err, errlen) != 0 ||
        grains_ckpt_load_fields(f, GRAINS_CK_RUN_BASELINE, baseline_fields, BASELINE_FIELDS, &c->b, 0, 1, err,
                                errlen) != 0) {
        H5Fclose(f);
        return 2;
    }
    if (!params_in_range(&c->p) || c->b.phase < 0 || c->b.phase > 1) {
        H5Fclose(f);
        snprintf(err, errlen, "checkpoint '%s': a parameter or the phase is out of its range", best_path);
        return 2;
    }
    if (grains_sim_load(f, GRAINS_CK_ENGINE, &c->sim, err, errlen) != 0) {
        H5Fclose(f);
        return 2;
    }
    c->have_sim = 1;
    if (c->sim.n != c->p.n || (int)c->sim.box != c->p.box || c->sim.n1 != c->p.n - c->p.n2) {
        H5Fclose(f);
        snprintf(err, errlen, "checkpoint '%s': the engine state does not match the run's parameters", best_path);
        return 2;
    }
    /* the drive and the wall rule restore their own fields (drivers.h, wall_rules.h) */
    if (grains_drive_load(&c->drive, (grains_drive_kind)c->p.drive, c->sim.n, f, GRAINS_CK_DRIVE_STATE, err,
                          errlen) != 0) {
        H5Fclose(f);
        return 2;
    }
    c->have_drive = 1;
    grains_drive_set_kicks(&c->drive, (grains_kicks_kind)c->p.kicks);
    if (grains_wall_load(&c->wall, (grains_wall_kind)c->p.wall, f, GRAINS_CK_DRIVE_WALL, err, errlen) != 0) {
        H5Fclose(f);
        return 2;
    }
    /* re-plug the driver without re-predicting: the saved predictions are the state */
    c->sim.driver = grains_drive_timed_driver(&c->drive);
    grains_sim_set_wall_rule(&c->sim, grains_wall_rule_of(&c->wall));
    if (c->b.phase) {
        /* each observer fresh from the saved parameters and state, then its saved fields;
         * first the names: those a fresh one saves (into memory) must be the checkpoint's,
         * so that a field missing or unknown is named */
        char why[GRAINS_ERR_LEN] = "";
        if (observers_init(c) != 0) rc = -1;
        if (!rc && grains_sampler_load(&c->obs.sampler, f, GRAINS_CK_RUN_SAMPLER, why, sizeof why) != 0) rc = -1;
        for (size_t k = 0; k < RUN_OBSERVER_KINDS && !rc; ++k) {
            char group[256];
            observer_group(group, sizeof group, k);
            hid_t mem = memory_file();
            rc |= mem < 0 || grains_run_observer_kinds[k]->save(c->obs.self[k], mem, group) != 0 ||
                  grains_ckpt_compare_members(mem, f, group, why, sizeof why) != 0;
            if (mem >= 0) H5Fclose(mem);
            if (!rc) rc |= grains_run_observer_kinds[k]->load(c->obs.self[k], f, group);
        }
        if (!rc) observers_attach(c);
        if (rc) {
            H5Fclose(f);
            snprintf(err, errlen, "checkpoint '%s': cannot restore the observations%s%s", best_path, *why ? ": " : "",
                     why);
            return 2;
        }
    }
    H5Fclose(f);
    return 0;
}

static int load_checkpoint_quietly(run_context *c, char *err, size_t errlen)
{
    H5E_auto2_t old_func;
    void *old_data;
    H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
    /* our own one-line messages instead of HDF5's error stack for a damaged file */
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    int rc = load_checkpoint(c, err, errlen);
    H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
    return rc;
}

/* q per kick and per wall contact (docs/reproduce.md, "The wall kick readings"): q counts
 * every kick a heating; under the re-heating readings (vector-reheat, normal-reheat) a contact
 * can kick several times, and q_per_contact counts each heated wall contact once. Given when
 * the heated wall is the run's only heating (drive = wall, or none with wall = heated) or
 * when every contact kicks once (then both equal q); omitted for a re-heating wall beside a
 * timed drive, whose heatings this summary cannot split. */
static void add_q_per_contact(cJSON *s, const grains_run_params *p, uint64_t heatings, uint64_t collisions,
                              uint64_t contacts)
{
    double c2 = collisions ? 2.0 * (double)collisions : 0.0;
    int reheat = p->wall == GRAINS_WALL_HEATED &&
                 (p->wall_kick == GRAINS_WALL_KICK_VECTOR_REHEAT || p->wall_kick == GRAINS_WALL_KICK_NORMAL_REHEAT);
    int wall_only = p->wall == GRAINS_WALL_HEATED && (p->drive == GRAINS_DRIVE_WALL || p->drive == GRAINS_DRIVE_NONE);
    cJSON_AddNumberToObject(s, "q_per_kick", c2 > 0 ? (double)heatings / c2 : 0.0);
    if (!reheat) cJSON_AddNumberToObject(s, "q_per_contact", c2 > 0 ? (double)heatings / c2 : 0.0);
    else if (wall_only) cJSON_AddNumberToObject(s, "q_per_contact", c2 > 0 ? (double)contacts / c2 : 0.0);
}

/* Honest errors of the velocity statistics (blocking over the samples, blocking.h):
 * temperature and kurtosis_x (the ratio <v_x^4>/<v_x^2>^2 of the means, its error by the
 * delta method), and the distribution of c = v / sqrt(T(t)), each sample scaled by its
 * own temperature: its kurtosis and the Sonine coefficient a2 = <|c|^4>/2 - 1 (2D; for a
 * cooling gas the homogeneous cooling state's, for a steady state without the
 * temperature's fluctuations). Errors are NaN below GRAINS_BLOCKING_MIN_BLOCKS samples. */
static void add_velocity_errors(cJSON *s, const grains_velocity_obs *vel)
{
    const grains_blocking *m = &vel->moments;
    double M2 = grains_blocking_mean(m, GRAINS_VM_V2), M4 = grains_blocking_mean(m, GRAINS_VM_V4);
    double wT[4] = {1, 0, 0, 0}, wK[4] = {-2.0 * M4 / (M2 * M2 * M2), 1.0 / (M2 * M2), 0, 0};
    double wA[4] = {0, 0, 1, 0}, wC[4] = {0, 0, 0, 1};
    uint64_t block = 0;
    cJSON_AddNumberToObject(s, "temperature_err", grains_blocking_error(m, wT, NULL));
    cJSON_AddNumberToObject(s, "kurtosis_x_err", grains_blocking_error(m, wK, &block));
    cJSON_AddNumberToObject(s, "kurtosis_x_err_block", (double)block);
    cJSON_AddNumberToObject(s, "kurtosis_x_scaled", grains_blocking_mean(m, GRAINS_VM_C4));
    cJSON_AddNumberToObject(s, "kurtosis_x_scaled_err", grains_blocking_error(m, wC, NULL));
    cJSON_AddNumberToObject(s, "a2", grains_blocking_mean(m, GRAINS_VM_A2));
    cJSON_AddNumberToObject(s, "a2_err", grains_blocking_error(m, wA, NULL));
    cJSON_AddNumberToObject(s, "statistical_inefficiency", grains_velocity_obs_inefficiency(vel));
}

/* van Noije & Ernst's first-Sonine a2 (theory.h) where it applies: the homogeneous
 * white-noise drives (uniform, poisson: every disk kicked alike), free cooling
 * (no drive, elastic walls: the homogeneous cooling state) and the elastic gas (0,
 * exact: a Maxwellian); null elsewhere (the local drives make the gas inhomogeneous). */
static void add_a2_theory(cJSON *s, const grains_run_params *p)
{
    const char *kind = NULL;
    double a2 = NAN;
    int homogeneous_walls = p->wall == GRAINS_WALL_ELASTIC;
    if ((p->drive == GRAINS_DRIVE_UNIFORM || p->drive == GRAINS_DRIVE_POISSON) && homogeneous_walls) {
        kind = "white-noise";
        a2 = grains_a2_white_noise(p->eta, 2.0);
    } else if (p->drive == GRAINS_DRIVE_NONE && homogeneous_walls) {
        kind = p->eta < 1.0 ? "cooling" : "elastic";
        a2 = p->eta < 1.0 ? grains_a2_cooling(p->eta, 2.0) : 0.0;
    }
    cJSON_AddNumberToObject(s, "a2_theory", a2);
    if (kind) cJSON_AddStringToObject(s, "a2_theory_kind", kind);
    else cJSON_AddNullToObject(s, "a2_theory_kind");
}

/* Self-diffusion (msd.h) where the gas is in a steady state in the periodic box (a
 * drive, not free cooling, whose D follows T(t)); null elsewhere (the circle box's wall
 * confines the disks). Enskog's value (theory.h, heated: zeta = 0) at the measured
 * temperature beside it for the homogeneous white-noise drives; null for the local ones. */
static void add_self_diffusion(cJSON *s, const grains_run_params *p, const grains_msd_obs *msd, double density,
                               double diameter, double T)
{
    double err = NAN, d = NAN, de = NAN;
    if (msd && msd->active && p->drive != GRAINS_DRIVE_NONE) d = grains_msd_obs_d(msd, &err);
    if ((p->drive == GRAINS_DRIVE_UNIFORM || p->drive == GRAINS_DRIVE_POISSON) && p->wall == GRAINS_WALL_ELASTIC &&
        p->box == GRAINS_BOX_PERIODIC)
        de = grains_enskog_self_diffusion(density, diameter, p->phi, T, p->eta, GRAINS_THEORY_HEATED);
    cJSON_AddNumberToObject(s, "self_diffusion", d);
    cJSON_AddNumberToObject(s, "self_diffusion_err", err);
    cJSON_AddNumberToObject(s, "self_diffusion_segments", msd ? (double)msd->segments : 0.0);
    cJSON_AddNumberToObject(s, "self_diffusion_enskog", de);
}

/* Rough disks (docs/theory.md, "Rough disks"): the measured T_rot = I <w^2> and T_rot /
 * T_tr (means over the samples, blocking errors), the spin distribution's kurtosis, and
 * the Maxwellian (molecular-chaos) ratio where it applies: constant restitution, elastic
 * walls, free cooling or the homogeneous white-noise drives (uniform, poisson: the kicks
 * are translational). It is not the Boltzmann equation's value, which a DSMC of the same
 * collisions gives (grains model kernel = hard-disk; about 5% lower at beta <= 0). */
static void add_rotation(cJSON *s, const grains_run_params *p, const grains_rotation_obs *rot)
{
    if (!rot || !rot->active) return;
    const grains_blocking *b = &rot->ratios;
    double wR[GRAINS_ROT_DIM] = {0, 1, 0}, wQ[GRAINS_ROT_DIM] = {0, 0, 1};
    cJSON_AddNumberToObject(s, "rotational_temperature", grains_blocking_mean(b, GRAINS_ROT_ROT));
    cJSON_AddNumberToObject(s, "rotational_temperature_err", grains_blocking_error(b, wR, NULL));
    cJSON_AddNumberToObject(s, "rotational_ratio", grains_blocking_mean(b, GRAINS_ROT_RATIO));
    cJSON_AddNumberToObject(s, "rotational_ratio_err", grains_blocking_error(b, wQ, NULL));
    cJSON_AddNumberToObject(s, "spin_kurtosis_scaled", grains_histogram_kurtosis(&rot->scaled));
    int walls = p->wall == GRAINS_WALL_ELASTIC, constant = p->restitution_law == 0;
    int cooling = p->drive == GRAINS_DRIVE_NONE && walls && constant;
    int heated = (p->drive == GRAINS_DRIVE_UNIFORM || p->drive == GRAINS_DRIVE_POISSON) && walls && constant;
    double theory = cooling || heated
                        ? grains_rough_ratio_theory(p->eta, p->beta, p->inertia,
                                                    cooling ? GRAINS_THEORY_COOLING : GRAINS_THEORY_HEATED)
                        : NAN;
    cJSON_AddNumberToObject(s, "rotational_ratio_theory", theory);
    if (cooling || heated)
        cJSON_AddStringToObject(s, "rotational_ratio_theory_kind",
                                cooling ? "maxwellian-cooling" : "maxwellian-white-noise");
    else
        cJSON_AddNullToObject(s, "rotational_ratio_theory_kind");
    cJSON_AddStringToObject(s, "rotational_ratio_note",
                            "rotational_ratio: measured (this simulation); rotational_ratio_theory: Maxwellian "
                            "(molecular chaos, Gaussian velocities and spins, Luding et al. 1998), not exact; the "
                            "Boltzmann equation's value is a DSMC's (grains model kernel=hard-disk with the same "
                            "eta, beta, inertia), about 5% below the Maxwellian at beta <= 0 (docs/theory.md)");
}

/* The slope of ln y against ln t by least squares over the points with t in [t_end/10,
 * t_end] (the last decade of time, counted from the run's start); NaN with fewer than 8
 * such points or when the series does not reach back to t_end/10. */
static double last_decade_exponent(const double *t, const double *y, size_t len, double (*law)(double, const void *),
                                   const void *ctx)
{
    if (len < 8 || !(t[len - 1] > 0.0) || t[0] > t[len - 1] / 10.0) return NAN;
    double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
    for (size_t k = 0; k < len; ++k) {
        if (t[k] < t[len - 1] / 10.0 || !(t[k] > 0.0)) continue;
        double v = law ? law(t[k], ctx) : y[k];
        if (!(v > 0.0)) return NAN;
        double x = log(t[k]), l = log(v);
        sx += x; sy += l; sxx += x * x; sxy += x * l; m += 1.0;
    }
    if (m < 8.0) return NAN;
    return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

typedef struct cooling_law {
    int viscoelastic;
    double T0, t0; /* Haff: T0 / (1 + t/t0)^2; viscoelastic: T0 (1 + t/t0)^(-5/3) */
} cooling_law;

static double cooling_law_at(double t, const void *ctx)
{
    const cooling_law *c = ctx;
    return c->viscoelastic ? grains_viscoelastic_temperature(t, c->T0, c->t0) : grains_haff_temperature(t, c->T0, c->t0);
}

/* Free cooling (no drive, elastic walls): the exponent of T(t) over the last decade of the
 * measurement (the time series, time from the run's start) beside the same fit of the
 * theory's law at the same times: Haff's T0/(1 + t/t0)^2 (rough disks: with the Maxwellian
 * cooling rate of the steady T_rot/T_tr) or the viscoelastic T0 (1 + t/tau0)^(-5/3)
 * (theory.h; omega0 the Enskog rate at init_temperature). Asymptotically -2 and -5/3. */
static void add_cooling_law(cJSON *s, const grains_run_params *p, const grains_timeseries_obs *ts, const grains_sim *sim)
{
    if (p->drive != GRAINS_DRIVE_NONE || p->wall != GRAINS_WALL_ELASTIC || !ts) return;
    int visco = p->restitution_law == 1;
    if (!visco && p->eta == 1.0 && p->beta == -1.0) return;
    geometry g = geometry_of(p);
    double T0 = p->init_temperature;
    double omega0 = grains_enskog_collision_rate(g.density, sim->diameter, p->phi, T0);
    cooling_law law = {visco, T0, NAN};
    if (visco && p->beta == -1.0) law.t0 = grains_viscoelastic_tau0(p->viscoelastic_delta, omega0, T0);
    else if (!visco && p->beta == -1.0) law.t0 = grains_haff_t0(p->eta, omega0);
    else if (!visco) law.t0 = 2.0 / (grains_rough_cooling_rate_theory(p->eta, p->beta, p->inertia) * omega0);
    cJSON_AddStringToObject(s, "cooling_law_theory", visco ? "viscoelastic: T0 (1 + t/tau0)^(-5/3)" : "haff: T0 (1 + t/t0)^(-2)");
    cJSON_AddNumberToObject(s, "cooling_time_theory", law.t0);
    cJSON_AddNumberToObject(s, "cooling_exponent", last_decade_exponent(ts->time, ts->energy, ts->thin.len, NULL, NULL));
    cJSON_AddNumberToObject(s, "cooling_exponent_theory",
                            isnan(law.t0) ? NAN : last_decade_exponent(ts->time, ts->energy, ts->thin.len, cooling_law_at, &law));
}

/* A mixture's species (n2 > 0): one object per species (its number, mass, size relative
 * to species 1, radius, temperature T_s = m_s <v^2>_s / 2, kurtosis), the measured T1/T2
 * (the mean of each sample's ratio) and the Maxwellian theory beside it (theory.h:
 * Garzo & Dufty's free cooling, Barrat & Trizac's white-noise heating with the run's
 * kicks; contact values of Jenkins & Mancini at phi) where it applies: free cooling or
 * uniform/poisson kicks, elastic walls (the periodic box: homogeneous); null elsewhere. */
static void add_species(cJSON *s, const grains_run_params *p, const grains_sim *sim, const grains_species_obs *sp,
                        uint64_t heatings)
{
    if (p->n2 == 0 || !sp) return;
    double err;
    double ratio = grains_species_obs_ratio(sp, &err);
    cJSON_AddNumberToObject(s, "temperature_ratio", ratio);
    cJSON_AddNumberToObject(s, "temperature_ratio_err", err);
    double x2 = (double)p->n2 / (double)p->n;
    grains_mixture mix = {{1.0 - x2, x2}, {1.0, p->mass2}, {1.0, p->size2},
                          {{p->eta, p->eta}, {p->eta, p->eta}}, {{1.0, 1.0}, {1.0, 1.0}}};
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) mix.chi[i][j] = grains_mixture_contact_value(&mix, p->phi, i, j);
    const char *kind = NULL;
    double theory = NAN;
    int homogeneous = p->wall == GRAINS_WALL_ELASTIC && p->box == GRAINS_BOX_PERIODIC;
    grains_white_noise_kind kicks = p->kicks == GRAINS_KICKS_MOMENTUM ? GRAINS_KICKS_EQUAL_MOMENTUM
                                                                      : GRAINS_KICKS_EQUAL_VELOCITY;
    if (homogeneous && p->drive == GRAINS_DRIVE_NONE) {
        kind = p->eta < 1.0 ? "cooling" : "elastic";
        theory = grains_mixture_temperature_ratio(&mix, GRAINS_THEORY_COOLING, kicks);
    } else if (homogeneous && (p->drive == GRAINS_DRIVE_UNIFORM || p->drive == GRAINS_DRIVE_POISSON)) {
        kind = p->kicks == GRAINS_KICKS_MOMENTUM ? "white-noise-momentum" : "white-noise-velocity";
        theory = grains_mixture_temperature_ratio(&mix, GRAINS_THEORY_HEATED, kicks);
    }
    cJSON_AddNumberToObject(s, "temperature_ratio_theory", theory);
    if (kind) cJSON_AddStringToObject(s, "temperature_ratio_theory_kind", kind);
    else cJSON_AddNullToObject(s, "temperature_ratio_theory_kind");
    cJSON_AddStringToObject(s, "temperature_ratio_note",
                            "measured: the mean over samples of T1/T2, T_s = m_s <v^2>_s / 2 in the centre-of-mass "
                            "frame; theory: Maxwellian (molecular chaos, each species Gaussian), Enskog contact "
                            "values (docs/theory.md, Mixtures)");
    cJSON *arr = cJSON_AddArrayToObject(s, "species");
    for (int q = 0; q < 2 && arr; ++q) {
        cJSON *o = cJSON_CreateObject();
        if (!o) break;
        cJSON_AddNumberToObject(o, "species", q + 1);
        cJSON_AddNumberToObject(o, "n", (double)sp->n[q]);
        cJSON_AddNumberToObject(o, "mass", sp->mass[q]);
        cJSON_AddNumberToObject(o, "size", q == 0 ? 1.0 : p->size2);
        cJSON_AddNumberToObject(o, "radius", q == 0 ? sim->radius1 : sim->radius2);
        double T = grains_species_obs_temperature(sp, q, &err);
        cJSON_AddNumberToObject(o, "temperature", T);
        cJSON_AddNumberToObject(o, "temperature_err", err);
        cJSON_AddNumberToObject(o, "sigma_x", sqrt(grains_histogram_mean_square(&sp->hist[q])));
        cJSON_AddNumberToObject(o, "kurtosis_x", grains_histogram_kurtosis(&sp->hist[q]));
        double k = grains_species_obs_scaled_kurtosis(sp, q, &err);
        cJSON_AddNumberToObject(o, "kurtosis_x_scaled", k);
        cJSON_AddNumberToObject(o, "kurtosis_x_scaled_err", err);
        /* q_s = heatings per particle / collisions per particle of the species; every disk
         * is kicked alike (uniform: each step; poisson: at one rate, so H/n is exact for
         * uniform and the expectation for poisson), so heatings per particle is H/n */
        double cpp = sp->n[q] ? (double)sp->collisions[q] / (double)sp->n[q] : 0.0;
        cJSON_AddNumberToObject(o, "collisions_per_particle", cpp);
        cJSON_AddNumberToObject(o, "q", cpp > 0.0 ? (double)heatings / (double)p->n / cpp : 0.0);
        cJSON_AddItemToArray(arr, o);
    }
}

static int write_outputs(run_context *c, char *err, size_t errlen)
{
    grains_sim *sim = &c->sim;
    const grains_run_params *p = &c->p;
    run_observers *obs = &c->obs;
    const run_baseline *b = &c->b;
    double wall = b->wall_measured + grains_now_seconds() - c->session_wall0;
    for (size_t k = 0; k < RUN_OBSERVER_KINDS; ++k)
        if (grains_run_observer_kinds[k]->finish) grains_run_observer_kinds[k]->finish(obs->self[k], sim);
    const grains_velocity_obs *vel = run_observer(obs, &grains_velocity_observer_kind);
    const grains_snapshot_obs *snap = run_observer(obs, &grains_snapshot_observer_kind);
    const grains_neighbour_obs *nbr = run_observer(obs, &grains_neighbour_observer_kind);
    const grains_spatial_obs *sp = run_observer(obs, &grains_spatial_observer_kind);
    double time = sim->time - b->t0;
    uint64_t collisions = sim->collisions - b->c0, events = sim->events - b->e0, heatings = sim->heatings - b->h0;
    double T = grains_histogram_mean_square(&vel->hist);
    geometry g = geometry_of(p);

    cJSON *s = grains_summary_new("run", grains_run_param_table, p, (uint64_t)p->seed);
    cJSON_AddNumberToObject(s, "radius", sim->radius);
    cJSON_AddNumberToObject(s, "wall_seconds", wall);
    cJSON_AddNumberToObject(s, "events_per_second", wall > 0 ? (double)events / wall : 0.0);
    cJSON_AddNumberToObject(s, "collisions_per_second", wall > 0 ? (double)collisions / wall : 0.0);
    cJSON_AddNumberToObject(s, "time", time);
    cJSON_AddNumberToObject(s, "events", (double)events);
    cJSON_AddNumberToObject(s, "collisions", (double)collisions);
    cJSON_AddNumberToObject(s, "wall_collisions", (double)(sim->wall_contacts - b->w0));
    cJSON_AddNumberToObject(s, "samples", (double)obs->sampler.st.samples);
    cJSON_AddNumberToObject(s, "spatial_samples", (double)obs->sampler.st.spatial_samples);
    cJSON_AddNumberToObject(s, "collision_rate", 2.0 * (double)collisions / ((double)p->n * time));
    cJSON_AddNumberToObject(s, "enskog_collision_rate",
                            grains_enskog_collision_rate(g.density, sim->diameter, p->phi, T));
    cJSON_AddNumberToObject(s, "temperature", T);
    cJSON_AddNumberToObject(s, "sigma_x", sqrt(T));
    cJSON_AddNumberToObject(s, "kurtosis_x", grains_histogram_kurtosis(&vel->hist));
    add_velocity_errors(s, vel);
    add_a2_theory(s, p);
    add_self_diffusion(s, p, run_observer(obs, &grains_msd_observer_kind), g.density, sim->diameter, T);
    add_rotation(s, p, run_observer(obs, &grains_rotation_observer_kind));
    add_cooling_law(s, p, run_observer(obs, &grains_timeseries_observer_kind), sim);
    add_species(s, p, sim, run_observer(obs, &grains_species_observer_kind), heatings);
    if (p->box == GRAINS_BOX_PERIODIC) {
        /* virial theorem for impulsive forces in 2D: P A = N T + (1/2t) sum_coll r_ij . J_ij */
        double pressure = ((double)p->n * T + (sim->virial - b->vir0) / (2.0 * time)) / g.area;
        cJSON_AddNumberToObject(s, "pressure", pressure);
        cJSON_AddNumberToObject(s, "compressibility", pressure * g.area / ((double)p->n * T));
    }
    if (p->box == GRAINS_BOX_CIRCLE) {
        /* angular momentum about the centre, L = sum x v_y - y v_x (mass 1), and the energy
         * of the rigid rotation carrying it, L^2 / (2 I), I = sum |x|^2: collisions and
         * specular reflections conserve L, only tangential wall kicks change it */
        double L = 0.0, inertia = 0.0;
        for (int32_t i = 0; i < sim->n; ++i) {
            grains_vec2 x = grains_sim_position(sim, i), v = grains_sim_velocity(sim, i);
            L += x.x * v.y - x.y * v.x;
            inertia += x.x * x.x + x.y * x.y;
        }
        cJSON_AddNumberToObject(s, "angular_momentum_end", L);
        cJSON_AddNumberToObject(s, "rotation_energy_end", inertia > 0 ? L * L / (2.0 * inertia) : 0.0);
    }
    cJSON_AddNumberToObject(s, "heatings", (double)heatings);
    cJSON_AddNumberToObject(s, "q", collisions ? (double)heatings / (2.0 * (double)collisions) : 0.0);
    add_q_per_contact(s, p, heatings, collisions, sim->wall_contacts - b->w0);
    cJSON_AddNumberToObject(s, "power_in", (sim->energy_in - b->ein0) / time);
    cJSON_AddNumberToObject(s, "power_lost", (sim->energy_lost - b->elost0) / time);
    cJSON_AddNumberToObject(s, "energy_in", sim->energy_in - b->ein0);
    cJSON_AddNumberToObject(s, "energy_lost", sim->energy_lost - b->elost0);
    cJSON_AddNumberToObject(s, "energy_start", b->energy_start);
    cJSON_AddNumberToObject(s, "energy_end", grains_sim_kinetic_energy_exact(sim));
    /* (energy_start, energy_end: translational; energy_lost: translational and rotational) */
    if (sim->w) cJSON_AddNumberToObject(s, "spin_energy_end", grains_sim_rotational_energy_exact(sim));
    cJSON_AddNumberToObject(s, "overlaps", (double)(sim->overlaps + grains_sim_count_overlaps_fast(sim)));
    cJSON_AddNumberToObject(s, "stale_events", (double)(sim->stale_events - b->stale0));
    cJSON_AddNumberToObject(s, "tc_elastic_collisions", (double)(sim->tc_elastic - b->tc0));
    cJSON_AddNumberToObject(s, "snapshots", (double)snap->frames);
    cJSON_AddNumberToObject(s, "snapshots_skipped", (double)snap->skipped);
    cJSON_AddNumberToObject(s, "n6r_mean", grains_histogram_mean(&nbr->hist));
    cJSON_AddNumberToObject(s, "n6r_mean_err", grains_blocking_error(&nbr->mean, (double[]){1.0}, NULL));
    /* per ring (concentric, width r_max/5 about the box centre): disks, temperature,
     * kurtosis, collisions and wall heatings counted where they happen */
    cJSON *rings = cJSON_AddArrayToObject(s, "rings");
    for (int k = 0; k < GRAINS_RINGS; ++k) {
        const grains_histogram *hk = &sp->ring_hist[k];
        cJSON *r = cJSON_CreateObject();
        double r0 = sp->r_max * k / GRAINS_RINGS, r1 = sp->r_max * (k + 1) / GRAINS_RINGS;
        double mean_disks = sp->samples ? (double)hk->n / 2.0 / (double)sp->samples : 0.0;
        cJSON_AddNumberToObject(r, "r_min", r0);
        cJSON_AddNumberToObject(r, "r_max", r1);
        cJSON_AddNumberToObject(r, "disks", mean_disks);
        cJSON_AddNumberToObject(r, "density", mean_disks / (GRAINS_PI * (r1 * r1 - r0 * r0)));
        cJSON_AddNumberToObject(r, "temperature", grains_histogram_mean_square(hk));
        cJSON_AddNumberToObject(r, "sigma_x", sqrt(grains_histogram_mean_square(hk)));
        cJSON_AddNumberToObject(r, "kurtosis_x", grains_histogram_kurtosis(hk));
        cJSON_AddNumberToObject(r, "collisions", (double)sp->ring_collisions[k]);
        cJSON_AddNumberToObject(r, "wall_heatings", (double)sp->ring_wall_heatings[k]);
        cJSON_AddItemToArray(rings, r);
    }
    cJSON_AddNumberToObject(s, "cell_crossings", (double)(sim->cell_crossings - b->crossings0));

    /* summary.json last: it marks the run complete. A failure removes what this run
     * wrote before it, so no half set of results is left (the checkpoints stay, to
     * resume once the disk has room). */
    static const char *const written[] = {"data.h5", "snapshots.xyz", "snapshot.xyz", "trajectory.gsd"};
    int nwritten = 0, rc = 0, xyz = grains_outputs_xyz(p->outputs), gsd = grains_outputs_gsd(p->outputs);
    if (write_data_h5(c->dir, p, obs, sim, err, errlen) != 0 || (++nwritten,
        xyz && write_xyz(c->dir, "snapshots.xyz", sim, snap, 0, err, errlen) != 0) || (++nwritten,
        xyz && write_xyz(c->dir, "snapshot.xyz", sim, snap, snap->frames - 1, err, errlen) != 0) ||
        (++nwritten, gsd && grains_gsd_write_trajectory(c->dir, "trajectory.gsd", sim, snap, err, errlen) != 0) ||
        (++nwritten, grains_summary_write(s, c->dir, err, errlen) != 0)) {
        rc = 1;
        for (int k = 0; k < nwritten; ++k) {
            char path[4200];
            snprintf(path, sizeof path, "%s/%s", c->dir, written[k]);
            unlink(path);
        }
    }
    cJSON_Delete(s);
    if (!rc) {
        /* complete: the checkpoints are no longer needed */
        char path[4200];
        for (int k = 0; k < 2; ++k) {
            snprintf(path, sizeof path, "%s/checkpoint-%d.h5", c->dir, k);
            unlink(path);
        }
    }
    return rc;
}

static void collapse_message(const run_context *c, const char *symptom, char *err, size_t errlen)
{
    snprintf(err, errlen, "inelastic collapse at t = %.6g after %llu collisions: %s; use the TC model, e.g. "
             "--set tc=%.3g (about 1e-4 mean free times: it changes a negligible fraction of collisions, "
             "counted in tc_elastic_collisions), or raise eta or the heating",
             c->sim.time, (unsigned long long)c->sim.collisions, symptom, 1e-4 * c->p.sample_dt);
}

/* Advance through the phases, writing checkpoints when asked and on a signal. */
static int run_loop(run_context *c, char *err, size_t errlen)
{
    grains_sim *sim = &c->sim;
    c->session_wall0 = grains_now_seconds();
    c->last_checkpoint_wall = c->session_wall0;
    c->ps.start_wall = c->session_wall0;
    c->ps.start_events = sim->events;
    sim->progress = run_progress;
    sim->progress_ctx = c;
    for (;;) {
        uint64_t target = c->b.phase ? c->b.target : c->b.eq_target;
        c->ps.phase = c->b.phase ? "measure" : "equilibrate";
        c->ps.start_collisions = c->b.phase ? c->b.c0 : 0;
        c->ps.target_collisions = target;
        grains_status st = grains_sim_advance(sim, target, INFINITY);
        if (st == GRAINS_STOPPED) {
            if (c->limit[0]) {
                if (c->show) fprintf(stderr, "\n");
                snprintf(err, errlen, "%s", c->limit);
                return 1;
            }
            int asked = c->opt.stop_after_events && sim->events >= c->opt.stop_after_events;
            if (!(asked && c->opt.fuzz_steps) && save_checkpoint(c, err, errlen) != 0) return 1;
            if (asked) {
                snprintf(err, errlen, "stopped after %llu events as asked (--stop-after-events); checkpoint "
                         "written to %s; resume with: grains resume %s", (unsigned long long)sim->events, c->dir, c->dir);
                return 3;
            }
            if (stop_signal) {
                if (c->show) fprintf(stderr, "\n");
                if (stop_signal == SIGXCPU)
                    snprintf(err, errlen, "the CPU time limit (ulimit -t) was reached at t = %.6g; checkpoint "
                             "written to %s; resume with: grains resume %s", sim->time, c->dir, c->dir);
                else
                    snprintf(err, errlen, "interrupted by signal %d at t = %.6g; checkpoint written to %s; "
                             "resume with: grains resume %s", (int)stop_signal, sim->time, c->dir, c->dir);
                return 3;
            }
            continue;
        }
        if (st == GRAINS_COLLAPSE) {
            if (c->show) fprintf(stderr, "\n");
            double T = grains_sim_kinetic_energy_exact(sim) / sim->n;
            if (!(T > 1e-300 * c->p.init_temperature) || !(sim->time > 0.0) ||
                sim->time + sim->diameter * 1e-6 / sqrt(2.0 * T) == sim->time) {
                /* not a collapse: nothing can move measurably, or the clock cannot advance */
                snprintf(err, errlen, "the run cannot advance at t = %.6g after %llu collisions: %s", sim->time,
                         (unsigned long long)sim->collisions,
                         !(T > 1e-300 * c->p.init_temperature)
                             ? "the disks have no kinetic energy left (T = 0); check eta, h and init_temperature"
                             : "time steps underflow at this time (the disks move less than the spacing of "
                               "doubles); check the time scales (h, init_temperature, size)");
                return 1;
            }
            collapse_message(c, "the event rate diverged (many events with the disks moving less than 1e-6 "
                             "diameters)", err, errlen);
            return 1;
        }
        if (c->b.phase == 0) {
            start_measurement(c);
            if (observers_init(c) != 0) {
                snprintf(err, errlen, "out of memory");
                return 1;
            }
            grains_sampler_start(&c->obs.sampler, c->b.sigma * c->b.sigma);
            observers_attach(c);
            c->session_wall0 = grains_now_seconds();
            continue;
        }
        break;
    }
    if (c->show) fprintf(stderr, "\n");
    uint64_t taken = c->obs.sampler.st.samples;
    if (taken == 0 && sim->collisions > c->b.c0) {
        /* no sample in the measurement. A collapse (a finite-time collision sequence,
         * faster than the guard's window) if the disks hardly moved while colliding many
         * times each; otherwise the measurement was simply shorter than one sample interval */
        double span = sim->time - c->b.t0, per_disk = 2.0 * (double)(sim->collisions - c->b.c0) / sim->n;
        double moved = sqrt(2.0 * c->b.energy_start / sim->n) * span;
        if (per_disk > 10.0 && moved < 1e-3 * sim->diameter) {
            collapse_message(c, "every measured collision happened before the next sample", err, errlen);
            return 1;
        }
        int at_steps = sim->driver.ops && sim->driver.ops->samples_at_events && c->p.sample_clock == GRAINS_SAMPLE_CLOCK_STEPS;
        if (c->p.sample_clock == GRAINS_SAMPLE_CLOCK_COLLISIONS)
            snprintf(err, errlen, "no sample in the measurement: it lasted t = %.6g (measure = %g collisions per disk), "
                     "shorter than the sample interval of sample_free_times = %g mean free times; lower "
                     "sample_free_times or raise measure", span, c->p.measure, c->p.sample_free_times);
        else
            snprintf(err, errlen, "no sample in the measurement: it lasted t = %.6g (measure = %g collisions per disk), "
                     "shorter than %s = %.6g; lower %s or raise measure", span, c->p.measure,
                     at_steps ? "the heating step dt" : "sample_dt", at_steps ? c->p.dt : c->p.sample_dt,
                     at_steps ? "dt" : "sample_dt");
        return 1;
    }
    if (sim->collisions < c->b.c0 + 1 || taken == 0) {
        snprintf(err, errlen, "the run ended without %s (no further events); check the parameters",
                 taken == 0 ? "any sample" : "collisions");
        return 1;
    }
    return write_outputs(c, err, errlen);
}

static void context_free(run_context *c)
{
    if (c->have_obs) observers_free(&c->obs);
    if (c->have_drive) grains_drive_free(&c->drive);
    if (c->have_sim) grains_sim_free(&c->sim);
}

/* Run with SIGINT, SIGTERM and SIGXCPU caught (so that they write a checkpoint),
 * restoring the previous handlers afterwards. SIGXCPU: the soft CPU limit (`ulimit -t`,
 * a batch system's) was reached; its default action kills the process mid-run with no
 * message, and the kernel repeats it every CPU second until the hard limit's SIGKILL. */
static int run_with_signals(run_context *c, char *err, size_t errlen)
{
    struct sigaction sa, old_int, old_term, old_xcpu;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    stop_signal = 0;
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
    sigaction(SIGXCPU, &sa, &old_xcpu);
    int rc = run_loop(c, err, errlen);
    sigaction(SIGINT, &old_int, NULL);
    sigaction(SIGTERM, &old_term, NULL);
    sigaction(SIGXCPU, &old_xcpu, NULL);
    return rc;
}

int grains_run_execute(const grains_run_params *p, const char *dir, const grains_run_options *opt,
                       char *err, size_t errlen)
{
    run_context *c = calloc(1, sizeof *c);
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    c->p = *p;
    c->dir = dir;
    c->opt = *opt;
    c->show = !opt->quiet && isatty(STDERR_FILENO);
    /* a directory holding another run is bad input unless --force (grains/rundir.h) */
    if (grains_rundir_check(dir, opt->force, err, errlen) != 0) {
        free(c);
        return 2;
    }
    grains_sim_config cfg = sim_config_of(p);
    errno = 0;
    if (grains_sim_init(&c->sim, &cfg, err, errlen) != 0) {
        /* a refused configuration is bad input; no memory for it (malloc's ENOMEM,
         * ulimit -v) is a failure of the machine */
        int e = errno;
        free(c);
        return e == ENOMEM ? 1 : 2;
    }
    c->have_sim = 1;
    if (grains_drive_init(&c->drive, (grains_drive_kind)p->drive, p->h, p->dt, p->heat_radius,
                          (uint64_t)p->seed, c->sim.n) != 0) {
        snprintf(err, errlen, "out of memory");
        context_free(c);
        free(c);
        return 1;
    }
    c->have_drive = 1;
    grains_drive_set_wall_kick(&c->drive, (grains_wall_kick)p->wall_kick);
    grains_drive_set_kicks(&c->drive, (grains_kicks_kind)p->kicks);
    grains_sim_set_driver(&c->sim, grains_drive_timed_driver(&c->drive));
    /* the wall rule in its own slot; its stream is "drive" when it is the only drive (so
     * drive = wall is drive = none with wall = heated, bit for bit), else "wall" */
    grains_driver timed = grains_drive_timed_driver(&c->drive);
    grains_wall_init(&c->wall, (grains_wall_kind)p->wall, (grains_wall_kick)p->wall_kick, p->h, (uint64_t)p->seed,
                     timed.ops ? "wall" : "drive");
    grains_sim_set_wall_rule(&c->sim, grains_wall_rule_of(&c->wall));
    c->b.eq_target = (uint64_t)ceil(p->equilibrate * (double)p->n / 2.0);
    /* the directory exists from here on (checkpoints live in it); results appear in it
     * only when complete */
    int created = access(dir, F_OK) != 0;
    char *identity = grains_run_identity("run", grains_run_param_table, p);
    /* an unusable --out is bad input (exit 2); so is a folder another process writes in,
     * or (checked again under its lock) one that a run finished into meanwhile; a
     * failure to claim it, a failure while running: 1 */
    grains_run_lock lock = {.fd = -1};
    int rc = grains_output_make_dir(dir, err, errlen) != 0 ? 2
             : !identity ? (snprintf(err, errlen, "out of memory"), 1)
             : grains_rundir_lock(dir, &lock, err, errlen);
    int locked = lock.fd >= 0;
    if (locked && !rc && grains_rundir_check(dir, opt->force, err, errlen) != 0) rc = 2;
    if (locked && !rc)
        rc = grains_rundir_claim(dir, "run", identity, err, errlen) != 0 ? 1 : run_with_signals(c, err, errlen);
    free(identity);
    if (rc == 1 && locked) {
        /* nothing to resume: the directory is left as it was found (or removed) */
        char path[4200];
        snprintf(path, sizeof path, "%s/checkpoint-0.h5", dir);
        int resumable = access(path, F_OK) == 0;
        snprintf(path, sizeof path, "%s/checkpoint-1.h5", dir);
        resumable |= access(path, F_OK) == 0;
        snprintf(path, sizeof path, "%s/%s", dir, GRAINS_RUN_IDENTITY_FILE);
        if (!resumable) unlink(path);
    }
    grains_rundir_unlock(&lock);
    /* a folder this run made is removed if nothing is left in it; never one another
     * process holds (its lock file keeps it from being empty anyway) */
    if (rc != 0 && rc != 3 && locked && created) rmdir(dir);
    context_free(c);
    free(c);
    return rc;
}

int grains_run_resume(const char *dir, const grains_run_options *opt, char *err, size_t errlen)
{
    run_context *c = calloc(1, sizeof *c);
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    c->dir = dir;
    c->opt = *opt;
    c->show = !opt->quiet && isatty(STDERR_FILENO);
    /* one writer: a run still going in dir (or another resume of it) is refused */
    grains_run_lock lock = {.fd = -1};
    struct stat st;
    int rc = 0;
    if (stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) rc = grains_rundir_lock(dir, &lock, err, errlen);
    if (rc == 0) rc = load_checkpoint_quietly(c, err, errlen);
    /* fuzzing: the next progress tick (where stop_after_events stops) at most fuzz_steps
     * events ahead, never later than the checkpoint's own */
    uint64_t *tick = &c->sim.next_progress_work;
    if (rc == 0 && opt->fuzz_steps && c->sim.events <= UINT64_MAX - opt->fuzz_steps &&
        *tick > c->sim.events + opt->fuzz_steps)
        *tick = c->sim.events + opt->fuzz_steps;
    if (rc == 0) rc = run_with_signals(c, err, errlen);
    grains_rundir_unlock(&lock);
    context_free(c);
    free(c);
    return rc;
}
