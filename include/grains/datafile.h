/* The names inside grains' HDF5 files: data.h5 (the results of a run or of the model)
 * and the checkpoints. Every writer and every reader names its groups, datasets and
 * attributes through these macros, so that the files are agreed on in one place
 * (docs/analysis.md describes what each one holds). The names are a contract: add
 * freely, never rename.
 *
 * Macros rather than const strings: they concatenate into paths at compile time
 * (GRAINS_DF_VELOCITY "/" ...) and serve as snprintf formats. */
#ifndef GRAINS_DATAFILE_H
#define GRAINS_DATAFILE_H

/* ---- data.h5 ---------------------------------------------------------------- */

/* Root attributes: the command, version, git revision, seed and every parameter
 * (grains_h5_write_params, output.c), named after the parameter table. */
#define GRAINS_DF_ATTR_COMMAND "command"
#define GRAINS_DF_ATTR_GRAINS_VERSION "grains_version"
#define GRAINS_DF_ATTR_GIT_REVISION "git_revision"
#define GRAINS_DF_ATTR_SEED "seed"
/* the model's data.h5 (grains model) adds these root attributes */
#define GRAINS_DF_ATTR_REPLICAS "replicas"
#define GRAINS_DF_ATTR_SIGMA_REF "sigma_ref"

/* A histogram is a dataset of uint64 counts with these attributes
 * (grains_h5_write_histogram / grains_h5_read_histogram). */
#define GRAINS_DF_HIST_LO "lo"
#define GRAINS_DF_HIST_HI "hi"
#define GRAINS_DF_HIST_NBINS "nbins"
#define GRAINS_DF_HIST_UNDERFLOW "underflow"
#define GRAINS_DF_HIST_OVERFLOW "overflow"
#define GRAINS_DF_HIST_N "n"
#define GRAINS_DF_HIST_SUM1 "sum1"
#define GRAINS_DF_HIST_SUM2 "sum2"
#define GRAINS_DF_HIST_SUM4 "sum4"

/* velocity observer (and the model): v_x, v_y pooled, centre-of-mass frame */
#define GRAINS_DF_VELOCITY_HISTOGRAM "velocity/histogram"
/* c_x = v_x / sqrt(T(t)), each sample scaled by its own temperature (observers.h) */
#define GRAINS_DF_VELOCITY_SCALED "velocity/scaled_histogram"
#define GRAINS_DF_VELOCITY_SPEED "velocity/speed_histogram" /* c = |v| / sqrt(2 T(t)) */
/* attribute of velocity/histogram: the variance of its kurtosis from blocking (blocking.h)
 * over the variance its counts would give as independent values; the factor by which
 * the histogram's counting errors are too small (NaN: the run had too few samples) */
#define GRAINS_DF_ATTR_INEFFICIENCY "statistical_inefficiency"
/* spatial observer: ring k of the concentric rings about the box centre (snprintf format) */
/* a mixture's species k = 1, 2 (observers.h grains_species_obs; attributes mass, radius,
 * disks, temperature on the first) */
#define GRAINS_DF_SPECIES_HISTOGRAM_FMT "species/%d/histogram"
#define GRAINS_DF_SPECIES_SCALED_FMT "species/%d/scaled_histogram"
#define GRAINS_DF_ATTR_MASS "mass"
#define GRAINS_DF_ATTR_TEMPERATURE "temperature"
#define GRAINS_DF_VELOCITY_RING_FMT "velocity/rings/%d"

/* time series (run: time, energy, collisions, heatings; model: step instead of time) */
#define GRAINS_DF_TIMESERIES_TIME "timeseries/time"
#define GRAINS_DF_TIMESERIES_STEP "timeseries/step"
#define GRAINS_DF_TIMESERIES_ENERGY "timeseries/energy"
#define GRAINS_DF_TIMESERIES_COLLISIONS "timeseries/collisions"
#define GRAINS_DF_TIMESERIES_HEATINGS "timeseries/heatings"

/* spatial observer: radial profiles in annuli */
#define GRAINS_DF_PROFILES "profiles"
#define GRAINS_DF_PROFILES_R_EDGES "profiles/r_edges"
#define GRAINS_DF_PROFILES_DENSITY "profiles/density"
#define GRAINS_DF_PROFILES_V2 "profiles/v2"
#define GRAINS_DF_PROFILES_COUNTS "profiles/counts"
#define GRAINS_DF_PROFILES_OBSERVATIONS "profiles/observations"

/* neighbour observers */
#define GRAINS_DF_NEIGHBOURS_N6R "neighbours/n6r"
#define GRAINS_DF_LARGEST_CLUSTER "neighbours/largest_cluster"
#define GRAINS_DF_ATTR_LINK_RADII "link_radii"

