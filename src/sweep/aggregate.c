/* Tables over a sweep's finished runs: DIR/results.tsv (one row per run) and
 * DIR/summary.tsv (mean and standard error over the replicas of each point).
 * Columns (docs/sweep.md): id, point, replica, the statepoint's parameters,
 * then every number of summary.json (nested objects flattened with dots,
 * arrays left out, "parameters" already in the statepoint) and of
 * analysis.json prefixed "analysis." (without its copies of the parameters,
 * "source", and of its settings, "options"). Rows are in spec order, so the tables
 * do not depend on which worker finished first. */
#include "grains/sweep.h"
#include "grains/util.h"

#include <math.h>
#include <stdio.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "grains/keyvalue.h"
#include "grains/output.h"
#include "grains/tables.h"

#define NAME_LEN 160

/* ---- flattened numbers of one run ------------------------------------------------ */

typedef struct named_value {
    char name[NAME_LEN];
    double value;
} named_value;

typedef struct run_row {
    int present;           /* the run is finished */
    cJSON *statepoint;
    named_value *values;
    size_t n, cap;
} run_row;

static int row_add(run_row *r, const char *name, double value)
{
    if (r->n == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 64;
        named_value *v = realloc(r->values, cap * sizeof *v);
        if (!v) return -1;
        r->values = v;
        r->cap = cap;
    }
    snprintf(r->values[r->n].name, NAME_LEN, "%s", name);
    r->values[r->n].value = value;
    ++r->n;
    return 0;
}

/* Objects that repeat the statepoint or constant settings. */
static int skipped_object(const char *name)
{
    return !strcmp(name, "parameters") || !strcmp(name, "analysis.source") || !strcmp(name, "analysis.options");
}

static int flatten(const cJSON *obj, const char *prefix, run_row *r)
{
    for (const cJSON *item = obj->child; item; item = item->next) {
        if (!item->string) continue;
        char name[NAME_LEN];
        if ((size_t)snprintf(name, sizeof name, "%s%s", prefix, item->string) >= sizeof name) continue;
        int rc = 0;
        if (cJSON_IsNumber(item)) rc = row_add(r, name, item->valuedouble);
        else if (cJSON_IsBool(item)) rc = row_add(r, name, cJSON_IsTrue(item) ? 1.0 : 0.0);
        else if (cJSON_IsNull(item)) rc = row_add(r, name, NAN); /* analyze writes null for "not finite" */
        else if (cJSON_IsObject(item) && !skipped_object(name)) {
            char inner[NAME_LEN + 1];
            snprintf(inner, sizeof inner, "%s.", name);
            rc = flatten(item, inner, r);
        }
        if (rc != 0) return -1;
    }
    return 0;
}

/* The whole file as JSON (bounded, regular files only: grains/keyvalue.h), or NULL. */
static cJSON *read_json(const char *path)
{
    char *text;
    size_t len;
    char why[512];
    if (grains_kv_read_bytes(path, &text, &len, why, sizeof why) != 0) return NULL;
    const char *end = NULL;
    cJSON *json = cJSON_ParseWithLengthOpts(text, len, &end, 0);
    /* a truncated or padded file is damaged, not a shorter document */
    for (const char *p = end; json && p < text + len; ++p)
        if (*p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') {
            cJSON_Delete(json);
            json = NULL;
        }
    free(text);
    return json;
}

static const double *row_find(const run_row *r, const char *name)
{
    for (size_t k = 0; k < r->n; ++k)
        if (!strcmp(r->values[k].name, name)) return &r->values[k].value;
    return NULL;
}

/* ---- columns: the union of names in order of first appearance ------------------ */

typedef struct columns {
    char (*name)[NAME_LEN];
    size_t n, cap;
} columns;

static int columns_add(columns *c, const char *name)
{
    for (size_t k = 0; k < c->n; ++k)
        if (!strcmp(c->name[k], name)) return 0;
    if (c->n == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 64;
        char(*n)[NAME_LEN] = realloc(c->name, cap * sizeof *n);
        if (!n) return -1;
        c->name = n;
        c->cap = cap;
    }
    snprintf(c->name[c->n++], NAME_LEN, "%s", name);
    return 0;
}

