/* The reproduce figures' curves over replicas, on synthetic run folders whose tables
 * are known by hand: a figure's curve is the mean over its point's finished replicas
 * and its error bar the standard error over them, s/sqrt(n) (s the sample standard
 * deviation, divisor n - 1); each replica's velocity table is on its own u grid (the
 * bins are 0.01 sigma at the start of the measurement), so it is interpolated onto the
 * first replica's grid, never across a gap of dropped bins, and a grid point is kept
 * only where every replica has a value. A figure whose point has one replica says so
 * (legend, table, caption) and draws no error bars instead of zero ones. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../../src/reproduce/reproduce_internal.h"
#include "grains/analyze.h"
#include "grains/histogram.h"
#include "grains/output.h"

/* |a - b| <= eps in double precision (cmocka's float assertion rounds to float); NAN fails */
#define assert_double_equal(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) fail_msg("%s:%d: %.12g is not %.12g within %g", file, line, a, b, eps);
}

#define NREP 3
#define SEM3 (0.3 / sqrt(3.0)) /* three values a - 0.3, a, a + 0.3: s = 0.3 */

static void write_text(const char *dir, const char *name, const char *text)
{
    char path[4096];
    assert_true(snprintf(path, sizeof path, "%s/%s", dir, name) < (int)sizeof path);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* Replica k (0, 1, 2) of one point (N = 350, eta = 0.8), its tables in dir:
 * - n6r.tsv: P(N_6r = 0, 1, 2) = (.5 .3 .2), (.4 .4 .2), (.6 .2 .2): mean (.5 .3 .2),
 *   s.e. (0.1/sqrt 3, 0.1/sqrt 3, 0);
 * - transform_folded.tsv: u = (j + 1) w on grids w = 0.1, 0.11, 0.09 (j = 0..9), with
 *   y = 2 - u, 2.3 - u, 1.7 - u (linear: the interpolation is exact) and count 100, 200,
 *   300; replica 2 lacks its bin u = 0.45 (a gap);
 * - pdf.tsv: u = -0.2 .. 0.2 (same bins), counts below, P = count / 20;
 * - fit.tsv: y_two = 3 - u, 3.3 - u, 2.7 - u over u in [0.1, 1], [0.2, 1.2], [0.1, 0.8]. */
static void make_replica(rp_run *r, const char *root, int k)
{
    memset(r, 0, sizeof *r);
    snprintf(r->command, sizeof r->command, "run");
    const char *names[] = {"n", "phi", "eta", "seed"};
    char seed[16];
    snprintf(seed, sizeof seed, "%d", 11 + k);
    const char *values[] = {"350", "0.1", "0.8", seed};
    for (int i = 0; i < 4; ++i) {
        snprintf(r->params[i].name, sizeof r->params[i].name, "%s", names[i]);
        snprintf(r->params[i].value, sizeof r->params[i].value, "%s", values[i]);
    }
    r->nparams = 4;
    r->replica = k;
    snprintf(r->hash, sizeof r->hash, "replica%d", k);
    snprintf(r->dir, sizeof r->dir, "%s/%s", root, r->hash);
    assert_int_equal(mkdir(r->dir, 0777), 0);
    r->state = RP_DONE;
    r->summary = cJSON_CreateObject();
    /* the clustering diagram's inputs: classes (uniform, beside, beside), dense fractions 0.1, 0.4, 0.5 */
    static const char *const cls[NREP] = {"uniform gas", "gas beside a cluster", "gas beside a cluster"};
    static const double dense[NREP] = {0.1, 0.4, 0.5};
    r->analysis = cJSON_CreateObject();
    cJSON *cluster = cJSON_AddObjectToObject(r->analysis, "cluster");
    cJSON_AddStringToObject(cluster, "class", cls[k]);
    cJSON_AddNumberToObject(cluster, "dense_fraction", dense[k]);

    static const double n6r[NREP][3] = {{.5, .3, .2}, {.4, .4, .2}, {.6, .2, .2}};
    char text[8192];
    size_t u = (size_t)snprintf(text, sizeof text, "# N_6r\tcount\tP\tP_err\n");
    for (int j = 0; j < 3; ++j)
        u += (size_t)snprintf(text + u, sizeof text - u, "%d\t%d\t%g\t0.01\n", j, (int)(100 * n6r[k][j]), n6r[k][j]);
    write_text(r->dir, "n6r.tsv", text);

    static const double width[NREP] = {0.1, 0.11, 0.09}, offset[NREP] = {2.0, 2.3, 1.7};
    u = (size_t)snprintf(text, sizeof text, "# u=v_x/sigma_x\tx=ln(u)\tcount\tP\tP_err\ty=-ln(-ln P)\ty_err\n");
    for (int j = 0; j < 10; ++j) {
        if (k == 2 && j == 4) continue; /* u = 0.45 dropped */
        double uu = (j + 1) * width[k];
        u += (size_t)snprintf(text + u, sizeof text - u, "%.10g\t%.10g\t%d\t0.5\t0.01\t%.10g\t0.01\n", uu, log(uu),
                              100 * (k + 1), offset[k] - uu);
    }
    write_text(r->dir, "transform_folded.tsv", text);

    static const int pdf_count[NREP][5] = {{0, 10, 20, 10, 2}, {4, 10, 20, 10, 0}, {2, 10, 20, 10, 7}};
    u = (size_t)snprintf(text, sizeof text, "# v_x\tu=v_x/sigma_x\tcount\tP(max=1)\tP_err\tdensity(u)\tdensity_err\n");
    for (int j = 0; j < 5; ++j)
        u += (size_t)snprintf(text + u, sizeof text - u, "%g\t%g\t%d\t%g\t0\t0\t0\n", 0.1 * (j - 2), 0.1 * (j - 2),
                              pdf_count[k][j], pdf_count[k][j] / 20.0);
    write_text(r->dir, "pdf.tsv", text);

    static const double fit_lo[NREP] = {0.1, 0.2, 0.1}, fit_hi[NREP] = {1.0, 1.2, 0.8};
    u = (size_t)snprintf(text, sizeof text, "# u\tx=ln(u)\ty_one_exponent\ty_two_regimes\n");
    for (int j = 0; j <= 20; ++j) {
        double uu = fit_lo[k] + (fit_hi[k] - fit_lo[k]) * j / 20.0;
        u += (size_t)snprintf(text + u, sizeof text - u, "%.10g\t%.10g\t0\t%.10g\n", uu, log(uu), offset[k] + 1 - uu);
    }
    write_text(r->dir, "fit.tsv", text);
}

static void set_panel(rp_panel *p, const char *kind)
{
    memset(p, 0, sizeof *p);
    snprintf(p->kind, sizeof p->kind, "%s", kind);
    snprintf(p->groups[0], sizeof p->groups[0], "main");
    snprintf(p->styles[0], sizeof p->styles[0], "points");
    p->ngroups = 1;
    snprintf(p->label, sizeof p->label, "eta");
    p->ring = -1;
}

/* A figure of panels n6r (a), transform with the fit (b), pdf (c) over the runs
 * runs[0..nruns-1], made into out/figures/synthetic/. */
static void make_figure(rp_run *runs, int nruns, const char *out, rp_figure *fig)
{
    static grains_reproduce_options opt;
    memset(&opt, 0, sizeof opt);
    opt.out_dir = out;
    rp_context ctx = {.opt = &opt, .runs = runs, .nruns = nruns};
    memset(fig, 0, sizeof *fig);
    snprintf(fig->name, sizeof fig->name, "synthetic");
    snprintf(fig->title, sizeof fig->title, "synthetic replicas");
    snprintf(fig->layout, sizeof fig->layout, "1,3");
    rp_group *g = &fig->groups[fig->ngroups++];
    snprintf(g->name, sizeof g->name, "main");
    for (int i = 0; i < nruns; ++i) g->runs[g->nruns++] = i;
    set_panel(&fig->panels[0], "n6r");
    set_panel(&fig->panels[1], "transform");
    snprintf(fig->panels[1].fit, sizeof fig->panels[1].fit, "two");
    set_panel(&fig->panels[2], "pdf");
    fig->npanels = 3;
    ctx.figures = fig;
    ctx.nfigures = 1;
    int rc = rp_make_figure(&ctx, fig);
    if (rc) fprintf(stderr, "figure: %s\n", fig->problem);
    assert_int_equal(rc, 0);
}

/* The clustering diagram over the same runs (one point, phi = 0.1, eta = 0.8). */
static void make_phase_figure(rp_run *runs, int nruns, const char *out, rp_figure *fig)
{
    static grains_reproduce_options opt;
    memset(&opt, 0, sizeof opt);
    opt.out_dir = out;
    rp_context ctx = {.opt = &opt, .runs = runs, .nruns = nruns};
    memset(fig, 0, sizeof *fig);
    snprintf(fig->name, sizeof fig->name, "synthetic");
    snprintf(fig->layout, sizeof fig->layout, "1,1");
    rp_group *g = &fig->groups[fig->ngroups++];
    snprintf(g->name, sizeof g->name, "main");
    for (int i = 0; i < nruns; ++i) g->runs[g->nruns++] = i;
    set_panel(&fig->panels[0], "phase");
    fig->npanels = 1;
    ctx.figures = fig;
    ctx.nfigures = 1;
    assert_int_equal(rp_make_figure(&ctx, fig), 0);
}

/* The data rows of a figure table: columns x, y, sem, replicas, sd, count. */
typedef struct row {
    double x, y, sem, replicas, sd, count;
} row;

static int read_rows(const char *out, const char *name, row *rows, int max, char **header)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/figures/synthetic/data/%s", out, name);
    char *text = ts_read_file(path, NULL);
    assert_non_null(text);
    int n = 0;
    for (char *save = NULL, *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        if (line[0] == '#') continue;
        row *r = &rows[n];
        assert_int_equal(sscanf(line, "%lf\t%lf\t%lf\t%lf\t%lf\t%lf", &r->x, &r->y, &r->sem, &r->replicas, &r->sd,
                                &r->count),
                         6);
        if (++n == max) break;
    }
    free(text);
    if (header) *header = ts_read_file(path, NULL); /* the whole file, for its comment lines */
    return n;
}

