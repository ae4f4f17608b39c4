/* A whole simulation run: parameters, equilibration, measurement and outputs
 * (summary.json, data.h5). `grains run` is a thin layer over this, and so will
 * be the sweep runner. */
#ifndef GRAINS_RUN_H
#define GRAINS_RUN_H

#include <stddef.h>
#include <stdint.h>

#include "grains/config.h"
#include "grains/theory.h"

typedef struct grains_run_params {
    int64_t n;
    double phi, eta;
    int box;              /* index into grains_box_names: periodic, circle */
    double size;          /* L (periodic, default 2) or R (circle, default 1); NaN = auto */
    int drive;            /* index into grains_drive_names */
    int64_t seed;
    double equilibrate, measure; /* collisions per particle */
    double sample_dt;     /* NaN = auto */
    double tc;
    double h, dt, heat_radius; /* driving strength, heating interval, central-disc radius (NaN = auto) */
    double init_temperature;
    double snapshot_every;    /* time between snapshots (0: final state only) */
    int64_t max_snapshots;
    double cell_occupancy;
    int wall_kick;        /* index into grains_wall_kick_names (grains_wall_kick, drivers.h) */
    int init_angular_momentum; /* index into grains_init_angular_momentum_names: random, zero */
    int wall;             /* index into grains_wall_names (grains_wall_kind, wall_rules.h); auto until resolved */
    int sample_clock;     /* index into grains_sample_clock_names (sampling.h); auto until resolved */
    double sample_free_times;  /* collisions clock: mean free times between samples */
    double spatial_free_times; /* mean free times between N_6r / cluster samples (0: every sample); NaN = auto */
    int outputs;          /* index into grains_outputs_names: which snapshot files beside data.h5 */
    /* rough disks and viscoelastic restitution (issue 26; docs/theory.md): the defaults
     * (beta = -1, restitution_law = constant) are the paper's smooth disks, to the bit */
    double beta;          /* tangential restitution, -1 (smooth) ... 1 (perfectly rough) */
    double inertia;       /* I / (m r^2) */
    int restitution_law;  /* index into grains_restitution_law_names: constant, viscoelastic */
    double viscoelastic_delta;
    double init_rotational_temperature; /* rough disks: initial I <w^2> (NaN = auto: init_temperature) */
    int64_t n2;           /* how many of the n disks are of the second species (0: one species) */
    double mass2, size2;  /* its mass and radius relative to the first species' */
    int kicks;            /* index into grains_kicks_names (grains_kicks_kind, drivers.h): uniform and
                             poisson kicks of a mixture equal in velocity or in momentum */
} grains_run_params;

extern const grains_param_spec grains_run_param_table[];
extern const char *const grains_box_names[];
extern const char *const grains_drive_names[];
extern const char *const grains_wall_kick_names[];
extern const char *const grains_init_angular_momentum_names[];
extern const char *const grains_restitution_law_names[]; /* constant, viscoelastic */
extern const char *const grains_kicks_names[];
/* The values of `outputs`: data.h5 always (the analysis reads it), and the trajectory
 * files chosen: trajectory.gsd, snapshots.xyz and snapshot.xyz. */
extern const char *const grains_outputs_names[];
typedef enum grains_outputs {
    GRAINS_OUTPUTS_ALL,     /* "h5,gsd,xyz" */
    GRAINS_OUTPUTS_H5,      /* "h5" */
    GRAINS_OUTPUTS_H5_GSD,  /* "h5,gsd" */
    GRAINS_OUTPUTS_H5_XYZ,  /* "h5,xyz" */
    GRAINS_OUTPUTS_ALL_PLUS,    /* "h5+gsd+xyz" (the default; the same as "h5,gsd,xyz") */
    GRAINS_OUTPUTS_H5_GSD_PLUS, /* "h5+gsd" */
    GRAINS_OUTPUTS_H5_XYZ_PLUS  /* "h5+xyz" */
} grains_outputs;
static inline int grains_outputs_gsd(int o)
{
    return o == GRAINS_OUTPUTS_ALL || o == GRAINS_OUTPUTS_H5_GSD || o == GRAINS_OUTPUTS_ALL_PLUS || o == GRAINS_OUTPUTS_H5_GSD_PLUS;
}
static inline int grains_outputs_xyz(int o)
{
    return o == GRAINS_OUTPUTS_ALL || o == GRAINS_OUTPUTS_H5_XYZ || o == GRAINS_OUTPUTS_ALL_PLUS || o == GRAINS_OUTPUTS_H5_XYZ_PLUS;
}

