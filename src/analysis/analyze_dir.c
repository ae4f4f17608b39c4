/* grains_analyze_dir (grains/analyze.h): velocity distributions, exponents,
 * profiles, N_6r and clustering from DIR/data.h5, written to DIR/analysis.json
 * and tab-separated tables DIR/NAME.tsv (docs/analysis.md describes every file
 * and field). `grains analyze` is argument parsing around this one call. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>
#include <hdf5.h>

#include "grains/analysis.h"
#include "grains/datafile.h"
#include "grains/analyze.h"
#include "grains/numfmt.h"
#include "grains/observers.h"
#include "grains/vec2.h"
#include "grains/histogram.h"
#include "grains/output.h"
#include "grains/rundir.h"
#include "grains/safe_file.h"
#include "grains/tables.h"
#include "grains/util.h"

/* Everything derived from one velocity histogram. */
typedef struct velocity_analysis {
    int present, usable;
    double inefficiency;        /* data.h5's statistical_inefficiency (NaN: none, 1 is used) */
    grains_histogram hist;
    grains_vdist dist;
    grains_transformed positive, folded;
    grains_local_exponent_curve local;
    grains_stretched_fit one;
    grains_two_regime_fit two;
    grains_regime_comparison cmp;
    grains_three_regime_fit three;
    grains_three_regime_comparison cmp3;
    grains_fit_range_sys sys;
} velocity_analysis;

typedef struct profiles_data {
    int present;
    double *r_edges, *density, *v2;
    double *observations;       /* disk positions counted per annulus (total over samples) */
    size_t nedges, ndensity, nv2, nobservations;
} profiles_data;

/* ---- reading data.h5 ------------------------------------------------------ */

/* 1 if every component of path exists, 0 if one is missing. */
static int h5_path_exists(hid_t file, const char *path)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf; ; ++p) {
        if (*p == '/' || *p == '\0') {
            char saved = *p;
            *p = '\0';
            if (H5Lexists(file, buf, H5P_DEFAULT) <= 0) return 0;
            *p = saved;
            if (saved == '\0') return 1;
        }
    }
}

static herr_t add_root_attribute(hid_t loc, const char *name, const H5A_info_t *info, void *data)
{
    (void)info;
    cJSON *obj = data;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0) return 0;
    hid_t type = H5Aget_type(a);
    hid_t space = H5Aget_space(a);
    H5T_class_t cls = H5Tget_class(type);
    if (H5Sget_simple_extent_npoints(space) == 1) {
        if (cls == H5T_STRING && !H5Tis_variable_str(type)) {
            size_t len = H5Tget_size(type);
            char *s = calloc(len + 1, 1);
            if (s && H5Aread(a, type, s) >= 0) cJSON_AddStringToObject(obj, name, s);
            free(s);
        } else if (cls == H5T_FLOAT || cls == H5T_INTEGER) {
            double v;
            if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0) cJSON_AddNumberToObject(obj, name, v);
        }
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Aclose(a);
    return 0;
}

/* Reads an optional histogram: 0 read, 1 absent, -1 present but unreadable. */
static int read_optional_histogram(hid_t file, const char *path, grains_histogram *h)
{
    memset(h, 0, sizeof *h);
    if (!h5_path_exists(file, path)) return 1;
    if (grains_h5_read_histogram(file, path, h) != 0 || h->nbins <= 0 || !(h->hi > h->lo)) {
        grains_histogram_free(h);
        return -1;
    }
    return 0;
}

/* The attribute statistical_inefficiency of the histogram at hpath into *g (NaN when
 * absent: a run from before it). 0, or -1 with a message when present but unreadable. */
static int read_inefficiency(hid_t file, const char *hpath, double *g, const char *path, char *err, size_t errlen)
{
    *g = NAN;
    if (H5Aexists_by_name(file, hpath, GRAINS_DF_ATTR_INEFFICIENCY, H5P_DEFAULT) <= 0) return 0;
    if (grains_h5_get_attr_double(file, hpath, GRAINS_DF_ATTR_INEFFICIENCY, g) == 0) return 0;
    snprintf(err, errlen, "%s: %s's %s is unreadable", path, hpath, GRAINS_DF_ATTR_INEFFICIENCY);
    return -1;
}

/* A number a dataset's attribute declares (docs/analysis.md, "What a data.h5 may
 * declare"): finite and >= 0 (positive: > 0). 0, else -1 with a message naming it. */
static int declared_number(hid_t file, const char *path, const char *obj, const char *name, int positive, double *v,
                           char *err, size_t errlen)
{
    if (grains_h5_get_attr_double(file, obj, name, v) != 0) {
        snprintf(err, errlen, "%s: %s is unreadable (no attribute '%s')", path, obj, name);
        return -1;
    }
    if (!isfinite(*v)) {
        snprintf(err, errlen, "%s: %s attribute '%s' is not a finite number", path, obj, name);
        return -1;
    }
    if (positive ? !(*v > 0) : !(*v >= 0)) {
        snprintf(err, errlen, "%s: %s attribute '%s' = %.17g is outside its range (%s)", path, obj, name, *v,
                 positive ? "> 0" : ">= 0");
        return -1;
    }
    return 0;
}

static int read_optional_doubles(hid_t file, const char *path, double **x, size_t *n)
{
    *x = NULL;
    *n = 0;
    if (!h5_path_exists(file, path)) return 1;
    return grains_h5_read_doubles(file, path, x, n) == 0 ? 0 : -1;
}

/* What data.h5 declares at its root, checked before it is used (docs/analysis.md,
 * "What a data.h5 may declare"): every number finite; n a whole number of disks in
 * [1, 1e8] and phi in (0, 1], size > 0 where given; a file of grains run or grains
 * model has its velocity histogram (the other datasets are optional: listed in
 * "missing"). 0, or -1 with a one-line message (exit 2). */
static int check_declarations(const cJSON *source, const velocity_analysis *whole, const char *path, char *err,
                              size_t errlen)
{
    const cJSON *item;
    cJSON_ArrayForEach(item, source) {
        if (!cJSON_IsNumber(item)) continue;
        double v = item->valuedouble;
        const char *name = item->string;
        if (!isfinite(v)) {
            snprintf(err, errlen, "%s: root attribute '%.100s' is not a finite number", path, name);
            return -1;
        }
        if ((!strcmp(name, "n") && !(v >= 1 && v <= 1e8 && v == floor(v))) ||
            (!strcmp(name, "phi") && !(v > 0 && v <= 1)) || (!strcmp(name, "size") && !(v > 0))) {
            snprintf(err, errlen, "%s: root attribute '%s' = %.17g is outside its range (%s)", path, name, v,
                     !strcmp(name, "n") ? "a whole number in [1, 1e8]" : !strcmp(name, "phi") ? "(0, 1]" : "> 0");
            return -1;
        }
    }
    const char *command = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(source, GRAINS_DF_ATTR_COMMAND));
    int run = command && !strcmp(command, "run"), model = command && !strcmp(command, "model");
    if ((run || model) && !whole->present) {
        snprintf(err, errlen, "%s: a data.h5 of grains %s without %s (damaged)", path, command,
                 GRAINS_DF_VELOCITY_HISTOGRAM);
        return -1;
    }
    return 0;
}

/* ---- analysis ------------------------------------------------------------- */

static void analyse_velocity(velocity_analysis *va, const grains_analyze_options *o)
{
    if (grains_vdist_from_histogram(&va->hist, &va->dist) != 0) return;
    if (grains_transform(&va->dist, GRAINS_SIDE_POSITIVE, o->min_count, &va->positive) != 0) return;
    if (grains_transform(&va->dist, GRAINS_SIDE_FOLDED, o->min_count, &va->folded) != 0) return;
    /* correlated samples: every counting error x sqrt(inefficiency), the cuts unchanged */
    grains_vdist_set_inefficiency(&va->dist, va->inefficiency);
    grains_transform_set_inefficiency(&va->positive, va->inefficiency);
    grains_transform_set_inefficiency(&va->folded, va->inefficiency);
    grains_local_exponent_options leo = grains_local_exponent_defaults();
    if (grains_local_exponent(&va->folded, &leo, &va->local) != 0) return;
    va->usable = 1;
    grains_fit_transform(&va->folded, o->fit_min, o->fit_max, &va->one, &va->two, &va->three);
    if (va->one.ok)
        grains_fit_range_systematic(&va->folded, exp(va->one.x_min), exp(va->one.x_max), GRAINS_FIT_RANGE_SHIFT,
                                    &va->one, &va->two, &va->sys);
    else
        va->sys = (grains_fit_range_sys){0, NAN, NAN, NAN, NAN};
    grains_compare_regimes(&va->one, &va->two, o->p_threshold, &va->cmp);
    grains_compare_three_regimes(&va->two, &va->three, o->p_threshold, &va->cmp3);
}

static void free_velocity(velocity_analysis *va)
{
    grains_histogram_free(&va->hist);
    grains_vdist_free(&va->dist);
    grains_transform_free(&va->positive);
    grains_transform_free(&va->folded);
    grains_local_exponent_free(&va->local);
}

/* ---- output --------------------------------------------------------------- */

