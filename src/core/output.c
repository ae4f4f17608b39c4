#include "grains/output.h"
#include "grains/datafile.h"
#include "grains/rundir.h"
#include "grains/safe_file.h"

#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <fnmatch.h>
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

const char *grains_path_shown(const char *path, char *buf, size_t len)
{
    size_t n = strlen(path);
    if (n <= 240 || len < 200) return path;
    snprintf(buf, len, "%.80s...%s", path, path + n - 120);
    return buf;
}

int grains_output_check_runs_dir(const char *dir, char *err, size_t errlen)
{
    if (strlen(dir) > GRAINS_OUTPUT_RUNS_DIR_MAX) {
        char shown[256];
        snprintf(err, errlen, "'%s': path too long for a folder of runs (%zu bytes; at most %d, so that the run "
                 "folders inside, DIR/.sweep/tmp/<id>.<pid>, fit in PATH_MAX)", grains_path_shown(dir, shown, sizeof shown),
                 strlen(dir), GRAINS_OUTPUT_RUNS_DIR_MAX);
        return -1;
    }
    return grains_output_check_dir(dir, 0, err, errlen);
}

int grains_output_check_dir(const char *dir, int must_exist, char *err, size_t errlen)
{
    char path[4096], shown[256];
    if (*dir == '\0') {
        snprintf(err, errlen, "'': an empty path");
        return -1;
    }
    if (strlen(dir) > GRAINS_OUTPUT_DIR_MAX) {
        snprintf(err, errlen, "'%s': path too long (%zu bytes; at most %d, so that the files grains writes "
                 "inside fit in PATH_MAX)", grains_path_shown(dir, shown, sizeof shown), strlen(dir),
                 GRAINS_OUTPUT_DIR_MAX);
        return -1;
    }
    strcpy(path, dir);
    struct stat st;
    /* the nearest existing ancestor (the directory itself if it exists) */
    for (;;) {
        size_t len = strlen(path);
        while (len > 1 && path[len - 1] == '/') path[--len] = '\0';
        if (stat(path, &st) == 0) break;
        if (errno == ENOTDIR) {
            /* a component is a regular file: cut back to it */
        } else if (errno != ENOENT) {
            snprintf(err, errlen, "'%.400s': %s", path, strerror(errno));
            return -1;
        } else if (must_exist) {
            snprintf(err, errlen, "'%.400s': no such directory", dir);
            return -1;
        }
        char *slash = strrchr(path, '/');
        if (!slash) { strcpy(path, "."); continue; }
        if (slash == path) slash[1] = '\0';
        else *slash = '\0';
    }
    if (!S_ISDIR(st.st_mode)) {
        if (strcmp(path, dir) == 0) snprintf(err, errlen, "'%.400s' is not a directory", dir);
        else snprintf(err, errlen, "'%.400s': '%.400s' is not a directory", dir, path);
        return -1;
    }
    if (access(path, W_OK | X_OK) != 0) {
        snprintf(err, errlen, "'%.400s': cannot write in '%.400s' (%s)", dir, path, strerror(errno));
        return -1;
    }
    return 0;
}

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
                char shown[256];
                int e = errno;
                snprintf(err, errlen, "cannot create directory '%s': %s", grains_path_shown(path, shown, sizeof shown),
                         strerror(e));
                return -1;
            }
            *p = saved;
            if (saved == '\0') break;
        }
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        char shown[256];
        snprintf(err, errlen, "'%s' is not a directory", grains_path_shown(dir, shown, sizeof shown));
        return -1;
    }
    return 0;
}