/* The observer kinds every run records (observer_kind.h), NULL-terminated, in the
 * order their results go into data.h5. */
extern const struct grains_observer_kind *const grains_run_observer_kinds[];

/* Defaults of every parameter. */
void grains_run_params_defaults(grains_run_params *p);

/* Cross-parameter checks and resolution of "auto" values. Returns 0 or -1 with a
 * one-line message naming the parameter. */
int grains_run_params_resolve(grains_run_params *p, char *err, size_t errlen);

typedef struct grains_run_options {
    int quiet;              /* no progress line */
    double checkpoint_every;/* wall-clock seconds between checkpoints (0: only on SIGINT/SIGTERM) */
    uint64_t stop_after_events; /* testing: behave as if interrupted at the first progress tick
                                   (every 65536 events) after this many events (0: never) */
    int force;              /* replace the run a directory holds (else such a directory is refused) */
    /* fuzzing only (fuzz/fuzz_checkpoint.c; 0 otherwise). A resume then steps a loaded
     * state at most this many events (its next progress tick brought closer) and, with
     * stop_after_events, stops there without writing a checkpoint; and it computes each
     * checkpoint's CRC-32 over every byte (a file the walk cannot read is refused) but does
     * not compare it with the stored one: a harness that mutates a checkpoint need not
     * restamp it, and nothing is written that the reader does not depend on. */
    uint64_t fuzz_steps;
} grains_run_options;

/* Run and write DIR/summary.json, DIR/data.h5 and the snapshots. The directory is
 * created only once the state has been built; the results appear in it when complete.
 * A directory that holds another run is refused (2) unless opt->force; forced, its
 * outputs are removed first (grains/rundir.h). DIR/run_identity.json records the run.
 * Checkpoints (DIR/checkpoint-0.h5 and -1.h5, in turn, each written atomically) every
 * opt->checkpoint_every wall seconds and on SIGINT/SIGTERM; removed on completion.
 * Returns 0; 2 bad input (nothing written); 1 a failure while running; 3 interrupted by
 * a signal after writing a checkpoint (message in err says how to resume). */
int grains_run_execute(const grains_run_params *p, const char *dir, const grains_run_options *opt,
                       char *err, size_t errlen);

/* Continue the run in DIR from its newest usable checkpoint: one whose CRC-32 matches
 * its contents and whose identity is that of DIR/run_identity.json (a damaged or
 * foreign checkpoint is refused, said on stderr, and the other one used). The result
 * is bit-identical to an uninterrupted run with the same parameters (wall-clock fields
 * aside). Returns as grains_run_execute; 2 if there is no usable checkpoint. */
int grains_run_resume(const char *dir, const grains_run_options *opt, char *err, size_t errlen);

/* The observers a run records in its measurement (grains_run_observer_kinds, with the
 * sample clocks of sampling.h), made from resolved parameters and attached to sim (in
 * place of its observers) as a run's measurement starts them: for benchmarks of what a
 * run costs (bench_workload --observers). The sim's driver must be set. NULL: out of
 * memory. Destroy after the last advance (sim keeps pointers into it until then). */
typedef struct grains_run_observers grains_run_observers;
struct grains_sim;
grains_run_observers *grains_run_observers_start(const grains_run_params *p, struct grains_sim *sim);
void grains_run_observers_destroy(grains_run_observers *o);

/* grains_henderson_contact_value, the Enskog rate and the rest of the kinetic theory:
 * grains/theory.h (included here for the callers of the old declaration). */

#endif
