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
#include "grains/tables.h"
#include "reproduce_internal.h"

static const int point_types[] = {6, 4, 12, 8, 10, 14, 2, 1, 3};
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

/* Copy a table, keeping the header and the rows whose column `positive_col`
 * (1-based; 0 = none) is > 0. Returns the number of data rows kept, -1 if missing. */
static int copy_table(const char *from, const char *to, int positive_col, double at_least)
{
    FILE *in = fopen(from, "r");
    if (!in) return -1;
    grains_out o;
    FILE *out = rp_out_open(&o, to);
    if (!out) { fclose(in); return -1; }
    char line[4096];
    int rows = 0;
    while (fgets(line, sizeof line, in)) {
        if (line[0] == '#') { fputs(line, out); continue; }
        if (positive_col > 0) {
            char copy[4096];
            snprintf(copy, sizeof copy, "%s", line);
            char *save = NULL, *tok = strtok_r(copy, "\t\n", &save);
            for (int c = 1; tok && c < positive_col; ++c) tok = strtok_r(NULL, "\t\n", &save);
            if (!tok || !(strtod(tok, NULL) >= at_least)) continue;
        }
        fputs(line, out);
        ++rows;
    }
    fclose(in);
    return rp_out_close(&o) == 0 ? rows : -1;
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

static void curve_style(char *out, size_t len, const char *style, int index)
{
    if (!strcmp(style, "lines"))
        snprintf(out, len, "with lines lw 2 dt %d lc %d", 1 + index % 5, 1 + index);
    else
        snprintf(out, len, "with points pt %d ps 0.8 lc %d", point_types[index % NPOINT_TYPES], 1 + index);
}

/* One curve per point (or per ring of each point) of the panel's groups: the point's
 * first replica (replica 0; the others give the report's error bars). */
static void distribution_curves(rp_context *ctx, rp_figure *fig, const rp_panel *p, int panel_index,
                                const char *figdir, plot_list *pl)
{
    const int is_pdf = !strcmp(p->kind, "pdf");
    const int is_n6r = !strcmp(p->kind, "n6r"), is_density = !strcmp(p->kind, "density"),
              is_v2 = !strcmp(p->kind, "v2");
    const char *table = is_pdf ? GRAINS_TABLE_PDF : is_n6r ? GRAINS_TABLE_N6R
                        : (is_density || is_v2) ? GRAINS_TABLE_PROFILES : GRAINS_TABLE_TRANSFORM_FOLDED;
    /* gnuplot's `using X:Y` (grains/tables.h) */
    char columns[32];
    if (is_pdf) snprintf(columns, sizeof columns, "%d:%d", GRAINS_PDF_COL_U, GRAINS_PDF_COL_P);
    else if (is_n6r) snprintf(columns, sizeof columns, "%d:%d", GRAINS_N6R_COL_N6R, GRAINS_N6R_COL_P);
    else if (is_density)
        snprintf(columns, sizeof columns, "%d:%d", GRAINS_PROFILES_COL_R_MID, GRAINS_PROFILES_COL_DENSITY);
    else if (is_v2) snprintf(columns, sizeof columns, "%d:%d", GRAINS_PROFILES_COL_R_MID, GRAINS_PROFILES_COL_V2);
    else snprintf(columns, sizeof columns, "%d:%d", GRAINS_TRANSFORM_COL_X, GRAINS_TRANSFORM_COL_Y);
    int curve = 0;
    for (int k = 0; k < p->ngroups; ++k) {
        rp_group *g = rp_find_group(fig, p->groups[k]);
        int ring_lo = p->ring, ring_hi = p->ring;
        if (p->ring == -2) { ring_lo = 0; ring_hi = GRAINS_RINGS - 1; }
        for (int i = 0; i < g->nruns; ++i) {
            rp_run *r = &ctx->runs[g->runs[i]];
            if (r->replica != 0) continue;
            for (int ring = ring_lo; ring <= ring_hi; ++ring) {
                char label[256], from[RP_PATH + 64], name[256], to[RP_PATH + 512], style[128];
                if (p->ring == -2 || (p->ring >= 0 && !strcmp(p->label, "ring")))
                    snprintf(label, sizeof label, "%.1f < r ≤ %.1f", (double)ring / GRAINS_RINGS,
                             (double)(ring + 1) / GRAINS_RINGS);
                else
                    curve_label(r, p->label, g->name, label, sizeof label);
                if (r->state != RP_DONE) {
                    add_problem(fig, "missing curve (%s: run failed); ", label);
                    continue;
                }
                if (ring >= 0 && (is_pdf || !strcmp(p->kind, "transform")))
                    snprintf(from, sizeof from, "%s/" GRAINS_TABLE_RING_PREFIX "%s", r->dir, ring, table);
                else
                    snprintf(from, sizeof from, "%s/%s", r->dir, table);
                if (ring >= 0)
                    snprintf(name, sizeof name, "%c_%s_%d_ring%d.tsv", 'a' + panel_index, g->name, i, ring);
                else
                    snprintf(name, sizeof name, "%c_%s_%d.tsv", 'a' + panel_index, g->name, i);
                snprintf(to, sizeof to, "%s/data/%s", figdir, name);
                /* pdf: bins with a few counts at least (single counts make a floor of noise); density: annuli visited */
                int rows = copy_table(from, to, is_pdf ? GRAINS_PDF_COL_COUNT : is_density ? GRAINS_PROFILES_COL_COUNT : 0,
                                      is_pdf ? 3 : 1);
                if (rows <= 0) {
                    add_problem(fig, "empty curve (%s); ", label);
                    if (rows == 0) unlink(to);
                    continue;
                }
                curve_style(style, sizeof style, p->styles[k], curve);
                plot_add(pl, "%s'data/%s' using %s %s title \"%s\"", pl->curves ? ", \\\n     " : "plot ", name,
                         columns, style, label);
                ++pl->curves;
                ++curve;
            }
        }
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
        fprintf(out[k], "# phi\teta\tclass\tlargest_fraction\tlargest_fraction_sd\tdense_fraction\tdense_reference"
                        "\tcentre_density_ratio\tbimodality_coefficient\tn6r_bimodal\tn6r_mean\n");
    }
    int count[NFILES] = {0};
    for (int i = 0; i < g->nruns; ++i) {
        rp_run *r = &ctx->runs[g->runs[i]];
        if (r->replica != 0) continue; /* one square per point: its first replica */
        double phi = strtod(rp_param_get(r->params, r->nparams, "phi"), NULL);
        double eta = strtod(rp_param_get(r->params, r->nparams, "eta"), NULL);
        int k = FAILED;
        const char *cls = "failed";
        double lf = NAN, lsd = NAN, df = NAN, dref = NAN, cr = NAN, b = NAN, mean = NAN;
        int bimodal = 0;
        if (r->state == RP_DONE) {
            const cJSON *c = rp_json_path(r->analysis, "cluster.class");
            cls = cJSON_IsString(c) ? c->valuestring : "undetermined";
            k = !strcmp(cls, "mostly cluster") ? MOSTLY : !strcmp(cls, "gas beside a cluster") ? MIXED
              : !strcmp(cls, "uniform gas") ? GAS : FAILED;
            lf = rp_json_number(r->analysis, "cluster.largest_fraction");
            lsd = rp_json_number(r->analysis, "cluster.largest_fraction_sd");
            df = rp_json_number(r->analysis, "cluster.dense_fraction");
            dref = rp_json_number(r->analysis, "cluster.dense_reference");
            cr = rp_json_number(r->analysis, "cluster.centre_density_ratio");
            b = rp_json_number(r->analysis, "n6r.bimodality_coefficient");
            mean = rp_json_number(r->analysis, "n6r.mean");
            bimodal = cJSON_IsTrue(rp_json_path(r->analysis, "n6r.bimodal"));
        }
        for (int pass = 0; pass < 2; ++pass) {
            int f = pass ? CLUSTERED : k;
            if (pass && k != MIXED && k != MOSTLY) break;
            fprintf(out[f], "%g\t%g\t\"%s\"\t%.4g\t%.4g\t%.4g\t%.4g\t%.4g\t%.4g\t%d\t%.4g\n", phi, eta, cls, lf, lsd,
                    df, dref, cr, b, bimodal, mean);
            ++count[f];
        }
    }
    int lost = 0;
    for (int k = 0; k < NFILES; ++k) lost |= rp_out_close(&o[k]) != 0;
    if (lost) {
        add_problem(fig, "%s", "cannot write the phase tables; ");
        return;
    }
    plot_add(pl, "set cbrange [0:1]\nset cblabel 'fraction of disks with N_{6r} ≥ 16'\n"
                 "set palette defined (0 '#2166ac', 0.5 '#f7f7f7', 1 '#b2182b')\n");
    const char *sep = "plot ";
    const char *style[3] = {"pt 7", "pt 9", "pt 5"};
    const char *title[3] = {"uniform gas", "gas beside a cluster", "mostly cluster"};
    for (int k = GAS; k <= MOSTLY; ++k) {
        if (!count[k]) continue;
        plot_add(pl, "%s'data/%s' using 1:2:6 with points %s ps 2.5 lw 1.5 palette title '%s'", sep, files[k], style[k],
                 title[k]);
        sep = ", \\\n     ";
    }
    if (count[FAILED]) {
        plot_add(pl, "%s'data/phase_failed.tsv' using 1:2 with points pt 2 ps 2.5 lc rgb 'black' title 'run failed or undetermined'",
                 sep);
        add_problem(fig, "%s", "some runs of the diagram failed or could not be classified (marked x); ");
    }
    plot_add(pl, "\n");
    pl->curves = count[GAS] + count[MIXED] + count[MOSTLY] + count[FAILED];
}

static int run_gnuplot(const char *figdir, const char *script, char *msg, size_t len)
{
    char log_path[RP_PATH + 64];
    snprintf(log_path, sizeof log_path, "%s/gnuplot.log", figdir);
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int log = open(log_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        if (log >= 0) { dup2(log, 1); dup2(log, 2); }
        if (chdir(figdir)) _exit(126);
        execlp("gnuplot", "gnuplot", script, (char *)NULL);
        _exit(127);
    }
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
    if (rc == 127) snprintf(msg, len, "gnuplot not found (install gnuplot-nox: scripts/install-deps.sh)");
    else if (rc) snprintf(msg, len, "gnuplot failed (see %.400s)", log_path);
    return rc;
}

int rp_make_figure(rp_context *ctx, rp_figure *fig)
{
    char figdir[RP_PATH], datadir[RP_PATH + 8];
    snprintf(figdir, sizeof figdir, "%s/figures/%s", ctx->opt->out_dir, fig->name);
    snprintf(datadir, sizeof datadir, "%s/data", figdir);
    if (rp_mkdirs(datadir)) {
        snprintf(fig->problem, sizeof fig->problem, "cannot create %.400s", datadir);
        return -1;
    }
    fig->problem[0] = '\0';
    fig->rendered_png[0] = '\0';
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
        plot_add(pl, "\n# ---- panel %c: %s\nreset session\nset encoding utf8\nset grid lc rgb '#dddddd'\n"
                     "set key top right font ',10'\nset title \"%s\"\n",
                 'a' + p, kind, title);
        if (panel->xrange[0]) plot_add(pl, "set xrange %s\n", panel->xrange);
        if (panel->yrange[0]) plot_add(pl, "set yrange %s\n", panel->yrange);
        plot_list one = {.used = 0, .curves = 0};
        one.text[0] = '\0';
        if (!strcmp(kind, "pdf")) {
            plot_add(pl, "set logscale y\nset format y '10^{%%L}'\nset xlabel 'v_x/σ_x'\nset ylabel 'P(v_x/σ_x)'\n");
            distribution_curves(ctx, fig, panel, p, figdir, &one);
        } else if (!strcmp(kind, "transform")) {
            plot_add(pl, "set xlabel 'ln(v_x/σ_x)'\nset ylabel '-ln(-ln P)'\nset key bottom left font ',10'\n");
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
            for (char *c = one.text; (c = strstr(c, "with points")); c += 11) memcpy(c, "with lp    ", 11);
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
            plot_add(pl, "set xlabel 'N φ'\nset ylabel 'q = N_H/N_C'\nset key top right\n");
            qlaw_panel(ctx, fig, panel, figdir, &one);
        } else if (!strcmp(kind, "phase")) {
            plot_add(pl, "set xlabel 'φ'\nset ylabel 'η'\nset key outside bottom center horizontal\n");
            phase_panel(ctx, fig, panel, figdir, &one);
        }
        if (one.curves) {
            plot_add(pl, "%s\n", one.text);
        } else {
            plot_add(pl, "set label 1 'no data' at graph 0.5, graph 0.5 center\nplot NaN notitle\nunset label 1\n");
            add_problem(fig, "panel %s has no data; ", kind);
        }
        total_curves += one.curves;
    }
    plot_add(pl, "\nunset multiplot\n");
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
    int width = cols * 640, height = rows * 520;
    fprintf(f, "# Run from this folder: gnuplot %s.gp  (writes %s.png and %s.pdf)\n"
               "set terminal pngcairo size %d,%d font 'DejaVu Sans,12' enhanced\nset output '%s.png'\nload '%s_plot.gp'\n"
               "set terminal pdfcairo size %.1fin,%.1fin font 'DejaVu Sans,9' enhanced\nset output '%s.pdf'\nload '%s_plot.gp'\n"
               "set output\n",
            fig->name, fig->name, fig->name, width, height, fig->name, fig->name, width / 160.0, height / 160.0,
            fig->name, fig->name);
    if (rp_out_close(&o) != 0) return -1;
    char script[128], msg[RP_PATH + 64];
    snprintf(script, sizeof script, "%s.gp", fig->name);
    msg[0] = '\0';
    int rc = run_gnuplot(figdir, script, msg, sizeof msg);
    if (rc) {
        add_problem(fig, "%s; ", msg);
        fig->made = 0;
        return -1;
    }
    fig->made = total_curves > 0;
    return 0;
}