static void free_runs(rp_run *runs, int n)
{
    for (int i = 0; i < n; ++i) {
        cJSON_Delete(runs[i].summary);
        cJSON_Delete(runs[i].analysis);
    }
}

static void mean_and_sem_over_three_replicas(void **state)
{
    (void)state;
    const char *root = ts_tmpdir("curves3");
    rp_run runs[NREP];
    for (int k = 0; k < NREP; ++k) make_replica(&runs[k], root, k);
    rp_figure fig;
    make_figure(runs, NREP, root, &fig);

    row rows[64];
    /* n6r: the same bins, matched exactly */
    int n = read_rows(root, "a_main_0.tsv", rows, 64, NULL);
    assert_int_equal(n, 3);
    const double count[3] = {150, 90, 60}; /* 50 + 40 + 60, ... */
    const double mean[3] = {.5, .3, .2}, sem[3] = {0.1 / sqrt(3.0), 0.1 / sqrt(3.0), 0};
    for (int j = 0; j < 3; ++j) {
        assert_double_equal(rows[j].x, j, 1e-12);
        assert_double_equal(rows[j].y, mean[j], 1e-9);
        assert_double_equal(rows[j].sem, sem[j], 1e-6);
        assert_double_equal(rows[j].sd, sem[j] * sqrt(3.0), 1e-6);
        assert_double_equal(rows[j].replicas, 3, 0);
        assert_double_equal(rows[j].count, count[j], 1e-9);
    }

    /* transform: replica 0's grid u = 0.1 .. 1.0; u = 0.1 lies below replica 1's first
     * bin (0.11) and 1.0 above replica 2's last (0.9); 0.4 and 0.5 fall in replica 2's
     * gap (0.36 .. 0.54, two bin widths). Left: u = 0.2, 0.3, 0.6, 0.7, 0.8, 0.9, where
     * y = 2 - u (the mean of 2.3 - u, 2 - u, 1.7 - u), s.e. 0.3/sqrt(3), x = ln u. */
    char *header = NULL;
    n = read_rows(root, "b_main_0.tsv", rows, 64, &header);
    const double expect_u[] = {0.2, 0.3, 0.6, 0.7, 0.8, 0.9};
    assert_int_equal(n, 6);
    for (int j = 0; j < n; ++j) {
        assert_double_equal(rows[j].x, log(expect_u[j]), 1e-9);
        assert_double_equal(rows[j].y, 2 - expect_u[j], 1e-9);
        assert_double_equal(rows[j].sem, SEM3, 1e-6);
        assert_double_equal(rows[j].count, 600, 1e-6);
    }
    assert_non_null(strstr(header, "standard error over the replicas"));
    assert_non_null(strstr(header, "replica0 replica1 replica2"));
    free(header);

    /* the fit: the mean of the replicas' lines where all three are fitted, u = 0.2 .. 0.8 */
    n = read_rows(root, "b_main_0_fit.tsv", rows, 64, NULL);
    assert_int_equal(n, 13); /* replica 0's fit grid, step 0.045, inside [0.2, 0.8] */
    for (int j = 0; j < n; ++j) {
        double uu = exp(rows[j].x);
        assert_true(uu >= 0.2 - 1e-9 && uu <= 0.8 + 1e-9);
        assert_double_equal(rows[j].y, 3 - uu, 1e-9);
        assert_double_equal(rows[j].sem, SEM3, 1e-6);
    }

    /* pdf: zeros count in the mean; a bin is drawn when the replicas' counts sum to 3
     * per replica: u = -0.2 (0 + 4 + 2 = 6 < 9) is not, u = 0.2 (2 + 0 + 7 = 9) is, with
     * P = (0.1 + 0 + 0.35)/3 = 0.15 and s = sqrt(0.0325) */
    n = read_rows(root, "c_main_0.tsv", rows, 64, NULL);
    assert_int_equal(n, 4);
    assert_double_equal(rows[0].x, -0.1, 1e-12);
    assert_double_equal(rows[3].x, 0.2, 1e-12);
    assert_double_equal(rows[3].y, 0.15, 1e-12);
    assert_double_equal(rows[3].sd, sqrt(0.0325), 1e-6);
    assert_double_equal(rows[3].sem, sqrt(0.0325 / 3), 1e-6);
    assert_double_equal(rows[1].sem, 0, 1e-12); /* u = 0: 20 counts in every replica */

    /* the script draws error bars from column 3, the caption says so */
    char path[4096];
    snprintf(path, sizeof path, "%s/figures/synthetic/synthetic_plot.gp", root);
    char *script = ts_read_file(path, NULL);
    assert_non_null(script);
    assert_non_null(strstr(script, "'data/b_main_0.tsv' using 1:2:3 with yerrorbars"));
    assert_non_null(strstr(script, "'data/b_main_0_fit.tsv' using 1:2 with lines"));
    assert_null(strstr(script, "1 replica"));
    free(script);
    assert_non_null(strstr(fig.replica_note, "mean over the 3 independent replicas"));
    assert_non_null(strstr(fig.replica_note, "standard error over those replicas"));
    assert_non_null(strstr(fig.replica_note, "Dashed lines"));
    free_runs(runs, NREP);
}