typedef struct table {
    grains_out out;
    int opened;
    char err[GRAINS_ERR_LEN];
} table;

static FILE *table_open(table *t, const char *dir, const char *name, const char *header)
{
    t->opened = grains_out_open(&t->out, dir, name, t->err, sizeof t->err) == 0;
    if (!t->opened) return NULL;
    fprintf(t->out.f, "%s\n", header);
    return t->out.f;
}

static int table_close(table *t, cJSON *files, char *err, size_t errlen)
{
    if (!t->opened) {
        snprintf(err, errlen, "%s", t->err);
        return -1;
    }
    if (grains_out_commit(&t->out, err, errlen) != 0) return -1;
    const char *slash = strrchr(t->out.final_path, '/');
    cJSON_AddItemToArray(files, cJSON_CreateString(slash ? slash + 1 : t->out.final_path));
    return 0;
}

/* A table left out (grains_analyze_options.skip_tables): an older analysis's copy of it
 * is removed, so that every table in dir is of this analysis ("files" lists them). */
static void drop_table(const char *dir, const char *name)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    unlink(path);
}

static void add_number(cJSON *obj, const char *name, double v)
{
    if (isfinite(v)) cJSON_AddNumberToObject(obj, name, v);
    else cJSON_AddNullToObject(obj, name);
}

static int write_transform_table(const grains_transformed *t, const char *dir, const char *name,
                                 cJSON *files, char *err, size_t errlen)
{
    table tb;
    FILE *f = table_open(&tb, dir, name, GRAINS_TABLE_TRANSFORM_HEADER);
    if (f)
        for (size_t i = 0; i < t->n; ++i)
            if (t->valid[i]) {
                grains_row row;
                grains_row_start(&row);
                grains_row_g(&row, t->u[i], 10);
                grains_row_g(&row, t->x[i], 10);
                grains_row_u64(&row, (unsigned long long)t->count[i]);
                grains_row_g(&row, t->p[i], 10);
                grains_row_g(&row, t->p_err[i], 6);
                grains_row_g(&row, t->y[i], 10);
                grains_row_g(&row, t->y_err[i], 6);
                grains_row_write(&row, f);
            }
    return table_close(&tb, files, err, errlen);
}

static int write_velocity_tables(const velocity_analysis *va, const char *dir, const char *prefix,
                                 unsigned skip, cJSON *files, char *err, size_t errlen)
{
    char name[256];
    table tb;
    const grains_vdist *d = &va->dist;
    FILE *f;
    snprintf(name, sizeof name, "%s" GRAINS_TABLE_PDF, prefix);
    if (skip & GRAINS_ANALYZE_TABLE_PDF) {
        drop_table(dir, name);
        goto transforms;
    }
    f = table_open(&tb, dir, name, GRAINS_TABLE_PDF_HEADER);
    if (f)
        for (size_t k = 0; k < d->nbins; ++k) {
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, d->v[k], 10);
            grains_row_g(&row, d->u[k], 10);
            grains_row_u64(&row, (unsigned long long)d->count[k]);
            grains_row_g(&row, d->p[k], 10);
            grains_row_g(&row, d->p_err[k], 6);
            grains_row_g(&row, d->density[k], 10);
            grains_row_g(&row, d->density_err[k], 6);
            grains_row_write(&row, f);
        }
    if (table_close(&tb, files, err, errlen) != 0) return -1;

transforms:
    snprintf(name, sizeof name, "%s" GRAINS_TABLE_TRANSFORM_POSITIVE, prefix);
    if (skip & GRAINS_ANALYZE_TABLE_TRANSFORM_POSITIVE) drop_table(dir, name);
    else if (write_transform_table(&va->positive, dir, name, files, err, errlen) != 0) return -1;
    snprintf(name, sizeof name, "%s" GRAINS_TABLE_TRANSFORM_FOLDED, prefix);
    if (skip & GRAINS_ANALYZE_TABLE_TRANSFORM_FOLDED) drop_table(dir, name);
    else if (write_transform_table(&va->folded, dir, name, files, err, errlen) != 0) return -1;

    const grains_local_exponent_curve *le = &va->local;
    snprintf(name, sizeof name, "%s" GRAINS_TABLE_LOCAL_EXPONENT, prefix);
    if (skip & GRAINS_ANALYZE_TABLE_LOCAL_EXPONENT) {
        drop_table(dir, name);
        goto fit;
    }
    f = table_open(&tb, dir, name, GRAINS_TABLE_LOCAL_EXPONENT_HEADER);
    if (f)
        for (size_t k = 0; k < le->n; ++k) {
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, le->u[k], 10);
            grains_row_g(&row, le->x[k], 10);
            grains_row_u64(&row, (unsigned long long)le->count[k]);
            grains_row_int(&row, le->nmerged[k]);
            grains_row_g(&row, le->y[k], 10);
            grains_row_g(&row, le->y_err[k], 6);
            grains_row_g(&row, le->alpha[k], 10);
            grains_row_g(&row, le->alpha_err[k], 6);
            grains_row_int(&row, le->half_window[k]);
            grains_row_write(&row, f);
        }
    if (table_close(&tb, files, err, errlen) != 0) return -1;

fit:
    snprintf(name, sizeof name, "%s" GRAINS_TABLE_FIT, prefix);
    if (skip & GRAINS_ANALYZE_TABLE_FIT) {
        drop_table(dir, name);
        return 0;
    }
    f = table_open(&tb, dir, name, GRAINS_TABLE_FIT_HEADER);
    if (f && va->one.ok) {
        const size_t npts = 200;
        for (size_t k = 0; k < npts; ++k) {
            double x = va->one.x_min + (va->one.x_max - va->one.x_min) * (double)k / (double)(npts - 1);
            double y2 = va->two.ok ? grains_two_regime_fit_eval(&va->two, x) : NAN;
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, exp(x), 10);
            grains_row_g(&row, x, 10);
            grains_row_g(&row, grains_stretched_fit_eval(&va->one, x), 10);
            grains_row_g(&row, y2, 10);
            grains_row_write(&row, f);
        }
    }
    return table_close(&tb, files, err, errlen);
}

static void velocity_json(cJSON *obj, const velocity_analysis *va)
{
    const grains_vdist *d = &va->dist;
    cJSON_AddNumberToObject(obj, "n_values", (double)va->hist.n);
    add_number(obj, "sigma_x", d->sigma_x);
    add_number(obj, "sigma_x_err", d->sigma_x_err);
    add_number(obj, "statistical_inefficiency", d->inefficiency);
    add_number(obj, "kurtosis_x", d->kurtosis_x);
    add_number(obj, "mean_x", va->hist.n ? va->hist.sum1 / (double)va->hist.n : NAN);
    cJSON_AddNumberToObject(obj, "underflow", (double)va->hist.underflow);
    cJSON_AddNumberToObject(obj, "overflow", (double)va->hist.overflow);
    cJSON_AddNumberToObject(obj, "transform_points", (double)va->folded.nvalid);
    const grains_stretched_fit *one = &va->one;
    cJSON_AddNumberToObject(obj, "fit_points", (double)one->npoints);
    add_number(obj, "fit_u_min", one->ok ? exp(one->x_min) : NAN);
    add_number(obj, "fit_u_max", one->ok ? exp(one->x_max) : NAN);
    add_number(obj, "alpha", one->ok ? one->alpha : NAN);
    add_number(obj, "alpha_err", one->ok ? one->alpha_err : NAN);
    add_number(obj, "alpha_err_stat", one->ok ? one->alpha_err_stat : NAN);
    add_number(obj, "alpha_err_norm", one->ok ? one->alpha_err_norm : NAN);
    add_number(obj, "norm_rel_err", va->folded.norm_rel_err);
    add_number(obj, "beta", one->ok ? one->beta : NAN);
    add_number(obj, "beta_err", one->ok ? one->beta_err : NAN);
    add_number(obj, "chi2", one->ok ? one->chi2 : NAN);
    add_number(obj, "dof", one->ok ? one->dof : NAN);
    const grains_two_regime_fit *two = &va->two;
    add_number(obj, "alpha_1", two->ok ? two->alpha_1 : NAN);
    add_number(obj, "alpha_1_err", two->ok ? two->alpha_1_err : NAN);
    add_number(obj, "alpha_2", two->ok ? two->alpha_2 : NAN);
    add_number(obj, "alpha_2_err", two->ok ? two->alpha_2_err : NAN);
    add_number(obj, "v_c", two->ok ? two->v_c : NAN);
    add_number(obj, "v_c_err", two->ok ? two->v_c_err : NAN);
    add_number(obj, "v_c_raw", two->ok ? two->v_c * d->sigma_x : NAN);
    /* the fit-range systematic (grains_fit_range_systematic) */
    add_number(obj, "alpha_sys", one->ok ? va->sys.alpha : NAN);
    add_number(obj, "alpha_1_sys", one->ok && two->ok ? va->sys.alpha_1 : NAN);
    add_number(obj, "alpha_2_sys", one->ok && two->ok ? va->sys.alpha_2 : NAN);
    add_number(obj, "v_c_sys", one->ok && two->ok ? va->sys.v_c : NAN);
    cJSON_AddNumberToObject(obj, "fit_range_variants", (double)va->sys.variants);
    add_number(obj, "chi2_two", two->ok ? two->chi2 : NAN);
    add_number(obj, "dof_two", two->ok ? two->dof : NAN);
    const grains_regime_comparison *c = &va->cmp;
    add_number(obj, "f_stat", c->f_stat);
    add_number(obj, "p_value", c->p_value);
    add_number(obj, "delta_aic", c->delta_aic);
    add_number(obj, "difference_sigma", c->difference_sigma);
    cJSON_AddBoolToObject(obj, "one_exponent_enough", c->one_exponent_enough);
    cJSON_AddStringToObject(obj, "verdict", !one->ok ? "no fit"
                                            : c->one_exponent_enough ? "one exponent" : "two regimes");
    /* two crossovers (alpha_1 -> alpha_2 -> alpha_3) */
    const grains_three_regime_fit *three = &va->three;
    const grains_three_regime_comparison *c3 = &va->cmp3;
    add_number(obj, "alpha_3", three->ok ? three->alpha_3 : NAN);
    add_number(obj, "alpha_3_err", three->ok ? three->alpha_3_err : NAN);
    /* the paper's second crossover: a third regime is resolved and the exponent rises
     * again above it (a steady fall through three segments is a smooth single crossover) */
    int rises = three->ok && three->alpha_3 > three->alpha_2;
    cJSON_AddBoolToObject(obj, "second_crossover", c3->ok && c3->three_regimes && rises);
    cJSON *t = cJSON_AddObjectToObject(obj, "three_regimes");
    cJSON_AddBoolToObject(t, "resolved", c3->ok && c3->three_regimes);
    add_number(t, "alpha_1", three->ok ? three->alpha_1 : NAN);
    add_number(t, "alpha_1_err", three->ok ? three->alpha_1_err : NAN);
    add_number(t, "alpha_2", three->ok ? three->alpha_2 : NAN);
    add_number(t, "alpha_2_err", three->ok ? three->alpha_2_err : NAN);
    add_number(t, "alpha_3", three->ok ? three->alpha_3 : NAN);
    add_number(t, "alpha_3_err", three->ok ? three->alpha_3_err : NAN);
    add_number(t, "v_c1", three->ok ? three->v_c1 : NAN);
    add_number(t, "v_c2", three->ok ? three->v_c2 : NAN);
    add_number(t, "chi2", three->ok ? three->chi2 : NAN);
    add_number(t, "dof", three->ok ? three->dof : NAN);
    add_number(t, "f_stat", c3->f_stat);
    add_number(t, "p_value", c3->p_value);
    add_number(t, "delta_aic", c3->delta_aic);
    add_number(t, "difference_sigma", c3->difference_sigma);
}