/* snapshot observer: every frame, and the final state alone (attributes on snapshot/x) */
#define GRAINS_DF_SNAPSHOTS_TIME "snapshots/time"
#define GRAINS_DF_SNAPSHOTS_STATE "snapshots/state"
#define GRAINS_DF_SNAPSHOTS_IMAGE "snapshots/image" /* [frames][2n] int32: image_x, image_y blocks */
#define GRAINS_DF_SNAPSHOT_X "snapshot/x"
#define GRAINS_DF_SNAPSHOT_Y "snapshot/y"
#define GRAINS_DF_SNAPSHOT_VX "snapshot/vx"
#define GRAINS_DF_SNAPSHOT_VY "snapshot/vy"
/* rough disks: the spins (z component of the angular velocity) of every frame, [frames][n] */
#define GRAINS_DF_SNAPSHOTS_SPIN "snapshots/spin"
#define GRAINS_DF_SNAPSHOT_SPIN "snapshot/spin"
#define GRAINS_DF_ATTR_TIME "time"
#define GRAINS_DF_ATTR_RADIUS "radius"

/* free-flight observer: histogram of the time between successive collisions of a disk
 * (both partners), with the totals behind the per-disk collision frequency */
#define GRAINS_DF_FREE_FLIGHT_HISTOGRAM "free_flight/histogram"
/* the mean-squared displacement (msd.h): lags and the mean MSD over the segments */
#define GRAINS_DF_MSD_LAG "msd/lag"
#define GRAINS_DF_MSD_VALUE "msd/value"
#define GRAINS_DF_ATTR_MEAN_FREE_TIME_SCALE "time_scale"  /* the bins' unit: Enskog mean free time */
#define GRAINS_DF_ATTR_DISK_COLLISIONS "disk_collisions"  /* collisions counted per disk (2 per collision) */
#define GRAINS_DF_ATTR_DISKS "disks"
#define GRAINS_DF_ATTR_DURATION "duration"                /* time observed */

/* collision-loss observer: histogram of the kinetic energy lost in each collision */
#define GRAINS_DF_COLLISION_LOSS_HISTOGRAM "collision_loss/histogram"
#define GRAINS_DF_ATTR_ENERGY_SCALE "energy_scale"        /* the bins' unit: (1 - eta^2) T at the start */
#define GRAINS_DF_ATTR_TEMPERATURE_START "temperature_start"

/* rotation observer (rough disks only): c_w = w sqrt(I / T_rot(t)) pooled over samples,
 * and per sample T_tr = <|v - v_cm|^2>/2 and T_rot = I <w^2> (observers.h); the
 * histogram's attributes give inertia = I / (m r^2) and beta */
#define GRAINS_DF_ROTATION_SCALED "rotation/scaled_histogram"
#define GRAINS_DF_ROTATION_TIME "rotation/time"
#define GRAINS_DF_ROTATION_T_TR "rotation/translational_temperature"
#define GRAINS_DF_ROTATION_T_ROT "rotation/rotational_temperature"
#define GRAINS_DF_ATTR_INERTIA "inertia"
#define GRAINS_DF_ATTR_BETA "beta"

/* ---- checkpoints ------------------------------------------------------------ */

/* root attributes */
#define GRAINS_CK_ATTR_SEQUENCE "sequence"
#define GRAINS_CK_ATTR_RUN_IDENTITY "run_identity"
#define GRAINS_CK_ATTR_CRC "state_crc32"  /* CRC-32 of everything else in the file */
/* the layout of the checkpoint: 3 = every part as named fields, one dataset per field
 * (run/params, run/baseline, engine/..., drive/state, drive/wall, observers/<kind name>/;
 * README.md "Checkpoints and restart"). 2 (observers as fields, the rest raw structs) and
 * checkpoints without it, from before, are refused. */
#define GRAINS_CK_ATTR_LAYOUT "checkpoint_layout"
#define GRAINS_CK_LAYOUT 3

#define GRAINS_CK_RUN_PARAMS "run/params"      /* one field per parameter, named after the table */
#define GRAINS_CK_RUN_SAMPLER "run/sampler"    /* the sample clocks' state (sampling.h) */
#define GRAINS_CK_RUN_BASELINE "run/baseline"  /* the run's phase and counters at the measurement's start */
#define GRAINS_CK_ENGINE "engine"              /* sim, particles, particles_local, cells, calendar (checkpoint.h) */
#define GRAINS_CK_DRIVE_STATE "drive/state"    /* the timed drive's fields (grains_drive_save, drivers.h) */
#define GRAINS_CK_DRIVE_WALL "drive/wall"      /* the wall rule's fields (grains_wall_save, wall_rules.h) */
/* observer kind NAME saves its fields in group GRAINS_CK_OBSERVERS "/" NAME */
#define GRAINS_CK_OBSERVERS "observers"

#endif
