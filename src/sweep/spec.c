/* SPEC files: parsing, expansion into runs, validation, statepoints, seeds.
 * The syntax is documented in docs/sweep.md; in short
 *
 *     command = run            # or model
 *     replicas = 3
 *     seed = 7                 # the sweep seed
 *     n = 100                  # a base parameter
 *     eta = 0.4, 0.6, 0.8      # a list
 *     phi = 0.01:0.05:0.02     # an inclusive range
 *     [points]
 *     n = 100, phi = 1e-3      # one explicit point per line
 */
#include "grains/sweep.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/config.h"
#include "grains/keyvalue.h"
#include "grains/model.h"
#include "grains/rng.h"
#include "grains/run.h"

#define MAX_RUNS 1000000
#define MAX_REPLICAS 100000

/* ---- the commands a sweep can run ------------------------------------------ */

typedef struct sweep_command {
    const char *name;
    const grains_param_spec *table;
    size_t params_size;
    int (*resolve)(void *params, char *err, size_t errlen);
} sweep_command;

static int resolve_run(void *p, char *err, size_t errlen) { return grains_run_params_resolve(p, err, errlen); }
static int resolve_model(void *p, char *err, size_t errlen) { return grains_model_resolve(p, err, errlen); }

static const sweep_command commands[] = {
    {"run", grains_run_param_table, sizeof(grains_run_params), resolve_run},
    {"model", grains_model_param_table, sizeof(grains_model_params), resolve_model},
};
#define NCOMMANDS (sizeof commands / sizeof *commands)

struct grains_sweep_spec {
    const sweep_command *command;
    long replicas;
    uint64_t seed;
    int analyze;
    unsigned analyze_skip_tables; /* grains_analyze_options.skip_tables of its analyses */
    size_t npoints, njobs;
    grains_sweep_job *jobs;
};

/* ---- small text helpers ------------------------------------------------------ */

static char *dup_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

/* A growable array of strings. */
typedef struct strings {
    char **item;
    size_t n, cap;
} strings;

static int strings_push(strings *s, const char *text)
{
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 8;
        char **item = realloc(s->item, cap * sizeof *item);
        if (!item) return -1;
        s->item = item;
        s->cap = cap;
    }
    if (!(s->item[s->n] = dup_string(text))) return -1;
    ++s->n;
    return 0;
}

static void strings_free(strings *s)
{
    for (size_t k = 0; k < s->n; ++k) free(s->item[k]);
    free(s->item);
    memset(s, 0, sizeof *s);
}

/* A double as Python's repr() writes it (the shortest text that reads back
 * as the same double; exponent form below 1e-4 and from 1e16 on), so that
 * statepoints hash to the ids signac computes with json.dumps. */
static void format_python_double(double x, char *buf, size_t len)
{
    if (isnan(x) || isinf(x)) { snprintf(buf, len, "null"); return; }
    if (x == 0.0) { snprintf(buf, len, signbit(x) ? "-0.0" : "0.0"); return; }
    char sci[64];
    for (int digits = 1; digits <= 17; ++digits) {
        snprintf(sci, sizeof sci, "%.*e", digits - 1, x);
        if (strtod(sci, NULL) == x) break;
    }
    /* sci = [-]d[.ddd]e[+-]XX: split into sign, digit string and exponent */
    const char *p = sci;
    int negative = *p == '-';
    if (negative) ++p;
    char mant[32];
    size_t nd = 0;
    for (; *p && *p != 'e'; ++p)
        if (isdigit((unsigned char)*p)) mant[nd++] = *p;
    while (nd > 1 && mant[nd - 1] == '0') --nd;
    mant[nd] = '\0';
    int exp10 = atoi(p + 1);
    char out[64];
    size_t o = 0;
    if (negative) out[o++] = '-';
    if (exp10 < -4 || exp10 >= 16) {
        out[o++] = mant[0];
        if (nd > 1) {
            out[o++] = '.';
            for (size_t k = 1; k < nd; ++k) out[o++] = mant[k];
        }
        snprintf(out + o, sizeof out - o, "e%c%02d", exp10 < 0 ? '-' : '+', abs(exp10));
    } else if (exp10 < 0) {
        out[o++] = '0';
        out[o++] = '.';
        for (int k = -1; k > exp10; --k) out[o++] = '0';
        for (size_t k = 0; k < nd; ++k) out[o++] = mant[k];
        out[o] = '\0';
    } else {
        size_t int_digits = (size_t)exp10 + 1;
        for (size_t k = 0; k < int_digits; ++k) out[o++] = k < nd ? mant[k] : '0';
        out[o++] = '.';
        if (nd > int_digits)
            for (size_t k = int_digits; k < nd; ++k) out[o++] = mant[k];
        else
            out[o++] = '0';
        out[o] = '\0';
    }
    snprintf(buf, len, "%s", out);
}

