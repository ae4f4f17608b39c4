/* Run outputs: the output directory, atomic files, summary.json and data.h5.
 *
 * Every file is written under a temporary name in its final directory and
 * renamed into place when complete (rename(2) is atomic on POSIX file
 * systems), so an interrupted run never leaves a file that looks complete.
 */
#ifndef GRAINS_OUTPUT_H
#define GRAINS_OUTPUT_H

#include <stddef.h>
#include <stdint.h>
#include <cjson/cJSON.h>
#include <hdf5.h>

#include "grains/config.h"
#include "grains/histogram.h"

const char *grains_version(void);
const char *grains_git_revision(void);

/* mkdir -p DIR. Returns 0 or -1 with a message. */
int grains_output_make_dir(const char *dir, char *err, size_t errlen);

typedef struct grains_atomic_file {
    char final_path[4096];
    char tmp_path[4096];
} grains_atomic_file;

/* Choose DIR/.NAME.tmp.<pid> as the temporary name of DIR/NAME. */
int grains_atomic_begin(grains_atomic_file *f, const char *dir, const char *name);
/* Rename the temporary file into place. */
int grains_atomic_commit(grains_atomic_file *f);
/* Remove the temporary file. */
void grains_atomic_abort(grains_atomic_file *f);

/* A summary object with "command", "grains_version", "git_revision", "seed"
 * and "parameters" (every resolved parameter of the table). */
cJSON *grains_summary_new(const char *command, const grains_param_spec *table, const void *params,
                          uint64_t seed);
/* Write DIR/summary.json atomically. */
int grains_summary_write(const cJSON *summary, const char *dir, char *err, size_t errlen);

/* Create (truncate) an HDF5 file with no timestamps in it, so the same run gives
 * the same bytes. */
hid_t grains_h5_create(const char *path);
/* 1 if path is an HDF5 file as grains_h5_create writes it: the signature at offset 0 and
 * a superblock of version 2 or later (metadata with checksums); 0 otherwise. Read
 * before HDF5 is let at a file that must be ours (checkpoints). */
int grains_h5_has_checksums(const char *path);

/* HDF5 helpers. Paths may contain groups ("velocity/histogram"); missing
 * groups are created. All return 0 or -1. */
int grains_h5_write_params(hid_t loc, const char *command, const grains_param_spec *table,
                           const void *params, uint64_t seed);
int grains_h5_write_histogram(hid_t file, const char *path, const grains_histogram *h);
int grains_h5_write_doubles(hid_t file, const char *path, const double *x, size_t n);
int grains_h5_write_u64s(hid_t file, const char *path, const uint64_t *x, size_t n);
/* Raw bytes (checkpoints): read back only into a buffer of exactly the same size. */
int grains_h5_write_blob(hid_t file, const char *path, const void *data, size_t bytes);
int grains_h5_read_blob(hid_t file, const char *path, void *data, size_t bytes);
/* A rows x cols row-major array. */
int grains_h5_write_doubles_2d(hid_t file, const char *path, const double *x, size_t rows, size_t cols);
int grains_h5_set_attr_double(hid_t loc, const char *name, double value);
int grains_h5_set_attr_string(hid_t loc, const char *name, const char *value);

/* Readers (for grains analyze and tests). The histogram's counts are allocated. */
int grains_h5_read_histogram(hid_t file, const char *path, grains_histogram *h);
int grains_h5_read_doubles(hid_t file, const char *path, double **x, size_t *n);
int grains_h5_read_u64s(hid_t file, const char *path, uint64_t **x, size_t *n);
int grains_h5_get_attr_double(hid_t loc, const char *obj, const char *name, double *value);

#endif