/* The shortest text that reads back as the same double ("0.4", not
 * 0.40000000000000002); integers without an exponent. */
static void print_number(FILE *f, double x)
{
    if (isnan(x)) { fputs("nan", f); return; }
    if (x == floor(x) && fabs(x) < 1e16) { fprintf(f, "%.0f", x); return; } /* counts and seeds in full */
    char buf[40];
    for (int digits = 1; digits <= 17; ++digits) {
        snprintf(buf, sizeof buf, "%.*g", digits, x);
        if (strtod(buf, NULL) == x) break;
    }
    fputs(buf, f);
}

static void print_json_value(FILE *f, const cJSON *v)
{
    if (cJSON_IsString(v)) fputs(v->valuestring, f);
    else if (cJSON_IsNumber(v)) print_number(f, v->valuedouble);
    else if (cJSON_IsBool(v)) fputs(cJSON_IsTrue(v) ? "1" : "0", f);
    else fputs("nan", f);
}

static int is_point_key(const char *key) { return strcmp(key, "replica") != 0 && strcmp(key, "seed") != 0; }

static int write_results(const grains_sweep_spec *spec, const run_row *rows, const columns *params,
                         const columns *cols, const char *dir, char *err, size_t errlen)
{
    grains_out out;
    if (grains_out_open(&out, dir, GRAINS_TABLE_RESULTS, err, errlen) != 0) return -1;
    FILE *f = out.f;
    fputs(GRAINS_TABLE_RESULTS_FIXED, f);
    for (size_t c = 0; c < params->n; ++c) fprintf(f, "\t%s", params->name[c]);
    for (size_t c = 0; c < cols->n; ++c) fprintf(f, "\t%s", cols->name[c]);
    fputc('\n', f);
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) {
        if (!rows[k].present) continue;
        const grains_sweep_job *job = grains_sweep_spec_job(spec, k);
        fprintf(f, "%s\t%zu\t%ld", job->id, job->point, job->replica);
        for (size_t c = 0; c < params->n; ++c) {
            fputc('\t', f);
            print_json_value(f, cJSON_GetObjectItemCaseSensitive(rows[k].statepoint, params->name[c]));
        }
        for (size_t c = 0; c < cols->n; ++c) {
            const double *v = row_find(&rows[k], cols->name[c]);
            fputc('\t', f);
            print_number(f, v ? *v : NAN);
        }
        fputc('\n', f);
    }
    return grains_out_commit(&out, err, errlen);
}

/* Mean and standard error of the mean (sample standard deviation / sqrt(n))
 * over the replicas where the value is finite; the error is nan below 2. */
static void mean_and_error(const run_row *rows, const size_t *members, size_t n, const char *name, double *mean,
                           double *sem)
{
    double sum = 0.0;
    size_t used = 0;
    for (size_t k = 0; k < n; ++k) {
        const double *v = row_find(&rows[members[k]], name);
        if (v && isfinite(*v)) { sum += *v; ++used; }
    }
    *mean = used ? sum / (double)used : NAN;
    *sem = NAN;
    if (used < 2) return;
    double ss = 0.0;
    for (size_t k = 0; k < n; ++k) {
        const double *v = row_find(&rows[members[k]], name);
        if (v && isfinite(*v)) ss += (*v - *mean) * (*v - *mean);
    }
    *sem = sqrt(ss / (double)(used - 1) / (double)used);
}

