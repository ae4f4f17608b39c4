#include "grains/config.h"

#include "grains/keyvalue.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const grains_param_spec *grains_param_find(const grains_param_spec *table, const char *name)
{
    for (; table->name; ++table)
        if (strcmp(table->name, name) == 0) return table;
    return NULL;
}

static int is_auto(const char *v) { return strcmp(v, "auto") == 0; }

int grains_is_decimal_number(const char *s)
{
    int digits = 0;
    if (*s == '+' || *s == '-') ++s;
    for (; isdigit((unsigned char)*s); ++s) ++digits;
    if (*s == '.')
        for (++s; isdigit((unsigned char)*s); ++s) ++digits;
    if (!digits) return 0;
    if (*s == 'e' || *s == 'E') {
        ++s;
        if (*s == '+' || *s == '-') ++s;
        if (!isdigit((unsigned char)*s)) return 0;
        while (isdigit((unsigned char)*s)) ++s;
    }
    return *s == '\0';
}

int grains_param_parse(const grains_param_spec *spec, void *params, const char *value,
                       char *err, size_t errlen)
{
    char *p = (char *)params + spec->offset;
    char *end = NULL;
    if (*value == '\0') {
        snprintf(err, errlen, "parameter '%s': empty value", spec->name);
        return -1;
    }
    switch (spec->type) {
    case GRAINS_PARAM_INT: {
        if (spec->allow_auto && is_auto(value)) { *(int64_t *)p = -1; return 0; }
        if (!grains_is_decimal_number(value)) {
            snprintf(err, errlen, "parameter '%s': '%s' is not a decimal integer (such as 16 or 1e6)", spec->name,
                     value);
            return -1;
        }
        errno = 0;
        long long x = strtoll(value, &end, 10);
        if (errno || *end != '\0') {
            /* accept integral values written as reals, e.g. 1e6; one that underflows
             * (1e-400, which strtod returns as 0 with ERANGE) is no more an integer than
             * 1e-320 */
            errno = 0;
            double d = strtod(value, &end);
            if (errno == ERANGE || *end != '\0' || !isfinite(d) || d != floor(d) || fabs(d) > 9.0e18) {
                snprintf(err, errlen, "parameter '%s': '%s' is not an integer", spec->name, value);
                return -1;
            }
            x = (long long)d;
        }
        if ((double)x < spec->min || (double)x > spec->max) {
            snprintf(err, errlen, "parameter '%s': %lld is out of range [%.17g, %.17g]",
                     spec->name, x, spec->min, spec->max);
            return -1;
        }
        *(int64_t *)p = x;
        return 0;
    }
    case GRAINS_PARAM_DOUBLE: {
        if (spec->allow_auto && is_auto(value)) { *(double *)p = NAN; return 0; }
        errno = 0;
        double x = strtod(value, &end);
        int range = errno == ERANGE;
        if (*end != '\0' || !isfinite(x) || (range && fabs(x) > 1.0)) {
            snprintf(err, errlen, "parameter '%s': '%s' is not a finite number", spec->name, value);
            return -1;
        }
        if (!grains_is_decimal_number(value)) {
            snprintf(err, errlen, "parameter '%s': '%s' is not a decimal number (such as 0.25 or 1e-3)", spec->name,
                     value);
            return -1;
        }
        /* strtod's ERANGE below DBL_MIN: a subnormal (finite, with fewer digits than a
         * double has) or an underflow to 0; either way not the number written */
        if (range || (x != 0.0 && fabs(x) < DBL_MIN)) {
            snprintf(err, errlen, "parameter '%s': '%s' is smaller in magnitude than the smallest normal double "
                     "(%.17g); write 0 or a larger value", spec->name, value, DBL_MIN);
            return -1;
        }
        if (x < spec->min || x > spec->max) {
            snprintf(err, errlen, "parameter '%s': %g is out of range [%g, %g]",
                     spec->name, x, spec->min, spec->max);
            return -1;
        }
        *(double *)p = x;
        return 0;
    }
    case GRAINS_PARAM_CHOICE: {
        for (int k = 0; spec->choices[k]; ++k) {
            if (strcmp(spec->choices[k], value) == 0) { *(int *)p = k; return 0; }
        }
        size_t used = (size_t)snprintf(err, errlen, "parameter '%s': '%s' is not one of", spec->name, value);
        for (int k = 0; spec->choices[k] && used < errlen; ++k)
            used += (size_t)snprintf(err + used, errlen - used, " %s", spec->choices[k]);
        return -1;
    }
    }
    snprintf(err, errlen, "parameter '%s': unknown type", spec->name);
    return -1;
}

int grains_params_apply_defaults(const grains_param_spec *table, void *params, char *err, size_t errlen)
{
    for (; table->name; ++table)
        if (grains_param_parse(table, params, table->default_text, err, errlen) != 0) return -1;
    return 0;
}

