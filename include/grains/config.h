/* Configuration: `name = value` files plus `--set name=value` overrides,
 * applied to a table of parameter specifications.
 *
 * Each command (run, model, ...) owns a struct of parameters and a table of
 * grains_param_spec that says, per name, its type, default, range and units.
 * Parsing is table-driven so that every command reports bad input the same
 * way: one line naming the parameter, and the caller exits with status 2.
 */
#ifndef GRAINS_CONFIG_H
#define GRAINS_CONFIG_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define GRAINS_ERR_LEN 512

typedef enum grains_param_type {
    GRAINS_PARAM_INT,    /* int64_t */
    GRAINS_PARAM_DOUBLE, /* double */
    GRAINS_PARAM_CHOICE  /* int index into a NULL-terminated list of names */
} grains_param_type;

typedef struct grains_param_spec {
    const char *name;
    grains_param_type type;
    size_t offset;           /* offsetof(struct, field) */
    const char *default_text;/* parsed like user input; "auto" allowed where documented */
    double min, max;         /* inclusive range for INT and DOUBLE */
    const char *const *choices; /* CHOICE only */
    const char *units;
    const char *doc;
    int allow_auto;          /* 1: the literal "auto" is accepted and stored as NaN / -1 */
    /* NULL: always in a sweep run's statepoint. Otherwise the name of a parameter (this
     * one's own, or the one it serves): this one is left out while that one is at its
     * default, so parameters added after sweeps had ids and seeds keep those ids. */
    const char *statepoint_unless_set;
} grains_param_spec;

/* 1 if the parameter says which files a run writes, not what it computes (`outputs`):
 * left out of a sweep run's statepoint, so its id and derived seed do not depend on it,
 * and not required of a finished run's summary.json (runs made before it existed stay). */
int grains_param_output_only(const char *name);

/* 1 if s is a number written in decimal: [+-] digits [. digits] [e|E [+-] digits], at
 * least one digit before the exponent, nothing else. Every number grains reads from a
 * user (parameters, SPEC ranges, numeric options) must be; strtod alone would also take
 * "0x10", "0x1p-3", "inf", "nan" and leading spaces. */
int grains_is_decimal_number(const char *s);
/* 1 if spec has a statepoint_unless_set and that parameter (in table) holds its default in
 * params: left out of a sweep run's statepoint (the run command's only), so that the runs
 * of the paper's model keep their ids and derived seeds (and so their bits). */
int grains_param_statepoint_omitted(const grains_param_spec *table, const grains_param_spec *spec, const void *params);

/* Parse one value into the field of params described by spec.
 * Returns 0, or -1 with a message in err. */
int grains_param_parse(const grains_param_spec *spec, void *params, const char *value,
                       char *err, size_t errlen);

/* Look up a spec by name; NULL if unknown. */
const grains_param_spec *grains_param_find(const grains_param_spec *table, const char *name);

/* Apply defaults of every entry of the table. Returns 0 or -1 (a bug in the table). */
int grains_params_apply_defaults(const grains_param_spec *table, void *params, char *err, size_t errlen);

/* Read `name = value` lines from a file with the shared reader (grains/keyvalue.h):
 * '#' starts a comment, blank lines and `[section]` headers are ignored. Each
 * assignment is applied through the table. Unknown names, a name given twice,
 * malformed lines, bad bytes, non-regular files and bad values are errors naming
 * file, line and parameter. Returns 0 or -1. */
int grains_params_load_file(const grains_param_spec *table, void *params, const char *path,
                            char *err, size_t errlen);

/* The same rules for len bytes of text held in memory (the C API's parameter string,
 * grains/api.h); messages name NAME and the line. Returns 0 or -1. */
int grains_params_load_text(const grains_param_spec *table, void *params, const char *bytes, size_t len,
                            const char *name, char *err, size_t errlen);

/* Apply one `name=value` override (the argument of --set). */
int grains_params_set(const grains_param_spec *table, void *params, const char *assignment,
                      char *err, size_t errlen);

/* The value of a parameter as text, as it would be written back (for summaries). */
void grains_param_format(const grains_param_spec *spec, const void *params, char *buf, size_t len);

/* Print the table as documentation (name, default, range, units, doc). */
void grains_params_print_help(const grains_param_spec *table, FILE *stream);

#endif