int grains_output_make_subdir(const char *base, const char *sub, char *err, size_t errlen)
{
    char path[4096], shown[256];
    int n = snprintf(path, sizeof path, "%s/%s", base, sub);
    if (n < 0 || (size_t)n >= sizeof path || !*sub || *sub == '/') {
        snprintf(err, errlen, "--out: bad directory name");
        errno = ENAMETOOLONG;
        return -1;
    }
    for (char *p = path + strlen(base) + 1;; ++p) {
        if (*p != '/' && *p != '\0') continue;
        char saved = *p;
        *p = '\0';
        struct stat st;
        if (mkdir(path, 0777) != 0 && errno != EEXIST) {
            int e = errno;
            snprintf(err, errlen, "cannot create directory '%s': %s", grains_path_shown(path, shown, sizeof shown),
                     strerror(e));
            errno = e;
            return -1;
        }
        if (lstat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
            int link = lstat(path, &st) == 0 && S_ISLNK(st.st_mode);
            snprintf(err, errlen, "'%s' is %s", grains_path_shown(path, shown, sizeof shown),
                     link ? "a symbolic link that grains did not make (remove it)" : "not a directory");
            errno = link ? ELOOP : ENOTDIR;
            return -1;
        }
        *p = saved;
        if (saved == '\0') return 0;
    }
}

/* The test-only fault: GRAINS_TEST_FAIL_WRITE=PATTERN fails the write of every file
 * whose name matches PATTERN, after half of its bytes (a disk that fills up midway). */
static int injected_failure(const char *final_path)
{
    const char *pattern = getenv("GRAINS_TEST_FAIL_WRITE");
    if (!pattern || !*pattern) return 0;
    const char *name = strrchr(final_path, '/');
    name = name ? name + 1 : final_path;
    return fnmatch(pattern, name, 0) == 0;
}

static int write_all(int fd, const char *data, size_t len)
{
    while (len > 0) {
        ssize_t w = write(fd, data, len);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            if (w == 0) errno = EIO;
            return -1;
        }
        data += w;
        len -= (size_t)w;
    }
    return 0;
}

int grains_write_file_atomic(const char *final_path, const void *data, size_t len, char *err, size_t errlen)
{
    char tmp[4200];
    /* a fresh temporary (grains/safe_file.h): never a link or file someone left there */
    char shown[256];
    int fd = grains_safe_create_tmp(final_path, tmp, sizeof tmp);
    if (fd < 0) {
        int e = errno;
        snprintf(err, errlen, "cannot write '%s': %s", grains_path_shown(final_path, shown, sizeof shown),
                 e == ENAMETOOLONG ? "path too long" : strerror(e));
        return -1;
    }
    int failed = 0, cause = 0;
    if (injected_failure(final_path)) {
        (void)write_all(fd, data, len / 2);
        failed = 1;
        cause = ENOSPC;
    } else if (write_all(fd, data, len) != 0 || fsync(fd) != 0) {
        failed = 1;
        cause = errno;
    }
    if (close(fd) != 0 && !failed) {
        failed = 1;
        cause = errno;
    }
    if (!failed && rename(tmp, final_path) != 0) {
        failed = 1;
        cause = errno;
    }
    if (failed) {
        unlink(tmp);
        snprintf(err, errlen, "cannot write '%s': %s", grains_path_shown(final_path, shown, sizeof shown),
                 strerror(cause));
        return -1;
    }
    return 0;
}

int grains_out_open_path(grains_out *o, const char *final_path, char *err, size_t errlen)
{
    o->buf = NULL;
    o->len = 0;
    o->f = NULL;
    if (strlen(final_path) >= sizeof o->final_path) {
        snprintf(err, errlen, "cannot write '%.400s': path too long", final_path);
        return -1;
    }
    strcpy(o->final_path, final_path);
    o->f = open_memstream(&o->buf, &o->len);
    if (!o->f) {
        snprintf(err, errlen, "cannot write '%s': %s", o->final_path, strerror(errno));
        return -1;
    }
    return 0;
}

int grains_out_open(grains_out *o, const char *dir, const char *name, char *err, size_t errlen)
{
    char path[sizeof o->final_path];
    int k = snprintf(path, sizeof path, "%s/%s", dir, name);
    if (k < 0 || (size_t)k >= sizeof path) {
        snprintf(err, errlen, "cannot write '%.400s/%s': path too long", dir, name);
        o->f = NULL;
        o->buf = NULL;
        return -1;
    }
    return grains_out_open_path(o, path, err, errlen);
}

