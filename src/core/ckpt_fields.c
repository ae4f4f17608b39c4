/* Checkpoint fields (include/grains/ckpt_fields.h): structs, parameter tables, a
 * plug-in's named values and histograms as typed HDF5 datasets, one per field. */
#include "grains/ckpt_fields.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/output.h"

/* group/name; a path that does not fit becomes "" so that the HDF5 call on it
 * fails with an error instead of using a truncated, wrong name. */
static void join(char *buf, size_t len, const char *group, const char *name)
{
    int n = snprintf(buf, len, "%s/%s", group, name);
    if (n < 0 || (size_t)n >= len) buf[0] = '\0';
}

/* ---- fields ---- */

typedef struct stored_type {
    const char *name;
    H5T_class_t class;
    size_t size;
    H5T_sign_t sign;
    hid_t (*native)(void);
} stored_type;

static hid_t native_double(void) { return H5T_NATIVE_DOUBLE; }
static hid_t native_u64(void) { return H5T_NATIVE_UINT64; }
static hid_t native_i64(void) { return H5T_NATIVE_INT64; }
static hid_t native_u32(void) { return H5T_NATIVE_UINT32; }
static hid_t native_i32(void) { return H5T_NATIVE_INT32; }
static hid_t native_u8(void) { return H5T_NATIVE_UINT8; }

/* indexed by grains_ckpt_type */
static const stored_type stored_types[] = {
    {"double", H5T_FLOAT, 8, H5T_SGN_ERROR, native_double}, {"uint64", H5T_INTEGER, 8, H5T_SGN_NONE, native_u64},
    {"int64", H5T_INTEGER, 8, H5T_SGN_2, native_i64},       {"uint32", H5T_INTEGER, 4, H5T_SGN_NONE, native_u32},
    {"int32", H5T_INTEGER, 4, H5T_SGN_2, native_i32},       {"uint8", H5T_INTEGER, 1, H5T_SGN_NONE, native_u8},
};

/* The name of the stored type of a dataset (class, size, sign), or "another type". */
static const char *type_name_of(hid_t dtype, int *match, const stored_type *want)
{
    H5T_class_t cls = H5Tget_class(dtype);
    size_t size = H5Tget_size(dtype);
    H5T_sign_t sign = cls == H5T_INTEGER ? H5Tget_sign(dtype) : H5T_SGN_ERROR;
    *match = 0;
    for (size_t k = 0; k < sizeof stored_types / sizeof *stored_types; ++k) {
        const stored_type *t = &stored_types[k];
        if (t->class == cls && t->size == size && (cls != H5T_INTEGER || t->sign == sign)) {
            *match = t == want;
            return t->name;
        }
    }
    return "another type";
}

int grains_ckpt_save_fields(hid_t file, const char *group, const grains_ckpt_field *fields, size_t nfields,
                            const void *base, size_t stride, size_t n)
{
    char path[512];
    int rc = 0;
    for (size_t f = 0; f < nfields && !rc; ++f) {
        const grains_ckpt_field *fd = &fields[f];
        const stored_type *t = &stored_types[fd->type];
        size_t values = n * fd->count, width = t->size * fd->count;
        /* gather the field of every element into one array (the bytes as in memory) */
        unsigned char *buf = malloc(values ? values * t->size : 1);
        if (!buf) return -1;
        for (size_t k = 0; k < n; ++k) memcpy(buf + k * width, (const char *)base + k * stride + fd->offset, width);
        join(path, sizeof path, group, fd->name);
        hsize_t dims[1] = {(hsize_t)values};
        rc = grains_h5_write_array(file, path, t->native(), buf, 1, dims);
        free(buf);
    }
    return rc ? -1 : 0;
}

void grains_ckpt_copy_fields(void *dst, const void *src, const grains_ckpt_field *fields, size_t nfields)
{
    for (size_t f = 0; f < nfields; ++f)
        memcpy((char *)dst + fields[f].offset, (const char *)src + fields[f].offset,
               fields[f].count * stored_types[fields[f].type].size);
}

typedef struct name_list {
    char **names;
    size_t count, cap;
} name_list;

static herr_t add_name(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)g;
    (void)info;
    name_list *l = data;
    size_t len = strlen(name);
    if (l->count == l->cap || len > 4096) return -1;
    if (!(l->names[l->count] = malloc(len + 1))) return -1;
    memcpy(l->names[l->count++], name, len + 1);
    return 0;
}