/* How much the density varies within each ring (the paper: by more than 10% only near
 * the clustering state). A ring's annuli are grouped in 4 sub-rings of equal width;
 * the variation is (max - min) of their mean densities over the ring's. Circle box
 * only (the periodic profile lumps the corners beyond L/2 into its last annulus), and
 * over the area a centre can reach (r <= R - r_disk), so that the wall's excluded
 * shell does not read as a density drop. Errors from the counted positions (Poisson,
 * time correlations ignored: a lower bound). Written into each ring's object and, as
 * the largest, into `ring_density_variation_max`. */
static void ring_density_variation(const profiles_data *p, const cJSON *source, cJSON *ring_array, cJSON *root)
{
    const cJSON *box = cJSON_GetObjectItem(source, "box");
    double R = cJSON_GetNumberValue(cJSON_GetObjectItem(source, "size"));
    double phi = cJSON_GetNumberValue(cJSON_GetObjectItem(source, "phi"));
    double n = cJSON_GetNumberValue(cJSON_GetObjectItem(source, "n"));
    size_t nb = p->nedges - 1;
    if (!cJSON_IsString(box) || strcmp(box->valuestring, "circle") || !(R > 0) || !(n > 0) || !(phi > 0) ||
        p->nobservations != nb)
        return;
    double reach = R - R * sqrt(phi / n), r_max = p->r_edges[nb];
    enum { SUB = 4 };
    double obs[GRAINS_RINGS][SUB] = {{0}}, area[GRAINS_RINGS][SUB] = {{0}};
    for (size_t b = 0; b < nb; ++b) {
        double lo = fmin(p->r_edges[b], reach), hi = fmin(p->r_edges[b + 1], reach);
        double mid = 0.5 * (p->r_edges[b] + p->r_edges[b + 1]);
        int k = (int)(mid / r_max * GRAINS_RINGS), j = (int)(mid / r_max * GRAINS_RINGS * SUB) - SUB * k;
        if (k < 0 || k >= GRAINS_RINGS || j < 0 || j >= SUB) continue;
        obs[k][j] += p->observations[b];
        area[k][j] += GRAINS_PI * (hi * hi - lo * lo);
    }
    double largest = NAN, largest_err = NAN;
    for (int k = 0; k < GRAINS_RINGS; ++k) {
        double o_ring = 0.0, a_ring = 0.0, hi = -INFINITY, lo = INFINITY, hi_err = NAN, lo_err = NAN;
        for (int j = 0; j < SUB; ++j) {
            if (!(area[k][j] > 0.0) || !(obs[k][j] > 0.0)) { hi = NAN; break; }
            o_ring += obs[k][j];
            a_ring += area[k][j];
            double rho = obs[k][j] / area[k][j], e = rho / sqrt(obs[k][j]);
            if (rho > hi) { hi = rho; hi_err = e; }
            if (rho < lo) { lo = rho; lo_err = e; }
        }
        double rho_ring = o_ring / a_ring;
        double var = isfinite(hi) ? (hi - lo) / rho_ring : NAN;
        double var_err = isfinite(var) ? hypot(hi_err, lo_err) / rho_ring : NAN;
        for (int i = 0; i < cJSON_GetArraySize(ring_array); ++i) {
            cJSON *ro = cJSON_GetArrayItem(ring_array, i);
            if ((int)cJSON_GetNumberValue(cJSON_GetObjectItem(ro, "ring")) != k) continue;
            add_number(ro, "density_variation", var);
            add_number(ro, "density_variation_err", var_err);
        }
        if (isfinite(var) && !(var <= largest)) { largest = var; largest_err = var_err; }
    }
    add_number(root, "ring_density_variation_max", largest);
    add_number(root, "ring_density_variation_max_err", largest_err);
}

/* ---- clustering (docs/analysis.md, "Clustering") ------------------------------ */

typedef struct cluster_input {
    int have_hist;              /* neighbours/largest_cluster, recorded during the run */
    grains_histogram hist;
    double link_radii;
    double *frames;             /* else: snapshots/state, frames x 4n (x, y, vx, vy blocks) */
    size_t nframes_values;
} cluster_input;

/* Box, N and disk radius from the run's parameters (data.h5 root attributes). */
static int run_geometry(const cJSON *source, int *periodic, double *size, int32_t *n, double *radius)
{
    const cJSON *box = cJSON_GetObjectItem(source, "box");
    double sz = cJSON_GetNumberValue(cJSON_GetObjectItem(source, "size"));
    double phi = cJSON_GetNumberValue(cJSON_GetObjectItem(source, "phi"));
    double nd = cJSON_GetNumberValue(cJSON_GetObjectItem(source, "n"));
    if (!cJSON_IsString(box) || !(sz > 0) || !(phi > 0) || !(nd >= 2)) return -1;
    *periodic = !strcmp(box->valuestring, "periodic");
    *size = sz;
    *n = (int32_t)nd;
    double area = *periodic ? sz * sz : GRAINS_PI * sz * sz;
    *radius = sqrt(phi * area / (GRAINS_PI * nd)); /* phi = N pi r^2 / A */
    return 0;
}

/* Density within GRAINS_CLUSTER_CENTRE_RADIUS r_max over the mean, from the counted
 * positions of the radial profile; circle only (a periodic box has no centre). */
static double centre_density_ratio(const profiles_data *p, int periodic)
{
    if (periodic || !p->present || p->nobservations != p->nedges - 1) return NAN;
    size_t nb = p->nedges - 1;
    double r_max = p->r_edges[nb], r_c = GRAINS_CLUSTER_CENTRE_RADIUS * r_max;
    double inner = 0.0, total = 0.0;
    for (size_t b = 0; b < nb; ++b) {
        total += p->observations[b];
        if (p->r_edges[b + 1] <= r_c * (1.0 + 1e-9)) inner += p->observations[b];
    }
    if (!(total > 0)) return NAN;
    return (inner / (r_c * r_c)) / (total / (r_max * r_max));
}