int grains_out_commit(grains_out *o, char *err, size_t errlen)
{
    int bad = ferror(o->f);
    if (fclose(o->f) != 0) bad = 1;
    o->f = NULL;
    int rc = 0;
    if (bad || !o->buf) {
        snprintf(err, errlen, "cannot write '%s': out of memory", o->final_path);
        rc = -1;
    } else rc = grains_write_file_atomic(o->final_path, o->buf, o->len, err, errlen);
    free(o->buf);
    o->buf = NULL;
    return rc;
}

void grains_out_discard(grains_out *o)
{
    if (o->f) fclose(o->f);
    o->f = NULL;
    free(o->buf);
    o->buf = NULL;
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

cJSON *grains_json_int(int64_t x)
{
    char text[32];
    snprintf(text, sizeof text, "%lld", (long long)x);
    return cJSON_CreateRaw(text);
}

cJSON *grains_json_uint(uint64_t x)
{
    char text[32];
    snprintf(text, sizeof text, "%llu", (unsigned long long)x);
    return cJSON_CreateRaw(text);
}

/* Integers below 1e16 in full; else the first of %.15g, %.16g, %.17g that strtod
 * reads back as x (%.17g always does). */
static void format_double_exact(double x, char *text, size_t len)
{
    if (x == floor(x) && fabs(x) < 1e16) {
        snprintf(text, len, "%.0f", x);
        return;
    }
    for (int digits = 15; digits <= 17; ++digits) {
        snprintf(text, len, "%.*g", digits, x);
        if (strtod(text, NULL) == x) return;
    }
}

/* Turn every number item under item, in place, into a raw item with its exact text
 * (names and order kept). */
static int exact_numbers(cJSON *item)
{
    for (cJSON *child = item->child; child; child = child->next) {
        if (cJSON_IsNumber(child)) {
            if (isfinite(child->valuedouble)) {
                char text[40];
                format_double_exact(child->valuedouble, text, sizeof text);
                char *copy = malloc(strlen(text) + 1);
                if (!copy) return -1;
                strcpy(copy, text);
                child->valuestring = copy; /* freed by cJSON_Delete, as for every raw item */
                child->type = cJSON_Raw;
            } else child->type = cJSON_NULL;
        } else if (exact_numbers(child) != 0) return -1;
    }
    return 0;
}

char *grains_json_print(const cJSON *root)
{
    cJSON *copy = cJSON_Duplicate(root, 1);
    char *text = copy && exact_numbers(copy) == 0 ? cJSON_Print(copy) : NULL;
    cJSON_Delete(copy);
    return text;
}

static void add_param_json(cJSON *obj, const grains_param_spec *spec, const void *params)
{
    const char *p = (const char *)params + spec->offset;
    switch (spec->type) {
    case GRAINS_PARAM_INT: cJSON_AddItemToObject(obj, spec->name, grains_json_int(*(const int64_t *)p)); break;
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
    cJSON_AddItemToObject(s, "seed", grains_json_uint(seed));
    /* the run's identity digest (grains/rundir.h): what a sweep checks a finished run by */
    char *identity = grains_run_identity(command, table, params), digest[16];
    if (identity) {
        grains_identity_digest(identity, digest);
        cJSON_AddStringToObject(s, "identity_crc32", digest);
    }
    free(identity);
    cJSON *p = cJSON_AddObjectToObject(s, "parameters");
    for (; table->name; ++table) add_param_json(p, table, params);
    return s;
}

int grains_summary_write(const cJSON *summary, const char *dir, char *err, size_t errlen)
{
    char path[4200];
    int k = snprintf(path, sizeof path, "%s/summary.json", dir);
    if (k < 0 || (size_t)k >= sizeof path) {
        snprintf(err, errlen, "output path too long");
        return -1;
    }
    char *text = grains_json_print(summary);
    if (!text) {
        snprintf(err, errlen, "cannot write '%s': out of memory", path);
        return -1;
    }
    size_t len = strlen(text);
    text[len] = '\n'; /* the terminating NUL becomes the final newline */
    int rc = grains_write_file_atomic(path, text, len + 1, err, errlen);
    free(text);
    return rc;
}

/* ---- HDF5 ---- */

/* Checkpoints keep every link and attribute in its object header (checksummed in the
 * 1.8 format), never in the "dense" storage HDF5 uses beyond 8 of them: a fractal heap
 * whose blocks carry no checksum, so that one flipped bit there crashed HDF5 1.10.8
 * (double free in H5G__link_release_table, from the CRC walk of a damaged checkpoint).
 * The bounds are far above what a checkpoint's groups hold (about 50). */
#define COMPACT_MAX 4096
#define COMPACT_MIN_DENSE 4000

static int set_compact(hid_t plist)
{
    return H5Pset_link_phase_change(plist, COMPACT_MAX, COMPACT_MIN_DENSE) >= 0 &&
                   H5Pset_attr_phase_change(plist, COMPACT_MAX, COMPACT_MIN_DENSE) >= 0
               ? 0
               : -1;
}

/* 1 if the file's root keeps its links compact (grains_h5_create_checkpoint): its new
 * groups do too. */
static int links_compact(hid_t file)
{
    hid_t root = H5Gopen2(file, "/", H5P_DEFAULT);
    hid_t plist = root >= 0 ? H5Gget_create_plist(root) : -1;
    unsigned max_compact = 0, min_dense = 0;
    int compact = plist >= 0 && H5Pget_link_phase_change(plist, &max_compact, &min_dense) >= 0 &&
                  max_compact == COMPACT_MAX;
    if (plist >= 0) H5Pclose(plist);
    if (root >= 0) H5Gclose(root);
    return compact;
}

/* Open group path, creating each missing component without timestamps (HDF5's
 * intermediate groups would carry the creation second: the same run, other bytes) and,
 * when compact, with compact storage. */
static hid_t open_groups(hid_t file, char *path, int compact)
{
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    int ok = gcpl >= 0 && (!compact || set_compact(gcpl) == 0) && H5Pset_obj_track_times(gcpl, 0) >= 0;
    for (char *p = path; ok && *p; ++p) {
        if (*p != '/' && p[1] != '\0') continue;
        char keep = 0;
        if (*p == '/') {
            if (p == path) continue;
            keep = *p;
            *p = '\0';
        }
        if (H5Lexists(file, path, H5P_DEFAULT) <= 0) {
            hid_t g = H5Gcreate2(file, path, H5P_DEFAULT, gcpl, H5P_DEFAULT);
            if (g < 0) ok = 0;
            else H5Gclose(g);
        }
        if (keep) *p = keep;
    }
    if (gcpl >= 0) H5Pclose(gcpl);
    return ok ? H5Gopen2(file, path, H5P_DEFAULT) : -1;
}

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
    return open_groups(file, buf, links_compact(file));
}

static int read_array(hid_t file, const char *path, hid_t type, size_t elsize, void **x, size_t *n);

/* Data files (not checkpoints, whose every byte is checked by their CRC and read back
 * by HDF5 only once it matches) store every dataset of at least COMPRESS_MIN_BYTES
 * compressed: byte shuffle then deflate (zlib, level COMPRESS_LEVEL), in chunks of at
 * most COMPRESS_CHUNK_BYTES (whole rows). A velocity histogram of 8000 bins, most of
 * them empty, goes from 64 kB to 1-3 kB; deflate is deterministic, so the same run
 * still gives the same bytes. Every HDF5 reader (h5py, h5dump, HDF5's C library)
 * decompresses on reading. Without the deflate filter in the HDF5 library the
 * dataset is written uncompressed. */
#define COMPRESS_MIN_BYTES 1024
#define COMPRESS_LEVEL 4
#define COMPRESS_CHUNK_BYTES ((hsize_t)1 << 20)

static void set_compressed(hid_t dcpl, hid_t type, int rank, const hsize_t *dims)
{
    size_t elsize = H5Tget_size(type);
    hsize_t row = (rank > 1 ? dims[1] : 1) * (hsize_t)elsize;
    if (!elsize || !row || dims[0] * row < COMPRESS_MIN_BYTES || H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) return;
    hsize_t rows = COMPRESS_CHUNK_BYTES / row;
    if (rows < 1) rows = 1;
    if (rows > dims[0]) rows = dims[0];
    hsize_t chunk[2] = {rows, rank > 1 ? dims[1] : 1};
    if (H5Pset_chunk(dcpl, rank, chunk) < 0 || H5Pset_shuffle(dcpl) < 0 || H5Pset_deflate(dcpl, COMPRESS_LEVEL) < 0)
    {
        /* filters that cannot be set: none at all */
        H5Premove_filter(dcpl, H5Z_FILTER_ALL);
        H5Pset_layout(dcpl, H5D_CONTIGUOUS);
    }
}

/* A dataset of rank 1 or 2 (dims[1] ignored for rank 1). */
static int write_dataset(hid_t file, const char *path, hid_t type, const void *x, int rank, const hsize_t *dims)
{
    char leaf[1024];
    hid_t g = open_parent(file, path, leaf, sizeof leaf);
    if (g < 0) return -1;
    hid_t space = H5Screate_simple(rank, dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0); /* no timestamps: same run, same bytes */
    if (!links_compact(file)) set_compressed(dcpl, type, rank, dims);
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

int grains_h5_write_array(hid_t file, const char *path, hid_t type, const void *x, int rank, const hsize_t *dims)
{
    return write_dataset(file, path, type, x, rank, dims);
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

static hid_t create_file(const char *final_path, int compact);

hid_t grains_h5_create(const char *final_path)
{
    return create_file(final_path, 0);
}

hid_t grains_h5_create_checkpoint(const char *final_path)
{
    return create_file(final_path, 1);
}

static hid_t create_file(const char *final_path, int compact)
{
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE), fapl = H5Pcreate(H5P_FILE_ACCESS);
    hid_t f = -1;
    if (compact && fcpl >= 0 && set_compact(fcpl) != 0) {
        H5Pclose(fcpl);
        fcpl = -1;
    }
    /* in memory (grown 1 MiB at a time, never written by HDF5): the disk is touched
     * only by grains_h5_commit, whose every write is checked. The 1.8 file format: its
     * superblock, object headers and indices carry checksums, which HDF5 verifies on
     * every read, so damaged metadata is refused instead of being walked (HDF5 1.10's
     * parser of the unchecked format crashes on some damage) */
    if (fcpl >= 0 && fapl >= 0 && H5Pset_obj_track_times(fcpl, 0) >= 0 &&
        H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST) >= 0 &&
        H5Pset_fapl_core(fapl, (size_t)1 << 16, 0) >= 0)
        f = H5Fcreate(final_path, H5F_ACC_TRUNC, fcpl, fapl);
    if (fcpl >= 0) H5Pclose(fcpl);
    if (fapl >= 0) H5Pclose(fapl);
    return f;
}

/* Bob Jenkins' lookup3 hashlittle (byte-wise), the checksum of HDF5's metadata (HDF5
 * file format specification, "Metadata checksums"). */
static uint32_t rotl32(uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }

static uint32_t lookup3(const unsigned char *k, size_t length)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (uint32_t)length;
    while (length > 12) {
        a += k[0] + ((uint32_t)k[1] << 8) + ((uint32_t)k[2] << 16) + ((uint32_t)k[3] << 24);
        b += k[4] + ((uint32_t)k[5] << 8) + ((uint32_t)k[6] << 16) + ((uint32_t)k[7] << 24);
        c += k[8] + ((uint32_t)k[9] << 8) + ((uint32_t)k[10] << 16) + ((uint32_t)k[11] << 24);
        a -= c; a ^= rotl32(c, 4);  c += b;
        b -= a; b ^= rotl32(a, 6);  a += c;
        c -= b; c ^= rotl32(b, 8);  b += a;
        a -= c; a ^= rotl32(c, 16); c += b;
        b -= a; b ^= rotl32(a, 19); a += c;
        c -= b; c ^= rotl32(b, 4);  b += a;
        length -= 12;
        k += 12;
    }
    if (length == 0) return c;
    uint32_t tail[3] = {0, 0, 0};
    for (size_t i = 0; i < length; ++i) tail[i / 4] += (uint32_t)k[i] << (8 * (i % 4));
    a += tail[0];
    b += tail[1];
    c += tail[2];
    c ^= b; c -= rotl32(b, 14);
    a ^= c; a -= rotl32(c, 11);
    b ^= a; b -= rotl32(a, 25);
    c ^= b; c -= rotl32(b, 16);
    a ^= c; a -= rotl32(c, 4);
    b ^= a; b -= rotl32(a, 14);
    c ^= b; c -= rotl32(b, 24);
    return c;
}

