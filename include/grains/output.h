/* Run outputs: the output directory, atomic files, summary.json and data.h5.
 *
 * Every file is written under a temporary name in its final directory and
 * renamed into place when complete (rename(2) is atomic on POSIX file
 * systems), so an interrupted run never leaves a file that looks complete.
 */
#ifndef GRAINS_OUTPUT_H
#define GRAINS_OUTPUT_H

#include <stddef.h>
#include <stdio.h>
#include <stdint.h>
#include <cjson/cJSON.h>
#include <hdf5.h>

#include "grains/config.h"
#include "grains/histogram.h"

const char *grains_version(void);
const char *grains_git_revision(void);

/* Is DIR usable as an output directory, before anything is written? It must be a
 * non-empty path; if it exists (required when must_exist) it must be a writable
 * directory, else its nearest existing ancestor must be one (not a regular file,
 * not read-only). 0, or -1 with a message "'DIR': why" (the caller names the option). */
int grains_output_check_dir(const char *dir, int must_exist, char *err, size_t errlen);
/* The same for a folder of runs (sweep, reproduce): each of its runs is built in
 * DIR/.sweep/tmp/<id>.<pid>, a run folder held to GRAINS_OUTPUT_DIR_MAX itself, so DIR
 * is held to GRAINS_OUTPUT_RUNS_DIR_MAX (else every run would fail, each with the cause
 * far down a line of its path). */
int grains_output_check_runs_dir(const char *dir, char *err, size_t errlen);

/* The longest output folder grains takes: PATH_MAX (4096, with its NUL) less room for
 * the names it writes inside (a sweep's .sweep/tmp/<id>.<pid>/.checkpoint-0.h5.tmp.<pid>,
 * reproduce's workspace/<id>/ and figures/<figure>/data/...). A longer one is refused
 * before anything is written (grains_output_check_dir), with the cause named. */
#define GRAINS_OUTPUT_DIR_MAX (4095 - 256)
#define GRAINS_OUTPUT_RUNS_DIR_MAX (GRAINS_OUTPUT_DIR_MAX - 64) /* "/.sweep/tmp/" id "." pid, with room */

/* path as shown in a one-line message: itself when short, else its first and last
 * bytes around "...", so that a path near PATH_MAX never pushes the cause out of the
 * message. Returns buf (or path). */
const char *grains_path_shown(const char *path, char *buf, size_t len);

/* mkdir -p DIR. Returns 0 or -1 with a message. */
int grains_output_make_dir(const char *dir, char *err, size_t errlen);
/* BASE/SUB (SUB relative, e.g. "figures/fig2/data"), each folder of SUB made if missing;
 * every one of them must be a folder itself, never a symbolic link (one planted there
 * would take grains' outputs into whatever folder it names). BASE, the user's choice,
 * may be a link. 0, or -1 with a message (errno ELOOP for a link). */
int grains_output_make_subdir(const char *base, const char *sub, char *err, size_t errlen);

typedef struct grains_atomic_file {
    char final_path[4096];
    char tmp_path[4096];
} grains_atomic_file;

/* ---- every output file goes through one writer ----
 * A file is built in memory (an open_memstream FILE for text, HDF5's core driver
 * for data.h5 and checkpoints) and only then written to DIR/.NAME.tmp.<pid> with
 * every write(2), fsync(2) and close(2) checked, and renamed to DIR/NAME. A failure
 * (disk full, an unwritable directory) removes the temporary file and leaves a
 * one-line message "cannot write 'DIR/NAME': CAUSE"; nothing that looks complete.
 *
 * Fault injection for the tests: with GRAINS_TEST_FAIL_WRITE=PATTERN in the
 * environment, writing any file whose final name (the last path component)
 * matches the fnmatch(3) PATTERN fails with ENOSPC after half its bytes. */
int grains_write_file_atomic(const char *final_path, const void *data, size_t len, char *err, size_t errlen);

/* A text output built in memory: fprintf into o->f, then grains_out_commit. */
typedef struct grains_out {
    FILE *f;
    char *buf;
    size_t len;
    char final_path[4096];
} grains_out;
/* Open an in-memory stream for DIR/NAME; 0, or -1 with a message. */
int grains_out_open(grains_out *o, const char *dir, const char *name, char *err, size_t errlen);
/* The same for a whole path. */
int grains_out_open_path(grains_out *o, const char *final_path, char *err, size_t errlen);
/* Finish the stream and write it atomically; frees it either way. 0 or -1 with a message. */
int grains_out_commit(grains_out *o, char *err, size_t errlen);
/* Drop the stream, writing nothing. */
void grains_out_discard(grains_out *o);

