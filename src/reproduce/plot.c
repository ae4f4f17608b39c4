/* Figures: the tables of the runs (written by `grains analyze`) are copied into
 * DIR/figures/<name>/data/, a gnuplot script is written next to them
 * (<name>.gp sets the terminals and loads <name>_plot.gp, the plot itself), and
 * gnuplot makes <name>.png and <name>.pdf. A user restyles by editing the scripts. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "grains/movie.h"
#include "grains/observers.h"
#include "grains/render.h"
#include "grains/safe_file.h"
#include "grains/tables.h"
#include "reproduce_internal.h"

static const int point_types[] = {6, 4, 12, 8, 10, 14, 2, 1, 3};

/* The colours of curves 1, 2, ...: Okabe and Ito's colour-blind-safe set without its
 * yellow (which vanishes on white), ordered so that neighbours differ in lightness too;
 * in grey the curves also differ by dash type (lines) and point type (points). */
static const char palette[] =
    "set linetype 1 lc rgb '#0072b2'\nset linetype 2 lc rgb '#d55e00'\nset linetype 3 lc rgb '#009e73'\n"
    "set linetype 4 lc rgb '#000000'\nset linetype 5 lc rgb '#cc79a7'\nset linetype 6 lc rgb '#56b4e9'\n"
    "set linetype 7 lc rgb '#e69f00'\nset linetype 8 lc rgb '#666666'\nset linetype cycle 8\n";
#define NPOINT_TYPES ((int)(sizeof point_types / sizeof point_types[0]))

static const char *symbol_of(const char *name)
{
    if (!strcmp(name, "eta")) return "η";
    if (!strcmp(name, "phi")) return "φ";
    if (!strcmp(name, "n")) return "N";
    if (!strcmp(name, "dt")) return "Δt";
    return name;
}

/* The value of a label token for run r, into buf: the run's own assignment
 * (verbatim, as the spec wrote it); else the resolved parameter in its
 * summary.json (the model's q when the spec gives H and C); else a number at
 * the top of summary.json (what the run measured: a simulation's q). A model
 * run's "drive" is the model itself. NULL when none has it. */
static const char *label_value(const rp_run *r, const char *token, char *buf, size_t len)
{
    const char *v = rp_param_get(r->params, r->nparams, token);
    if (v) return v;
    if (!strcmp(token, "drive") && !strcmp(r->command, "model")) return "model";
    const cJSON *node = r->summary ? cJSON_GetObjectItemCaseSensitive(
                                         cJSON_GetObjectItemCaseSensitive(r->summary, "parameters"), token)
                                   : NULL;
    if (!node && r->summary) node = cJSON_GetObjectItemCaseSensitive(r->summary, token);
    if (cJSON_IsString(node)) return node->valuestring;
    if (cJSON_IsNumber(node) && isfinite(node->valuedouble)) {
        snprintf(buf, len, "%.3g", node->valuedouble);
        return buf;
    }
    return NULL;
}