/* H5Fget_file_image of HDF5 1.10 clears the superblock's status flags (set while the
 * file is open for writing) in the image but keeps the checksum computed with them, so
 * a checksummed superblock (version >= 2, grains_h5_create's format) would read back
 * as damaged: restamp its checksum over the bytes as they are. The superblock is at
 * offset 0: signature (8), version, sizes of offsets and lengths, flags, four
 * addresses, checksum. */
static void restamp_superblock(unsigned char *image, size_t size)
{
    if (size < 12 || image[8] < 2 || image[8] > 3) return;
    size_t covered = 12 + 4 * (size_t)image[9];
    if (covered + 4 > size) return;
    uint32_t sum = lookup3(image, covered);
    for (int i = 0; i < 4; ++i) image[covered + (size_t)i] = (unsigned char)(sum >> (8 * i));
}

int grains_h5_commit(hid_t file, int ok, const char *final_path, char *err, size_t errlen)
{
    void *image = NULL;
    ssize_t size = -1;
    if (ok && H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0) size = H5Fget_file_image(file, NULL, 0);
    if (size > 0 && (image = malloc((size_t)size)) != NULL && H5Fget_file_image(file, image, (size_t)size) != size) {
        free(image);
        image = NULL;
    }
    int closed = H5Fclose(file) >= 0;
    int rc = 0;
    if (!ok) {
        snprintf(err, errlen, "cannot write '%s': HDF5 could not store the data", final_path);
        rc = -1;
    } else if (!image || !closed) {
        snprintf(err, errlen, "cannot write '%s': HDF5 could not build the file image (out of memory?)", final_path);
        rc = -1;
    } else {
        restamp_superblock(image, (size_t)size);
        rc = grains_write_file_atomic(final_path, image, (size_t)size, err, errlen);
    }
    free(image);
    return rc;
}