static void cluster_json(cJSON *root, const cluster_input *ci, const profiles_data *prof,
                         const grains_n6r_stats *n6r, const cJSON *source, double threshold)
{
    int periodic = 0;
    double size = NAN, radius = NAN;
    int32_t n = 0;
    int geometry = run_geometry(source, &periodic, &size, &n, &radius) == 0;
    grains_cluster_stats cs = {.largest_fraction = NAN, .dense_fraction = NAN,
                               .dense_reference = NAN, .dense_excess = NAN, .centre_density_ratio = NAN};
    cJSON *co = cJSON_AddObjectToObject(root, "cluster");
    double largest_sd = NAN, samples = 0, link = GRAINS_CLUSTER_LINK_RADII;
    const char *largest_from = "none";
    if (ci->have_hist && ci->hist.n > 0 && geometry) {
        /* bin k: k disks in the largest cluster */
        double mean = grains_histogram_mean(&ci->hist), ms = grains_histogram_mean_square(&ci->hist);
        cs.largest_fraction = mean / (double)n;
        largest_sd = sqrt(fmax(0.0, ms - mean * mean)) / (double)n;
        samples = (double)ci->hist.n;
        link = ci->link_radii;
        largest_from = GRAINS_DF_LARGEST_CLUSTER;
    } else if (ci->frames && geometry && ci->nframes_values >= 4 * (size_t)n && n > 0) {
        /* older files: the recorded snapshots (at least the final state) */
        size_t frames = ci->nframes_values / (4 * (size_t)n);
        int32_t *parent = malloc((size_t)n * sizeof *parent), *sz = malloc((size_t)n * sizeof *sz);
        if (parent && sz) {
            double s1 = 0, s2 = 0;
            for (size_t f = 0; f < frames; ++f) {
                const double *x = ci->frames + f * 4 * (size_t)n, *y = x + n;
                double frac = (double)grains_largest_cluster_positions(x, y, n, link * radius,
                                                                       periodic ? size : 0.0, parent, sz) /
                              (double)n;
                s1 += frac;
                s2 += frac * frac;
            }
            cs.largest_fraction = s1 / (double)frames;
            largest_sd = sqrt(fmax(0.0, s2 / (double)frames - cs.largest_fraction * cs.largest_fraction));
            samples = (double)frames;
            largest_from = GRAINS_DF_SNAPSHOTS_STATE;
        }
        free(parent);
        free(sz);
    }
    double ref_mean = NAN, ref_tail = NAN;
    if (geometry) grains_n6r_uniform_reference(n, radius, periodic, size, threshold, &ref_mean, &ref_tail);
    if (n6r && n6r->ok) {
        cs.dense_fraction = n6r->cluster_fraction;
        cs.dense_reference = ref_tail;
        cs.dense_excess = cs.dense_fraction - ref_tail;
    }
    cs.centre_density_ratio = centre_density_ratio(prof, periodic);
    grains_cluster_classify(&cs);

    cJSON_AddStringToObject(co, "class", grains_cluster_class_name(cs.cls));
    cJSON_AddBoolToObject(co, "clustered", cs.cls == GRAINS_CLUSTER_MIXED || cs.cls == GRAINS_CLUSTER_MOSTLY);
    add_number(co, "largest_fraction", cs.largest_fraction);
    add_number(co, "largest_fraction_sd", largest_sd);
    cJSON_AddNumberToObject(co, "largest_samples", samples);
    cJSON_AddStringToObject(co, "largest_from", largest_from);
    cJSON_AddNumberToObject(co, "link_radii", link);
    add_number(co, "dense_fraction", cs.dense_fraction);
    add_number(co, "dense_reference", cs.dense_reference);
    add_number(co, "dense_excess", cs.dense_excess);
    add_number(co, "n6r_reference_mean", ref_mean);
    cJSON_AddNumberToObject(co, "dense_threshold", threshold);
    add_number(co, "centre_density_ratio", cs.centre_density_ratio);
    cJSON *ind = cJSON_AddObjectToObject(co, "indicators");
    cJSON_AddBoolToObject(ind, "largest", cs.largest_says);
    cJSON_AddBoolToObject(ind, "dense", cs.dense_says);
    cJSON *th = cJSON_AddObjectToObject(co, "thresholds");
    cJSON_AddNumberToObject(th, "largest_fraction", GRAINS_CLUSTER_LARGEST_MIN);
    cJSON_AddNumberToObject(th, "dense_excess", GRAINS_CLUSTER_DENSE_EXCESS_MIN);
    cJSON_AddNumberToObject(th, "mostly", GRAINS_CLUSTER_MOSTLY_MIN);
    cJSON_AddNumberToObject(th, "centre_radius", GRAINS_CLUSTER_CENTRE_RADIUS);
}

static int write_profiles_table(const profiles_data *p, const char *dir, cJSON *files, char *err,
                                size_t errlen)
{
    size_t nb = p->nedges > 0 ? p->nedges - 1 : 0;
    table tb;
    FILE *f = table_open(&tb, dir, GRAINS_TABLE_PROFILES, GRAINS_TABLE_PROFILES_HEADER);
    if (f)
        for (size_t k = 0; k < nb; ++k) {
            double rho = k < p->ndensity ? p->density[k] : NAN;
            double v2 = k < p->nv2 ? p->v2[k] : NAN;
            /* Poisson on the positions counted in the annulus (time correlations ignored);
             * files without profiles/observations give no error */
            double cnt = k < p->nobservations ? p->observations[k] : NAN;
            double rho_err = cnt > 0 ? rho / sqrt(cnt) : NAN;
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, p->r_edges[k], 10);
            grains_row_g(&row, p->r_edges[k + 1], 10);
            grains_row_g(&row, 0.5 * (p->r_edges[k] + p->r_edges[k + 1]), 10);
            grains_row_g(&row, rho, 10);
            grains_row_g(&row, rho_err, 6);
            grains_row_g(&row, v2, 10);
            grains_row_g(&row, cnt, 10);
            grains_row_write(&row, f);
        }
    return table_close(&tb, files, err, errlen);
}

static int write_n6r_table(const grains_histogram *h, const char *dir, cJSON *files, char *err,
                           size_t errlen)
{
    table tb;
    FILE *f = table_open(&tb, dir, GRAINS_TABLE_N6R, GRAINS_TABLE_N6R_HEADER);
    uint64_t total = 0;
    for (int64_t k = 0; k < h->nbins; ++k) total += h->counts[k];
    if (f)
        for (int64_t k = 0; k < h->nbins; ++k) {
            double c = (double)h->counts[k];
            double t = total ? (double)total : 1.0;
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, grains_histogram_bin_centre(h, k), 10);
            grains_row_u64(&row, (unsigned long long)h->counts[k]);
            grains_row_g(&row, c / t, 10);
            grains_row_g(&row, sqrt(c) / t, 6);
            grains_row_write(&row, f);
        }
    return table_close(&tb, files, err, errlen);
}

/* Rough disks: the distribution of the scaled spin c_w = w sqrt(I / T_rot(t)) (every
 * sample scaled by its own T_rot; rotation observer, observers.h) as a density beside
 * the unit Gaussian, and its moments in analysis.json ("rotation"). */
static int write_rotation(const grains_histogram *h, cJSON *root, const char *dir, cJSON *files, char *err,
                          size_t errlen)
{
    cJSON *ro = cJSON_AddObjectToObject(root, "rotation");
    double var = grains_histogram_mean_square(h);
    cJSON_AddNumberToObject(ro, "n_values", (double)h->n);
    add_number(ro, "variance", var);
    add_number(ro, "kurtosis", grains_histogram_kurtosis(h));
    cJSON_AddNumberToObject(ro, "kurtosis_gaussian", 3.0);
    cJSON_AddNumberToObject(ro, "underflow", (double)h->underflow);
    cJSON_AddNumberToObject(ro, "overflow", (double)h->overflow);
    table tb;
    FILE *f = table_open(&tb, dir, GRAINS_TABLE_ROTATION, GRAINS_TABLE_ROTATION_HEADER);
    double width = grains_histogram_bin_width(h), t = h->n ? (double)h->n * width : 1.0;
    if (f)
        for (int64_t k = 0; k < h->nbins; ++k) {
            double c = (double)h->counts[k], x = grains_histogram_bin_centre(h, k);
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, x, 10);
            grains_row_u64(&row, (unsigned long long)h->counts[k]);
            grains_row_g(&row, c / t, 10);
            grains_row_g(&row, sqrt(c) / t, 6);
            grains_row_g(&row, exp(-0.5 * x * x) / sqrt(2.0 * GRAINS_PI), 10);
            grains_row_write(&row, f);
        }
    return table_close(&tb, files, err, errlen);
}

static int write_json(const cJSON *root, const char *dir, char *err, size_t errlen)
{
    grains_out out;
    if (grains_out_open(&out, dir, "analysis.json", err, errlen) != 0) return -1;
    char *text = grains_json_print(root);
    if (!text) {
        grains_out_discard(&out);
        snprintf(err, errlen, "cannot write '%.400s/analysis.json': out of memory", dir);
        return -1;
    }
    fprintf(out.f, "%s\n", text);
    free(text);
    return grains_out_commit(&out, err, errlen);
}

/* collision statistics tables (defined at the end of this file) */
typedef struct collision_tables {
    grains_histogram free_flight, loss;
    int have_free_flight, have_loss;
    double time_scale, disk_collisions, disks, duration, energy_scale;
} collision_tables;
static int collision_tables_read(hid_t file, const char *path, collision_tables *t, char *err, size_t errlen);
static int collision_tables_write(const collision_tables *t, const char *dir, unsigned skip, cJSON *files,
                                  char *err, size_t errlen);
