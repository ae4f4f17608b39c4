/* A figure's curve over the independent replicas of its point: each replica's analysis
 * table (pdf.tsv, transform_folded.tsv, fit.tsv, n6r.tsv, profiles.tsv) is read as a
 * series (x, y, count), the series are brought onto one grid (the first replica's x)
 * and the curve is their mean with the standard error over replicas, s/sqrt(n) (s the
 * sample standard deviation, divisor n - 1). The replicas are independent runs (own
 * seeds), so this error counts every correlation inside a run, unlike a bin's Poisson
 * error. The report's numbers are replica means of the same tables' fits, so the
 * plotted curve and the quoted value come from the same replicas. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "grains/analysis.h"
#include "grains/datafile.h"
#include "grains/histogram.h"
#include "reproduce_internal.h"

void rp_series_free(rp_series *s)
{
    free(s->x);
    free(s->y);
    free(s->count);
    memset(s, 0, sizeof *s);
}

void rp_mean_series_free(rp_mean_series *m)
{
    free(m->x);
    free(m->y);
    free(m->sem);
    free(m->sd);
    free(m->count);
    memset(m, 0, sizeof *m);
}

static int grow(rp_series *s, size_t *cap)
{
    size_t want = *cap ? 2 * *cap : 256;
    double *x = realloc(s->x, want * sizeof *x);
    if (x) s->x = x;
    double *y = realloc(s->y, want * sizeof *y);
    if (y) s->y = y;
    double *c = realloc(s->count, want * sizeof *c);
    if (c) s->count = c;
    if (!x || !y || !c) return -1;
    *cap = want;
    return 0;
}

int rp_read_series(const char *path, int xcol, int ycol, int countcol, rp_series *s)
{
    memset(s, 0, sizeof *s);
    FILE *in = fopen(path, "r");
    if (!in) return -1;
    char line[4096];
    size_t cap = 0;
    int rc = 0;
    while (fgets(line, sizeof line, in)) {
        if (line[0] == '#' || line[0] == '\n') continue;
        double x = NAN, y = NAN, c = NAN;
        char *save = NULL;
        int col = 1;
        for (char *tok = strtok_r(line, "\t\n", &save); tok; tok = strtok_r(NULL, "\t\n", &save), ++col) {
            if (col == xcol) x = strtod(tok, NULL);
            if (col == ycol) y = strtod(tok, NULL);
            if (col == countcol) c = strtod(tok, NULL);
        }
        if (!isfinite(x)) continue;
        if (s->n == cap && grow(s, &cap)) { rc = -1; break; }
        s->x[s->n] = x;
        s->y[s->n] = y;
        s->count[s->n] = countcol > 0 ? c : NAN;
        s->n++;
    }
    fclose(in);
    if (rc) rp_series_free(s);
    return rc;
}

int rp_read_pdf_series(const char *run_dir, int ring, rp_series *s)
{
    memset(s, 0, sizeof *s);
    char path[RP_PATH + 64], name[64];
    snprintf(path, sizeof path, "%s/data.h5", run_dir);
    if (ring >= 0) snprintf(name, sizeof name, GRAINS_DF_VELOCITY_RING_FMT, ring);
    else snprintf(name, sizeof name, "%s", GRAINS_DF_VELOCITY_HISTOGRAM);
    grains_h5_quiet();
    if (H5Fis_hdf5(path) <= 0) return -1;
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) return -1;
    grains_histogram h;
    memset(&h, 0, sizeof h);
    grains_vdist d;
    memset(&d, 0, sizeof d);
    int rc = H5Lexists(file, name, H5P_DEFAULT) > 0 && grains_h5_read_histogram(file, name, &h) == 0 &&
                     grains_vdist_from_histogram(&h, &d) == 0
                 ? 0
                 : -1;
    H5Fclose(file);
    if (!rc) {
        s->x = malloc((d.nbins ? d.nbins : 1) * sizeof *s->x);
        s->y = malloc((d.nbins ? d.nbins : 1) * sizeof *s->y);
        s->count = malloc((d.nbins ? d.nbins : 1) * sizeof *s->count);
        if (!s->x || !s->y || !s->count) rc = -1;
        for (size_t k = 0; !rc && k < d.nbins; ++k) {
            s->x[k] = d.u[k];
            s->y[k] = d.p[k];
            s->count[k] = (double)d.count[k];
        }
        if (!rc) s->n = d.nbins;
        else rp_series_free(s);
    }
    grains_vdist_free(&d);
    grains_histogram_free(&h);
    return rc;
}

/* The smallest positive step between consecutive x of s (its bin width for a binned table). */
static double smallest_step(const rp_series *s)
{
    double step = INFINITY;
    for (size_t i = 1; i < s->n; ++i) {
        double d = s->x[i] - s->x[i - 1];
        if (d > 0 && d < step) step = d;
    }
    return step;
}