void grains_h5_quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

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

static int set_attr_scalar(hid_t loc, const char *name, hid_t file_type, hid_t mem_type, const void *value)
{
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
    int rc = (a >= 0 && H5Awrite(a, mem_type, value) >= 0) ? 0 : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    return rc;
}

int grains_h5_set_attr_int64(hid_t loc, const char *name, int64_t value)
{
    return set_attr_scalar(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

int grains_h5_set_attr_u64(hid_t loc, const char *name, uint64_t value)
{
    return set_attr_scalar(loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}

char *grains_h5_get_attr_string(hid_t loc, const char *name, size_t max_bytes)
{
    if (H5Aexists(loc, name) <= 0) return NULL;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    hid_t type = a >= 0 ? H5Aget_type(a) : -1;
    char *text = NULL;
    hid_t space = a >= 0 ? H5Aget_space(a) : -1;
    int one = space >= 0 && H5Sget_simple_extent_npoints(space) == 1; /* else H5Aread writes past text */
    if (space >= 0) H5Sclose(space);
    if (one && type >= 0 && H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) == 0) {
        size_t size = H5Tget_size(type);
        hid_t mem = H5Tcopy(H5T_C_S1);
        H5Tset_size(mem, size + 1);
        text = size <= max_bytes ? calloc(size + 1, 1) : NULL;
        if (text && H5Aread(a, mem, text) < 0) {
            free(text);
            text = NULL;
        }
        H5Tclose(mem);
    }
    if (type >= 0) H5Tclose(type);
    if (a >= 0) H5Aclose(a);
    return text;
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
    rc |= grains_h5_set_attr_string(loc, GRAINS_DF_ATTR_COMMAND, command);
    rc |= grains_h5_set_attr_string(loc, GRAINS_DF_ATTR_GRAINS_VERSION, grains_version());
    rc |= grains_h5_set_attr_string(loc, GRAINS_DF_ATTR_GIT_REVISION, grains_git_revision());
    char seedbuf[32];
    snprintf(seedbuf, sizeof seedbuf, "%llu", (unsigned long long)seed);
    rc |= grains_h5_set_attr_string(loc, GRAINS_DF_ATTR_SEED, seedbuf);
    for (; table->name; ++table) {
        const char *p = (const char *)params + table->offset;
        if (H5Aexists(loc, table->name) > 0) continue; /* "seed" is written above, exactly */
        if (table->type == GRAINS_PARAM_CHOICE)
            rc |= grains_h5_set_attr_string(loc, table->name, table->choices[*(const int *)p]);
        else if (table->type == GRAINS_PARAM_INT)
            rc |= grains_h5_set_attr_int64(loc, table->name, *(const int64_t *)p);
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
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_HIST_LO, h->lo);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_HIST_HI, h->hi);
    rc |= grains_h5_set_attr_int64(ds, GRAINS_DF_HIST_NBINS, (int64_t)h->nbins);
    rc |= grains_h5_set_attr_u64(ds, GRAINS_DF_HIST_UNDERFLOW, (uint64_t)h->underflow);
    rc |= grains_h5_set_attr_u64(ds, GRAINS_DF_HIST_OVERFLOW, (uint64_t)h->overflow);
    rc |= grains_h5_set_attr_u64(ds, GRAINS_DF_HIST_N, (uint64_t)h->n);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_HIST_SUM1, h->sum1);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_HIST_SUM2, h->sum2);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_HIST_SUM4, h->sum4);
    H5Dclose(ds);
    return rc ? -1 : 0;
}

