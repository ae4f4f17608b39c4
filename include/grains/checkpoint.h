/* Checkpoints of the engine state, for restarts that continue bit for bit.
 *
 * Everything is stored as named fields, never as struct bytes or pointers: one HDF5
 * dataset per field, with its own type (double, uint64, int64, uint32, int32, uint8),
 * so that a checkpoint does not depend on how a struct is laid out in memory, and a
 * field added to or removed from a struct is an error naming the field (never a
 * misread). The values are the exact bits in memory (no conversion), which is what
 * makes the continuation exact. The engine's state (grains_sim_save) is
 *   GROUP/sim/NAME             each scalar of grains_sim (rng_init.key, ...: its stream)
 *   GROUP/particles/NAME       each field of grains_particle, one value per disk
 *   GROUP/particles_local/NAME each field of grains_particle_local, one per disk
 *   GROUP/cells/NAME           slot (4 per cell), count, overflow
 *   GROUP/calendar/key         the calendar's keys (its buckets are rebuilt from them)
 * Driver, wall rule, observers and the progress callback are not part of the engine
 * state; their owners save them beside it (drivers.h, wall_rules.h, observer_kind.h).
 * The field layer (one typed dataset per field): ckpt_fields.h. The layout is
 * documented in README.md ("Checkpoints and restart"). */
#ifndef GRAINS_CHECKPOINT_H
#define GRAINS_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>
#include <hdf5.h>

#include "grains/ckpt_fields.h"
#include "grains/sim.h"

/* grains_h5_state_crc32: the CRC-32 of a file's contents (the checkpoints' seal). */
#include "grains/h5digest.h"

int grains_sim_save(hid_t file, const char *group, const grains_sim *sim);
/* Rebuild a simulation from a checkpoint (allocates; driver and observers unset). */
int grains_sim_load(hid_t file, const char *group, grains_sim *sim, char *err, size_t errlen);

/* Checks of a state read from a checkpoint (src/formats/checkpoint_check.c): the scalars (before its
 * arrays are allocated) and the whole state (ranges, links, cell list, no overlaps).
 * grains_sim_load applies both. Return 0, or -1 with a message. */
int grains_sim_check_scalars(const grains_sim *sim, char *err, size_t errlen);
int grains_sim_check_state(const grains_sim *sim, char *err, size_t errlen);

#endif