/* The value of s at x: exact (a row with this x, to 1e-9 relative) when max_gap == 0,
 * else linear between the two rows around x, if they are at most max_gap x the
 * smallest step apart (adjacent bins: no interpolation across a gap of dropped bins).
 * x of s increases. Returns 0 and *y, *c; -1 when s has no value there. */
static int value_at(const rp_series *s, double step, double max_gap, double x, double *y, double *c)
{
    if (!s->n) return -1;
    /* binary search: the last row with x_i <= x */
    size_t lo = 0, hi = s->n;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (s->x[mid] <= x) lo = mid;
        else hi = mid;
    }
    double tol = 1e-9 * fmax(fabs(x), 1.0);
    if (max_gap == 0) {
        for (size_t i = lo; i < s->n && i <= lo + 1; ++i)
            if (fabs(s->x[i] - x) <= tol) {
                *y = s->y[i];
                *c = s->count[i];
                return isfinite(*y) ? 0 : -1;
            }
        return -1;
    }
    if (fabs(s->x[lo] - x) <= tol) {
        *y = s->y[lo];
        *c = s->count[lo];
        return isfinite(*y) ? 0 : -1;
    }
    if (lo + 1 >= s->n || x < s->x[lo]) return -1; /* outside this replica's range */
    double x0 = s->x[lo], x1 = s->x[lo + 1];
    if (!(x1 - x0 <= max_gap * step)) return -1;
    double t = (x - x0) / (x1 - x0);
    *y = (1 - t) * s->y[lo] + t * s->y[lo + 1];
    *c = (1 - t) * s->count[lo] + t * s->count[lo + 1];
    return isfinite(*y) ? 0 : -1;
}

int rp_mean_over_replicas(const rp_series *reps, int nrep, double max_gap, rp_mean_series *m)
{
    memset(m, 0, sizeof *m);
    m->replicas = nrep;
    if (nrep < 1 || nrep > RP_MAX_GROUP_RUNS) return -1;
    const rp_series *grid = &reps[0];
    size_t cap = grid->n ? grid->n : 1;
    m->x = malloc(cap * sizeof *m->x);
    m->y = malloc(cap * sizeof *m->y);
    m->sem = malloc(cap * sizeof *m->sem);
    m->sd = malloc(cap * sizeof *m->sd);
    m->count = malloc(cap * sizeof *m->count);
    if (!m->x || !m->y || !m->sem || !m->sd || !m->count) {
        rp_mean_series_free(m);
        return -1;
    }
    double steps[RP_MAX_GROUP_RUNS];
    for (int r = 0; r < nrep; ++r) steps[r] = smallest_step(&reps[r]);
    for (size_t j = 0; j < grid->n; ++j) {
        double x = grid->x[j], v[RP_MAX_GROUP_RUNS], csum = 0;
        int ok = 1;
        /* every replica must give a value here: a mean over the replicas that happen to
         * have a bin (the tail's fluctuations up) would be biased */
        for (int r = 0; r < nrep && ok; ++r) {
            double c;
            ok = value_at(&reps[r], steps[r], max_gap, x, &v[r], &c) == 0;
            csum += c;
        }
        if (!ok) continue;
        rp_stat st = rp_stat_of(v, nrep);
        m->x[m->n] = x;
        m->y[m->n] = st.mean;
        m->sd[m->n] = nrep > 1 ? st.sd : NAN;
        m->sem[m->n] = nrep > 1 ? st.sem : NAN;
        m->count[m->n] = csum;
        m->n++;
    }
    return 0;
}