static void format_json_string(const char *s, char *buf, size_t len)
{
    size_t o = 0;
    if (len < 3) { if (len) buf[0] = '\0'; return; }
    buf[o++] = '"';
    for (; *s && o + 8 < len; ++s) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') { buf[o++] = '\\'; buf[o++] = (char)c; }
        else if (c < 0x20 || c >= 0x7f) o += (size_t)snprintf(buf + o, len - o, "\\u%04x", c);
        else buf[o++] = (char)c;
    }
    buf[o++] = '"';
    buf[o] = '\0';
}

/* ---- canonical statepoint JSON ---------------------------------------------- */

typedef struct json_field {
    char key[64];
    char value[128];
} json_field;

static int compare_fields(const void *a, const void *b)
{
    return strcmp(((const json_field *)a)->key, ((const json_field *)b)->key);
}

/* {"key": value, ...} with sorted keys and Python's default separators: the
 * text json.dumps(statepoint, sort_keys=True) produces. */
static char *canonical_json(json_field *fields, size_t n)
{
    qsort(fields, n, sizeof *fields, compare_fields);
    size_t cap = 3;
    for (size_t k = 0; k < n; ++k) cap += strlen(fields[k].key) + strlen(fields[k].value) + 8;
    char *out = malloc(cap);
    if (!out) return NULL;
    size_t o = 0;
    out[o++] = '{';
    for (size_t k = 0; k < n; ++k) {
        char key[80];
        format_json_string(fields[k].key, key, sizeof key);
        o += (size_t)snprintf(out + o, cap - o, "%s%s: %s", k ? ", " : "", key, fields[k].value);
    }
    out[o++] = '}';
    out[o] = '\0';
    return out;
}

/* Statepoint fields of resolved parameters: every table entry (seed last
 * replaced by the caller), plus command and replica. */
static size_t statepoint_fields(const sweep_command *cmd, const void *params, long replica, int with_seed,
                                json_field *fields, size_t cap)
{
    size_t n = 0;
    snprintf(fields[n].key, sizeof fields[n].key, "command");
    format_json_string(cmd->name, fields[n].value, sizeof fields[n].value);
    ++n;
    snprintf(fields[n].key, sizeof fields[n].key, "replica");
    snprintf(fields[n].value, sizeof fields[n].value, "%ld", replica);
    ++n;
    for (const grains_param_spec *s = cmd->table; s->name && n < cap; ++s) {
        if (!with_seed && !strcmp(s->name, "seed")) continue;
        if (grains_param_output_only(s->name)) continue; /* the same results whichever files are written */
        /* issue 26's run parameters at their defaults (the model's statepoints have held
         * its own since they came) */
        if (!strcmp(cmd->name, "run") && grains_param_statepoint_omitted(cmd->table, s, params)) continue;
        const char *field = (const char *)params + s->offset;
        snprintf(fields[n].key, sizeof fields[n].key, "%s", s->name);
        switch (s->type) {
        case GRAINS_PARAM_INT:
            snprintf(fields[n].value, sizeof fields[n].value, "%lld", (long long)*(const int64_t *)field);
            break;
        case GRAINS_PARAM_DOUBLE:
            format_python_double(*(const double *)field, fields[n].value, sizeof fields[n].value);
            break;
        case GRAINS_PARAM_CHOICE:
            format_json_string(s->choices[*(const int *)field], fields[n].value, sizeof fields[n].value);
            break;
        }
        ++n;
    }
    return n;
}

/* The run's seed: a hash of the sweep seed and the statepoint without the
 * seed, so a run's seed depends on nothing but its own parameters. 48 bits:
 * within every command's seed range, and below 1e15, so that JSON writers
 * that print 15 significant digits (cJSON in summary.json) keep it exact. */
static int64_t derive_seed(uint64_t sweep_seed, const char *statepoint_without_seed)
{
    uint64_t h = grains_hash_string(statepoint_without_seed, grains_mix64(sweep_seed ^ 0x5eedc0de5eedc0deULL));
    return (int64_t)(h >> 16);
}

/* ---- values: lists and ranges ------------------------------------------------ */

/* Decimal places a number is written with: "0.25" 2, "1e-3" 3, "2.5e-4" 5, "10" 0. */
static int decimal_places(const char *text)
{
    const char *dot = strchr(text, '.');
    const char *e = strpbrk(text, "eE");
    int frac = 0;
    if (dot && (!e || dot < e))
        for (const char *p = dot + 1; isdigit((unsigned char)*p); ++p) ++frac;
    int exponent = e ? atoi(e + 1) : 0;
    int places = frac - exponent;
    return places > 0 ? places : 0;
}

static int parse_full_double(const char *text, double *x)
{
    char *end = NULL;
    errno = 0;
    *x = strtod(text, &end);
    return end != text && *end == '\0' && errno != ERANGE && isfinite(*x) && grains_is_decimal_number(text) ? 0 : -1;
}