static void collision_tables_free(collision_tables *t);
typedef struct speed_table {
    grains_histogram hist;
    int present;
    double inefficiency, disks;
} speed_table;
static int speed_table_read(hid_t file, const char *path, speed_table *t, char *err, size_t errlen);
static int speed_table_write(const speed_table *t, const char *dir, cJSON *root, cJSON *files, char *err,
                             size_t errlen);

/* ---- the call ------------------------------------------------------------- */

grains_analyze_options grains_analyze_defaults(void)
{
    return (grains_analyze_options){.fit_min = 0.0, .fit_max = INFINITY, .min_count = 10,
                                    .cluster_threshold = GRAINS_N6R_CLUSTER_THRESHOLD,
                                    .p_threshold = GRAINS_REGIME_P_THRESHOLD};
}

static const char *const table_names[] = {"pdf", "transform_positive", "transform_folded", "local_exponent", "fit",
                                          "profiles", "n6r", "free_flight", "collision_loss", "scaled"};
#define NTABLE_NAMES (sizeof table_names / sizeof table_names[0])

const char *grains_analyze_table_name(unsigned bit)
{
    for (size_t k = 0; k < NTABLE_NAMES; ++k)
        if (bit == 1u << k) return table_names[k];
    return NULL;
}

int grains_analyze_tables_parse(const char *list, unsigned *skip, char *err, size_t errlen)
{
    if (!strcmp(list, "all")) return *skip = 0, 0;
    if (!strcmp(list, "none")) return *skip = GRAINS_ANALYZE_TABLES_ALL, 0;
    unsigned keep = 0;
    for (const char *p = list;;) {
        size_t len = strcspn(p, ",");
        size_t k = 0;
        while (k < NTABLE_NAMES && !(strlen(table_names[k]) == len && !strncmp(p, table_names[k], len))) ++k;
        if (k == NTABLE_NAMES) {
            snprintf(err, errlen, "tables: '%.*s' is not a table (all, none, or of: pdf, transform_positive, "
                     "transform_folded, local_exponent, fit, profiles, n6r, free_flight, collision_loss, scaled)",
                     (int)(len > 64 ? 64 : len), p);
            return -1;
        }
        keep |= 1u << k;
        if (!p[len]) break;
        p += len + 1;
    }
    *skip = GRAINS_ANALYZE_TABLES_ALL & ~keep;
    return 0;
}

void grains_analyze_tables_format(unsigned skip, char *buf, size_t len)
{
    skip &= GRAINS_ANALYZE_TABLES_ALL;
    if (len) buf[0] = '\0';
    if (!skip) { snprintf(buf, len, "all"); return; }
    if (skip == GRAINS_ANALYZE_TABLES_ALL) { snprintf(buf, len, "none"); return; }
    size_t used = 0;
    for (size_t k = 0; k < NTABLE_NAMES; ++k) {
        if (skip & (1u << k)) continue;
        int n = snprintf(buf + used, len > used ? len - used : 0, "%s%s", used ? "," : "", table_names[k]);
        if (n > 0) used += (size_t)n;
    }
}

static void fill_summary(grains_analyze_summary *sm, const velocity_analysis *whole, const cJSON *root)
{
    memset(sm, 0, sizeof *sm);
    if (whole->usable && whole->one.ok) {
        sm->have_fit = 1;
        sm->sigma_x = whole->dist.sigma_x;
        sm->kurtosis_x = whole->dist.kurtosis_x;
        sm->alpha = whole->one.alpha;
        sm->alpha_err = whole->one.alpha_err;
    }
    if (whole->usable) sm->one_exponent_enough = whole->cmp.one_exponent_enough;
    if (whole->usable && whole->two.ok) {
        sm->have_two = 1;
        sm->alpha_1 = whole->two.alpha_1;
        sm->alpha_1_err = whole->two.alpha_1_err;
        sm->alpha_2 = whole->two.alpha_2;
        sm->alpha_2_err = whole->two.alpha_2_err;
        sm->v_c = whole->two.v_c;
        sm->v_c_err = whole->two.v_c_err;
    }
    if (whole->usable && whole->three.ok && whole->cmp3.ok && whole->cmp3.three_regimes &&
        whole->three.alpha_3 > whole->three.alpha_2) {
        sm->second_crossover = 1;
        sm->v_c2 = whole->three.v_c2;
        sm->alpha_3 = whole->three.alpha_3;
        sm->alpha_3_err = whole->three.alpha_3_err;
    }
    const cJSON *co = cJSON_GetObjectItem(root, "cluster");
    if (co) {
        sm->have_cluster = 1;
        const char *cls = cJSON_GetStringValue(cJSON_GetObjectItem(co, "class"));
        snprintf(sm->cluster_class, sizeof sm->cluster_class, "%s", cls ? cls : "");
        sm->largest_fraction = cJSON_GetNumberValue(cJSON_GetObjectItem(co, "largest_fraction"));
        sm->dense_fraction = cJSON_GetNumberValue(cJSON_GetObjectItem(co, "dense_fraction"));
    }
}

/* HDF5 could not read path: why, and the exit status. HDF5 does not say whether the
 * file or the machine is at fault, so the file is opened again: a shortage (no file
 * descriptor left, no memory) is a failure while running (1, with its cause), a
 * file that opens but that HDF5 cannot read is bad input (2). */
static int unopenable(const char *path, const char *what, char *err, size_t errlen)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        snprintf(err, errlen, "cannot open '%.3800s': %s", path, strerror(e));
        return grains_errno_is_resource(e) ? 1 : 2;
    }
    close(fd);
    snprintf(err, errlen, "'%.3800s' %s", path, what);
    return 2;
}