/* Choose DIR/.NAME.tmp.<pid> as the temporary name of DIR/NAME. */
int grains_atomic_begin(grains_atomic_file *f, const char *dir, const char *name);
/* Rename the temporary file into place. */
int grains_atomic_commit(grains_atomic_file *f);
/* Remove the temporary file. */
void grains_atomic_abort(grains_atomic_file *f);

/* JSON numbers written exactly. cJSON stores numbers as doubles and prints 15
 * significant digits when they compare equal within a relative epsilon (0.30000000000000004
 * became 0.3, a seed of 9007199254740993 became 9.00719925474099e+15):
 * grains_json_int is an integer printed in full, grains_json_print prints every
 * other number with the fewest digits that read back as the same double (up to 17),
 * and non-finite ones as null. */
cJSON *grains_json_int(int64_t x);
cJSON *grains_json_uint(uint64_t x);
/* cJSON_Print with exact numbers; malloc'ed text, NULL if out of memory. */
char *grains_json_print(const cJSON *root);

/* A summary object with "command", "grains_version", "git_revision", "seed"
 * and "parameters" (every resolved parameter of the table). */
cJSON *grains_summary_new(const char *command, const grains_param_spec *table, const void *params,
                          uint64_t seed);
/* Write DIR/summary.json atomically. */
int grains_summary_write(const cJSON *summary, const char *dir, char *err, size_t errlen);

/* An HDF5 file for FINAL_PATH built in memory (core driver, no backing store) with no
 * timestamps in it, so the same run gives the same bytes; -1 if HDF5 fails. */
hid_t grains_h5_create(const char *final_path);
/* The same for a checkpoint: every group and attribute kept in its (checksummed) object
 * header, never in HDF5's unchecksummed dense storage (output.c says why). */
hid_t grains_h5_create_checkpoint(const char *final_path);
/* Close a file from grains_h5_create and, if ok is nonzero, write its image atomically
 * to final_path (grains_write_file_atomic). The handle is closed exactly once either
 * way. 0, or -1 with a message naming the file. */
int grains_h5_commit(hid_t file, int ok, const char *final_path, char *err, size_t errlen);
/* Silence HDF5's automatic error-stack printing (every caller reports failures itself
 * in one line). */
void grains_h5_quiet(void);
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
/* A dataset of any (memory) type, rank 1 or 2 (dims[1] ignored for rank 1), no timestamps. */
int grains_h5_write_array(hid_t file, const char *path, hid_t type, const void *x, int rank, const hsize_t *dims);
/* Raw bytes: read back only into a buffer of exactly the same size (checkpoints store
 * fields, never these; kept for tests that damage files). */
int grains_h5_write_blob(hid_t file, const char *path, const void *data, size_t bytes);
int grains_h5_read_blob(hid_t file, const char *path, void *data, size_t bytes);
/* A rows x cols row-major array. */
int grains_h5_write_doubles_2d(hid_t file, const char *path, const double *x, size_t rows, size_t cols);
int grains_h5_set_attr_double(hid_t loc, const char *name, double value);
/* Integer-valued attributes as HDF5 integers (H5T_STD_I64LE, H5T_STD_U64LE): counts,
 * sizes and integer parameters, so that readers get integers (f.attrs["n"] indexes). */
int grains_h5_set_attr_int64(hid_t loc, const char *name, int64_t value);
int grains_h5_set_attr_u64(hid_t loc, const char *name, uint64_t value);
int grains_h5_set_attr_string(hid_t loc, const char *name, const char *value);

/* Readers (for grains analyze and tests). The histogram's counts are allocated. */
int grains_h5_read_histogram(hid_t file, const char *path, grains_histogram *h);
int grains_h5_read_doubles(hid_t file, const char *path, double **x, size_t *n);
int grains_h5_read_u64s(hid_t file, const char *path, uint64_t **x, size_t *n);
int grains_h5_get_attr_double(hid_t loc, const char *obj, const char *name, double *value);
/* A fixed-length string attribute of loc (malloc'ed; at most max_bytes long), or NULL when
 * it is missing, of another type, too long or unreadable. */
char *grains_h5_get_attr_string(hid_t loc, const char *name, size_t max_bytes);

#endif