static int parse_full_int(const char *text, long long *x)
{
    char *end = NULL;
    errno = 0;
    *x = strtoll(text, &end, 10);
    return end != text && *end == '\0' && errno == 0 && grains_is_decimal_number(text) ? 0 : -1;
}

/* start:stop:step, inclusive, appended to out as text. Integers stay exact.
 * Reals are start + k step, rounded to the decimal places written in start
 * and step (0.1:0.3:0.1 is 0.1, 0.2, 0.3, not 0.30000000000000004); stop is
 * included when it lies within 1e-9 steps of a grid point. */
static int expand_range_parts(char *buf, const char *item, strings *out, const char *where, const char *name,
                              size_t max, char *err, size_t errlen);

/* a range of at most max values (the sweep's bound on runs: refused before its values
 * are made, since each costs a shortest round-trip formatting) */
static int expand_range(const char *item, strings *out, const char *where, const char *name, size_t max,
                        char *err, size_t errlen)
{
    char *buf = dup_string(item);
    if (!buf) goto oom;
    int rc = expand_range_parts(buf, item, out, where, name, max, err, errlen);
    free(buf);
    return rc;
oom:
    snprintf(err, errlen, "out of memory");
    return -1;
}

/* expand_range on buf, a writable copy of item */
static int expand_range_parts(char *buf, const char *item, strings *out, const char *where, const char *name,
                              size_t max, char *err, size_t errlen)
{
    char *part[3];
    char *p = buf;
    for (int k = 0; k < 3; ++k) {
        part[k] = p;
        char *colon = strchr(p, ':');
        if (k < 2) {
            if (!colon) {
                snprintf(err, errlen, "%s: parameter '%s': range '%s' is not start:stop:step", where, name, item);
                return -1;
            }
            *colon = '\0';
            p = colon + 1;
        } else if (colon) {
            snprintf(err, errlen, "%s: parameter '%s': range '%s' is not start:stop:step", where, name, item);
            return -1;
        }
        part[k] = grains_kv_trim(part[k]);
    }
    long long i0, i1, istep;
    if (parse_full_int(part[0], &i0) == 0 && parse_full_int(part[1], &i1) == 0 &&
        parse_full_int(part[2], &istep) == 0) {
        /* stop - start and (stop - start) / step checked: both can overflow a long long
         * (LLONG_MIN / -1 raises SIGFPE) */
        long long diff;
        int too_wide = __builtin_sub_overflow(i1, i0, &diff) || (diff == LLONG_MIN && istep == -1);
        if (!too_wide && (istep == 0 || (diff != 0 && (diff > 0) != (istep > 0)))) {
            snprintf(err, errlen, "%s: parameter '%s': range '%s' is empty or its step is 0", where, name, item);
            return -1;
        }
        long long count = too_wide ? LLONG_MAX : diff / istep;
        if (count < 0 || (unsigned long long)count >= max) {
            snprintf(err, errlen, "%s: parameter '%s': range '%s' has more than %zu values (the sweep would have more than %zu runs)",
                     where, name, item, max, max);
            return -1;
        }
        ++count; /* stop included; every start + k step lies between start and stop */
        for (long long k = 0; k < count; ++k) {
            char v[32];
            snprintf(v, sizeof v, "%lld", i0 + k * istep);
            if (strings_push(out, v) != 0) goto oom;
        }
        return 0;
    }
    double x0, x1, step;
    if (parse_full_double(part[0], &x0) || parse_full_double(part[1], &x1) || parse_full_double(part[2], &step)) {
        snprintf(err, errlen, "%s: parameter '%s': range '%s': start, stop and step must be numbers", where, name,
                 item);
        return -1;
    }
    double span = (x1 - x0) / step;
    if (step == 0.0 || !isfinite(span) || span < -1e-9) {
        snprintf(err, errlen, "%s: parameter '%s': range '%s' is empty or its step is 0", where, name, item);
        return -1;
    }
    if (span + 1.0 > (double)max) {
        snprintf(err, errlen, "%s: parameter '%s': range '%s' has more than %zu values (the sweep would have more than %zu runs)",
                     where, name, item, max, max);
        return -1;
    }
    long count = (long)floor(span + 1e-9) + 1;
    int places = decimal_places(part[0]) > decimal_places(part[2]) ? decimal_places(part[0]) : decimal_places(part[2]);
    for (long k = 0; k < count; ++k) {
        double v = x0 + (double)k * step;
        double quantum = pow(10.0, -places);
        if (fabs(v) < 0.5 * quantum) {
            v = 0.0;
        } else {
            int significant = places + (int)floor(log10(fabs(v))) + 1;
            if (significant < 1) significant = 1;
            if (significant > 17) significant = 17;
            char rounded[64];
            snprintf(rounded, sizeof rounded, "%.*e", significant - 1, v);
            v = strtod(rounded, NULL);
        }
        char text[64];
        format_python_double(v, text, sizeof text);
        if (strings_push(out, text) != 0) goto oom;
    }
    return 0;
oom:
    snprintf(err, errlen, "out of memory");
    return -1;
}