int grains_analyze_dir(const char *dir, const grains_analyze_options *opt, grains_analyze_summary *summary,
                       char *err, size_t errlen)
{
    grains_analyze_options o = opt ? *opt : grains_analyze_defaults();
    if (summary) memset(summary, 0, sizeof *summary);
    if (!dir) {
        snprintf(err, errlen, "no folder given");
        return 2;
    }
    if (!(o.fit_min >= 0.0) || !(o.fit_max > o.fit_min)) {
        snprintf(err, errlen, "need 0 <= fit_min < fit_max (got %g, %g)", o.fit_min, o.fit_max);
        return 2;
    }
    if (o.min_count < 1) {
        snprintf(err, errlen, "min_count must be a positive integer");
        return 2;
    }
    /* N_6r counts other centres within 6r: 0 or less would put every sample in a cluster */
    if (!(o.cluster_threshold > 0.0 && o.cluster_threshold <= GRAINS_ANALYZE_MAX_CLUSTER_THRESHOLD)) {
        snprintf(err, errlen, "cluster_threshold must be a number in (0, %g] (got %g)",
                 (double)GRAINS_ANALYZE_MAX_CLUSTER_THRESHOLD, o.cluster_threshold);
        return 2;
    }

    struct stat st;
    if (grains_output_check_dir(dir, 1, err, errlen) != 0) return 2;
    char path[4096];
    if (snprintf(path, sizeof path, "%s/data.h5", dir) >= (int)sizeof path) {
        snprintf(err, errlen, "path too long");
        return 2;
    }
    if (stat(path, &st) != 0) {
        snprintf(err, errlen, "no data.h5 in '%.3800s'", dir);
        return 2;
    }
    if (!S_ISREG(st.st_mode)) {
        /* a FIFO or a device would block or never end: refused before opening */
        snprintf(err, errlen, "'%.3800s' is not a regular file", path);
        return 2;
    }
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* our own one-line messages instead of HDF5's stack */
    if (H5Fis_hdf5(path) <= 0) return unopenable(path, "is not a readable HDF5 file", err, errlen);
    /* one writer per run folder (grains/rundir.h): not while a run, resume or another
     * analysis writes in it */
    grains_run_lock lock;
    int locked = grains_rundir_lock(dir, &lock, err, errlen);
    if (locked != 0) return locked;
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        int rc = unopenable(path, "cannot be opened by HDF5", err, errlen); /* with the lock's fd still open */
        grains_rundir_unlock(&lock);
        return rc;
    }

    int status = 2;
    velocity_analysis whole, rings[GRAINS_RINGS], scaled;
    velocity_analysis species[2][2]; /* a mixture's species k + 1: [k][0] raw, [k][1] scaled */
    memset(species, 0, sizeof species);
    double energy_ratio = NAN;
    memset(&scaled, 0, sizeof scaled);
    memset(&whole, 0, sizeof whole);
    memset(rings, 0, sizeof rings);
    profiles_data prof;
    memset(&prof, 0, sizeof prof);
    grains_histogram n6r_hist, spin_hist;
    memset(&n6r_hist, 0, sizeof n6r_hist);
    memset(&spin_hist, 0, sizeof spin_hist);
    int have_n6r = 0, have_spin = 0;
    cluster_input clusters;
    memset(&clusters, 0, sizeof clusters);
    collision_tables collision;
    memset(&collision, 0, sizeof collision);
    speed_table speed;
    memset(&speed, 0, sizeof speed);
    cJSON *root = cJSON_CreateObject();
    cJSON *missing = cJSON_CreateArray();

    /* Read everything first so that bad input leaves nothing behind. A read that fails
     * for want of memory (ulimit -v) is not damage: errno ENOMEM, from the failed
     * allocation, tells it apart at out: below (exit 1, said so). */
    errno = 0;
    int r = read_optional_histogram(file, GRAINS_DF_VELOCITY_HISTOGRAM, &whole.hist);
    if (r < 0) {
        snprintf(err, errlen, "%s: velocity/histogram is unreadable", path);
        goto out;
    }
    whole.present = (r == 0);
    if (!whole.present) cJSON_AddItemToArray(missing, cJSON_CreateString(GRAINS_DF_VELOCITY_HISTOGRAM));
    /* the statistical inefficiency of the run's samples, on every velocity histogram
     * (absent before it existed: 1) */
    if (whole.present && read_inefficiency(file, GRAINS_DF_VELOCITY_HISTOGRAM, &whole.inefficiency, path, err, errlen) != 0)
        goto out;
    r = read_optional_histogram(file, GRAINS_DF_VELOCITY_SCALED, &scaled.hist);
    if (r < 0) {
        snprintf(err, errlen, "%s: %s is unreadable", path, GRAINS_DF_VELOCITY_SCALED);
        goto out;
    }
    scaled.present = (r == 0);
    if (scaled.present && read_inefficiency(file, GRAINS_DF_VELOCITY_SCALED, &scaled.inefficiency, path, err, errlen) != 0)
        goto out;
    {
        /* how far the temperature moved in the measurement: the energy's time series */
        double *energy = NULL;
        size_t ne = 0;
        if (read_optional_doubles(file, GRAINS_DF_TIMESERIES_ENERGY, &energy, &ne) < 0) {
            snprintf(err, errlen, "%s: %s is unreadable", path, GRAINS_DF_TIMESERIES_ENERGY);
            goto out;
        }
        /* the mean of its first tenth against that of its last (the larger over the
         * smaller): a drift, not the fluctuations of a steady state (whose extremes
         * differ by tens of percent at N = 350) */
        size_t m = ne / 10;
        if (m >= 2) {
            double first = 0.0, last = 0.0;
            for (size_t k = 0; k < m; ++k) {
                first += energy[k];
                last += energy[ne - m + k];
            }
            if (first > 0.0 && last > 0.0) energy_ratio = fmax(first / last, last / first);
        }
        free(energy);
    }
    for (int i = 0; i < GRAINS_RINGS; ++i) {
        char ring_path[64];
        snprintf(ring_path, sizeof ring_path, GRAINS_DF_VELOCITY_RING_FMT, i);
        r = read_optional_histogram(file, ring_path, &rings[i].hist);
        if (r < 0) {
            snprintf(err, errlen, "%s: %s is unreadable", path, ring_path);
            goto out;
        }
        rings[i].present = (r == 0);
        if (!rings[i].present) cJSON_AddItemToArray(missing, cJSON_CreateString(ring_path));
        if (rings[i].present && read_inefficiency(file, ring_path, &rings[i].inefficiency, path, err, errlen) != 0)
            goto out;
    }
    /* a mixture's species (one species: absent, and not missing) */
    for (int k = 0; k < 2; ++k)
        for (int q = 0; q < 2; ++q) {
            char sp_path[64];
            snprintf(sp_path, sizeof sp_path, q ? GRAINS_DF_SPECIES_SCALED_FMT : GRAINS_DF_SPECIES_HISTOGRAM_FMT, k + 1);
            r = read_optional_histogram(file, sp_path, &species[k][q].hist);
            if (r < 0) {
                snprintf(err, errlen, "%s: %s is unreadable", path, sp_path);
                goto out;
            }
            species[k][q].present = (r == 0);
            if (species[k][q].present && read_inefficiency(file, sp_path, &species[k][q].inefficiency, path, err, errlen) != 0)
                goto out;
        }
    r = read_optional_doubles(file, GRAINS_DF_PROFILES_R_EDGES, &prof.r_edges, &prof.nedges);
    if (r == 0) {
        if (read_optional_doubles(file, GRAINS_DF_PROFILES_DENSITY, &prof.density, &prof.ndensity) < 0 ||
            read_optional_doubles(file, GRAINS_DF_PROFILES_V2, &prof.v2, &prof.nv2) < 0 ||
            read_optional_doubles(file, GRAINS_DF_PROFILES_OBSERVATIONS, &prof.observations, &prof.nobservations) < 0) {
            snprintf(err, errlen, "%s: profiles are unreadable", path);
            goto out;
        }
        prof.present = prof.nedges >= 2;
        /* density, v2 (and observations, when there) per annulus: one fewer than the edges */
        int sizes_ok = !prof.present || (prof.ndensity == prof.nedges - 1 && prof.nv2 == prof.nedges - 1 &&
                                         (prof.nobservations == 0 || prof.nobservations == prof.nedges - 1));
        for (size_t k = 0; sizes_ok && k < prof.nedges; ++k)
            if (!isfinite(prof.r_edges[k]) || (k > 0 && !(prof.r_edges[k] > prof.r_edges[k - 1]))) sizes_ok = 0;
        if (!sizes_ok) {
            snprintf(err, errlen, "%s: profiles are damaged (sizes or edges that do not fit together)", path);
            goto out;
        }
    } else if (r < 0) {
        snprintf(err, errlen, "%s: profiles/r_edges is unreadable", path);
        goto out;
    }
    if (!prof.present) cJSON_AddItemToArray(missing, cJSON_CreateString(GRAINS_DF_PROFILES));
    r = read_optional_histogram(file, GRAINS_DF_NEIGHBOURS_N6R, &n6r_hist);
    if (r < 0) {
        snprintf(err, errlen, "%s: neighbours/n6r is unreadable", path);
        goto out;
    }
    have_n6r = (r == 0);
    if (!have_n6r) cJSON_AddItemToArray(missing, cJSON_CreateString(GRAINS_DF_NEIGHBOURS_N6R));
    r = read_optional_histogram(file, GRAINS_DF_ROTATION_SCALED, &spin_hist); /* rough disks only */
    if (r < 0) {
        snprintf(err, errlen, "%s: %s is unreadable", path, GRAINS_DF_ROTATION_SCALED);
        goto out;
    }
    have_spin = (r == 0);
    r = read_optional_histogram(file, GRAINS_DF_LARGEST_CLUSTER, &clusters.hist);
    if (r < 0) {
        snprintf(err, errlen, "%s: neighbours/largest_cluster is unreadable", path);
        goto out;
    }
    if (r == 0 && declared_number(file, path, GRAINS_DF_LARGEST_CLUSTER, GRAINS_DF_ATTR_LINK_RADII, 1,
                                  &clusters.link_radii, err, errlen) != 0)
        goto out;
    clusters.have_hist = (r == 0);
    if (!clusters.have_hist) {
        cJSON_AddItemToArray(missing, cJSON_CreateString(GRAINS_DF_LARGEST_CLUSTER));
        if (read_optional_doubles(file, GRAINS_DF_SNAPSHOTS_STATE, &clusters.frames, &clusters.nframes_values) < 0) {
            snprintf(err, errlen, "%s: snapshots/state is unreadable", path);
            goto out;
        }
    }
    if (collision_tables_read(file, path, &collision, err, errlen) != 0) goto out;
    if (speed_table_read(file, path, &speed, err, errlen) != 0) goto out;
    if (!whole.present && !prof.present && !have_n6r) {
        int any_ring = 0;
        for (int i = 0; i < GRAINS_RINGS; ++i) any_ring |= rings[i].present;
        if (!any_ring) {
            snprintf(err, errlen, "%s holds none of the datasets grains analyze reads", path);
            goto out;
        }
    }

    cJSON_AddStringToObject(root, "command", "analyze");
    cJSON_AddStringToObject(root, "grains_version", grains_version());
    cJSON_AddStringToObject(root, "git_revision", grains_git_revision());
    cJSON_AddNumberToObject(root, "analysis_version", GRAINS_ANALYSIS_VERSION);
    cJSON *source = cJSON_AddObjectToObject(root, "source");
    cJSON_AddStringToObject(source, "file", "data.h5");
    H5Aiterate2(file, H5_INDEX_NAME, H5_ITER_INC, NULL, add_root_attribute, source);
    H5Fclose(file);
    file = -1;
    if (check_declarations(source, &whole, path, err, errlen) != 0) goto out;

    cJSON *opts = cJSON_AddObjectToObject(root, "options");
    add_number(opts, "fit_min", o.fit_min);
    add_number(opts, "fit_max", o.fit_max); /* null: no upper limit */
    cJSON_AddNumberToObject(opts, "min_count", (double)o.min_count);
    cJSON_AddNumberToObject(opts, "cluster_threshold", o.cluster_threshold);
    cJSON_AddNumberToObject(opts, "p_threshold", o.p_threshold);
    cJSON_AddNumberToObject(opts, "min_difference_sigma", GRAINS_REGIME_MIN_SIGMA);
    cJSON_AddNumberToObject(opts, "peak_fraction", GRAINS_PEAK_FRACTION);
    cJSON_AddNumberToObject(opts, "fit_range_shift", GRAINS_FIT_RANGE_SHIFT);
    grains_local_exponent_options leo = grains_local_exponent_defaults();
    cJSON_AddNumberToObject(opts, "local_max_rel_err", leo.max_rel_err);
    cJSON_AddNumberToObject(opts, "local_target_alpha_err", leo.target_alpha_err);
    cJSON_AddNumberToObject(opts, "local_max_half_window", leo.max_half_window);
    char tables[256];
    grains_analyze_tables_format(o.skip_tables, tables, sizeof tables);
    cJSON_AddStringToObject(opts, "tables", tables);
    cJSON_AddItemToObject(root, "missing", missing);
    missing = NULL;
    cJSON *files = cJSON_CreateArray();

    status = 1; /* from here on a failure is a failure to write */
    /* analysis.json, written last, marks the analysis complete: an older one must not
     * stand beside tables of this analysis if it fails midway */
    char old_json[4200];
    snprintf(old_json, sizeof old_json, "%s/analysis.json", dir);
    unlink(old_json);
    /* temporaries of an earlier writer killed before its rename (grains/safe_file.h) */
    grains_safe_remove_stale(dir, NULL);
    if (whole.present) {
        analyse_velocity(&whole, &o);
        if (whole.usable) {
            velocity_json(root, &whole);
            if (write_velocity_tables(&whole, dir, "", o.skip_tables, files, err, errlen) != 0) goto write_failed;
        } else {
            cJSON_AddStringToObject(root, "verdict", "empty velocity histogram");
        }
    }
    if (isfinite(energy_ratio)) {
        cJSON *tm = cJSON_AddObjectToObject(root, "temperature_mixing");
        cJSON_AddNumberToObject(tm, "energy_ratio", energy_ratio);
        int mixed = energy_ratio > GRAINS_ANALYZE_MIXING_RATIO;
        cJSON_AddBoolToObject(tm, "mixed", mixed);
        if (mixed)
            cJSON_AddStringToObject(tm, "warning", "the temperature changed by more than the mixing ratio in the "
                                    "measurement (a cooling gas): the velocity histogram mixes temperatures; use "
                                    "\"scaled\", the distribution of v / sqrt(T(t))");
    }
    if (scaled.present) {
        analyse_velocity(&scaled, &o);
        if (scaled.usable) {
            cJSON *so = cJSON_AddObjectToObject(root, "scaled");
            velocity_json(so, &scaled);
            unsigned skip = o.skip_tables & GRAINS_ANALYZE_TABLE_SCALED ? GRAINS_ANALYZE_TABLES_ALL : o.skip_tables;
            if (write_velocity_tables(&scaled, dir, GRAINS_TABLE_SCALED_PREFIX, skip, files, err, errlen) != 0)
                goto write_failed;
        }
    }
    cJSON *ring_array = cJSON_AddArrayToObject(root, "rings");
    for (int i = 0; i < GRAINS_RINGS; ++i) {
        if (!rings[i].present) continue;
        cJSON *ro = cJSON_CreateObject();
        cJSON_AddItemToArray(ring_array, ro);
        cJSON_AddNumberToObject(ro, "ring", i);
        cJSON_AddNumberToObject(ro, "r_lo", 0.2 * i);
        cJSON_AddNumberToObject(ro, "r_hi", 0.2 * (i + 1));
        analyse_velocity(&rings[i], &o);
        if (!rings[i].usable) {
            cJSON_AddNumberToObject(ro, "n_values", (double)rings[i].hist.n);
            cJSON_AddStringToObject(ro, "verdict", "empty");
            continue;
        }
        velocity_json(ro, &rings[i]);
        char prefix[32];
        snprintf(prefix, sizeof prefix, GRAINS_TABLE_RING_PREFIX, i);
        if (write_velocity_tables(&rings[i], dir, prefix, o.skip_tables, files, err, errlen) != 0) goto write_failed;
    }
    if (species[0][0].present || species[1][0].present) {
        /* a mixture: each species' distribution and fits, raw and scaled by its own <v_x^2> */
        cJSON *sa = cJSON_AddArrayToObject(root, "species");
        for (int k = 0; k < 2; ++k) {
            if (!species[k][0].present) continue;
            cJSON *so = cJSON_CreateObject();
            cJSON_AddItemToArray(sa, so);
            cJSON_AddNumberToObject(so, "species", k + 1);
            for (int q = 0; q < 2; ++q) {
                velocity_analysis *va = &species[k][q];
                if (!va->present) continue;
                cJSON *vo = q ? cJSON_AddObjectToObject(so, "scaled") : so;
                analyse_velocity(va, &o);
                if (!va->usable) {
                    cJSON_AddNumberToObject(vo, "n_values", (double)va->hist.n);
                    cJSON_AddStringToObject(vo, "verdict", "empty");
                    continue;
                }
                velocity_json(vo, va);
                char prefix[32];
                snprintf(prefix, sizeof prefix, q ? GRAINS_TABLE_SPECIES_SCALED_PREFIX : GRAINS_TABLE_SPECIES_PREFIX, k + 1);
                if (write_velocity_tables(va, dir, prefix, o.skip_tables, files, err, errlen) != 0) goto write_failed;
            }
        }
    }
    if (prof.present) {
        cJSON *po = cJSON_AddObjectToObject(root, "profiles");
        cJSON_AddNumberToObject(po, "nbins", (double)(prof.nedges - 1));
        ring_density_variation(&prof, source, ring_array, root);
        if (o.skip_tables & GRAINS_ANALYZE_TABLE_PROFILES) drop_table(dir, GRAINS_TABLE_PROFILES);
        else if (write_profiles_table(&prof, dir, files, err, errlen) != 0) goto write_failed;
    }
    grains_n6r_stats s;
    memset(&s, 0, sizeof s);
    if (have_n6r) {
        cJSON *no = cJSON_AddObjectToObject(root, "n6r");
        if (grains_n6r_stats_from_histogram(&n6r_hist, o.cluster_threshold, &s) == 0) {
            cJSON_AddNumberToObject(no, "samples", (double)s.n);
            add_number(no, "mean", s.mean);
            add_number(no, "mean_err", s.mean_err);
            add_number(no, "variance", s.variance);
            add_number(no, "skewness", s.skewness);
            add_number(no, "excess_kurtosis", s.excess_kurtosis);
            add_number(no, "dispersion_index", s.dispersion_index);
            add_number(no, "bimodality_coefficient", s.bimodality_coefficient);
            cJSON_AddNumberToObject(no, "bimodality_uniform", GRAINS_BIMODALITY_UNIFORM);
            add_number(no, "cluster_threshold", s.cluster_threshold);
            add_number(no, "cluster_fraction", s.cluster_fraction);
            cJSON_AddBoolToObject(no, "bimodal", s.bimodal);
            cJSON_AddStringToObject(no, "verdict", s.bimodal ? "cluster" : "uniform gas");
        } else {
            cJSON_AddStringToObject(no, "verdict", "too few samples");
        }
        if (o.skip_tables & GRAINS_ANALYZE_TABLE_N6R) drop_table(dir, GRAINS_TABLE_N6R);
        else if (write_n6r_table(&n6r_hist, dir, files, err, errlen) != 0) goto write_failed;
    }
    if (have_n6r || clusters.have_hist || clusters.frames) cluster_json(root, &clusters, &prof, &s, source, o.cluster_threshold);
    if (collision_tables_write(&collision, dir, o.skip_tables, files, err, errlen) != 0) goto write_failed;
    if (speed_table_write(&speed, dir, root, files, err, errlen) != 0) goto write_failed;
    if (have_spin && write_rotation(&spin_hist, root, dir, files, err, errlen) != 0) goto write_failed;
    cJSON_AddItemToObject(root, "files", files);
    files = NULL;
    if (write_json(root, dir, err, errlen) != 0) goto write_failed;
    status = 0;
    if (summary) {
        fill_summary(summary, &whole, root);
        summary->energy_ratio = energy_ratio;
    }
    goto out;