/* One finished replica: the legend, the table and the caption say so, and no error
 * bar is drawn (its sem column is nan, not 0). A second replica that failed is named
 * among the figure's problems. */
static void one_replica_says_so(void **state)
{
    (void)state;
    const char *root = ts_tmpdir("curves1");
    rp_run runs[2];
    make_replica(&runs[0], root, 0);
    make_replica(&runs[1], root, 1);
    runs[1].state = RP_FAILED;
    rp_figure fig;
    make_figure(runs, 2, root, &fig);

    char path[4096];
    snprintf(path, sizeof path, "%s/figures/synthetic/synthetic_plot.gp", root);
    char *script = ts_read_file(path, NULL);
    assert_non_null(script);
    assert_null(strstr(script, "yerror"));
    assert_non_null(strstr(script, "(1 replica: no error bars)"));
    free(script);

    row rows[64];
    char *header = NULL;
    int n = read_rows(root, "b_main_0.tsv", rows, 64, &header);
    assert_int_equal(n, 10); /* its own grid, every bin */
    for (int j = 0; j < n; ++j) {
        assert_true(isnan(rows[j].sem));
        assert_true(isnan(rows[j].sd));
        assert_double_equal(rows[j].replicas, 1, 0);
        assert_double_equal(rows[j].y, 2 - 0.1 * (j + 1), 1e-9);
    }
    assert_non_null(strstr(header, "ONE replica"));
    free(header);
    assert_non_null(strstr(fig.replica_note, "has no error bars"));
    assert_non_null(strstr(fig.problem, "1 of 2 replicas failed"));
    free_runs(runs, 2);
}