/* A value: items separated by commas, each a single value or a range. */
static int expand_value(const char *value, strings *out, const char *where, const char *name, size_t max,
                        char *err, size_t errlen)
{
    char *buf = dup_string(value);
    if (!buf) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    char *save = NULL;
    size_t items = 0;
    for (char *p = buf;; p = NULL) {
        char *item = strtok_r(p, ",", &save);
        if (!item) break;
        item = grains_kv_trim(item);
        ++items;
        if (*item == '\0') break;
        if (strchr(item, ':')) {
            if (expand_range(item, out, where, name, max, err, errlen) != 0) { free(buf); return -1; }
        } else if (strings_push(out, item) != 0) {
            free(buf);
            snprintf(err, errlen, "out of memory");
            return -1;
        }
    }
    free(buf);
    /* strtok_r skips empty fields, so count commas to catch "0.1,,0.2" and "0.1," */
    size_t commas = 0;
    for (const char *p = value; *p; ++p) commas += *p == ',';
    if (items != commas + 1 || out->n == 0) {
        snprintf(err, errlen, "%s: parameter '%s': empty item in the list '%s'", where, name, value);
        return -1;
    }
    return 0;
}

/* ---- the parsed text ---------------------------------------------------------- */

typedef struct spec_entry {
    char *name;
    strings values;   /* expanded */
    char where[300];  /* "NAME:LINE" */
} spec_entry;

typedef struct points_line {
    strings names, values;
    char where[300];
} points_line;

typedef struct parsed_text {
    spec_entry *entry;
    size_t nentries, cap_entries;
    points_line *line;
    size_t nlines, cap_lines;
    int has_points_section;
    char name[256];   /* of the SPEC, for messages */
    size_t max_runs;  /* refused above this many runs, before any run is built */
} parsed_text;

static void parsed_free(parsed_text *t)
{
    for (size_t k = 0; k < t->nentries; ++k) {
        free(t->entry[k].name);
        strings_free(&t->entry[k].values);
    }
    for (size_t k = 0; k < t->nlines; ++k) {
        strings_free(&t->line[k].names);
        strings_free(&t->line[k].values);
    }
    free(t->entry);
    free(t->line);
}

static const char *const sweep_keys[] = {"command", "replicas", "seed", "analyze", NULL};

static int is_sweep_key(const char *name)
{
    for (int k = 0; sweep_keys[k]; ++k)
        if (!strcmp(sweep_keys[k], name)) return 1;
    return 0;
}

static spec_entry *find_entry(parsed_text *t, const char *name)
{
    for (size_t k = 0; k < t->nentries; ++k)
        if (!strcmp(t->entry[k].name, name)) return &t->entry[k];
    return NULL;
}

static int split_assignment(char *text, char **name, char **value, const char *where, char *err, size_t errlen)
{
    char *eq = strchr(text, '=');
    if (!eq) {
        snprintf(err, errlen, "%s: expected 'name = value', got '%s'", where, text);
        return -1;
    }
    *eq = '\0';
    *name = grains_kv_trim(text);
    *value = grains_kv_trim(eq + 1);
    if (**name == '\0') {
        snprintf(err, errlen, "%s: missing parameter name before '='", where);
        return -1;
    }
    if (**value == '\0') {
        snprintf(err, errlen, "%s: parameter '%s': empty value", where, *name);
        return -1;
    }
    return 0;
}

static int add_main_entry(parsed_text *t, const char *name, const char *value, const char *where, char *err,
                          size_t errlen)
{
    if (*value == '\0') {
        snprintf(err, errlen, "%s: parameter '%s': empty value", where, name);
        return -1;
    }
    spec_entry *prev = find_entry(t, name);
    if (prev) { /* the reader refuses repeated keys; kept as a guard */
        snprintf(err, errlen, "%s: parameter '%s' is already set at %s", where, name, prev->where);
        return -1;
    }
    if (t->nentries == t->cap_entries) {
        size_t cap = t->cap_entries ? 2 * t->cap_entries : 16;
        spec_entry *e = realloc(t->entry, cap * sizeof *e);
        if (!e) goto oom;
        t->entry = e;
        t->cap_entries = cap;
    }
    spec_entry *e = &t->entry[t->nentries];
    memset(e, 0, sizeof *e);
    snprintf(e->where, sizeof e->where, "%s", where);
    if (!(e->name = dup_string(name))) goto oom;
    ++t->nentries;
    if (is_sweep_key(name)) {
        if (strchr(value, ',') || strchr(value, ':')) {
            snprintf(err, errlen, "%s: '%s' takes one value, not a list or range%s", where, name,
                     strcmp(name, "seed") ? "" : " (independent runs: replicas = K)");
            return -1;
        }
        if (strings_push(&e->values, value) != 0) goto oom;
        return 0;
    }
    return expand_value(value, &e->values, where, name, t->max_runs, err, errlen);
oom:
    snprintf(err, errlen, "out of memory");
    return -1;
}