write_failed:
    {
        /* remove the tables this analysis wrote: no half set of results */
        const cJSON *written = files ? files : cJSON_GetObjectItemCaseSensitive(root, "files"), *name;
        cJSON_ArrayForEach(name, written) {
            char table_path[4200];
            snprintf(table_path, sizeof table_path, "%s/%s", dir, name->valuestring);
            unlink(table_path);
        }
    }
    cJSON_Delete(files);
out:
    if (status == 2 && errno == ENOMEM) {
        char shown[256];
        snprintf(err, errlen, "cannot read '%s': out of memory", grains_path_shown(path, shown, sizeof shown));
        status = 1;
    }
    if (file >= 0) H5Fclose(file);
    grains_rundir_unlock(&lock);
    cJSON_Delete(missing);
    cJSON_Delete(root);
    free_velocity(&whole);
    free_velocity(&scaled);
    for (int i = 0; i < GRAINS_RINGS; ++i) free_velocity(&rings[i]);
    for (int k = 0; k < 2; ++k)
        for (int q = 0; q < 2; ++q) free_velocity(&species[k][q]);
    free(prof.r_edges);
    free(prof.density);
    free(prof.v2);
    free(prof.observations);
    grains_histogram_free(&n6r_hist);
    grains_histogram_free(&spin_hist);
    grains_histogram_free(&clusters.hist);
    free(clusters.frames);
    collision_tables_free(&collision);
    grains_histogram_free(&speed.hist);
    return status;
}