/* rp_mean_over_replicas alone: exact matching (max_gap 0) skips a bin a replica lacks. */
static void exact_bins_need_every_replica(void **state)
{
    (void)state;
    double x0[] = {0, 1, 2, 3}, y0[] = {1, 2, 3, 4}, c0[] = {1, 1, 1, 1};
    double x1[] = {0, 2, 3}, y1[] = {3, 5, 8}, c1[] = {1, 1, 1};
    rp_series s[2] = {{x0, y0, c0, 4}, {x1, y1, c1, 3}};
    rp_mean_series m;
    assert_int_equal(rp_mean_over_replicas(s, 2, 0, &m), 0);
    assert_int_equal((int)m.n, 3);
    const double ex[] = {0, 2, 3}, ey[] = {2, 4, 6}, esem[] = {1, 1, 2}; /* two values a, b: s.e. |a - b|/2 */
    for (size_t j = 0; j < m.n; ++j) {
        assert_double_equal(m.x[j], ex[j], 0);
        assert_double_equal(m.y[j], ey[j], 1e-12);
        assert_double_equal(m.sem[j], esem[j], 1e-12);
        assert_double_equal(m.count[j], 2, 0);
    }
    rp_mean_series_free(&m);
}

/* The diagram's symbol is the class most replicas have (2 of 3 "gas beside a cluster"),
 * its colour the mean dense fraction (0.1 + 0.4 + 0.5)/3 with s = sqrt(0.0866667/2). */