int grains_h5_get_attr_double(hid_t loc, const char *obj, const char *name, double *value)
{
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) <= 0) return -1;
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return -1;
    /* one number: an attribute of another type, or of several elements (which H5Aread
     * would write past value), is not the one declared */
    hid_t space = H5Aget_space(a), type = H5Aget_type(a);
    H5T_class_t cls = type >= 0 ? H5Tget_class(type) : H5T_NO_CLASS;
    int rc = space >= 0 && H5Sget_simple_extent_npoints(space) == 1 && (cls == H5T_FLOAT || cls == H5T_INTEGER) &&
                     H5Aread(a, H5T_NATIVE_DOUBLE, value) >= 0
                 ? 0
                 : -1;
    if (space >= 0) H5Sclose(space);
    if (type >= 0) H5Tclose(type);
    H5Aclose(a);
    return rc;
}

/* The largest ratio of data to its deflate stream: deflate codes at most 258 bytes in
 * a symbol of at least 1 bit, 1032:1 (RFC 1951); the zlib header and checksum add bytes. */
#define DEFLATE_MAX_RATIO 1032.0

/* How far a dataset's stored bytes may be outgrown by its data: 1 for a dataset stored
 * as it is (contiguous or chunked, no filter), DEFLATE_MAX_RATIO when its filters are
 * byte shuffle and deflate (what set_compressed writes) with chunks no larger than the
 * dataset; 0 (refused) for any other filter or a chunk larger than the data. */
