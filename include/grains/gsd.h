/* GSD files (General Simulation Data, the format of HOOMD-blue, read by OVITO, freud,
 * MDAnalysis and the gsd Python package), written from the published specification
 * (gsd.readthedocs.io: "File layer", version 2.0, and "HOOMD schema", version 1.4).
 * Debian has no C library for it; the layer is small:
 *   header (256 bytes) | data chunks | index (32 bytes per chunk) | name list
 * all little-endian. The whole file is built in memory and written through
 * grains_write_file_atomic, so a failure leaves nothing half-written.
 *
 * Two levels: a generic writer of named chunks per frame (grains_gsd_writer), and
 * the trajectory of a run's snapshots in the HOOMD schema (grains_gsd_write_trajectory). */
#ifndef GRAINS_GSD_H
#define GRAINS_GSD_H

#include <stddef.h>
#include <stdint.h>

#include "grains/observers.h"
#include "grains/sim.h"

/* The chunk types of the file layer (their numeric codes are part of the format). */
typedef enum grains_gsd_type {
    GRAINS_GSD_UINT8 = 1,
    GRAINS_GSD_UINT16 = 2,
    GRAINS_GSD_UINT32 = 3,
    GRAINS_GSD_UINT64 = 4,
    GRAINS_GSD_INT8 = 5,
    GRAINS_GSD_INT16 = 6,
    GRAINS_GSD_INT32 = 7,
    GRAINS_GSD_INT64 = 8,
    GRAINS_GSD_FLOAT = 9,
    GRAINS_GSD_DOUBLE = 10
} grains_gsd_type;

typedef struct grains_gsd_entry {
    uint64_t frame, n, location;
    uint32_t m;
    uint16_t id;
    uint8_t type;
} grains_gsd_entry;

/* A GSD file being built in memory. */
typedef struct grains_gsd_writer {
    unsigned char *buf;          /* the file so far: header (filled at the end) and data */
    size_t len, cap;
    grains_gsd_entry *entries;
    size_t nentries, entries_cap, frame_first; /* frame_first: first entry of the current frame */
    char *names;                 /* the name list: names separated by 0 bytes */
    size_t names_len, names_cap;
    uint16_t nnames;
    uint64_t frame;
    int failed;                  /* out of memory, or a name or size beyond the format's limits */
    char application[64], schema[64];
    uint32_t schema_version;     /* 0xaaaabbbb: aaaa.bbbb */
} grains_gsd_writer;

/* Start a file whose header names the application and the schema (at most 63 bytes each). */
int grains_gsd_begin(grains_gsd_writer *w, const char *application, const char *schema, uint32_t schema_version);
/* A chunk of N x M values of type in the current frame; data holds them in host order
 * (row-major, M the fast index) and is converted to little-endian. Errors are
 * remembered and reported by grains_gsd_commit. */
void grains_gsd_chunk(grains_gsd_writer *w, const char *name, grains_gsd_type type, uint64_t n, uint32_t m,
                      const void *data);
/* Close the current frame and start the next one. */
void grains_gsd_end_frame(grains_gsd_writer *w);
/* Lay out index and name list, write DIR/NAME atomically, free the writer.
 * 0, or -1 with "cannot write 'DIR/NAME': CAUSE". */
int grains_gsd_commit(grains_gsd_writer *w, const char *final_path, char *err, size_t errlen);
/* Free the writer, writing nothing. */
void grains_gsd_discard(grains_gsd_writer *w);

/* The snapshots of a run as a HOOMD-schema trajectory DIR/NAME, one frame per snapshot
 * (the frames of data.h5's snapshots/): configuration/step (the collision count, or
 * the previous frame's step + 1 when that is larger: steps strictly increase),
 * dimensions 2, the box (Lx, Ly, Lz = 0, 0, 0, 0: HOOMD's 2D box; periodic: L x L;
 * circle: 4R x 4R about the circle's centre, so that no minimum image differs from the
 * pair itself, with the radius in log/radius), positions centred at 0, velocities, diameters,
 * images (periodic: particles/image, position + image * L the unwrapped position),
 * and log/time, log/temperature (sum |v - v_cm|^2 / 2N of the frame), log/collisions,
 * log/heatings. */
int grains_gsd_write_trajectory(const char *dir, const char *name, const grains_sim *sim,
                                const grains_snapshot_obs *o, char *err, size_t errlen);

#endif