/* Links planted where gnuplot's outputs go (issue 28): the log, the PNG and the PDF are
 * written to grains' own temporaries and renamed over the links; the files the links
 * point at are never touched. */
static void planted_links_in_the_figure_folder_are_not_followed(void **state)
{
    (void)state;
    const char *root = ts_tmpdir("curveslinks");
    rp_run runs[NREP];
    for (int k = 0; k < NREP; ++k) make_replica(&runs[k], root, k);
    char dir[4096], victim[4200], link[4200];
    snprintf(dir, sizeof dir, "%s/figures/synthetic", root);
    char cmd[4300];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    assert_int_equal(system(cmd), 0);
    const char *names[] = {"gnuplot.log", "synthetic.png", "synthetic.pdf"};
    for (int k = 0; k < 3; ++k) {
        snprintf(victim, sizeof victim, "%s/victim%d", root, k);
        FILE *f = fopen(victim, "w");
        assert_non_null(f);
        fputs("precious\n", f);
        fclose(f);
        snprintf(link, sizeof link, "%s/%s", dir, names[k]);
        assert_int_equal(symlink(victim, link), 0);
    }
    rp_figure fig;
    make_figure(runs, NREP, root, &fig);
    for (int k = 0; k < 3; ++k) {
        snprintf(victim, sizeof victim, "%s/victim%d", root, k);
        char *text = ts_read_file(victim, NULL);
        assert_non_null(text);
        if (strcmp(text, "precious\n")) fail_msg("%s was written through the link %s", victim, names[k]);
        free(text);
        snprintf(link, sizeof link, "%s/%s", dir, names[k]);
        struct stat st;
        assert_int_equal(lstat(link, &st), 0);
        if (!S_ISREG(st.st_mode)) fail_msg("%s is not a regular file of grains", link);
        if (k > 0) assert_true(st.st_size > 0);
    }
    free_runs(runs, NREP);
    ts_rmtree(root);
}

static void phase_point_is_the_majority_of_replicas(void **state)
{
    (void)state;
    const char *root = ts_tmpdir("curves_phase");
    rp_run runs[NREP];
    for (int k = 0; k < NREP; ++k) make_replica(&runs[k], root, k);
    rp_figure fig;
    make_phase_figure(runs, NREP, root, &fig);
    char path[4096];
    snprintf(path, sizeof path, "%s/figures/synthetic/data/phase_mixed.tsv", root);
    char *text = ts_read_file(path, NULL);
    assert_non_null(text);
    const char *line = text;
    while (line && *line == '#') line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL;
    assert_non_null(line);
    double phi, eta, f[7], dense_sem;
    char cls[64], votes[16];
    int bimodal, replicas;
    assert_int_equal(sscanf(line, "%lf\t%lf\t\"%63[^\"]\"\t%lf\t%lf\t%lf\t%lf\t%lf\t%lf\t%d\t%lf\t%d\t%15s\t%lf", &phi,
                            &eta, cls, &f[0], &f[1], &f[2], &f[3], &f[4], &f[5], &bimodal, &f[6], &replicas, votes,
                            &dense_sem),
                     14);
    assert_string_equal(cls, "gas beside a cluster");
    assert_string_equal(votes, "2/3");
    assert_int_equal(replicas, 3);
    assert_double_equal(f[2], 1.0 / 3.0, 1e-4);
    assert_double_equal(dense_sem, sqrt(0.26 / 3.0 / 2.0 / 3.0), 1e-4);
    free(text);
    snprintf(path, sizeof path, "%s/figures/synthetic/data/phase_gas.tsv", root);
    text = ts_read_file(path, NULL);
    assert_non_null(text);
    assert_null(strstr(text, "uniform gas")); /* the minority class draws no symbol */
    free(text);
    assert_non_null(strstr(fig.replica_note, "most of its replicas"));
    free_runs(runs, NREP);
}