static int write_summary(const grains_sweep_spec *spec, const run_row *rows, const columns *params,
                         const columns *cols, const char *dir, char *err, size_t errlen)
{
    grains_out out;
    size_t *members = malloc(((size_t)grains_sweep_spec_replicas(spec) + 1) * sizeof *members);
    if (!members) {
        snprintf(err, errlen, "cannot write '%s/" GRAINS_TABLE_SWEEP_SUMMARY "': out of memory", dir);
        return -1;
    }
    if (grains_out_open(&out, dir, GRAINS_TABLE_SWEEP_SUMMARY, err, errlen) != 0) {
        free(members);
        return -1;
    }
    FILE *f = out.f;
    fputs(GRAINS_TABLE_SWEEP_SUMMARY_POINT, f);
    for (size_t c = 0; c < params->n; ++c)
        if (is_point_key(params->name[c])) fprintf(f, "\t%s", params->name[c]);
    fputs("\t" GRAINS_TABLE_SWEEP_SUMMARY_REPLICAS, f);
    for (size_t c = 0; c < cols->n; ++c) fprintf(f, "\t%s.mean\t%s.sem", cols->name[c], cols->name[c]);
    fputc('\n', f);
    size_t njobs = grains_sweep_spec_size(spec);
    for (size_t k = 0; k < njobs;) {
        size_t point = grains_sweep_spec_job(spec, k)->point, n = 0;
        for (; k < njobs && grains_sweep_spec_job(spec, k)->point == point; ++k)
            if (rows[k].present) members[n++] = k;
        if (n == 0) continue;
        fprintf(f, "%zu", point);
        for (size_t c = 0; c < params->n; ++c) {
            if (!is_point_key(params->name[c])) continue;
            fputc('\t', f);
            print_json_value(f, cJSON_GetObjectItemCaseSensitive(rows[members[0]].statepoint, params->name[c]));
        }
        fprintf(f, "\t%zu", n);
        for (size_t c = 0; c < cols->n; ++c) {
            double mean, sem;
            mean_and_error(rows, members, n, cols->name[c], &mean, &sem);
            fputc('\t', f);
            print_number(f, mean);
            fputc('\t', f);
            print_number(f, sem);
        }
        fputc('\n', f);
    }
    free(members);
    return grains_out_commit(&out, err, errlen);
}

int grains_sweep_aggregate(const grains_sweep_spec *spec, const char *dir, char *err, size_t errlen)
{
    size_t njobs = grains_sweep_spec_size(spec);
    run_row *rows = calloc(njobs + 1, sizeof *rows);
    columns params = {0}, cols = {0};
    int rc = -1;
    if (!rows) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t k = 0; k < njobs; ++k) {
        const grains_sweep_job *job = grains_sweep_spec_job(spec, k);
        char path[4400];
        snprintf(path, sizeof path, "%s/workspace/%s/summary.json", dir, job->id);
        cJSON *summary = read_json(path);
        if (!summary) {
            /* not finished, or (damaged since the sweep checked it) said, never silent */
            if (access(path, F_OK) == 0)
                grains_print_line(stderr, "grains sweep: run %s: summary.json is damaged; left out of the tables", job->id);
            continue;
        }
        snprintf(path, sizeof path, "%s/workspace/%s/analysis.json", dir, job->id);
        cJSON *analysis = read_json(path);
        if (!analysis && access(path, F_OK) == 0)
            grains_print_line(stderr, "grains sweep: run %s: analysis.json is damaged; its columns are nan", job->id);
        rows[k].present = 1;
        rows[k].statepoint = cJSON_Parse(job->statepoint);
        int ok = rows[k].statepoint != NULL && flatten(summary, "", &rows[k]) == 0 &&
                 (!analysis || flatten(analysis, "analysis.", &rows[k]) == 0);
        cJSON_Delete(summary);
        cJSON_Delete(analysis);
        if (!ok) {
            snprintf(err, errlen, "out of memory");
            goto done;
        }
        for (const cJSON *item = rows[k].statepoint->child; item; item = item->next)
            if (strcmp(item->string, "replica") != 0 && columns_add(&params, item->string) != 0) goto oom;
        for (size_t v = 0; v < rows[k].n; ++v)
            if (strcmp(rows[k].values[v].name, "seed") != 0 && columns_add(&cols, rows[k].values[v].name) != 0)
                goto oom;
    }
    if (write_results(spec, rows, &params, &cols, dir, err, errlen) == 0 &&
        write_summary(spec, rows, &params, &cols, dir, err, errlen) == 0)
        rc = 0;
    goto done;
oom:
    snprintf(err, errlen, "out of memory");
done:
    for (size_t k = 0; k < njobs; ++k) {
        cJSON_Delete(rows[k].statepoint);
        free(rows[k].values);
    }
    free(rows);
    free(params.name);
    free(cols.name);
    return rc;
}