/* `name = value, name = value`: one explicit point. */
static int add_points_line(parsed_text *t, char *text, const char *where, char *err, size_t errlen)
{
    /* text is the reader's copy of the line (its storage is ours to split) */
    if (t->nlines == t->cap_lines) {
        size_t cap = t->cap_lines ? 2 * t->cap_lines : 16;
        points_line *l = realloc(t->line, cap * sizeof *l);
        if (!l) goto oom;
        t->line = l;
        t->cap_lines = cap;
    }
    points_line *line = &t->line[t->nlines++];
    memset(line, 0, sizeof *line);
    snprintf(line->where, sizeof line->where, "%s", where);
    size_t commas = 0;
    for (const char *p = text; *p; ++p) commas += *p == ',';
    size_t pieces = 0;
    char *save = NULL;
    for (char *p = text;; p = NULL) {
        char *piece = strtok_r(p, ",", &save);
        if (!piece) break;
        ++pieces;
        char *name, *value;
        if (split_assignment(piece, &name, &value, where, err, errlen) != 0) return -1;
        if (strchr(value, ':')) {
            snprintf(err, errlen, "%s: parameter '%s': a point takes single values, not the range '%s'", where,
                     name, value);
            return -1;
        }
        if (is_sweep_key(name)) {
            snprintf(err, errlen, "%s: '%s' applies to the whole sweep and cannot be set per point", where, name);
            return -1;
        }
        for (size_t k = 0; k < line->names.n; ++k)
            if (!strcmp(line->names.item[k], name)) {
                snprintf(err, errlen, "%s: parameter '%s' is set twice in this point", where, name);
                return -1;
            }
        if (strings_push(&line->names, name) != 0 || strings_push(&line->values, value) != 0) goto oom;
    }
    if (pieces != commas + 1) {
        snprintf(err, errlen, "%s: empty assignment in the point (stray comma)", where);
        return -1;
    }
    return 0;
oom:
    snprintf(err, errlen, "out of memory");
    return -1;
}

/* The SPEC's lines through the shared reader (grains/keyvalue.h): sections
 * [sweep] (the default) and [points] (one point per line, kept whole). */
static const char *const spec_sections[] = {"sweep", "points", NULL};
static const char *const spec_text_sections[] = {"points", NULL};
const grains_kv_options grains_sweep_spec_syntax = {spec_sections, spec_text_sections, NULL, 0};

static int parse_text(const char *text, size_t len, const char *name, parsed_text *t, char *err, size_t errlen)
{
    grains_kv_doc doc;
    if (grains_kv_parse(text, len, name, &grains_sweep_spec_syntax, &doc, err, errlen) != 0) return -1;
    int rc = 0;
    for (size_t k = 0; k < doc.n && rc == 0; ++k) {
        const grains_kv_entry *e = &doc.entry[k];
        char where[300];
        snprintf(where, sizeof where, "%.240s:%d", name, e->line);
        if (e->kind == GRAINS_KV_SECTION) {
            if (!strcmp(e->key, "points")) t->has_points_section = 1;
        } else if (e->kind == GRAINS_KV_TEXT) {
            rc = add_points_line(t, (char *)e->value, where, err, errlen);
        } else {
            rc = add_main_entry(t, e->key, e->value, where, err, errlen);
        }
    }
    grains_kv_free(&doc);
    return rc;
}

/* ---- from the parsed text to runs -------------------------------------------- */