/* The pdf panels read a run's distribution from its data.h5 when the workspace keeps
 * no pdf.tsv: the same bins, u and P as the table `grains analyze` writes (printed with
 * 10 digits), for the whole system and a ring. */
static void pdf_from_data_file_is_the_pdf_table(void **state)
{
    (void)state;
    const char *root = ts_tmpdir("curves_pdf_h5");
    char dir[4096], path[4200];
    snprintf(dir, sizeof dir, "%s/run", root);
    assert_int_equal(mkdir(dir, 0777), 0);
    snprintf(path, sizeof path, "%s/data.h5", dir);
    grains_histogram whole, ring;
    assert_int_equal(grains_histogram_init(&whole, -5.0, 5.0, 2000), 0);
    assert_int_equal(grains_histogram_init(&ring, -5.0, 5.0, 2000), 0);
    uint64_t x = 12345;
    for (int k = 0; k < 200000; ++k) {
        /* a sum of uniforms: bell-shaped, a few empty tail bins */
        double v = 0;
        for (int j = 0; j < 4; ++j) {
            x = x * 6364136223846793005ull + 1442695040888963407ull;
            v += (double)(x >> 11) / 9007199254740992.0 - 0.5;
        }
        grains_histogram_add(&whole, 0.7 * v);
        if (k % 3 == 0) grains_histogram_add(&ring, 0.5 * v);
    }
    hid_t f = grains_h5_create(path);
    assert_true(f >= 0);
    int rc = grains_h5_write_histogram(f, "velocity/histogram", &whole);
    rc |= grains_h5_write_histogram(f, "velocity/rings/2", &ring);
    char err[512] = "";
    assert_int_equal(grains_h5_commit(f, rc == 0, path, err, sizeof err), 0);
    assert_int_equal(grains_analyze_dir(dir, NULL, NULL, err, sizeof err), 0);
    for (int r = -1; r <= 2; r += 3) {
        rp_series table, fromh5;
        if (r < 0) snprintf(path, sizeof path, "%s/pdf.tsv", dir);
        else snprintf(path, sizeof path, "%s/ring%d_pdf.tsv", dir, r);
        assert_int_equal(rp_read_series(path, 2, 4, 3, &table), 0);
        assert_int_equal(rp_read_pdf_series(dir, r, &fromh5), 0);
        assert_int_equal(table.n, fromh5.n);
        assert_int_equal(table.n, 2000);
        for (size_t k = 0; k < table.n; ++k) {
            assert_double_equal(fromh5.x[k], table.x[k], 1e-9 * fmax(1, fabs(table.x[k])));
            assert_double_equal(fromh5.y[k], table.y[k], 1e-9 * fmax(1e-3, fabs(table.y[k])));
            assert_double_equal(fromh5.count[k], table.count[k], 0);
        }
        rp_series_free(&table);
        rp_series_free(&fromh5);
    }
    rp_series none;
    assert_int_equal(rp_read_pdf_series(dir, 4, &none), -1); /* no such ring in the file */
    grains_histogram_free(&whole);
    grains_histogram_free(&ring);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(mean_and_sem_over_three_replicas),
        cmocka_unit_test(one_replica_says_so),
        cmocka_unit_test(exact_bins_need_every_replica),
        cmocka_unit_test(phase_point_is_the_majority_of_replicas),
        cmocka_unit_test(planted_links_in_the_figure_folder_are_not_followed),
        cmocka_unit_test(pdf_from_data_file_is_the_pdf_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