/* The names of the members of group (malloc'ed array of malloc'ed names), or -1. One
 * pass over the links (H5Literate): H5Lget_name_by_idx builds and sorts the group's
 * link table on every call, quadratic in the members. */
static int member_names(hid_t file, const char *group, char ***names, size_t *count)
{
    *names = NULL;
    *count = 0;
    if (H5Lexists(file, group, H5P_DEFAULT) <= 0) return -1;
    H5O_info_t info;
    if (H5Oget_info_by_name(file, group, &info, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_GROUP) return -1;
    hid_t g = H5Gopen2(file, group, H5P_DEFAULT);
    if (g < 0) return -1;
    H5G_info_t gi;
    int rc = H5Gget_info(g, &gi) < 0 || gi.nlinks > 100000 ? -1 : 0;
    name_list l = {NULL, 0, rc ? 0 : (size_t)gi.nlinks};
    if (!rc && !(l.names = calloc(l.cap ? l.cap : 1, sizeof *l.names))) rc = -1;
    hsize_t idx = 0;
    if (!rc && H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, &idx, add_name, &l) < 0) rc = -1;
    if (!rc && l.count != l.cap) rc = -1; /* fewer links than the group declares */
    H5Gclose(g);
    *names = l.names;
    *count = l.count;
    return rc;
}

static void free_names(char **names, size_t count)
{
    for (size_t k = 0; k < count; ++k) free(names[k]);
    free(names);
}

/* The first member of group not among the expected names: 0 if none, 1 (named in err) if
 * one, -1 if the group cannot be listed. expected(k) gives the k-th name. */
static int unexpected_member(hid_t file, const char *group, const char *(*expected)(const void *, size_t),
                             const void *list, size_t count, char *err, size_t errlen)
{
    char **names;
    size_t nnames;
    if (member_names(file, group, &names, &nnames) != 0) {
        free_names(names, nnames);
        snprintf(err, errlen, "checkpoint: group '%.200s' is missing or unreadable", group);
        return -1;
    }
    int found = 0;
    for (size_t k = 0; k < nnames && !found; ++k) {
        size_t j = 0;
        while (j < count && strcmp(names[k], expected(list, j)) != 0) ++j;
        if (j == count) {
            snprintf(err, errlen, "checkpoint: unexpected field '%.200s/%.100s' (written by another version of grains)",
                     group, names[k]);
            found = 1;
        }
    }
    free_names(names, nnames);
    return found;
}

static const char *field_name_at(const void *list, size_t k) { return ((const grains_ckpt_field *)list)[k].name; }
static const char *name_at(const void *list, size_t k) { return ((const char *const *)list)[k]; }

int grains_ckpt_check_members(hid_t file, const char *group, const char *const *names, size_t count, char *err,
                              size_t errlen)
{
    if (unexpected_member(file, group, name_at, names, count, err, errlen) != 0) return -1;
    char path[512];
    for (size_t k = 0; k < count; ++k) {
        join(path, sizeof path, group, names[k]);
        if (H5Lexists(file, path, H5P_DEFAULT) <= 0) {
            snprintf(err, errlen, "checkpoint: field '%.300s' is missing (written by another version of grains)", path);
            return -1;
        }
    }
    return 0;
}

