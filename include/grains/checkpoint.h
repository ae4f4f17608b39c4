/* Checkpoints of the engine state, for restarts that continue bit for bit.
 *
 * The state is stored as raw bytes (every particle, the cell list, the calendar and
 * the scalars of grains_sim) in an HDF5 group, with the git revision and the struct
 * sizes as attributes: a checkpoint is resumed by the same build of grains that wrote
 * it, which is what makes the continuation exact. Driver, observers and the progress
 * callback are not part of the engine state; their owners save them beside it. */
#ifndef GRAINS_CHECKPOINT_H
#define GRAINS_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>
#include <hdf5.h>

#include "grains/histogram.h"
#include "grains/sim.h"

/* CRC-32 (zlib; it detects every single-bit error and every burst of up to 32
 * bits) over everything an HDF5 file holds: each object's path, each attribute's
 * name and bytes, each dataset's bytes, in name order, as stored (no type
 * conversion). skip_attribute (a root attribute, or NULL) is left out: it holds the
 * result. Returns 0, or -1 if the file cannot be walked (then it is damaged). */
int grains_h5_state_crc32(hid_t file, const char *skip_attribute, uint32_t *crc);

int grains_sim_save(hid_t file, const char *group, const grains_sim *sim);
/* Rebuild a simulation from a checkpoint (allocates; driver and observers unset). */
int grains_sim_load(hid_t file, const char *group, grains_sim *sim, char *err, size_t errlen);

/* Checks of a state read from a checkpoint (state_check.c): the scalars (before its
 * arrays are allocated) and the whole state (ranges, links, cell list, no overlaps).
 * grains_sim_load applies both. Return 0, or -1 with a message. */
int grains_sim_check_scalars(const grains_sim *sim, char *err, size_t errlen);
int grains_sim_check_state(const grains_sim *sim, char *err, size_t errlen);

/* Fields of a plug-in's state (observers, observer_kind.h): one dataset per field,
 * GROUP/NAME, stored with its type, no struct bytes. The readers require exactly the
 * count asked for (a field missing or of another size fails). All return 0 or -1. */
int grains_ckpt_put_u64(hid_t file, const char *group, const char *name, uint64_t v);
int grains_ckpt_get_u64(hid_t file, const char *group, const char *name, uint64_t *v);
int grains_ckpt_put_double(hid_t file, const char *group, const char *name, double v);
int grains_ckpt_get_double(hid_t file, const char *group, const char *name, double *v);
int grains_ckpt_put_u64s(hid_t file, const char *group, const char *name, const uint64_t *x, size_t n);
int grains_ckpt_get_u64s(hid_t file, const char *group, const char *name, uint64_t *x, size_t n);
int grains_ckpt_put_doubles(hid_t file, const char *group, const char *name, const double *x, size_t n);
int grains_ckpt_get_doubles(hid_t file, const char *group, const char *name, double *x, size_t n);

/* Histograms (counts and moments) as fields in group PATH (lo, hi, nbins, underflow,
 * overflow, n, sum1, sum2, sum4, counts). Load requires the same binning as at save. */
int grains_histogram_save(hid_t file, const char *path, const grains_histogram *h);
int grains_histogram_load(hid_t file, const char *path, grains_histogram *h);

#endif
