/* H5MD 1.1 ("HDF5 for molecular data", nongnu.org/h5md, version 1.1.0 of the
 * specification) inside data.h5, beside grains' own groups, so that H5MD readers
 * (h5py scripts written for H5MD, MDAnalysis' H5MD reader, pyh5md) find the
 * trajectory and the observables where the specification puts them:
 *
 *   h5md                      +version = [1, 1]
 *     author                  +name (GRAINS_AUTHOR from the environment, else "unknown")
 *     creator                 +name = "grains", +version
 *   particles/all
 *     box                     +dimension = 2, +boundary = [periodic, periodic] | [none, none]
 *       edges [2]             periodic: (L, L); circle: the bounding square (2R, 2R), a placeholder
 *     position {step, time, value [frames][N][2]}   the snapshots (data.h5 snapshots/; time a
 *                             hard link to snapshots/time)
 *     velocity {step, time, value [frames][N][2]}   step and time hard links to position's
 *     image {step, time, value [frames][N][2]}      periodic box: Integer image counts
 *                             (data.h5 snapshots/image), position + image * edges the
 *                             unwrapped position; step and time links to position's
 *     species [N]             Integer, 0 (one species)
 *     id [N]                  Integer, the disk's index 0 .. N-1 (the XYZ files' id)
 *     mass [N]                Float, 1
 *     radius [N]              Float, r (grains' own element: H5MD names none for a size)
 *   observables
 *     kinetic_energy, collisions, heatings {step, time, value [samples]}  the time series:
 *                             time and value hard links to timeseries/time, energy,
 *                             collisions, heatings (one copy of the data, two names)
 *
 * step (Integer) is the collision count at the frame or sample, raised where needed so
 * that an element's steps strictly increase (step_k = max(collisions_k, step_{k-1} + 1);
 * trajectory.gsd's configuration/step follows the same rule, so its frames have
 * particles/all/position's steps); time is the simulation time. The count itself is in
 * observables/collisions/value. Since each element is raised on its own, one instant may
 * carry different steps in position and in the observables where no collision fell
 * between two entries: match elements by time.
 *
 * Units (the `unit` attribute of value, time, edges, mass and radius, H5MD's unit
 * strings: factors separated by spaces, powers appended): grains' reduced units (README,
 * "Units"), named by symbols of their own: `l` the length unit (the box's: periodic
 * L = 2, circle R = 1 by default), `m` the disk mass, `t` the time unit (velocities in
 * units of the initial temperature's: init_temperature = <v^2>/2 = 1). Counts
 * (collisions, heatings) carry none. */
#define GRAINS_H5MD_UNIT_LENGTH "l"
#define GRAINS_H5MD_UNIT_TIME "t"
#define GRAINS_H5MD_UNIT_MASS "m"
#define GRAINS_H5MD_UNIT_VELOCITY "l t-1"
#define GRAINS_H5MD_UNIT_ENERGY "m l+2 t-2"
#define GRAINS_H5MD_UNIT_ANGULAR_VELOCITY "t-1" /* rough disks: particles/all/angular_velocity */
#ifndef GRAINS_H5MD_H
#define GRAINS_H5MD_H

#include <hdf5.h>

#include "grains/observers.h"
#include "grains/sim.h"

/* Write the H5MD groups into an open data.h5 (grains_h5_create). 0 or -1. */
int grains_h5md_write(hid_t file, const grains_sim *sim, const grains_snapshot_obs *snapshots,
                      const grains_timeseries_obs *ts);

#endif