int grains_ckpt_load_fields(hid_t file, const char *group, const grains_ckpt_field *fields, size_t nfields,
                            void *base, size_t stride, size_t n, char *err, size_t errlen)
{
    if (unexpected_member(file, group, field_name_at, fields, nfields, err, errlen) != 0) return -1;
    char path[512];
    for (size_t f = 0; f < nfields; ++f) {
        const grains_ckpt_field *fd = &fields[f];
        const stored_type *t = &stored_types[fd->type];
        size_t values = n * fd->count, width = t->size * fd->count;
        join(path, sizeof path, group, fd->name);
        H5O_info_t info;
        if (H5Lexists(file, path, H5P_DEFAULT) <= 0 || H5Oget_info_by_name(file, path, &info, H5P_DEFAULT) < 0 ||
            info.type != H5O_TYPE_DATASET) {
            snprintf(err, errlen, "checkpoint: field '%.300s' is missing (written by another version of grains)", path);
            return -1;
        }
        hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
        if (ds < 0) {
            snprintf(err, errlen, "checkpoint: field '%.300s' is unreadable", path);
            return -1;
        }
        hid_t dtype = H5Dget_type(ds), space = H5Dget_space(ds);
        int match = 0;
        const char *stored = dtype >= 0 ? type_name_of(dtype, &match, t) : "an unreadable type";
        hssize_t points = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
        int rc = -1;
        if (!match)
            snprintf(err, errlen, "checkpoint: field '%.300s' is stored as %s, expected %s", path, stored, t->name);
        else if (points < 0 || (size_t)points != values)
            snprintf(err, errlen, "checkpoint: field '%.300s' has %lld values, expected %zu", path, (long long)points,
                     values);
        else {
            unsigned char *buf = malloc(values ? values * t->size : 1);
            if (buf && (values == 0 || H5Dread(ds, t->native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0)) {
                for (size_t k = 0; k < n; ++k) memcpy((char *)base + k * stride + fd->offset, buf + k * width, width);
                rc = 0;
            } else {
                snprintf(err, errlen, "checkpoint: field '%.300s' is unreadable", path);
            }
            free(buf);
        }
        if (dtype >= 0) H5Tclose(dtype);
        if (space >= 0) H5Sclose(space);
        H5Dclose(ds);
        if (rc) return -1;
    }
    return 0;
}

static int has_name(char **names, size_t count, const char *name)
{
    for (size_t k = 0; k < count; ++k)
        if (!strcmp(names[k], name)) return 1;
    return 0;
}

static int is_group(hid_t file, const char *path)
{
    H5O_info_t info;
    return H5Oget_info_by_name(file, path, &info, H5P_DEFAULT) >= 0 && info.type == H5O_TYPE_GROUP;
}

int grains_ckpt_compare_members(hid_t expected, hid_t actual, const char *group, char *err, size_t errlen)
{
    char **want = NULL, **have = NULL;
    size_t nwant = 0, nhave = 0;
    int rc = 0;
    if (member_names(expected, group, &want, &nwant) != 0) {
        snprintf(err, errlen, "checkpoint: cannot list the fields of '%.300s'", group);
        rc = -1;
    } else if (member_names(actual, group, &have, &nhave) != 0) {
        snprintf(err, errlen, "checkpoint: group '%.300s' is missing or unreadable", group);
        rc = -1;
    }
    for (size_t k = 0; !rc && k < nhave; ++k)
        if (!has_name(want, nwant, have[k])) {
            snprintf(err, errlen, "checkpoint: unexpected field '%.200s/%.100s' (written by another version of grains)",
                     group, have[k]);
            rc = -1;
        }
    for (size_t k = 0; !rc && k < nwant; ++k) {
        char path[512];
        join(path, sizeof path, group, want[k]);
        if (!has_name(have, nhave, want[k]) || is_group(expected, path) != is_group(actual, path)) {
            snprintf(err, errlen, "checkpoint: field '%.300s' is missing (written by another version of grains)", path);
            rc = -1;
        } else if (is_group(expected, path)) {
            rc = grains_ckpt_compare_members(expected, actual, path, err, errlen);
        }
    }
    free_names(want, nwant);
    free_names(have, nhave);
    return rc;
}

/* the parameter table as fields (INT: int64_t, DOUBLE: double, CHOICE: int) */
static grains_ckpt_field *param_fields(const grains_param_spec *table, size_t *count)
{
    size_t n = 0;
    while (table[n].name) ++n;
    grains_ckpt_field *fields = malloc((n ? n : 1) * sizeof *fields);
    if (!fields) return NULL;
    _Static_assert(sizeof(int) == sizeof(int32_t), "a CHOICE parameter (int) is stored as int32");
    for (size_t k = 0; k < n; ++k) {
        grains_ckpt_type type = table[k].type == GRAINS_PARAM_INT      ? GRAINS_CKPT_I64
                                : table[k].type == GRAINS_PARAM_DOUBLE ? GRAINS_CKPT_F64
                                                                       : GRAINS_CKPT_I32;
        fields[k] = (grains_ckpt_field){table[k].name, type, table[k].offset, 1};
    }
    *count = n;
    return fields;
}

int grains_ckpt_save_params(hid_t file, const char *group, const grains_param_spec *table, const void *params)
{
    size_t n;
    grains_ckpt_field *fields = param_fields(table, &n);
    int rc = fields ? grains_ckpt_save_fields(file, group, fields, n, params, 0, 1) : -1;
    free(fields);
    return rc;
}

int grains_ckpt_load_params(hid_t file, const char *group, const grains_param_spec *table, void *params, char *err,
                            size_t errlen)
{
    size_t n;
    grains_ckpt_field *fields = param_fields(table, &n);
    if (!fields) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    int rc = grains_ckpt_load_fields(file, group, fields, n, params, 0, 1, err, errlen);
    free(fields);
    return rc;
}

static int field_path(char *buf, size_t len, const char *group, const char *name)
{
    return snprintf(buf, len, "%s/%s", group, name) < (int)len ? 0 : -1;
}

int grains_ckpt_put_u64s(hid_t file, const char *group, const char *name, const uint64_t *x, size_t n)
{
    char path[512];
    return field_path(path, sizeof path, group, name) ? -1 : grains_h5_write_u64s(file, path, x, n);
}

int grains_ckpt_put_doubles(hid_t file, const char *group, const char *name, const double *x, size_t n)
{
    char path[512];
    return field_path(path, sizeof path, group, name) ? -1 : grains_h5_write_doubles(file, path, x, n);
}

int grains_ckpt_get_u64s(hid_t file, const char *group, const char *name, uint64_t *x, size_t n)
{
    char path[512];
    uint64_t *buf = NULL;
    size_t got = 0;
    if (field_path(path, sizeof path, group, name) || grains_h5_read_u64s(file, path, &buf, &got) != 0) return -1;
    int rc = got == n ? 0 : -1;
    if (!rc && n) memcpy(x, buf, n * sizeof *x);
    free(buf);
    return rc;
}

int grains_ckpt_get_doubles(hid_t file, const char *group, const char *name, double *x, size_t n)
{
    char path[512];
    double *buf = NULL;
    size_t got = 0;
    if (field_path(path, sizeof path, group, name) || grains_h5_read_doubles(file, path, &buf, &got) != 0) return -1;
    int rc = got == n ? 0 : -1;
    if (!rc && n) memcpy(x, buf, n * sizeof *x);
    free(buf);
    return rc;
}

int grains_ckpt_put_u64(hid_t file, const char *group, const char *name, uint64_t v)
{
    return grains_ckpt_put_u64s(file, group, name, &v, 1);
}

int grains_ckpt_get_u64(hid_t file, const char *group, const char *name, uint64_t *v)
{
    return grains_ckpt_get_u64s(file, group, name, v, 1);
}

int grains_ckpt_put_double(hid_t file, const char *group, const char *name, double v)
{
    return grains_ckpt_put_doubles(file, group, name, &v, 1);
}

int grains_ckpt_get_double(hid_t file, const char *group, const char *name, double *v)
{
    return grains_ckpt_get_doubles(file, group, name, v, 1);
}

int grains_histogram_save(hid_t file, const char *path, const grains_histogram *h)
{
    int rc = 0;
    rc |= grains_ckpt_put_double(file, path, "lo", h->lo);
    rc |= grains_ckpt_put_double(file, path, "hi", h->hi);
    rc |= grains_ckpt_put_u64(file, path, "nbins", (uint64_t)h->nbins);
    rc |= grains_ckpt_put_u64(file, path, "underflow", h->underflow);
    rc |= grains_ckpt_put_u64(file, path, "overflow", h->overflow);
    rc |= grains_ckpt_put_u64(file, path, "n", h->n);
    rc |= grains_ckpt_put_double(file, path, "sum1", h->sum1);
    rc |= grains_ckpt_put_double(file, path, "sum2", h->sum2);
    rc |= grains_ckpt_put_double(file, path, "sum4", h->sum4);
    rc |= grains_ckpt_put_u64s(file, path, "counts", h->counts, (size_t)h->nbins);
    return rc ? -1 : 0;
}

int grains_histogram_load(hid_t file, const char *path, grains_histogram *h)
{
    double lo, hi;
    uint64_t nbins;
    if (grains_ckpt_get_double(file, path, "lo", &lo) || grains_ckpt_get_double(file, path, "hi", &hi) ||
        grains_ckpt_get_u64(file, path, "nbins", &nbins))
        return -1;
    /* the binning comes from create (the same parameters): a checkpoint of another one is not ours */
    if (nbins != (uint64_t)h->nbins || lo != h->lo || hi != h->hi) return -1;
    int rc = 0;
    rc |= grains_ckpt_get_u64(file, path, "underflow", &h->underflow);
    rc |= grains_ckpt_get_u64(file, path, "overflow", &h->overflow);
    rc |= grains_ckpt_get_u64(file, path, "n", &h->n);
    rc |= grains_ckpt_get_double(file, path, "sum1", &h->sum1);
    rc |= grains_ckpt_get_double(file, path, "sum2", &h->sum2);
    rc |= grains_ckpt_get_double(file, path, "sum4", &h->sum4);
    rc |= grains_ckpt_get_u64s(file, path, "counts", h->counts, (size_t)h->nbins);
    return rc ? -1 : 0;
}
