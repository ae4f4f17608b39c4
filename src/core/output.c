#include "grains/output.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef GRAINS_VERSION_STRING
#define GRAINS_VERSION_STRING "0.0.0"
#endif
#ifndef GRAINS_GIT_REVISION
#define GRAINS_GIT_REVISION "unknown"
#endif

const char *grains_version(void) { return GRAINS_VERSION_STRING; }
const char *grains_git_revision(void) { return GRAINS_GIT_REVISION; }

int grains_output_make_dir(const char *dir, char *err, size_t errlen)
{
    char path[4096];
    if (strlen(dir) >= sizeof path || *dir == '\0') {
        snprintf(err, errlen, "--out: bad directory name");
        return -1;
    }
    strcpy(path, dir);
    for (char *p = path + 1; ; ++p) {
        if (*p == '/' || *p == '\0') {
            char saved = *p;
            *p = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST) {
                snprintf(err, errlen, "cannot create directory '%s': %s", path, strerror(errno));
                return -1;
            }
            *p = saved;
            if (saved == '\0') break;
        }
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "'%s' is not a directory", dir);
        return -1;
    }
    return 0;
}

int grains_atomic_begin(grains_atomic_file *f, const char *dir, const char *name)
{
    int a = snprintf(f->final_path, sizeof f->final_path, "%s/%s", dir, name);
    int b = snprintf(f->tmp_path, sizeof f->tmp_path, "%s/.%s.tmp.%ld", dir, name, (long)getpid());
    if (a < 0 || b < 0 || (size_t)a >= sizeof f->final_path || (size_t)b >= sizeof f->tmp_path) return -1;
    return 0;
}

int grains_atomic_commit(grains_atomic_file *f)
{
    return rename(f->tmp_path, f->final_path) == 0 ? 0 : -1;
}

void grains_atomic_abort(grains_atomic_file *f) { unlink(f->tmp_path); }

static void add_param_json(cJSON *obj, const grains_param_spec *spec, const void *params)
{
    const char *p = (const char *)params + spec->offset;
    switch (spec->type) {
    case GRAINS_PARAM_INT: cJSON_AddNumberToObject(obj, spec->name, (double)*(const int64_t *)p); break;
    case GRAINS_PARAM_DOUBLE: cJSON_AddNumberToObject(obj, spec->name, *(const double *)p); break;
    case GRAINS_PARAM_CHOICE: cJSON_AddStringToObject(obj, spec->name, spec->choices[*(const int *)p]); break;
    }
}

cJSON *grains_summary_new(const char *command, const grains_param_spec *table, const void *params,
                          uint64_t seed)
{
    cJSON *s = cJSON_CreateObject();
    cJSON_AddStringToObject(s, "command", command);
    cJSON_AddStringToObject(s, "grains_version", grains_version());
    cJSON_AddStringToObject(s, "git_revision", grains_git_revision());
    cJSON_AddNumberToObject(s, "seed", (double)seed);
    cJSON *p = cJSON_AddObjectToObject(s, "parameters");
    for (; table->name; ++table) add_param_json(p, table, params);
    return s;
}

int grains_summary_write(const cJSON *summary, const char *dir, char *err, size_t errlen)
{
    grains_atomic_file af;
    if (grains_atomic_begin(&af, dir, "summary.json") != 0) {
        snprintf(err, errlen, "output path too long");
        return -1;
    }
    char *text = cJSON_Print(summary);
    if (!text) {
        snprintf(err, errlen, "out of memory formatting summary.json");
        return -1;
    }
    FILE *f = fopen(af.tmp_path, "w");
    int ok = f && fputs(text, f) >= 0 && fputc('\n', f) != EOF;
    if (f && fclose(f) != 0) ok = 0;
    free(text);
    if (!ok || grains_atomic_commit(&af) != 0) {
        snprintf(err, errlen, "cannot write '%s': %s", af.final_path, strerror(errno));
        grains_atomic_abort(&af);
        return -1;
    }
    return 0;
}

/* ---- HDF5 ---- */

/* Create every group on the way to the last component of path; returns the
 * parent group (to be closed by the caller) and the leaf name. */
static hid_t open_parent(hid_t file, const char *path, char *leaf, size_t leaflen)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", path);
    char *slash = strrchr(buf, '/');
    if (!slash) {
        snprintf(leaf, leaflen, "%s", buf);
        return H5Gopen2(file, "/", H5P_DEFAULT);
    }
    *slash = '\0';
    snprintf(leaf, leaflen, "%s", slash + 1);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gcpl, 0); /* no timestamps: same run, same bytes */
    hid_t g;
    if (H5Lexists(file, buf, H5P_DEFAULT) > 0) g = H5Gopen2(file, buf, H5P_DEFAULT);
    else g = H5Gcreate2(file, buf, lcpl, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    H5Pclose(lcpl);
    return g;
}