static double stored_ratio(hid_t ds, hid_t space)
{
    hid_t dcpl = H5Dget_create_plist(ds);
    if (dcpl < 0) return 0;
    double ratio = 1;
    int nf = H5Pget_nfilters(dcpl);
    if (nf < 0) ratio = 0;
    for (int k = 0; k < nf && ratio > 0; ++k) {
        unsigned flags = 0, conf = 0;
        size_t nvalues = 0;
        char name[64];
        H5Z_filter_t id = H5Pget_filter2(dcpl, (unsigned)k, &flags, &nvalues, NULL, sizeof name, name, &conf);
        if (id == H5Z_FILTER_DEFLATE) ratio = DEFLATE_MAX_RATIO;
        else if (id != H5Z_FILTER_SHUFFLE) ratio = 0;
    }
    if (ratio > 0 && H5Pget_layout(dcpl) == H5D_CHUNKED) {
        /* a chunk is decompressed whole: none larger than the dataset's extent */
        hsize_t chunk[H5S_MAX_RANK], dims[H5S_MAX_RANK];
        int rank = H5Pget_chunk(dcpl, H5S_MAX_RANK, chunk), srank = H5Sget_simple_extent_dims(space, dims, NULL);
        if (rank < 1 || rank != srank) ratio = 0;
        for (int k = 0; k < rank && ratio > 0; ++k)
            if (chunk[k] < 1 || chunk[k] > dims[k]) ratio = 0;
    }
    H5Pclose(dcpl);
    return ratio;
}