/* "η = 0.8, φ = 0.02" from the run's parameters named in label */
static void curve_label(const rp_run *r, const char *label, const char *group, char *out, size_t len)
{
    out[0] = '\0';
    size_t used = 0;
    char names[64];
    snprintf(names, sizeof names, "%s", label[0] ? label : "");
    for (char *save = NULL, *tok = strtok_r(names, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char buf[64];
        const char *v = !strcmp(tok, "group") ? group : label_value(r, tok, buf, sizeof buf);
        if (!v) v = "?";
        if (!strcmp(tok, "drive") || !strcmp(tok, "group"))
            used += (size_t)snprintf(out + used, used < len ? len - used : 0, "%s%s", used ? ", " : "", v);
        else
            used += (size_t)snprintf(out + used, used < len ? len - used : 0, "%s%s = %s", used ? ", " : "",
                                     symbol_of(tok), v);
    }
    if (!out[0]) snprintf(out, len, "%s", group);
}

static void add_problem(rp_figure *fig, const char *fmt, const char *what)
{
    size_t used = strlen(fig->problem);
    if (used + 2 < sizeof fig->problem)
        snprintf(fig->problem + used, sizeof fig->problem - used, fmt, what);
}

typedef struct plot_list {
    char text[32768];
    size_t used;
    int curves;
} plot_list;

static void plot_add(plot_list *pl, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void plot_add(plot_list *pl, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (pl->used < sizeof pl->text) {
        int n = vsnprintf(pl->text + pl->used, sizeof pl->text - pl->used, fmt, ap);
        if (n > 0) pl->used += (size_t)n;
    }
    va_end(ap);
}


/* What a panel kind reads from each replica's analysis table, and how. */
typedef struct curve_source {
    const char *table;              /* analysis table (ring<k>_ prefixed for a ring) */
    int xcol, ycol, countcol;       /* columns of that table (grains/tables.h) */
    double max_gap;                 /* rp_mean_over_replicas: 0 same bins, else interpolate in u */
    double min_count_each;          /* a replica's rows below this count give no value */
    double min_count_mean;          /* keep a grid point when the summed count is >= this x replicas */
    int log_x;                      /* plot against ln(x) (the transform), x kept as column 7 */
    const char *xname, *yname;      /* column names of the figure table */
    const char *ydesc;              /* what y is, for the table's first line */
} curve_source;

static curve_source source_of(const char *kind)
{
    curve_source s = {0};
    if (!strcmp(kind, "pdf")) /* every bin, zeros included (an unbiased mean); the floor of single counts cut after;
                               * read from data.h5 (rp_read_pdf_series), the columns those of pdf.tsv */
        s = (curve_source){GRAINS_TABLE_PDF, GRAINS_PDF_COL_U, GRAINS_PDF_COL_P, GRAINS_PDF_COL_COUNT, 1.5, 0, 3, 0,
                           "u=v_x/sigma_x", "P", "P(v_x/sigma_x), maximum 1"};
    else if (!strcmp(kind, "transform")) /* usable bins only: a grid point needs every replica's */
        s = (curve_source){GRAINS_TABLE_TRANSFORM_FOLDED, GRAINS_TRANSFORM_COL_U, GRAINS_TRANSFORM_COL_Y,
                           GRAINS_TRANSFORM_COL_COUNT, 1.5, 0, 0, 1, "u", "y", "y = -ln(-ln P) against x = ln(u), u = v_x/sigma_x"};
    else if (!strcmp(kind, "n6r"))
        s = (curve_source){GRAINS_TABLE_N6R, GRAINS_N6R_COL_N6R, GRAINS_N6R_COL_P, GRAINS_N6R_COL_COUNT, 0, 0, 0, 0,
                           "N_6r", "P", "P(N_6r)"};
    else if (!strcmp(kind, "density")) /* annuli every replica visited */
        s = (curve_source){GRAINS_TABLE_PROFILES, GRAINS_PROFILES_COL_R_MID, GRAINS_PROFILES_COL_DENSITY,
                           GRAINS_PROFILES_COL_COUNT, 0, 1, 0, 0, "r_mid", "density", "the density of the annulus"};
    else if (!strcmp(kind, "v2"))
        s = (curve_source){GRAINS_TABLE_PROFILES, GRAINS_PROFILES_COL_R_MID, GRAINS_PROFILES_COL_V2,
                           GRAINS_PROFILES_COL_COUNT, 0, 1, 0, 0, "r_mid", "v2", "<v^2> in the annulus"};
    return s;
}

/* Drop the rows of s whose count is below k. */
static void drop_below(rp_series *s, double k)
{
    size_t m = 0;
    for (size_t i = 0; i < s->n; ++i)
        if (s->count[i] >= k) {
            s->x[m] = s->x[i];
            s->y[m] = s->y[i];
            s->count[m] = s->count[i];
            ++m;
        }
    s->n = m;
}

/* The mean over the replicas reps[0..nrep-1] (indices into ctx->runs) of one table,
 * written to data/<name> (the figure table, RP_CURVE_COL_*). Returns the rows written,
 * -1 when a replica's table is missing or the file cannot be written. */
static int mean_curve_table(const rp_context *ctx, const int *reps, int nrep, const char *table, int ring,
                            const curve_source *src, const char *what, const char *to)
{
    rp_series series[RP_MAX_GROUP_RUNS] = {{0}};
    int nread = 0, rc = -1;
    for (; nread < nrep; ++nread) {
        char from[RP_PATH + 64];
        const rp_run *r = &ctx->runs[reps[nread]];
        if (ring >= 0) snprintf(from, sizeof from, "%s/" GRAINS_TABLE_RING_PREFIX "%s", r->dir, ring, table);
        else snprintf(from, sizeof from, "%s/%s", r->dir, table);
        if (!strcmp(table, GRAINS_TABLE_PDF) && access(from, F_OK) != 0) {
            /* the distribution from data.h5, as pdf.tsv would give it: the workspace keeps
             * no pdf tables (RP_ANALYZE_SKIP_TABLES); a run analysed in full has its table */
            if (rp_read_pdf_series(r->dir, ring, &series[nread])) break;
        } else if (rp_read_series(from, src->xcol, src->ycol, src->countcol, &series[nread]))
            break;
        if (src->min_count_each > 0) drop_below(&series[nread], src->min_count_each);
    }
    rp_mean_series m = {0};
    if (nread == nrep && rp_mean_over_replicas(series, nrep, src->max_gap, &m) == 0) {
        grains_out o;
        FILE *out = rp_out_open(&o, to);
        if (out) {
            fprintf(out, "# %s; %s: the mean over %d independent replica%s of the point (own seeds); ", what,
                    src->ydesc, nrep, nrep == 1 ? "" : "s");
            if (nrep > 1)
                fprintf(out, "%s_sem is the standard error over the replicas, s/sqrt(%d) (s: their sample "
                             "standard deviation, %s_sd)\n", src->yname, nrep, src->yname);
            else
                fprintf(out, "ONE replica: %s_sem and %s_sd are nan (no error from replicas)\n", src->yname,
                        src->yname);
            fprintf(out, "# count: the replicas' counts summed (nan: the table has none); replicas (workspace ids):");
            for (int k = 0; k < nrep; ++k) fprintf(out, " %s", ctx->runs[reps[k]].hash);
            fprintf(out, "\n# %s\t%s\t%s_sem\treplicas\t%s_sd\tcount%s\n", src->log_x ? "x=ln(u)" : src->xname,
                    src->yname, src->yname, src->yname, src->log_x ? "\tu=v_x/sigma_x" : "");
            int rows = 0;
            for (size_t j = 0; j < m.n; ++j) {
                if (src->min_count_mean > 0 && !(m.count[j] >= src->min_count_mean * nrep)) continue;
                if (src->log_x && !(m.x[j] > 0)) continue;
                fprintf(out, "%.10g\t%.10g\t%.6g\t%d\t%.6g\t%.10g", src->log_x ? log(m.x[j]) : m.x[j], m.y[j], m.sem[j],
                        nrep, m.sd[j], m.count[j]);
                if (src->log_x) fprintf(out, "\t%.10g", m.x[j]);
                fputc('\n', out);
                ++rows;
            }
            rc = rp_out_close(&o) == 0 ? rows : -1;
        }
    }
    rp_mean_series_free(&m);
    for (int k = 0; k < nread; ++k) rp_series_free(&series[k]);
    return rc;
}

/* The most marks a curve of points gets in a figure: a denser table is drawn every s-th
 * row (gnuplot's `every`), the smallest s that keeps at most this many. */
#define RP_MAX_MARKS 150

/* gnuplot's style of curve `index` of the panel: error bars from the replicas when
 * there are two or more, plain points or lines for one. Earlier curves are drawn
 * first and larger (points 1.3 down to 0.6, lines 3 down to 1.5), so that a later curve
 * lying on them (a collapse) leaves them visible around its own marks. */
static void curve_style(char *out, size_t len, const char *style, int index, int nrep, int joined)
{
    double ps = fmax(0.6, 1.3 - 0.25 * index), lw = fmax(1.5, 3.0 - 0.5 * index);
    if (!strcmp(style, "lines"))
        snprintf(out, len, "using 1:2%s with %s lw %.2g dt %d lc %d%s", nrep > 1 ? ":3" : "",
                 nrep > 1 ? "yerrorlines" : "lines", lw, 1 + index % 5, 1 + index, nrep > 1 ? " ps 0" : "");
    else
        snprintf(out, len, "using 1:2%s with %s pt %d ps %.2g lc %d", nrep > 1 ? ":3" : "",
                 nrep > 1 ? (joined ? "yerrorlines" : "yerrorbars") : (joined ? "linespoints" : "points"),
                 point_types[index % NPOINT_TYPES], ps, 1 + index);
}

/* A log-y panel's range from its curves' points, not their error bars: the smallest
 * positive mean of every table plotted (gnuplot's stats), so that a bar reaching down
 * towards zero (a mean minus its error <= 0, or nearly) is clipped at the axis instead
 * of stretching it over decades. */
static void clip_log_y(plot_list *pl, const plot_list *one)
{
    plot_add(pl, "ylo_ = 1e300\n");
    for (const char *q = strstr(one->text, "'data/"); q; q = strstr(q + 1, "'data/")) {
        const char *end = strchr(q + 1, '\'');
        if (!end || end - q > 200) break;
        plot_add(pl, "stats %.*s using ($2 > 0 ? $2 : NaN) nooutput\nif (STATS_min < ylo_) ylo_ = STATS_min\n",
                 (int)(end - q + 1), q);
    }
    plot_add(pl, "if (ylo_ < 1e300) set yrange [10**floor(log10(ylo_)):*]\n");
}

/* Note on the figure how its curves use the replicas (the report's caption). */
static void note_replicas(rp_figure *fig, int nrep)
{
    if (nrep < fig->min_replicas || fig->min_replicas == 0) fig->min_replicas = nrep;
    if (nrep > fig->max_replicas) fig->max_replicas = nrep;
}

/* One curve per point (or per ring of each point) of the panel's groups: the mean over
 * the point's finished replicas with error bars ± the standard error over them; with
 * fit=one|two (transform panels) also the mean of the replicas' fitted lines (fit.tsv),
 * the fits whose exponents the report quotes as replica means. */
static void distribution_curves(rp_context *ctx, rp_figure *fig, const rp_panel *p, int panel_index,
                                const char *figdir, plot_list *pl)
{
    const curve_source src = source_of(p->kind);
    const int velocity = !strcmp(p->kind, "pdf") || !strcmp(p->kind, "transform");
    const int joined = !strcmp(p->kind, "n6r");
    const int with_fit = !strcmp(p->kind, "transform") && p->fit[0];
    int curve = 0, fit_titled = 0;
    plot_list *fits = with_fit ? calloc(1, sizeof *fits) : NULL;
    for (int k = 0; k < p->ngroups; ++k) {
        rp_group *g = rp_find_group(fig, p->groups[k]);
        int ring_lo = p->ring, ring_hi = p->ring;
        if (p->ring == -2) { ring_lo = 0; ring_hi = GRAINS_RINGS - 1; }
        int point_of[RP_MAX_GROUP_RUNS], first[RP_MAX_GROUP_RUNS];
        int npoints = rp_group_points(ctx, g->runs, g->nruns, point_of, first);
        for (int pt = 0; pt < npoints; ++pt) {
            int reps[RP_MAX_GROUP_RUNS], total = 0;
            int nrep = rp_replicas_of(ctx, g->runs, g->nruns, first[pt], reps, RP_MAX_GROUP_RUNS);
            for (int i = 0; i < g->nruns; ++i) total += point_of[i] == pt;
            /* the label from a finished replica (a model's q is read from its summary.json) */
            const rp_run *r = nrep ? &ctx->runs[reps[0]] : &ctx->runs[g->runs[first[pt]]];
            for (int ring = ring_lo; ring <= ring_hi; ++ring) {
                char label[256], name[256], to[RP_PATH + 512], style[160], what[512];
                if (p->ring == -2 || (p->ring >= 0 && !strcmp(p->label, "ring")))
                    snprintf(label, sizeof label, "%.1f < r ≤ %.1f", (double)ring / GRAINS_RINGS,
                             (double)(ring + 1) / GRAINS_RINGS);
                else
                    curve_label(r, p->label, g->name, label, sizeof label);
                if (!nrep) {
                    add_problem(fig, "missing curve (%s: every replica failed); ", label);
                    continue;
                }
                if (nrep < total) {
                    char missing[300];
                    snprintf(missing, sizeof missing, "curve %.200s: %d of %d replicas failed; ", label, total - nrep,
                             total);
                    add_problem(fig, "%s", missing);
                }
                const int tag = first[pt];
                if (ring >= 0) snprintf(name, sizeof name, "%c_%s_%d_ring%d.tsv", 'a' + panel_index, g->name, tag, ring);
                else snprintf(name, sizeof name, "%c_%s_%d.tsv", 'a' + panel_index, g->name, tag);
                snprintf(to, sizeof to, "%s/data/%s", figdir, name);
                snprintf(what, sizeof what, "%s of %s (%s), %s%s", p->kind, fig->name, g->name, label,
                         velocity && ring < 0 ? ", whole system" : "");
                /* scaled=yes: the distribution of each sample's components over its own sigma */
                const char *table = p->scaled ? GRAINS_TABLE_SCALED_PREFIX GRAINS_TABLE_TRANSFORM_FOLDED : src.table;
                int rows = mean_curve_table(ctx, reps, nrep, table, p->scaled ? -1 : velocity ? ring : -1, &src, what, to);
                if (rows <= 0) {
                    add_problem(fig, rows < 0 ? "curve %s: a replica's table is missing; " : "empty curve (%s); ", label);
                    if (rows == 0) unlink(to);
                    continue;
                }
                note_replicas(fig, nrep);
                char title[400];
                if (nrep == 1) snprintf(title, sizeof title, "%s (1 replica: no error bars)", label);
                else if (nrep < total) snprintf(title, sizeof title, "%s (%d of %d replicas)", label, nrep, total);
                else snprintf(title, sizeof title, "%s", label);
                curve_style(style, sizeof style, p->styles[k], curve, nrep, joined);
                char every[64] = "";
                if (rows > RP_MAX_MARKS && !joined && strcmp(p->styles[k], "lines")) {
                    /* every s-th row marked, each curve from its own offset: a dense curve (a bin
                     * every 0.01 sigma) is otherwise a solid band that hides the curves under
                     * it; the table keeps every row */
                    int step = (rows + RP_MAX_MARKS - 1) / RP_MAX_MARKS;
                    snprintf(every, sizeof every, "every %d::%d ", step, (curve * (step / 3 + 1)) % step);
                }
                plot_add(pl, "%s'data/%s' %s%s title \"%s\"", pl->curves ? ", \\\n     " : "plot ", name, every, style,
                         title);
                ++pl->curves;
                if (fits) {
                    /* the mean of the replicas' fitted lines over the range every fit covers */
                    curve_source fs = {GRAINS_TABLE_FIT, GRAINS_FIT_COL_U,
                                       !strcmp(p->fit, "one") ? GRAINS_FIT_COL_Y_ONE : GRAINS_FIT_COL_Y_TWO, 0,
                                       INFINITY, 0, 0, 1, "u", "y_fit",
                                       "the fitted line y = -ln(-ln P) against x = ln(u)"};
                    char fname[300], fto[RP_PATH + 600], fwhat[600];
                    snprintf(fname, sizeof fname, "%.*s_fit.tsv", (int)strlen(name) - 4, name);
                    snprintf(fto, sizeof fto, "%s/data/%s", figdir, fname);
                    snprintf(fwhat, sizeof fwhat, "%s fit to %s", !strcmp(p->fit, "one") ? "one-exponent" : "two-regime",
                             what);
                    if (mean_curve_table(ctx, reps, nrep, fs.table, ring, &fs, fwhat, fto) > 0) {
                        plot_add(fits, ", \\\n     'data/%s' using 1:2 with lines lw 1.5 dt 2 lc %d %s", fname,
                                 1 + curve, fit_titled ? "notitle" : !strcmp(p->fit, "one")
                                     ? "title \"fits (mean over replicas)\"" : "title \"two-regime fits (mean over replicas)\"");
                        fit_titled = 1;
                        fig->has_fits = 1;
                    } else {
                        unlink(fto);
                        add_problem(fig, "no fit line for %s; ", label);
                    }
                }
                ++curve;
            }
        }
    }
    if (fits) {
        if (pl->curves && fits->used) plot_add(pl, "%s", fits->text);
        free(fits);
    }
}

/* The final state of the panel's run, from its data.h5 (movie.h reads it): the table
 * data/snapshot.tsv for gnuplot, and <figure>_snapshot.png drawn by render.h (what
 * `grains movie DIR --png-only` draws), which the report shows beside the gnuplot
 * figure. Velocity lines in both: a disk at the rms speed gets 0.05 box widths (0.1 R). */
static void snapshot_panel(rp_context *ctx, rp_figure *fig, const rp_panel *p, const char *figdir, plot_list *pl)
{
    rp_group *g = rp_find_group(fig, p->groups[0]);
    if (!g->nruns || ctx->runs[g->runs[0]].state != RP_DONE) {
        add_problem(fig, "%s", "snapshot run failed; ");
        return;
    }
    rp_run *r = &ctx->runs[g->runs[0]];
    grains_snapshots snaps;
    char why[GRAINS_ERR_LEN];
    if (grains_snapshots_load(r->dir, &snaps, why, sizeof why) != 0) {
        add_problem(fig, "no snapshot (%.300s); ", why);
        return;
    }
    char to[RP_PATH + 64];
    snprintf(to, sizeof to, "%s/data/snapshot.tsv", figdir);
    grains_out o;
    FILE *out = rp_out_open(&o, to);
    if (!out) {
        grains_snapshots_free(&snaps);
        add_problem(fig, "%s", "cannot write data/snapshot.tsv; ");
        return;
    }
    double scale = grains_render_line_scale(snaps.state, snaps.frames, snaps.n, snaps.circle, snaps.size);
    grains_render_frame last = grains_snapshots_frame(&snaps, snaps.frames - 1, scale);
    fprintf(out, "# x\ty\tv_x\tv_y\tradius (final state of the run, t = %.9g, from data.h5)\n", last.time);
    for (int32_t i = 0; i < last.n; ++i)
        fprintf(out, "%.9g\t%.9g\t%.9g\t%.9g\t%.9g\n", last.x[i], last.y[i], last.vx[i], last.vy[i], snaps.radius);
    if (rp_out_close(&o) != 0) {
        grains_snapshots_free(&snaps);
        add_problem(fig, "%s", "cannot write data/snapshot.tsv; ");
        return;
    }
    char png[RP_PATH + 160];
    snprintf(png, sizeof png, "%s/%s_snapshot.png", figdir, fig->name);
    if (grains_render_png(&last, 720, 720, png, why, sizeof why) == 0)
        snprintf(fig->rendered_png, sizeof fig->rendered_png, "%s_snapshot.png", fig->name);
    else
        add_problem(fig, "%.300s; ", why);
    if (!(scale > 0.0)) scale = 1.0;
    /* the box itself with a margin of 5% (a velocity line may leave it), equal in x and y:
     * autoscaled, the ranges followed the velocity lines and the circle sat off centre */
    double lo = snaps.circle ? -1.05 * snaps.size : -0.05 * snaps.size, hi = 1.05 * snaps.size;
    plot_add(pl, "set xrange [%g:%g]\nset yrange [%g:%g]\nset xtics %g\nset ytics %g\n", lo, hi, lo, hi,
             snaps.size / 2, snaps.size / 2);
    if (snaps.circle)
        plot_add(pl, "set size ratio -1\nset object 1 circle at 0,0 size %g fs empty border lc rgb 'gray40' lw 1.5\n",
                 snaps.size);
    else
        plot_add(pl, "set size ratio -1\nset object 1 rect from 0,0 to %g,%g fs empty border lc rgb 'gray40' lw 1.5\n",
                 snaps.size, snaps.size);
    plot_add(pl, "arrow_scale = %.6g\n", scale);
    plot_add(pl, "plot 'data/snapshot.tsv' using 1:2:5 with circles lc rgb 'black' notitle, \\\n"
                 "     '' using 1:2:($3*arrow_scale):($4*arrow_scale) with vectors nohead lc rgb 'red' notitle\n"
                 "unset object 1\nset size noratio\n");
    pl->curves = 1;
    fig->has_snapshot = 1;
    grains_snapshots_free(&snaps);
}

static void qlaw_panel(rp_context *ctx, rp_figure *fig, const rp_panel *p, const char *figdir, plot_list *pl)
{
    int runs[RP_MAX_RUNS], n = 0;
    for (int k = 0; k < p->ngroups; ++k) {
        rp_group *g = rp_find_group(fig, p->groups[k]);
        for (int i = 0; i < g->nruns && n < RP_MAX_RUNS; ++i) runs[n++] = g->runs[i];
    }
    char to[RP_PATH + 64];
    snprintf(to, sizeof to, "%s/data/q_law.tsv", figdir);
    grains_out o;
    FILE *out = rp_out_open(&o, to);
    if (!out) return;
    fprintf(out, "# N\tphi\tN*phi\tq (mean over replicas)\tq_err (s.e. over replicas; one replica: counting lower bound)\treplicas\n");
    /* one block per N (blank-line separated, gnuplot index), one row per point */
    int point_of[RP_MAX_RUNS], first[RP_MAX_RUNS];
    int npoints = rp_group_points(ctx, runs, n, point_of, first);
    double ns[16];
    int nn = 0;
    for (int k = 0; k < npoints; ++k) {
        const rp_run *r = &ctx->runs[runs[first[k]]];
        const char *v = rp_param_get(r->params, r->nparams, "n");
        double x = v ? strtod(v, NULL) : 350;
        int seen = 0;
        for (int j = 0; j < nn; ++j) seen |= ns[j] == x;
        if (!seen && nn < 16) ns[nn++] = x;
    }
    int written = 0;
    for (int j = 0; j < nn; ++j) {
        if (j) fprintf(out, "\n\n");
        for (int k = 0; k < npoints; ++k) {
            rp_run *r = &ctx->runs[runs[first[k]]];
            const char *v = rp_param_get(r->params, r->nparams, "n");
            if ((v ? strtod(v, NULL) : 350) != ns[j]) continue;
            int reps[RP_MAX_RUNS];
            int nrep = rp_replicas_of(ctx, runs, n, first[k], reps, RP_MAX_RUNS);
            /* groups may share a run: count each once */
            int unique = 0;
            for (int a = 0; a < nrep; ++a) {
                int dup = 0;
                for (int c = 0; c < unique; ++c) dup |= reps[c] == reps[a];
                if (!dup) reps[unique++] = reps[a];
            }
            double counting;
            rp_stat q = rp_q_stat(ctx, reps, unique, &counting);
            if (!q.n) continue;
            double phi = strtod(rp_param_get(r->params, r->nparams, "phi"), NULL);
            fprintf(out, "%g\t%g\t%g\t%.6g\t%.3g\t%d\n", ns[j], phi, ns[j] * phi, q.mean,
                    q.n > 1 ? q.sem : counting, q.n);
            ++written;
        }
    }
    if (rp_out_close(&o) != 0) written = 0;
    double b, b_err, a;
    int used = rp_fit_q_law(ctx, runs, n, &b, &b_err, &a);
    plot_add(pl, "set logscale xy\nset format y '10^{%%L}'\nset format x '10^{%%L}'\n");
    for (int j = 0; j < nn; ++j)
        plot_add(pl, "%s'data/q_law.tsv' index %d using 3:4 with points pt %d ps 1 lc %d title \"N = %g\"",
                 j ? ", \\\n     " : "plot ", j, point_types[j % NPOINT_TYPES], 1 + j, ns[j]);
    if (used >= 3)
        plot_add(pl, ", \\\n     exp(%.6g)*x**(%.6g) with lines lc rgb 'black' title \"fit q ∝ (Nφ)^{%.2f±%.2f}\"", a, b,
                 b, b_err);
    plot_add(pl, "\nunset logscale\nset format x '%%g'\nset format y '%%g'\n");
    pl->curves = written;
    fig->has_qlaw = written > 0;
}

/* The clustering diagram: one point per run, its style the class of analysis.json
 * cluster.class (docs/analysis.md), its colour the fraction of disks with N_6r >= 16.
 * data/phase_{gas,mixed,mostly,failed}.tsv hold the points of each class with the
 * statistics behind them; phase_cluster.tsv all clustered points (mixed and mostly). */
static void phase_panel(rp_context *ctx, rp_figure *fig, const rp_panel *p, const char *figdir, plot_list *pl)
{
    rp_group *g = rp_find_group(fig, p->groups[0]);
    enum { GAS, MIXED, MOSTLY, FAILED, CLUSTERED, NFILES };
    const char *files[NFILES] = {"phase_gas.tsv", "phase_mixed.tsv", "phase_mostly.tsv", "phase_failed.tsv",
                                 "phase_cluster.tsv"};
    FILE *out[NFILES];
    grains_out o[NFILES];
    for (int k = 0; k < NFILES; ++k) {
        char to[RP_PATH + 64];
        snprintf(to, sizeof to, "%s/data/%s", figdir, files[k]);
        out[k] = rp_out_open(&o[k], to);
        if (!out[k]) {
            for (int j = 0; j < k; ++j) grains_out_discard(&o[j]);
            return;
        }
        fprintf(out[k], "# one row per point: its class is the one most of its finished replicas have (class_votes: "
                        "those replicas / all replicas of the point), the numbers are means over the finished "
                        "replicas, dense_fraction_sem the standard error over them\n");
        fprintf(out[k], "# phi\teta\tclass\tlargest_fraction\tlargest_fraction_sd\tdense_fraction\tdense_reference"
                        "\tcentre_density_ratio\tbimodality_coefficient\tn6r_bimodal\tn6r_mean\treplicas"
                        "\tclass_votes\tdense_fraction_sem\n");
    }
    int count[NFILES] = {0};
    /* one symbol per point: the class most of its finished replicas have (a tie: the
     * first replica's among the tied), the numbers their means */
    int point_of[RP_MAX_GROUP_RUNS], first[RP_MAX_GROUP_RUNS];
    int npoints = rp_group_points(ctx, g->runs, g->nruns, point_of, first);
    static const char *const class_names[] = {"uniform gas", "gas beside a cluster", "mostly cluster"};
    for (int pt = 0; pt < npoints; ++pt) {
        const rp_run *r0 = &ctx->runs[g->runs[first[pt]]];
        double phi = strtod(rp_param_get(r0->params, r0->nparams, "phi"), NULL);
        double eta = strtod(rp_param_get(r0->params, r0->nparams, "eta"), NULL);
        int reps[RP_MAX_GROUP_RUNS], total = 0;
        int nrep = rp_replicas_of(ctx, g->runs, g->nruns, first[pt], reps, RP_MAX_GROUP_RUNS);
        for (int i = 0; i < g->nruns; ++i) total += point_of[i] == pt;
        int votes[3] = {0}, first_vote[3] = {-1, -1, -1};
        double lf[RP_MAX_GROUP_RUNS], lsd[RP_MAX_GROUP_RUNS], df[RP_MAX_GROUP_RUNS], dref[RP_MAX_GROUP_RUNS],
            cr[RP_MAX_GROUP_RUNS], b[RP_MAX_GROUP_RUNS], mean[RP_MAX_GROUP_RUNS];
        int bimodal = 0;
        for (int j = 0; j < nrep; ++j) {
            const rp_run *r = &ctx->runs[reps[j]];
            const cJSON *c = rp_json_path(r->analysis, "cluster.class");
            for (int v = 0; v < 3; ++v)
                if (cJSON_IsString(c) && !strcmp(c->valuestring, class_names[v])) {
                    if (first_vote[v] < 0) first_vote[v] = j;
                    ++votes[v];
                }
            lf[j] = rp_json_number(r->analysis, "cluster.largest_fraction");
            lsd[j] = rp_json_number(r->analysis, "cluster.largest_fraction_sd");
            df[j] = rp_json_number(r->analysis, "cluster.dense_fraction");
            dref[j] = rp_json_number(r->analysis, "cluster.dense_reference");
            cr[j] = rp_json_number(r->analysis, "cluster.centre_density_ratio");
            b[j] = rp_json_number(r->analysis, "n6r.bimodality_coefficient");
            mean[j] = rp_json_number(r->analysis, "n6r.mean");
            bimodal += cJSON_IsTrue(rp_json_path(r->analysis, "n6r.bimodal"));
        }
        int best = -1;
        for (int v = 0; v < 3; ++v)
            if (votes[v] && (best < 0 || votes[v] > votes[best] ||
                             (votes[v] == votes[best] && first_vote[v] < first_vote[best])))
                best = v;
        int k = best == 2 ? MOSTLY : best == 1 ? MIXED : best == 0 ? GAS : FAILED;
        const char *cls = best >= 0 ? class_names[best] : nrep ? "undetermined" : "failed";
        rp_stat s_df = rp_stat_of(df, nrep);
        for (int pass = 0; pass < 2; ++pass) {
            int f = pass ? CLUSTERED : k;
            if (pass && k != MIXED && k != MOSTLY) break;
            fprintf(out[f], "%g\t%g\t\"%s\"\t%.4g\t%.4g\t%.4g\t%.4g\t%.4g\t%.4g\t%d\t%.4g\t%d\t%d/%d\t%.4g\n", phi,
                    eta, cls, rp_stat_of(lf, nrep).mean, rp_stat_of(lsd, nrep).mean, s_df.mean,
                    rp_stat_of(dref, nrep).mean, rp_stat_of(cr, nrep).mean, rp_stat_of(b, nrep).mean,
                    2 * bimodal > nrep, rp_stat_of(mean, nrep).mean, nrep, best >= 0 ? votes[best] : 0, total,
                    s_df.sem);
            ++count[f];
        }
    }
    int lost = 0;
    for (int k = 0; k < NFILES; ++k) lost |= rp_out_close(&o[k]) != 0;
    if (lost) {
        add_problem(fig, "%s", "cannot write the phase tables; ");
        return;
    }
    /* ColorBrewer's YlGnBu: lightness falls monotonically from 0 to 1, so that the scale
     * reads the same in grey (a blue-white-red scale makes 0 and 1 the same grey) */
    plot_add(pl, "set cbrange [0:1]\nset cblabel 'fraction of disks with N_{6r} ≥ 16'\n"
                 "set palette defined (0 '#ffffd9', 0.25 '#c7e9b4', 0.5 '#41b6c4', 0.75 '#225ea8', 1 '#081d58')\n");
    const char *sep = "plot ";
    const char *style[3] = {"pt 7", "pt 9", "pt 5"};
    const char *outline[3] = {"pt 6", "pt 8", "pt 4"}; /* the same marks, open: a black edge */
    const char *title[3] = {"uniform gas", "gas beside a cluster", "mostly cluster"};
    for (int k = GAS; k <= MOSTLY; ++k) {
        if (!count[k]) continue;
        /* filled in the palette's colour and edged in black, so that a mark near the
         * palette's white middle stays visible; the key shows the black mark (a
         * palette-coloured key sample takes an arbitrary colour) */
        plot_add(pl, "%s'data/%s' using 1:2:6 with points %s ps 2.5 lw 1.5 palette notitle, \
"
                     "     '' using 1:2 with points %s ps 2.5 lw 1 lc rgb 'black' notitle, \
"
                     "     keyentry with points %s ps 2 lw 1 lc rgb 'black' title '%s'",
                 sep, files[k], style[k], outline[k], outline[k], title[k]);
        sep = ", \\\n     ";
    }
    if (count[FAILED]) {
        plot_add(pl, "%s'data/phase_failed.tsv' using 1:2 with points pt 2 ps 2.5 lc rgb 'black' title 'run failed or undetermined'",
                 sep);
        add_problem(fig, "%s", "some runs of the diagram failed or could not be classified (marked x); ");
    }
    plot_add(pl, "\n");
    pl->curves = count[GAS] + count[MIXED] + count[MOSTLY] + count[FAILED];
    fig->has_phase = pl->curves > 0;
}

/* The caption's sentence on replicas and error bars (the report prints it). */
static void compose_replica_note(rp_figure *fig)
{
    char *n = fig->replica_note;
    const size_t len = sizeof fig->replica_note;
    size_t u = 0;
#define NOTE(...) (u += (size_t)snprintf(n + u, u < len ? len - u : 0, __VA_ARGS__))
    if (fig->max_replicas > 0) {
        if (fig->min_replicas == fig->max_replicas)
            NOTE("Each curve is the mean over the %d independent replica%s of its point", fig->max_replicas,
                 fig->max_replicas == 1 ? "" : "s");
        else
            NOTE("Each curve is the mean over the %d to %d independent replicas of its point", fig->min_replicas,
                 fig->max_replicas);
        if (fig->max_replicas > 1)
            NOTE(" (own seeds); error bars: ± the standard error over those replicas, s/√n with s their sample "
                 "standard deviation (velocity curves: each replica's table interpolated onto the first one's u grid; "
                 "a point is drawn where every replica has a value).");
        else
            NOTE(".");
        if (fig->min_replicas == 1)
            NOTE(" A curve marked \"1 replica\" has no error bars: one run gives no error from replicas, and the "
                 "scatter of its bins is not one.");
        NOTE(" The tables data/*.tsv hold each curve with its replica count and error column.");
    }
    if (fig->has_fits)
        NOTE(" Dashed lines: the mean of the replicas' fitted lines, the fits whose exponents the report quotes as "
             "replica means.");
    if (fig->has_qlaw)
        NOTE(" q law: each point the mean q over its replicas ± the standard error over them; the line is the fit "
             "of the report's q-law row (the same points and weights).");
    if (fig->has_phase)
        NOTE(" Diagram: each point's symbol is the class most of its replicas have (the table gives the votes), "
             "its colour the replicas' mean fraction of dense disks.");
    if (fig->has_snapshot) NOTE(" The snapshot is one run's final state (the point's first replica).");
#undef NOTE
}

/* What gnuplot writes for a figure: its log, the PNG and the PDF, each to a fresh
 * temporary of grains (grains/safe_file.h) that gnuplot reaches through an inherited
 * descriptor (/dev/fd/3, /dev/fd/4: <figure>.gp's commands with these names), renamed into
 * place by gnuplot_done. No name in the folder is opened by gnuplot, so a link planted
 * at gnuplot.log, NAME.png or NAME.pdf is replaced, never written through. */
enum { GP_LOG, GP_PNG, GP_PDF, GP_FILES };

/* The commands of <figure>.gp: the PNG and then the PDF of <figure>_plot.gp, written to
 * png and pdf ("" for <figure>.png, <figure>.pdf), lines joined by sep. */
static void gnuplot_driver(const rp_figure *fig, const char *png, const char *pdf, const char *sep, char *out,
                           size_t len)
{
    int rows = 1, cols = 1;
    sscanf(fig->layout, "%d,%d", &rows, &cols);
    int width = cols * 640, height = rows * 520;
    char png_name[160], pdf_name[160];
    snprintf(png_name, sizeof png_name, "%s", *png ? png : fig->name);
    snprintf(pdf_name, sizeof pdf_name, "%s", *pdf ? pdf : fig->name);
    snprintf(out, len,
             "set terminal pngcairo size %d,%d font 'DejaVu Sans,12' enhanced%sset output '%s%s'%sload '%s_plot.gp'%s"
             "set terminal pdfcairo size %.1fin,%.1fin font 'DejaVu Sans,9' enhanced%sset output '%s%s'%s"
             "load '%s_plot.gp'%sset output%s",
             width, height, sep, png_name, *png ? "" : ".png", sep, fig->name, sep, width / 160.0, height / 160.0,
             sep, pdf_name, *pdf ? "" : ".pdf", sep, fig->name, sep, sep);
}

static void gnuplot_paths(const char *out_dir, const rp_figure *fig, char (*path)[RP_PATH + 64])
{
    snprintf(path[GP_LOG], RP_PATH + 64, "%s/figures/%s/gnuplot.log", out_dir, fig->name);
    snprintf(path[GP_PNG], RP_PATH + 64, "%s/figures/%s/%s.png", out_dir, fig->name, fig->name);
    snprintf(path[GP_PDF], RP_PATH + 64, "%s/figures/%s/%s.pdf", out_dir, fig->name, fig->name);
}

/* Move gnuplot's temporaries into place (ok: all; else the log only, the half-drawn
 * images removed). */
static void gnuplot_finish_files(const char *out_dir, const rp_figure *fig, int ok)
{
    char path[GP_FILES][RP_PATH + 64], tmp[RP_PATH + 128];
    gnuplot_paths(out_dir, fig, path);
    for (int k = 0; k < GP_FILES; ++k) {
        if (grains_safe_tmp_name(path[k], tmp, sizeof tmp) != 0) continue;
        if (ok || k == GP_LOG) {
            if (rename(tmp, path[k]) != 0) unlink(tmp);
        } else unlink(tmp);
    }
}

/* Descriptor fd as number target in a child about to exec (close-on-exec cleared). */
static void child_fd(int fd, int target)
{
    if (fd == target) fcntl(fd, F_SETFD, 0);
    else dup2(fd, target);
}

/* gnuplot <figure>.gp in the figure's folder: the child's pid, or -1 if it cannot be
 * started */
static pid_t start_gnuplot(const char *out_dir, const rp_figure *fig)
{
    char figdir[RP_PATH], path[GP_FILES][RP_PATH + 64], tmp[RP_PATH + 128];
    snprintf(figdir, sizeof figdir, "%s/figures/%s", out_dir, fig->name);
    gnuplot_paths(out_dir, fig, path);
    /* <figure>.gp's commands with the descriptors for names */
    char driver[1024];
    gnuplot_driver(fig, "/dev/fd/3", "/dev/fd/4", "; ", driver, sizeof driver);
    int fd[GP_FILES];
    for (int k = 0; k < GP_FILES; ++k) {
        fd[k] = grains_safe_create_tmp(path[k], tmp, sizeof tmp);
        if (fd[k] < 0) {
            int e = errno;
            for (int j = 0; j < k; ++j) close(fd[j]);
            gnuplot_finish_files(out_dir, fig, 0);
            errno = e;
            return -1;
        }
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        /* above every number the child is given, so that no dup2 overwrites another */
        int high[GP_FILES];
        for (int k = 0; k < GP_FILES; ++k) high[k] = fcntl(fd[k], F_DUPFD_CLOEXEC, 10);
        child_fd(high[GP_LOG], 1);
        child_fd(high[GP_LOG], 2);
        child_fd(high[GP_PNG], 3);
        child_fd(high[GP_PDF], 4);
        if (chdir(figdir)) _exit(126);
        execlp("gnuplot", "gnuplot", "-e", driver, (char *)NULL);
        _exit(127);
    }
    for (int k = 0; k < GP_FILES; ++k) close(fd[k]);
    if (pid < 0) gnuplot_finish_files(out_dir, fig, 0);
    return pid;
}

/* The figure is made when gnuplot exited 0 and it has a curve; else its problem says why. */
static void gnuplot_done(const char *out_dir, rp_figure *fig, int status)
{
    int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    gnuplot_finish_files(out_dir, fig, rc == 0);
    char msg[480];
    if (rc == 127) snprintf(msg, sizeof msg, "gnuplot not found (install gnuplot-nox: scripts/install-deps.sh)");
    else snprintf(msg, sizeof msg, "gnuplot failed (see %.300s/figures/%.63s/gnuplot.log)", out_dir, fig->name);
    if (rc) add_problem(fig, "%s; ", msg);
    fig->gnuplot_rc = rc;
    fig->made = rc == 0 && fig->curves > 0;
}

/* gnuplot on every figure whose scripts are written (fig->scripted), up to `jobs` at once
 * (each is its own process and folder); the outcomes are set per figure, so nothing
 * depends on the order they finish in. */
static void run_gnuplots(const char *out_dir, rp_figure *const *figs, int n, int jobs)
{
    if (jobs < 1) jobs = (int)sysconf(_SC_NPROCESSORS_ONLN);
    if (jobs < 1) jobs = 1;
    pid_t *pid = calloc((size_t)n + 1, sizeof *pid);
    if (!pid) jobs = 1;
    int next = 0, running = 0;
    while (next < n || running > 0) {
        while (next < n && running < jobs) {
            rp_figure *fig = figs[next];
            pid_t child = fig->scripted ? start_gnuplot(out_dir, fig) : 0;
            if (child < 0) {
                add_problem(fig, "cannot start gnuplot: %s; ", strerror(errno));
                fig->gnuplot_rc = -1;
                fig->made = 0;
            } else if (child > 0 && pid) {
                pid[next] = child;
                ++running;
            } else if (child > 0) { /* no room to track it: wait for it here */
                int status = 1;
                while (waitpid(child, &status, 0) < 0 && errno == EINTR) continue;
                gnuplot_done(out_dir, fig, status);
            }
            ++next;
        }
        if (!running) break;
        int status;
        pid_t done = waitpid(-1, &status, 0);
        if (done < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int k = 0; k < n; ++k)
            if (pid && pid[k] == done) {
                pid[k] = 0;
                --running;
                gnuplot_done(out_dir, figs[k], status);
            }
    }
    free(pid);
}

/* The tables and scripts of a figure (fig->scripted = 1 when written); gnuplot not run. */
static int write_figure(rp_context *ctx, rp_figure *fig)
{
    char figdir[RP_PATH], datadir[RP_PATH + 8];
    snprintf(figdir, sizeof figdir, "%s/figures/%s", ctx->opt->out_dir, fig->name);
    snprintf(datadir, sizeof datadir, "%s/data", figdir);
    char sub[RP_PATH];
    snprintf(sub, sizeof sub, "figures/%s/data", fig->name);
    /* never through a planted link; the message names the folder and why */
    if (grains_output_make_subdir(ctx->opt->out_dir, sub, fig->problem, sizeof fig->problem)) return -1;
    /* temporaries of an earlier reproduce killed before its renames */
    grains_safe_remove_stale(figdir, NULL);
    grains_safe_remove_stale(datadir, NULL);
    fig->problem[0] = '\0';
    fig->made = fig->scripted = fig->curves = fig->gnuplot_rc = 0;
    fig->rendered_png[0] = '\0';
    fig->replica_note[0] = '\0';
    fig->min_replicas = fig->max_replicas = 0;
    fig->has_fits = fig->has_snapshot = fig->has_phase = fig->has_qlaw = 0;
    int rows = 1, cols = 1;
    sscanf(fig->layout, "%d,%d", &rows, &cols);
    plot_list *pl = calloc(1, sizeof *pl);
    if (!pl) return -1;
    plot_add(pl, "# %s (%s): %s\n# Made by grains reproduce; data tables in data/ (columns named in their headers).\n",
             fig->name, fig->paper_label[0] ? fig->paper_label : "not in the paper", fig->title);
    plot_add(pl, "set encoding utf8\nset key top right font ',10' spacing 1.1\nset grid lc rgb '#dddddd'\n"
                 "set multiplot layout %d,%d title \"%s\" font ',13'\n",
             rows, cols, fig->title);
    int total_curves = 0;
    for (int p = 0; p < fig->npanels; ++p) {
        const rp_panel *panel = &fig->panels[p];
        const char *kind = panel->kind;
        char title[160];
        if (fig->npanels > 1) snprintf(title, sizeof title, "(%c) %s", 'a' + p, panel->title);
        else snprintf(title, sizeof title, "%s", panel->title);
        /* the key outside the data, right of the panel */
        plot_add(pl, "\n# ---- panel %c: %s\nreset session\nset encoding utf8\n%sset grid lc rgb '#dddddd'\n"
                     "set key outside right top vertical Left reverse samplen 2 font ',9' spacing 1.1\nset bars small\nset title \"%s\"\n",
                 'a' + p, kind, palette, title);
        if (panel->xrange[0]) plot_add(pl, "set xrange %s\n", panel->xrange);
        if (panel->yrange[0]) plot_add(pl, "set yrange %s\n", panel->yrange);
        plot_list one = {.used = 0, .curves = 0};
        one.text[0] = '\0';
        if (!strcmp(kind, "pdf")) {
            plot_add(pl, "set logscale y\nset format y '10^{%%L}'\nset xlabel 'v_x/σ_x'\nset ylabel 'P(v_x/σ_x)'\n");
            distribution_curves(ctx, fig, panel, p, figdir, &one);
        } else if (!strcmp(kind, "transform")) {
            plot_add(pl, "set xlabel 'ln(v_x/σ_x)'\nset ylabel '-ln(-ln P)'\n");
            if (!panel->xrange[0]) plot_add(pl, "set xrange [-3:*]\n"); /* below, P ~ 1 and the transform is noise */
            distribution_curves(ctx, fig, panel, p, figdir, &one);
            /* reference lines through the Gaussian's point at u = 1: -ln(-ln P) = ln 2 - alpha ln u */
            for (int s = 0; s < panel->nslopes && one.curves; ++s)
                plot_add(&one, ", \\\n     log(2) + (%g)*x with lines lw 2 lc rgb 'black' dt %d title \"slope %g%s\"",
                         panel->slopes[s], 1 + s, panel->slopes[s],
                         panel->slopes[s] == -2 ? " (Gaussian)" : panel->slopes[s] > -1.6 && panel->slopes[s] < -1.4 ? " (Rouyer-Menon)" : "");
        } else if (!strcmp(kind, "n6r")) {
            plot_add(pl, "set xlabel 'N_{6r}'\nset ylabel 'P(N_{6r})'\n");
            distribution_curves(ctx, fig, panel, p, figdir, &one);
        } else if (!strcmp(kind, "density") || !strcmp(kind, "v2")) {
            plot_add(pl, "set xlabel 'r'\nset ylabel '%s'\n", !strcmp(kind, "density") ? "ρ(r)" : "⟨v^2⟩(r)");
            /* temperatures span decades between eta = 0.9 and 0.4 */
            if (!strcmp(kind, "v2")) plot_add(pl, "set logscale y\n");
            for (int k = 1; k <= 4; ++k)
                plot_add(pl, "set arrow from %.1f, graph 0 to %.1f, graph 1 nohead dt 2 lc rgb 'gray50'\n", 0.2 * k,
                         0.2 * k);
            distribution_curves(ctx, fig, panel, p, figdir, &one);
        } else if (!strcmp(kind, "snapshot")) {
            plot_add(pl, "set xlabel 'x'\nset ylabel 'y'\n");
            snapshot_panel(ctx, fig, panel, figdir, &one);
        } else if (!strcmp(kind, "qlaw")) {
            plot_add(pl, "set xlabel 'N φ'\nset ylabel 'q = N_H/N_C'\n");
            qlaw_panel(ctx, fig, panel, figdir, &one);
        } else if (!strcmp(kind, "phase")) {
            plot_add(pl, "set xlabel 'φ'\nset ylabel 'η'\nset key outside top center horizontal\n");
            phase_panel(ctx, fig, panel, figdir, &one);
        }
        if (one.curves && (!strcmp(kind, "pdf") || !strcmp(kind, "v2"))) clip_log_y(pl, &one);
        if (one.curves) {
            plot_add(pl, "%s\n", one.text);
        } else {
            plot_add(pl, "set label 1 'no data' at graph 0.5, graph 0.5 center\nplot NaN notitle\nunset label 1\n");
            add_problem(fig, "panel %s has no data; ", kind);
        }
        total_curves += one.curves;
    }
    plot_add(pl, "\nunset multiplot\n");
    compose_replica_note(fig);
    char path[RP_PATH + 128];
    snprintf(path, sizeof path, "%s/%s_plot.gp", figdir, fig->name);
    grains_out o;
    FILE *f = rp_out_open(&o, path);
    if (!f) { free(pl); return -1; }
    fputs(pl->text, f);
    free(pl);
    if (rp_out_close(&o) != 0) return -1;
    snprintf(path, sizeof path, "%s/%s.gp", figdir, fig->name);
    f = rp_out_open(&o, path);
    if (!f) return -1;
    char driver[1024];
    gnuplot_driver(fig, "", "", "\n", driver, sizeof driver);
    fprintf(f, "# Run from this folder: gnuplot %s.gp  (writes %s.png and %s.pdf)\n%s", fig->name, fig->name,
            fig->name, driver);
    if (rp_out_close(&o) != 0) return -1;
    fig->curves = total_curves;
    fig->scripted = 1;
    return 0;
}

int rp_make_figure(rp_context *ctx, rp_figure *fig)
{
    int rc = write_figure(ctx, fig);
    run_gnuplots(ctx->opt->out_dir, &fig, 1, 1);
    return rc == 0 && fig->scripted && fig->gnuplot_rc == 0 ? 0 : -1;
}

void rp_make_figures(rp_context *ctx)
{
    rp_figure **figs = calloc((size_t)ctx->nfigures + 1, sizeof *figs);
    if (!figs) {
        for (int i = 0; i < ctx->nfigures; ++i) rp_make_figure(ctx, &ctx->figures[i]);
        return;
    }
    for (int i = 0; i < ctx->nfigures; ++i) {
        figs[i] = &ctx->figures[i];
        write_figure(ctx, figs[i]);
    }
    run_gnuplots(ctx->opt->out_dir, figs, ctx->nfigures, ctx->opt->jobs);
    free(figs);
}