static int read_array(hid_t file, const char *path, hid_t type, size_t elsize, void **x, size_t *n);

/* A dataset of rank 1 or 2 (dims[1] ignored for rank 1). */
static int write_dataset(hid_t file, const char *path, hid_t type, const void *x, int rank, const hsize_t *dims)
{
    char leaf[1024];
    hid_t g = open_parent(file, path, leaf, sizeof leaf);
    if (g < 0) return -1;
    hid_t space = H5Screate_simple(rank, dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0); /* no timestamps: same run, same bytes */
    hid_t ds = H5Dcreate2(g, leaf, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    hsize_t count = dims[0] * (rank > 1 ? dims[1] : 1);
    int rc = 0;
    if (ds < 0) rc = -1;
    else if (count > 0 && H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, x) < 0) rc = -1;
    if (ds >= 0) H5Dclose(ds);
    H5Sclose(space);
    H5Gclose(g);
    return rc;
}

static int write_array(hid_t file, const char *path, hid_t type, const void *x, size_t n)
{
    hsize_t dims[1] = {(hsize_t)n};
    return write_dataset(file, path, type, x, 1, dims);
}

int grains_h5_write_doubles_2d(hid_t file, const char *path, const double *x, size_t rows, size_t cols)
{
    hsize_t dims[2] = {(hsize_t)rows, (hsize_t)cols};
    return write_dataset(file, path, H5T_NATIVE_DOUBLE, x, 2, dims);
}

int grains_h5_write_blob(hid_t file, const char *path, const void *data, size_t bytes)
{
    return write_array(file, path, H5T_NATIVE_UCHAR, data, bytes);
}

int grains_h5_read_blob(hid_t file, const char *path, void *data, size_t bytes)
{
    void *buf = NULL;
    size_t n = 0;
    if (read_array(file, path, H5T_NATIVE_UCHAR, 1, &buf, &n) != 0) return -1;
    int rc = n == bytes ? 0 : -1;
    if (!rc) memcpy(data, buf, bytes);
    free(buf);
    return rc;
}

int grains_h5_write_doubles(hid_t file, const char *path, const double *x, size_t n)
{
    return write_array(file, path, H5T_NATIVE_DOUBLE, x, n);
}

int grains_h5_write_u64s(hid_t file, const char *path, const uint64_t *x, size_t n)
{
    return write_array(file, path, H5T_NATIVE_UINT64, x, n);
}

hid_t grains_h5_create(const char *path)
{
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_obj_track_times(fcpl, 0);
    /* the 1.8 file format: its superblock, object headers and indices carry checksums,
     * which HDF5 verifies on every read, so damaged metadata is refused instead of
     * being walked (HDF5 1.10's parser of the unchecked format crashes on some damage) */
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, fcpl, fapl);
    H5Pclose(fapl);
    H5Pclose(fcpl);
    return f;
}

int grains_h5_has_checksums(const char *path)
{
    static const unsigned char signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    unsigned char head[9];
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    size_t got = fread(head, 1, sizeof head, f);
    fclose(f);
    /* the superblock at offset 0 (grains writes no user block); version >= 2 is checksummed */
    return got == sizeof head && !memcmp(head, signature, sizeof signature) && head[8] >= 2;
}

int grains_h5_set_attr_double(hid_t loc, const char *name, double value)
{
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    int rc = (a >= 0 && H5Awrite(a, H5T_NATIVE_DOUBLE, &value) >= 0) ? 0 : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    return rc;
}

int grains_h5_set_attr_string(hid_t loc, const char *name, const char *value)
{
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, strlen(value) + 1);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    int rc = (a >= 0 && H5Awrite(a, type, value) >= 0) ? 0 : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    return rc;
}

int grains_h5_write_params(hid_t loc, const char *command, const grains_param_spec *table,
                           const void *params, uint64_t seed)
{
    int rc = 0;
    rc |= grains_h5_set_attr_string(loc, "command", command);
    rc |= grains_h5_set_attr_string(loc, "grains_version", grains_version());
    rc |= grains_h5_set_attr_string(loc, "git_revision", grains_git_revision());
    char seedbuf[32];
    snprintf(seedbuf, sizeof seedbuf, "%llu", (unsigned long long)seed);
    rc |= grains_h5_set_attr_string(loc, "seed", seedbuf);
    for (; table->name; ++table) {
        const char *p = (const char *)params + table->offset;
        if (H5Aexists(loc, table->name) > 0) continue; /* "seed" is written above, exactly */
        if (table->type == GRAINS_PARAM_CHOICE)
            rc |= grains_h5_set_attr_string(loc, table->name, table->choices[*(const int *)p]);
        else if (table->type == GRAINS_PARAM_INT)
            rc |= grains_h5_set_attr_double(loc, table->name, (double)*(const int64_t *)p);
        else
            rc |= grains_h5_set_attr_double(loc, table->name, *(const double *)p);
    }
    return rc ? -1 : 0;
}

