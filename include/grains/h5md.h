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
 *     position {step, time, value [frames][N][2]}   the snapshots (data.h5 snapshots/)
 *     velocity {step, time, value [frames][N][2]}   step and time hard links to position's
 *   observables
 *     kinetic_energy, collisions, heatings {step, time, value [samples]}  the time series
 *
 * step is the collision count at the frame or sample (Integer, non-decreasing; the
 * same count identifies the same instant in every element), time the simulation time. */
#ifndef GRAINS_H5MD_H
#define GRAINS_H5MD_H

#include <hdf5.h>

#include "grains/observers.h"
#include "grains/sim.h"

/* Write the H5MD groups into an open data.h5 (grains_h5_create). 0 or -1. */
int grains_h5md_write(hid_t file, const grains_sim *sim, const grains_snapshot_obs *snapshots,
                      const grains_timeseries_obs *ts);

#endif