static int apply_pair(const grains_param_spec *table, void *params, const char *name, const char *value,
                      const char *where, char *err, size_t errlen)
{
    if (*name == '\0') {
        snprintf(err, errlen, "%s: missing parameter name before '='", where);
        return -1;
    }
    const grains_param_spec *spec = grains_param_find(table, name);
    if (!spec) {
        snprintf(err, errlen, "%s: unknown parameter '%s'", where, name);
        return -1;
    }
    char inner[GRAINS_ERR_LEN];
    if (grains_param_parse(spec, params, value, inner, sizeof inner) != 0) {
        snprintf(err, errlen, "%s: %s", where, inner);
        return -1;
    }
    return 0;
}

int grains_params_load_text(const grains_param_spec *table, void *params, const char *bytes, size_t len,
                            const char *name, char *err, size_t errlen)
{
    /* the shared reader (grains/keyvalue.h): any [section] header, no key twice */
    grains_kv_doc doc;
    if (grains_kv_parse(bytes, len, name, NULL, &doc, err, errlen) != 0) return -1;
    int rc = 0;
    for (size_t k = 0; k < doc.n && rc == 0; ++k) {
        const grains_kv_entry *e = &doc.entry[k];
        if (e->kind != GRAINS_KV_PAIR) continue;
        char where[1024];
        snprintf(where, sizeof where, "%s:%d", name ? name : "", e->line);
        rc = apply_pair(table, params, e->key, e->value, where, err, errlen);
    }
    grains_kv_free(&doc);
    return rc;
}

int grains_params_load_file(const grains_param_spec *table, void *params, const char *path,
                            char *err, size_t errlen)
{
    char *bytes;
    size_t len;
    if (grains_kv_read_bytes(path, &bytes, &len, err, errlen) != 0) return -1;
    int rc = grains_params_load_text(table, params, bytes, len, path, err, errlen);
    free(bytes);
    return rc;
}

int grains_params_set(const grains_param_spec *table, void *params, const char *assignment,
                      char *err, size_t errlen)
{
    const char *eq = strchr(assignment, '=');
    if (!eq) {
        snprintf(err, errlen, "--set: expected 'name = value', got '%.200s'", assignment);
        return -1;
    }
    char *copy = strdup(assignment);
    if (!copy) {
        snprintf(err, errlen, "--set: out of memory");
        return -1;
    }
    copy[eq - assignment] = '\0';
    int rc = apply_pair(table, params, grains_kv_trim(copy), grains_kv_trim(copy + (eq - assignment) + 1), "--set",
                        err, errlen);
    free(copy);
    return rc;
}

void grains_param_format(const grains_param_spec *spec, const void *params, char *buf, size_t len)
{
    const char *p = (const char *)params + spec->offset;
    switch (spec->type) {
    case GRAINS_PARAM_INT: snprintf(buf, len, "%lld", (long long)*(const int64_t *)p); break;
    case GRAINS_PARAM_DOUBLE: snprintf(buf, len, "%.17g", *(const double *)p); break;
    case GRAINS_PARAM_CHOICE: snprintf(buf, len, "%s", spec->choices[*(const int *)p]); break;
    }
}

int grains_param_output_only(const char *name) { return !strcmp(name, "outputs"); }

/* 1 if params holds spec's default (parsed as user input into a scratch field at the
 * same offset) */
static int at_default(const grains_param_spec *spec, const void *params)
{
    unsigned char scratch[1024];
    if (spec->offset + sizeof(double) > sizeof scratch) return 0;
    char err[GRAINS_ERR_LEN], now[64], def[64];
    if (grains_param_parse(spec, scratch, spec->default_text, err, sizeof err) != 0) return 0;
    grains_param_format(spec, params, now, sizeof now);
    grains_param_format(spec, scratch, def, sizeof def);
    return strcmp(now, def) == 0;
}

int grains_param_statepoint_omitted(const grains_param_spec *table, const grains_param_spec *spec, const void *params)
{
    if (!spec->statepoint_unless_set) return 0;
    const grains_param_spec *gate = grains_param_find(table, spec->statepoint_unless_set);
    return gate && at_default(gate, params);
}

void grains_params_print_help(const grains_param_spec *table, FILE *stream)
{
    for (; table->name; ++table) {
        fprintf(stream, "  %-12s default %-10s", table->name, table->default_text);
        if (table->type == GRAINS_PARAM_CHOICE) {
            fprintf(stream, " one of:");
            for (int k = 0; table->choices[k]; ++k) fprintf(stream, " %s", table->choices[k]);
        } else {
            fprintf(stream, " range [%g, %g]", table->min, table->max);
        }
        if (table->units && *table->units) fprintf(stream, " (%s)", table->units);
        fprintf(stream, "\n      %s\n", table->doc);
    }
}