int grains_h5_write_histogram(hid_t file, const char *path, const grains_histogram *h)
{
    if (grains_h5_write_u64s(file, path, h->counts, (size_t)h->nbins) != 0) return -1;
    hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
    if (ds < 0) return -1;
    int rc = 0;
    rc |= grains_h5_set_attr_double(ds, "lo", h->lo);
    rc |= grains_h5_set_attr_double(ds, "hi", h->hi);
    rc |= grains_h5_set_attr_double(ds, "nbins", (double)h->nbins);
    rc |= grains_h5_set_attr_double(ds, "underflow", (double)h->underflow);
    rc |= grains_h5_set_attr_double(ds, "overflow", (double)h->overflow);
    rc |= grains_h5_set_attr_double(ds, "n", (double)h->n);
    rc |= grains_h5_set_attr_double(ds, "sum1", h->sum1);
    rc |= grains_h5_set_attr_double(ds, "sum2", h->sum2);
    rc |= grains_h5_set_attr_double(ds, "sum4", h->sum4);
    H5Dclose(ds);
    return rc ? -1 : 0;
}

int grains_h5_get_attr_double(hid_t loc, const char *obj, const char *name, double *value)
{
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) <= 0) return -1;
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return -1;
    int rc = H5Aread(a, H5T_NATIVE_DOUBLE, value) >= 0 ? 0 : -1;
    H5Aclose(a);
    return rc;
}

static int read_array(hid_t file, const char *path, hid_t type, size_t elsize, void **x, size_t *n)
{
    if (H5Lexists(file, path, H5P_DEFAULT) <= 0) return -1;
    hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
    if (ds < 0) return -1;
    hid_t space = H5Dget_space(ds);
    hssize_t count = H5Sget_simple_extent_npoints(space);
    int rc = -1;
    if (count >= 0) {
        *n = (size_t)count;
        *x = malloc(elsize * (*n ? *n : 1));
        if (*x && (*n == 0 || H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, *x) >= 0)) rc = 0;
        else { free(*x); *x = NULL; }
    }
    H5Sclose(space);
    H5Dclose(ds);
    return rc;
}

int grains_h5_read_doubles(hid_t file, const char *path, double **x, size_t *n)
{
    return read_array(file, path, H5T_NATIVE_DOUBLE, sizeof(double), (void **)x, n);
}

int grains_h5_read_u64s(hid_t file, const char *path, uint64_t **x, size_t *n)
{
    return read_array(file, path, H5T_NATIVE_UINT64, sizeof(uint64_t), (void **)x, n);
}

/* A count stored as a double: finite, whole, in [0, 2^64) (else not a count; the cast
 * of anything else to uint64_t is undefined, found by fuzz/fuzz_analyze.c). */
static int count_from_double(double v, uint64_t *out)
{
    if (!(v >= 0.0 && v < 18446744073709551616.0) || v != floor(v)) return -1;
    *out = (uint64_t)v;
    return 0;
}

int grains_h5_read_histogram(hid_t file, const char *path, grains_histogram *h)
{
    memset(h, 0, sizeof *h);
    size_t n = 0;
    if (grains_h5_read_u64s(file, path, &h->counts, &n) != 0) return -1;
    double v;
    int rc = 0;
    h->nbins = (int64_t)n;
    rc |= grains_h5_get_attr_double(file, path, "lo", &h->lo);
    rc |= grains_h5_get_attr_double(file, path, "hi", &h->hi);
    rc |= grains_h5_get_attr_double(file, path, "underflow", &v) || count_from_double(v, &h->underflow);
    rc |= grains_h5_get_attr_double(file, path, "overflow", &v) || count_from_double(v, &h->overflow);
    rc |= grains_h5_get_attr_double(file, path, "n", &v) || count_from_double(v, &h->n);
    if (!isfinite(h->lo) || !isfinite(h->hi)) rc = -1;
    rc |= grains_h5_get_attr_double(file, path, "sum1", &h->sum1);
    rc |= grains_h5_get_attr_double(file, path, "sum2", &h->sum2);
    rc |= grains_h5_get_attr_double(file, path, "sum4", &h->sum4);
    if (rc) { grains_histogram_free(h); return -1; }
    return 0;
}