/* A dataset's declaration checked against its data before anything is allocated: a
 * simple dataspace; the type of the class asked for (integers unsigned, for counts;
 * doubles may come from a float or an integer dataset); its elements stored in full
 * (a declared extent beyond the bytes stored, such as a huge dataset of unwritten
 * chunks, is refused; a compressed dataset, shuffle and deflate only, may hold up to
 * deflate's largest ratio, 1032, times its stored bytes) and, uncompressed, within the
 * file's size. So the allocation is bounded by the file the reader was given (at most
 * 1032 times its size). */
static int declaration_ok(hid_t ds, hid_t space, hid_t type, hssize_t count)
{
    if (H5Sget_simple_extent_type(space) == H5S_NULL) return count == 0;
    hid_t ftype = H5Dget_type(ds);
    if (ftype < 0) return 0;
    H5T_class_t cls = H5Tget_class(ftype), want = H5Tget_class(type);
    size_t fsize = H5Tget_size(ftype);
    int ok = fsize > 0 && fsize <= 16 &&
             (want == H5T_INTEGER ? cls == H5T_INTEGER && H5Tget_sign(ftype) == H5T_SGN_NONE
                                  : cls == H5T_FLOAT || cls == H5T_INTEGER);
    H5Tclose(ftype);
    if (!ok || count == 0) return ok;
    hsize_t stored = H5Dget_storage_size(ds), file_size = 0;
    hid_t file = H5Iget_file_id(ds);
    if (file < 0 || H5Fget_filesize(file, &file_size) < 0) ok = 0;
    if (file >= 0) H5Fclose(file);
    double declared = (double)count * (double)fsize, ratio = ok ? stored_ratio(ds, space) : 0;
    return ok && ratio > 0 && (double)stored * ratio >= declared && declared <= (double)file_size * ratio;
}

static int read_array(hid_t file, const char *path, hid_t type, size_t elsize, void **x, size_t *n)
{
    if (H5Lexists(file, path, H5P_DEFAULT) <= 0) return -1;
    hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
    if (ds < 0) return -1;
    hid_t space = H5Dget_space(ds);
    hssize_t count = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
    int rc = -1;
    if (count >= 0 && declaration_ok(ds, space, type, count)) {
        *n = (size_t)count;
        *x = malloc(elsize * (*n ? *n : 1));
        if (*x && (*n == 0 || H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, *x) >= 0)) rc = 0;
        else { free(*x); *x = NULL; }
    }
    if (space >= 0) H5Sclose(space);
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
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_LO, &h->lo);
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_HI, &h->hi);
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_UNDERFLOW, &v) || count_from_double(v, &h->underflow);
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_OVERFLOW, &v) || count_from_double(v, &h->overflow);
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_N, &v) || count_from_double(v, &h->n);
    if (!isfinite(h->lo) || !isfinite(h->hi)) rc = -1;
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_SUM1, &h->sum1);
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_SUM2, &h->sum2);
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_SUM4, &h->sum4);
    /* the declarations against the data: nbins is the dataset's length, n counts every
     * value entered (in the bins, under and over them), the moments are finite sums of
     * squares (>= 0) */
    double nbins = NAN;
    rc |= grains_h5_get_attr_double(file, path, GRAINS_DF_HIST_NBINS, &nbins);
    if (!rc && nbins != (double)n) rc = -1;
    if (!rc && !(isfinite(h->sum1) && h->sum2 >= 0.0 && isfinite(h->sum2) && h->sum4 >= 0.0 && isfinite(h->sum4)))
        rc = -1;
    if (!rc) {
        uint64_t total = h->underflow, before;
        int wrapped = (total += h->overflow) < h->overflow;
        for (size_t k = 0; k < n && !wrapped; ++k) {
            before = total;
            total += h->counts[k];
            wrapped = total < before;
        }
        if (wrapped || total != h->n) rc = -1;
    }
    if (rc) { grains_histogram_free(h); return -1; }
    return 0;
}