/* ==== collision statistics: free-flight times and energy lost per collision ==========
 * From free_flight/histogram and collision_loss/histogram (the observers of those names,
 * src/observers/); runs from before them and the model have neither: no table. Tables
 * free_flight.tsv and collision_loss.tsv (docs/analysis.md): per bin its range, count and
 * the probability density count / (all values x bin width), with its Poisson error. */

static int collision_tables_read(hid_t file, const char *path, collision_tables *t, char *err, size_t errlen)
{
    int r = read_optional_histogram(file, GRAINS_DF_FREE_FLIGHT_HISTOGRAM, &t->free_flight);
    if (r < 0) {
        snprintf(err, errlen, "%s: %s is unreadable", path, GRAINS_DF_FREE_FLIGHT_HISTOGRAM);
        return -1;
    }
    if (r == 0) {
        const char *h = GRAINS_DF_FREE_FLIGHT_HISTOGRAM;
        if (declared_number(file, path, h, GRAINS_DF_ATTR_MEAN_FREE_TIME_SCALE, 1, &t->time_scale, err, errlen) ||
            declared_number(file, path, h, GRAINS_DF_ATTR_DISK_COLLISIONS, 0, &t->disk_collisions, err, errlen) ||
            declared_number(file, path, h, GRAINS_DF_ATTR_DISKS, 0, &t->disks, err, errlen) ||
            declared_number(file, path, h, GRAINS_DF_ATTR_DURATION, 0, &t->duration, err, errlen))
            return -1;
    }
    t->have_free_flight = r == 0;
    r = read_optional_histogram(file, GRAINS_DF_COLLISION_LOSS_HISTOGRAM, &t->loss);
    if (r < 0) {
        snprintf(err, errlen, "%s: %s is unreadable", path, GRAINS_DF_COLLISION_LOSS_HISTOGRAM);
        return -1;
    }
    if (r == 0 && declared_number(file, path, GRAINS_DF_COLLISION_LOSS_HISTOGRAM, GRAINS_DF_ATTR_ENERGY_SCALE, 0,
                                  &t->energy_scale, err, errlen))
        return -1;
    t->have_loss = r == 0;
    return 0;
}

/* count, density and its error per bin; every bin, also the empty ones */
static void write_density_rows(FILE *f, const grains_histogram *h)
{
    double w = grains_histogram_bin_width(h), all = h->n ? (double)h->n : 1.0;
    for (int64_t k = 0; k < h->nbins; ++k) {
        double lo = h->lo + (double)k * w, c = (double)h->counts[k];
        grains_row row;
        grains_row_start(&row);
        grains_row_g(&row, lo, 10);
        grains_row_g(&row, lo + w, 10);
        grains_row_g(&row, lo + 0.5 * w, 10);
        grains_row_u64(&row, (unsigned long long)h->counts[k]);
        grains_row_g(&row, c / (all * w), 10);
        grains_row_g(&row, sqrt(c) / (all * w), 6);
        grains_row_write(&row, f);
    }
}

static int collision_tables_write(const collision_tables *t, const char *dir, unsigned skip, cJSON *files,
                                  char *err, size_t errlen)
{
    char header[1024];
    if (t->have_free_flight && (skip & GRAINS_ANALYZE_TABLE_FREE_FLIGHT)) drop_table(dir, GRAINS_TABLE_FREE_FLIGHT);
    else if (t->have_free_flight) {
        const grains_histogram *h = &t->free_flight;
        /* per-disk collision frequency omega = disk_collisions / (disks x duration) */
        double omega = t->disks > 0 && t->duration > 0 ? t->disk_collisions / (t->disks * t->duration) : NAN;
        snprintf(header, sizeof header,
                 "# time between successive collisions of a disk: %llu intervals, mean %.10g, 1/omega %.10g "
                 "(omega = %.10g collisions per disk per time), %llu beyond the last bin; time scale %.10g "
                 "(Enskog mean free time at the start)\n" GRAINS_TABLE_FREE_FLIGHT_COLUMNS,
                 (unsigned long long)h->n, grains_histogram_mean(h), 1.0 / omega, omega,
                 (unsigned long long)h->overflow, t->time_scale);
        table tb;
        FILE *f = table_open(&tb, dir, GRAINS_TABLE_FREE_FLIGHT, header);
        if (f) write_density_rows(f, h);
        if (table_close(&tb, files, err, errlen) != 0) return -1;
    }
    if (t->have_loss && (skip & GRAINS_ANALYZE_TABLE_COLLISION_LOSS)) drop_table(dir, GRAINS_TABLE_COLLISION_LOSS);
    else if (t->have_loss) {
        const grains_histogram *h = &t->loss;
        snprintf(header, sizeof header,
                 "# kinetic energy lost per collision: %llu collisions, mean %.10g, total %.10g, %llu beyond the "
                 "last bin; energy scale %.10g ((1 - eta^2) T at the start)\n" GRAINS_TABLE_COLLISION_LOSS_COLUMNS,
                 (unsigned long long)h->n, grains_histogram_mean(h), h->sum1, (unsigned long long)h->overflow,
                 t->energy_scale);
        table tb;
        FILE *f = table_open(&tb, dir, GRAINS_TABLE_COLLISION_LOSS, header);
        if (f) write_density_rows(f, h);
        if (table_close(&tb, files, err, errlen) != 0) return -1;
    }
    return 0;
}

static void collision_tables_free(collision_tables *t)
{
    grains_histogram_free(&t->free_flight);
    grains_histogram_free(&t->loss);
}
/* ==== end of collision statistics ==================================================== */

/* ==== the speed distribution ========================================================= */

static int speed_table_read(hid_t file, const char *path, speed_table *t, char *err, size_t errlen)
{
    int r = read_optional_histogram(file, GRAINS_DF_VELOCITY_SPEED, &t->hist);
    if (r == 0 && read_inefficiency(file, GRAINS_DF_VELOCITY_SPEED, &t->inefficiency, path, err, errlen) != 0) return -1;
    if (r == 0 && grains_h5_get_attr_double(file, ".", "n", &t->disks) != 0) r = -1;
    if (r < 0) {
        snprintf(err, errlen, "%s: %s is unreadable", path, GRAINS_DF_VELOCITY_SPEED);
        return -1;
    }
    t->present = r == 0 && t->hist.n > 0;
    return 0;
}

/* a2 = <c^4>/2 - 1 of the values entered (their exact moments, not the bins), with the
 * factor (N + 1) / N of a sample normalised by its own temperature (velocity.c) */
static int speed_table_write(const speed_table *t, const char *dir, cJSON *root, cJSON *files, char *err,
                             size_t errlen)
{
    if (!t->present) return 0;
    const grains_histogram *h = &t->hist;
    double all = (double)h->n, w = grains_histogram_bin_width(h), N = t->disks;
    double a2 = (N > 0 ? (N + 1.0) / N : 1.0) * (h->sum4 / all) / 2.0 - 1.0;
    double g = isfinite(t->inefficiency) && t->inefficiency > 1.0 ? t->inefficiency : 1.0;
    cJSON *so = cJSON_AddObjectToObject(root, "speed");
    add_number(so, "a2", a2);
    cJSON_AddNumberToObject(so, "values", all);
    cJSON_AddNumberToObject(so, "beyond", (double)h->overflow);
    char header[1024];
    snprintf(header, sizeof header,
             "# scaled speed c = |v| / sqrt(2 T(t)): %llu values, %llu beyond the last bin; a2 = %.6g (Sonine "
             "column); errors times sqrt(statistical inefficiency %.6g)\n" GRAINS_TABLE_SPEED_COLUMNS,
             (unsigned long long)h->n, (unsigned long long)h->overflow, a2, g);
    table tb;
    FILE *f = table_open(&tb, dir, GRAINS_TABLE_SPEED, header);
    if (f)
        for (int64_t k = 0; k < h->nbins; ++k) {
            double lo = h->lo + (double)k * w, c = lo + 0.5 * w, n = (double)h->counts[k], x = c * c;
            double maxwell = 2.0 * c * exp(-x);
            grains_row row;
            grains_row_start(&row);
            grains_row_g(&row, lo, 10);
            grains_row_g(&row, lo + w, 10);
            grains_row_g(&row, c, 10);
            grains_row_u64(&row, (unsigned long long)h->counts[k]);
            grains_row_g(&row, n / (all * w), 10);
            grains_row_g(&row, sqrt(n * g) / (all * w), 6);
            grains_row_g(&row, maxwell, 10);
            grains_row_g(&row, maxwell * (1.0 + a2 * (0.5 * x * x - 2.0 * x + 1.0)), 10);
            grains_row_write(&row, f);
        }
    return table_close(&tb, files, err, errlen);
}