static int sweep_settings(parsed_text *t, grains_sweep_spec *s, char *err, size_t errlen)
{
    s->command = &commands[0];
    s->replicas = 1;
    s->seed = 1;
    s->analyze = 1;
    spec_entry *e;
    if ((e = find_entry(t, "command"))) {
        s->command = NULL;
        for (size_t k = 0; k < NCOMMANDS; ++k)
            if (!strcmp(commands[k].name, e->values.item[0])) s->command = &commands[k];
        if (!s->command) {
            snprintf(err, errlen, "%s: command '%s' is not one of run model", e->where, e->values.item[0]);
            return -1;
        }
    }
    if ((e = find_entry(t, "replicas"))) {
        long long r;
        if (parse_full_int(e->values.item[0], &r) != 0 || r < 1 || r > MAX_REPLICAS) {
            snprintf(err, errlen, "%s: replicas: '%s' is not an integer in [1, %d]", e->where, e->values.item[0],
                     MAX_REPLICAS);
            return -1;
        }
        s->replicas = (long)r;
    }
    if ((e = find_entry(t, "seed"))) {
        char *end = NULL;
        errno = 0;
        unsigned long long v = strtoull(e->values.item[0], &end, 10);
        if (errno || *end != '\0' || e->values.item[0][0] == '-' || end == e->values.item[0] ||
            !grains_is_decimal_number(e->values.item[0])) {
            snprintf(err, errlen, "%s: seed: '%s' is not a non-negative 64-bit integer", e->where, e->values.item[0]);
            return -1;
        }
        s->seed = v;
    }
    if ((e = find_entry(t, "analyze"))) {
        const char *v = e->values.item[0];
        if (!strcmp(v, "yes") || !strcmp(v, "true") || !strcmp(v, "1")) s->analyze = 1;
        else if (!strcmp(v, "no") || !strcmp(v, "false") || !strcmp(v, "0")) s->analyze = 0;
        else {
            snprintf(err, errlen, "%s: analyze: '%s' is not yes or no", e->where, v);
            return -1;
        }
    }
    return 0;
}

/* Every value of every parameter through the command's table, so a typo is
 * reported with its line before anything is expanded. */
static int check_values(parsed_text *t, const sweep_command *cmd, void *scratch, char *err, size_t errlen)
{
    char inner[GRAINS_ERR_LEN];
    for (size_t k = 0; k < t->nentries; ++k) {
        spec_entry *e = &t->entry[k];
        if (is_sweep_key(e->name)) continue;
        const grains_param_spec *ps = grains_param_find(cmd->table, e->name);
        if (!ps) {
            snprintf(err, errlen, "%s: unknown parameter '%s' of grains %s", e->where, e->name, cmd->name);
            return -1;
        }
        for (size_t v = 0; v < e->values.n; ++v)
            if (grains_param_parse(ps, scratch, e->values.item[v], inner, sizeof inner) != 0) {
                snprintf(err, errlen, "%s: %s", e->where, inner);
                return -1;
            }
    }
    for (size_t l = 0; l < t->nlines; ++l) {
        points_line *line = &t->line[l];
        for (size_t k = 0; k < line->names.n; ++k) {
            const char *name = line->names.item[k];
            const grains_param_spec *ps = grains_param_find(cmd->table, name);
            if (!ps) {
                snprintf(err, errlen, "%s: unknown parameter '%s' of grains %s", line->where, name, cmd->name);
                return -1;
            }
            spec_entry *e = find_entry(t, name);
            if (e && e->values.n > 1) {
                snprintf(err, errlen, "%s: parameter '%s' is varied at %s and cannot also be set per point",
                         line->where, name, e->where);
                return -1;
            }
            if (grains_param_parse(ps, scratch, line->values.item[k], inner, sizeof inner) != 0) {
                snprintf(err, errlen, "%s: %s", line->where, inner);
                return -1;
            }
        }
    }
    return 0;
}

static void free_job(grains_sweep_job *j)
{
    free(j->statepoint);
    for (size_t k = 0; k < j->nsets; ++k) free(j->sets[k]);
    free(j->sets);
}

void grains_sweep_spec_free(grains_sweep_spec *spec)
{
    if (!spec) return;
    for (size_t k = 0; k < spec->njobs; ++k) free_job(&spec->jobs[k]);
    free(spec->jobs);
    free(spec);
}

/* A short description of a point for messages: its varied assignments. */
static void describe_point(const strings *names, const strings *values, const parsed_text *t, char *buf,
                           size_t len)
{
    size_t o = 0;
    buf[0] = '\0';
    for (size_t k = 0; k < names->n && o + 1 < len; ++k) {
        int varied = 0;
        for (size_t e = 0; e < t->nentries; ++e)
            if (!strcmp(t->entry[e].name, names->item[k])) varied = t->entry[e].values.n > 1;
        if (!varied && t->nlines == 0) continue;
        o += (size_t)snprintf(buf + o, len - o, "%s%s=%s", o ? ", " : "", names->item[k], values->item[k]);
    }
}

static int compare_ids(const void *a, const void *b)
{
    const grains_sweep_job *const *x = a, *const *y = b;
    return strcmp((*x)->id, (*y)->id);
}

