/* Checkpoint fields: a struct, a parameter table, a plug-in's named values or a
 * histogram stored as named HDF5 datasets, one per field, each with its own type
 * (double, uint64, int64, uint32, int32, uint8) and the exact bits in memory, so that a
 * checkpoint does not depend on a struct's layout and a field added or removed is an
 * error naming it, never a misread (src/core/ckpt_fields.c). The engine's state on top
 * of it: checkpoint.h. */
#ifndef GRAINS_CKPT_FIELDS_H
#define GRAINS_CKPT_FIELDS_H

#include <stddef.h>
#include <stdint.h>
#include <hdf5.h>

#include "grains/config.h"
#include "grains/histogram.h"

/* The stored type of a field (the dataset's HDF5 type is the native one of the same
 * class, size and sign; a load refuses any other). */
typedef enum grains_ckpt_type {
    GRAINS_CKPT_F64,
    GRAINS_CKPT_U64,
    GRAINS_CKPT_I64,
    GRAINS_CKPT_U32,
    GRAINS_CKPT_I32,
    GRAINS_CKPT_U8
} grains_ckpt_type;

/* One field of a struct: its dataset name, type, offset and number of values (an
 * array member: its length). */
typedef struct grains_ckpt_field {
    const char *name;
    grains_ckpt_type type;
    size_t offset;
    size_t count;
} grains_ckpt_field;

/* The type of a C lvalue (a compile error for a type without a stored form). An enum
 * is stored as the integer type the compiler gives it (GCC, clang: unsigned int if it
 * has no negative constant). */
#define GRAINS_CKPT_TYPE_OF(x)                                                                     \
    _Generic((x), double: GRAINS_CKPT_F64, uint64_t: GRAINS_CKPT_U64, int64_t: GRAINS_CKPT_I64, \
             uint32_t: GRAINS_CKPT_U32, int32_t: GRAINS_CKPT_I32, uint8_t: GRAINS_CKPT_U8)
/* A field row: member m of struct T (a nested member such as rng.counter is named
 * "rng.counter"); GRAINS_CKPT_ARRAY for an array member (all its values). */
#define GRAINS_CKPT_FIELD(T, m) {#m, GRAINS_CKPT_TYPE_OF(((T *)0)->m), offsetof(T, m), 1}
#define GRAINS_CKPT_ARRAY(T, m) \
    {#m, GRAINS_CKPT_TYPE_OF(((T *)0)->m[0]), offsetof(T, m), sizeof(((T *)0)->m) / sizeof(((T *)0)->m[0])}
/* The rows of a grains_rng member m of struct T (key, counter, spare, has_spare). */
#define GRAINS_CKPT_RNG(T, m) \
    GRAINS_CKPT_ARRAY(T, m.key), GRAINS_CKPT_FIELD(T, m.counter), GRAINS_CKPT_FIELD(T, m.spare), \
    GRAINS_CKPT_FIELD(T, m.has_spare)

/* Save n elements of a struct, element k at base + k stride: one dataset per field,
 * GROUP/NAME, of n x count values (a group of scalars: n = 1). 0 or -1. */
int grains_ckpt_save_fields(hid_t file, const char *group, const grains_ckpt_field *fields, size_t nfields,
                            const void *base, size_t stride, size_t n);
/* Load them back. GROUP must hold exactly these fields (a dataset for each, of its type
 * and n x count values) and nothing else. 0, or -1 with a message naming the field
 * ("checkpoint: field 'GROUP/NAME' is missing", "... has 3 values, expected 20", "...
 * is stored as int64, expected double", "unexpected field 'GROUP/NAME'"). */
int grains_ckpt_load_fields(hid_t file, const char *group, const grains_ckpt_field *fields, size_t nfields,
                            void *base, size_t stride, size_t n, char *err, size_t errlen);
/* Copy these fields (their bytes) of one struct into another of the same type. */
void grains_ckpt_copy_fields(void *dst, const void *src, const grains_ckpt_field *fields, size_t nfields);
/* GROUP holds exactly the members names[0 .. count-1] (groups or datasets), else -1 with
 * a message naming the first one missing or unexpected. */
int grains_ckpt_check_members(hid_t file, const char *group, const char *const *names, size_t count, char *err,
                              size_t errlen);

/* group holds, at every depth, the same members in actual as in expected (a file the
 * same code wrote, e.g. a plug-in's fresh state saved into memory): 0, else -1 with a
 * message naming the first field missing from actual or unexpected in it. For state
 * whose loader reads fields one by one (observers): it names what the loader would not. */
int grains_ckpt_compare_members(hid_t expected, hid_t actual, const char *group, char *err, size_t errlen);

/* A parameter struct described by table (config.h) as fields GROUP/<parameter name>:
 * INT as int64, DOUBLE as double, CHOICE as int32. Load: as grains_ckpt_load_fields
 * (exactly the table's parameters; no range check: the caller's). 0 or -1. */
int grains_ckpt_save_params(hid_t file, const char *group, const grains_param_spec *table, const void *params);
int grains_ckpt_load_params(hid_t file, const char *group, const grains_param_spec *table, void *params, char *err,
                            size_t errlen);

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