static int build_jobs(parsed_text *t, grains_sweep_spec *s, char *err, size_t errlen)
{
    const sweep_command *cmd = s->command;
    /* the varied parameters: every non-sweep entry, in file order, last fastest */
    size_t nparams = 0;
    spec_entry **param = calloc(t->nentries + 1, sizeof *param);
    size_t *index = calloc(t->nentries + 1, sizeof *index);
    void *params = calloc(1, cmd->params_size);
    json_field *fields = calloc(256, sizeof *fields);
    int rc = -1;
    if (!param || !index || !params || !fields) goto oom;
    /* the number of runs, a product of user counts: every step checked for overflow */
    size_t product = 1, nlines = t->nlines ? t->nlines : 1, njobs = 0;
    int too_many = 0;
    for (size_t k = 0; k < t->nentries; ++k)
        if (!is_sweep_key(t->entry[k].name)) {
            param[nparams++] = &t->entry[k];
            too_many |= __builtin_mul_overflow(product, t->entry[k].values.n, &product) || product > t->max_runs;
        }
    if (t->has_points_section && t->nlines == 0) {
        snprintf(err, errlen, "%s: the [points] section lists no point", t->name);
        goto done;
    }
    too_many |= __builtin_mul_overflow(product, nlines, &njobs) ||
                __builtin_mul_overflow(njobs, (size_t)s->replicas, &njobs) || njobs > t->max_runs;
    if (too_many) {
        snprintf(err, errlen, "%s: the sweep has more than %zu runs (points x replicas)", t->name, t->max_runs);
        goto done;
    }
    s->npoints = product * nlines;
    s->njobs = njobs;
    s->jobs = calloc(s->njobs, sizeof *s->jobs);
    if (!s->jobs) goto oom;
    size_t point = 0, job = 0;
    for (size_t l = 0; l < nlines; ++l) {
        memset(index, 0, (nparams + 1) * sizeof *index);
        for (size_t combo = 0; combo < product; ++combo, ++point) {
            /* the point's assignments: base and varied values, then the point line's */
            strings names = {0}, values = {0};
            int ok = 1;
            for (size_t k = 0; k < nparams && ok; ++k) {
                int overridden = 0;
                if (t->nlines)
                    for (size_t a = 0; a < t->line[l].names.n; ++a)
                        overridden |= !strcmp(t->line[l].names.item[a], param[k]->name);
                if (overridden) continue;
                ok = strings_push(&names, param[k]->name) == 0 &&
                     strings_push(&values, param[k]->values.item[index[k]]) == 0;
            }
            if (t->nlines)
                for (size_t a = 0; a < t->line[l].names.n && ok; ++a)
                    ok = strings_push(&names, t->line[l].names.item[a]) == 0 &&
                         strings_push(&values, t->line[l].values.item[a]) == 0;
            char inner[GRAINS_ERR_LEN];
            if (ok && grains_params_apply_defaults(cmd->table, params, inner, sizeof inner) != 0) {
                snprintf(err, errlen, "grains %s: bad default: %s", cmd->name, inner);
                strings_free(&names);
                strings_free(&values);
                goto done;
            }
            for (size_t a = 0; a < names.n && ok; ++a)
                ok = grains_param_parse(grains_param_find(cmd->table, names.item[a]), params, values.item[a], inner,
                                        sizeof inner) == 0;
            if (!ok) {
                snprintf(err, errlen, "out of memory");
                strings_free(&names);
                strings_free(&values);
                goto done;
            }
            if (cmd->resolve(params, inner, sizeof inner) != 0) {
                char desc[256];
                describe_point(&names, &values, t, desc, sizeof desc);
                snprintf(err, errlen, "%s: point %zu%s%s%s: %s", t->nlines ? t->line[l].where : t->name, point + 1,
                         *desc ? " (" : "", desc, *desc ? ")" : "", inner);
                strings_free(&names);
                strings_free(&values);
                goto done;
            }
            for (long r = 0; r < s->replicas; ++r, ++job) {
                grains_sweep_job *j = &s->jobs[job];
                j->point = point;
                j->replica = r;
                size_t nf = statepoint_fields(cmd, params, r, 0, fields, 256);
                char *without_seed = canonical_json(fields, nf);
                if (!without_seed) goto oom_point;
                j->seed = derive_seed(s->seed, without_seed);
                free(without_seed);
                const grains_param_spec *seed_spec = grains_param_find(cmd->table, "seed");
                *(int64_t *)((char *)params + seed_spec->offset) = j->seed;
                nf = statepoint_fields(cmd, params, r, 1, fields, 256);
                if (!(j->statepoint = canonical_json(fields, nf))) goto oom_point;
                grains_sweep_id(j->statepoint, j->id);
                j->sets = calloc(names.n + 1, sizeof *j->sets);
                if (!j->sets) goto oom_point;
                for (size_t a = 0; a < names.n; ++a) {
                    size_t len = strlen(names.item[a]) + strlen(values.item[a]) + 2;
                    if (!(j->sets[a] = malloc(len))) goto oom_point;
                    snprintf(j->sets[a], len, "%s=%s", names.item[a], values.item[a]);
                    j->nsets = a + 1;
                }
                char seed_set[40];
                snprintf(seed_set, sizeof seed_set, "seed=%lld", (long long)j->seed);
                if (!(j->sets[j->nsets] = dup_string(seed_set))) goto oom_point;
                ++j->nsets;
            }
            strings_free(&names);
            strings_free(&values);
            /* next combination: odometer, last parameter fastest */
            for (size_t k = nparams; k-- > 0;) {
                if (++index[k] < param[k]->values.n) break;
                index[k] = 0;
            }
            continue;
        oom_point:
            strings_free(&names);
            strings_free(&values);
            goto oom;
        }
    }
    /* two points that resolve to the same parameters would be one run twice */
    {
        const grains_sweep_job **sorted = malloc(s->njobs * sizeof *sorted);
        if (!sorted) goto oom;
        for (size_t k = 0; k < s->njobs; ++k) sorted[k] = &s->jobs[k];
        qsort(sorted, s->njobs, sizeof *sorted, compare_ids);
        for (size_t k = 1; k < s->njobs; ++k)
            if (!strcmp(sorted[k]->id, sorted[k - 1]->id)) {
                size_t a = sorted[k - 1]->point, b = sorted[k]->point;
                snprintf(err, errlen, "%s: points %zu and %zu have the same parameters (run %s)", t->name, (a < b ? a : b) + 1,
                         (a < b ? b : a) + 1, sorted[k]->id);
                free(sorted);
                goto done;
            }
        free(sorted);
    }
    rc = 0;
    goto done;
oom:
    snprintf(err, errlen, "out of memory");
done:
    free(param);
    free(index);
    free(params);
    free(fields);
    return rc;
}

int grains_sweep_spec_parse_string(const char *text, const char *name, grains_sweep_spec **out, char *err,
                                   size_t errlen)
{
    return grains_sweep_spec_parse_string_max(text, name, MAX_RUNS, out, err, errlen);
}

int grains_sweep_spec_parse_string_max(const char *text, const char *name, size_t max_runs, grains_sweep_spec **out,
                                       char *err, size_t errlen)
{
    *out = NULL;
    parsed_text t;
    memset(&t, 0, sizeof t);
    t.max_runs = max_runs < (size_t)MAX_RUNS ? max_runs : (size_t)MAX_RUNS;
    grains_sweep_spec *s = calloc(1, sizeof *s);
    void *scratch = NULL;
    int rc = -1;
    if (!s) {
        snprintf(err, errlen, "out of memory");
        goto done;
    }
    snprintf(t.name, sizeof t.name, "%s", name ? name : "SPEC");
    if (parse_text(text, strlen(text), t.name, &t, err, errlen) != 0) goto done;
    if (sweep_settings(&t, s, err, errlen) != 0) goto done;
    if (!(scratch = calloc(1, s->command->params_size))) {
        snprintf(err, errlen, "out of memory");
        goto done;
    }
    if (check_values(&t, s->command, scratch, err, errlen) != 0) goto done;
    if (build_jobs(&t, s, err, errlen) != 0) goto done;
    *out = s;
    s = NULL;
    rc = 0;
done:
    free(scratch);
    parsed_free(&t);
    grains_sweep_spec_free(s);
    return rc;
}

int grains_sweep_spec_parse_file(const char *path, grains_sweep_spec **out, char *err, size_t errlen)
{
    *out = NULL;
    char *text;
    size_t len;
    char why[GRAINS_ERR_LEN];
    if (grains_kv_read_bytes(path, &text, &len, why, sizeof why) != 0) {
        snprintf(err, errlen, "SPEC: %s", why);
        return -1;
    }
    /* a NUL byte would end the text early: the reader names its line */
    grains_kv_doc doc;
    if (strlen(text) != len && grains_kv_parse(text, len, path, &grains_sweep_spec_syntax, &doc, err, errlen) != 0) {
        free(text);
        return -1;
    }
    int rc = grains_sweep_spec_parse_string(text, path, out, err, errlen);
    free(text);
    return rc;
}

const char *grains_sweep_spec_command(const grains_sweep_spec *spec) { return spec->command->name; }
size_t grains_sweep_spec_points(const grains_sweep_spec *spec) { return spec->npoints; }
long grains_sweep_spec_replicas(const grains_sweep_spec *spec) { return spec->replicas; }
int grains_sweep_spec_analyze(const grains_sweep_spec *spec) { return spec->analyze; }
unsigned grains_sweep_spec_analyze_skip_tables(const grains_sweep_spec *spec) { return spec->analyze_skip_tables; }
void grains_sweep_spec_set_analyze_skip_tables(grains_sweep_spec *spec, unsigned skip)
{
    spec->analyze_skip_tables = skip;
}
size_t grains_sweep_spec_size(const grains_sweep_spec *spec) { return spec->njobs; }
const grains_sweep_job *grains_sweep_spec_job(const grains_sweep_spec *spec, size_t k)
{
    return k < spec->njobs ? &spec->jobs[k] : NULL;
}
