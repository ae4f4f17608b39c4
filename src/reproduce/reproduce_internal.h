/* Shared by the parts of `grains reproduce`: presets (figure.conf, *.spec), the
 * runs they expand to, the runner, the figures and the report. */
#ifndef GRAINS_REPRODUCE_INTERNAL_H
#define GRAINS_REPRODUCE_INTERNAL_H

#include <stddef.h>
#include <stdio.h>
#include <cjson/cJSON.h>

#include "grains/analyze.h"
#include "grains/output.h"
#include "grains/reproduce.h"

#define RP_PATH 4096
#define RP_MAX_PARAMS 32
#define RP_MAX_RUNS 1024
#define RP_MAX_GROUP_RUNS 512 /* a group of more runs is refused (was 128, cut silently) */
#define RP_MAX_GROUPS 8
#define RP_MAX_PANELS 6

typedef struct rp_param {
    char name[32];
    char value[128];
} rp_param;

typedef struct grains_sweep_spec grains_sweep_spec;

enum { RP_PENDING, RP_DONE, RP_FAILED };

typedef struct rp_run {
    char command[8]; /* run | model */
    rp_param params[RP_MAX_PARAMS];
    int nparams;
    char hash[33]; /* the sweep's run id (workspace/<id>) */
    long replica;  /* 0 .. replicas-1: runs of one point differ only in seed and replica */
    char dir[RP_PATH];
    int state, reused;
    int reanalysed; /* its analysis.json was of an older analysis version: analysed again */
    int keep_scaled; /* a panel reads its scaled_* tables (`scaled=yes`): the analysis writes them */
    double seconds;
    char error[256];
    cJSON *summary, *analysis; /* loaded once done */
} rp_run;

typedef struct rp_group {
    char name[64];
    char command[8];
    char *spec_text;             /* the sweep SPEC after the quick.* lines and --scale */
    grains_sweep_spec *spec;     /* parsed once its references are resolved */
    int has_references;
    int referenced;              /* another group of the figure names it (@name{...}:field) */
    int runs[RP_MAX_GROUP_RUNS]; /* indices into rp_context.runs, in spec order */
    int nruns;
} rp_group;

typedef struct rp_panel {
    char kind[32]; /* pdf transform n6r density v2 snapshot qlaw phase */
    char groups[4][64];
    char styles[4][16]; /* points | lines */
    int ngroups;
    char label[64];     /* parameters naming the curves ("eta", "n,phi") or "ring" */
    int ring;           /* -1 whole system, 0..4 one ring, -2 every ring as a curve */
    char fit[8];        /* transform panels: "one" or "two" draws the replicas' mean fit, "" none */
    int scaled;         /* transform panels: each sample scaled by its own sigma (scaled_transform_folded) */
    double slopes[4];
    int nslopes;
    char title[128];
    char xrange[64], yrange[64];
} rp_panel;

typedef struct rp_figure {
    char name[64];
    char paper_label[64], title[256], caption[2048], choices[2048];
    char layout[16];
    rp_group groups[RP_MAX_GROUPS];
    int ngroups;
    rp_panel panels[RP_MAX_PANELS];
    int npanels;
    int made;            /* 1 when the PNG was written */
    int scripted, curves, gnuplot_rc; /* plot.c: scripts written, curves drawn, gnuplot's status */
    char rendered_png[96]; /* a PNG drawn by render.h in the figure's folder (snapshot panels), or "" */
    char replica_note[1024]; /* how the curves use the replicas (plot.c), for the caption */
    int min_replicas, max_replicas; /* over the figure's curves (0: no replica curve) */
    int has_fits, has_snapshot, has_phase, has_qlaw;
    char problem[512];   /* why not, or which runs are missing */
} rp_figure;

typedef struct rp_context {
    const grains_reproduce_options *opt;
    rp_figure *figures;
    int nfigures;
    rp_run *runs;
    int nruns;
    double wall_seconds;
    char *paper_values; /* presets/paper_values.tsv, read and checked before any run */
    char *beyond_values; /* presets/beyond_values.tsv (optional), likewise (beyond.c) */
} rp_context;

/* preset.c */
int rp_load_figure(const char *presets_dir, const char *name, int quick, double scale, rp_figure *fig,
                   char *err, size_t errlen);
const char *rp_param_get(const rp_param *params, int n, const char *name);
/* Resolve the group's references against finished runs of the same figure, parse
 * its SPEC (the sweep's parser) and record its runs (deduplicated by id).
 * Returns 0, or -1 with a message. */
int rp_instantiate_group(rp_context *ctx, rp_figure *fig, rp_group *g, char *err, size_t errlen);
/* the analysis tables a run of group g of fig leaves out (RP_ANALYZE_SKIP_TABLES, less the
 * scaled ones when a `scaled=yes` panel reads the group) */
unsigned rp_group_skip_tables(const rp_figure *fig, const rp_group *g);
rp_group *rp_find_group(rp_figure *fig, const char *name);
/* Runs of group g whose parameters match the selector "k=v,k=v" (empty: all). */
int rp_select(const rp_context *ctx, const rp_group *g, const char *selector, int *out, int max);

void rp_free_figure(rp_figure *fig);

/* runner.c: the sweep runner on every group parsed in this pass */
int rp_execute_runs(rp_context *ctx, char *err, size_t errlen);
void rp_load_results(rp_context *ctx, rp_run *r);

/* values.c: read numbers out of the run outputs */

/* Replicas. A point is every parameter but the seed: runs of one point are independent
 * replicas. rp_group_points sorts runs[] into points (in order of first appearance):
 * point_of[i] is the point of runs[i], first[k] the index in runs[] of point k's first
 * run. Returns the number of points. */
int rp_same_point(const rp_run *a, const rp_run *b);
int rp_group_points(const rp_context *ctx, const int *runs, int nruns, int *point_of, int *first);
/* Mean and standard error of the mean, s/sqrt(n) with s the sample standard deviation
 * (divisor n-1), over the finite values; sem is NAN when fewer than 2. */
typedef struct rp_stat {
    double mean, sd, sem;
    int n;
} rp_stat;
rp_stat rp_stat_of(const double *values, int n);
/* The runs of runs[] that are replicas of runs[k] and finished (out: indices into ctx->runs). */
int rp_replicas_of(const rp_context *ctx, const int *runs, int nruns, int k, int *out, int max);
/* A numeric field (rp_json_path syntax) of "summary" or "analysis" over finished runs. */
rp_stat rp_field_stat(const rp_context *ctx, const int *runs, int nruns, const char *file, const char *path);
/* q over replicas: the mean and the s.e. over replicas; with one run its counting error. */
rp_stat rp_q_stat(const rp_context *ctx, const int *runs, int nruns, double *counting_err);

const cJSON *rp_json_path(const cJSON *root, const char *path);
double rp_json_number(const cJSON *root, const char *path);
/* q and its counting-statistics error from summary.json. */
double rp_run_q(const rp_run *r, double *err);
/* Fit ln q = a + b ln(N phi) over the points of the runs (q averaged over each
 * point's replicas, equal weights); returns the number of points used. */
int rp_fit_q_law(const rp_context *ctx, const int *runs, int nruns, double *b, double *b_err, double *a);
/* The same for ln(q g(sigma)), g Henderson's contact value at the point's phi: the
 * mean-field law with the Enskog collision rate, q g(sigma) ~ (N phi)^b, b = -1/2. */
int rp_fit_q_law_enskog(const rp_context *ctx, const int *runs, int nruns, double *b, double *b_err, double *a);
/* the same over the points with N phi <= max_nphi only (the mean field's range) */
int rp_fit_q_law_upto(const rp_context *ctx, const int *runs, int nruns, double max_nphi, double *b, double *b_err,
                      double *a);

/* A field against a parameter over the points of runs[]: the points in increasing order
 * of the parameter (at[]), each the field's mean and s.e. over its finished replicas
 * (stats[]). Returns the number of points (at most max); points whose field is not a
 * number are left out. */
int rp_trend(const rp_context *ctx, const int *runs, int nruns, const char *file, const char *path,
             const char *param, double *at, rp_stat *stats, int max);

/* Where a true/false field of analysis.json (cluster.clustered, n6r.bimodal) switches
 * with eta over runs[] (finished): each eta is judged by its replicas, true when at
 * least half of them say so; lo is the highest eta judged true (-1: none) and hi the
 * lowest eta above it judged false (2: none), with how many replicas said true there. */
typedef struct rp_transition {
    double lo, hi;
    int lo_true, lo_replicas, hi_true, hi_replicas;
} rp_transition;
rp_transition rp_find_transition(const rp_context *ctx, const int *runs, int nruns, const char *path);

/* Mean N_6r of a uniform hard-disk gas at area fraction phi to O(phi^2):
 * 32 phi + (12 sqrt(3)/pi) phi^2 (the ideal-gas 36 phi without the excluded core). */
double rp_n6r_hard_disks(double phi);

/* curves.c: a figure's curve over the replicas of its point */
typedef struct rp_series {
    double *x, *y, *count; /* count: NAN when the table has none */
    size_t n;
} rp_series;
/* Columns xcol, ycol, countcol (1-based, gnuplot's numbering; countcol 0: none) of a
 * table (lines starting with '#' skipped; rows in increasing x). 0, or -1 unreadable. */
int rp_read_series(const char *path, int xcol, int ycol, int countcol, rp_series *s);
/* The distribution of a run's velocity histogram (ring < 0: the whole system's, else
 * ring k's), read from run_dir/data.h5 and computed as `grains analyze` computes its
 * pdf.tsv (grains_vdist_from_histogram): x = u = v_x/sigma_x, y = P (maximum 1),
 * count, every bin. 0, or -1 when the file or the histogram is missing or unusable. */
int rp_read_pdf_series(const char *run_dir, int ring, rp_series *s);
/* The analysis tables `grains reproduce` does not read (grains_analyze_options
 * .skip_tables): its figures read transform_folded, fit, profiles and n6r tables, the report
 * the local_exponent tables (a cause's check, column 13 of paper_values.tsv), and
 * take the distributions straight from data.h5 (rp_read_pdf_series), so the workspace
 * keeps no table that no figure uses (`grains analyze DIR` writes them all). */
#define RP_ANALYZE_SKIP_TABLES                                                                                  \
    (GRAINS_ANALYZE_TABLE_PDF | GRAINS_ANALYZE_TABLE_TRANSFORM_POSITIVE | GRAINS_ANALYZE_TABLE_FREE_FLIGHT |     \
     GRAINS_ANALYZE_TABLE_COLLISION_LOSS | GRAINS_ANALYZE_TABLE_SCALED)
void rp_series_free(rp_series *s);
/* The mean of the local exponent (column 7 of <object>local_exponent.tsv, object "" or
 * "ringK_") over lo <= u <= hi in one analysed run folder, NaN when the table is missing
 * or the window holds no finite value: the report's `local_exponent:LO-HI` cause check. */
double rp_window_local_exponent(const char *dir, const char *object, double lo, double hi);
/* The mean over nrep replicas on the grid of reps[0]'s x: y the mean, sd the sample
 * standard deviation (divisor n - 1), sem = sd/sqrt(n) (both NAN for one replica),
 * count the replicas' counts summed. max_gap 0: a replica's value at x is its row with
 * the same x (same bins: N_6r, the annuli); max_gap > 0: linear interpolation between
 * two rows at most max_gap x its bin width apart (its own u grid: the bins are
 * 0.01 sigma at the start of the measurement, so they differ between replicas).
 * A grid point is kept only where every replica has a value. 0, or -1 out of memory. */
typedef struct rp_mean_series {
    double *x, *y, *sem, *sd, *count;
    size_t n;
    int replicas;
} rp_mean_series;
int rp_mean_over_replicas(const rp_series *reps, int nrep, double max_gap, rp_mean_series *m);
void rp_mean_series_free(rp_mean_series *m);

/* plot.c */
int rp_make_figure(rp_context *ctx, rp_figure *fig);
/* Every figure of ctx: tables and scripts one by one, then gnuplot on them --jobs at once. */
void rp_make_figures(rp_context *ctx);

/* report.c */
int rp_write_report(rp_context *ctx, char *err, size_t errlen);
/* Read presets/paper_values.tsv into ctx->paper_values and check that every row parses
 * (bad input before anything runs). 0, or -1 with a one-line message naming the file. */
int rp_read_paper_values(rp_context *ctx, char *err, size_t errlen);
/* The verdict of a statement: agrees (within twice the honest uncertainty: replica
 * s.e., fit-range systematic and the paper's reading uncertainty, in quadrature), or
 * differs, explained by a cause class of paper_values.tsv (reading, unstated-parameter,
 * theory, statistics, defect, paper-inconsistent, clustered), or differs, unexplained (no
 * class, or "unexplained"), or not evaluated. */
typedef enum rp_verdict_class { RP_AGREES, RP_EXPLAINED, RP_UNEXPLAINED, RP_NOT_EVALUATED, RP_NCLASSES } rp_verdict_class;
int rp_cause_is_known(const char *cause);

/* One row of presets/paper_values.tsv: id, figure, statement, paper value, its
 * uncertainty, kind, source, note, then (optional, appended columns) cause class,
 * reason (for an unexplained one: what was tried), evidence (a link or anchor) and the
 * command that reproduces the evidence, and a check of the cause on the row's own runs
 * ("local_exponent:LO-HI", report.c). marginal: the verdict lies within one sigma of
 * its threshold (2 sigma). */
#define RP_MAX_STATEMENTS 256
typedef struct rp_statement {
    char id[64], figure[64], statement[512], paper[64], kind[16], source[256], note[512];
    double paper_unc;
    char cause[32], reason[1024], evidence[256], command[1024], check[64];
    rp_verdict_class cls;
    int marginal;
    char ours[256], method[256], verdict[1400];
} rp_statement;
/* Parse one tab-separated line (modified in place). Returns 0, -1 if it has fewer than 7 fields. */
int rp_parse_statement(char *line, rp_statement *st);
/* The verdict text of st (st->cls set) from the comparison's detail ("by +0.3 (...)"). */
void rp_compose_verdict(const rp_statement *st, const char *detail, char *out, size_t len);
/* agrees: 1, 0 differs, -1 not evaluated */
rp_verdict_class rp_classify(int agrees, const char *cause);
const char *rp_verdict_class_name(rp_verdict_class c);

/* audit.c: what keeps the explanations honest (docs/reproduce.md, "One reading") */
/* The wall_kick of the wall-heated runs of ctx: the one reading if all use the same (into
 * out), "" if there are none; returns the number of distinct readings. */
int rp_wall_reading(const rp_context *ctx, char *out, size_t len);
/* The first wall reading other than `reading` that text names ("vector-abs", "wall_kick =
 * normal", ...), or NULL: an explanation under another reading is no explanation. */
const char *rp_names_other_reading(const char *text, const char *reading);
/* The report's sections: the one reading (top), the estimators declared in advance, and
 * the generated sensitivity table (every statement under every reading). */
void rp_reading_header(const rp_context *ctx, FILE *f);
void rp_estimators_section(FILE *f);
void rp_sensitivity_section(const rp_context *ctx, FILE *f);

/* report.c, statements.c, sections.c: the report */
/* s with <, > and & escaped for HTML */
void rp_html_text(FILE *f, const char *s);
rp_figure *rp_find_figure(rp_context *ctx, const char *name);
/* one statement's evaluation: ours, the verdict's text, the method */
typedef struct rp_statement_result {
    char ours[256], verdict[640], method[256];
    int agrees; /* 1 agrees, 0 differs, -1 not evaluated */
    double z;   /* the compared distance in sigma (its threshold is 2), NAN when none */
} rp_statement_result;

/* the value of a statement of `kind` with the given source, compared with paper +- paper_unc */
void rp_evaluate_statement(rp_context *ctx, const char *figure, const char *paper, double paper_unc, const char *kind,
                           const char *source, const char *note, rp_statement_result *res);
/* the checks of causes "clustered" and `local_exponent:LO-HI` (column 13): 1 if it holds;
 * out says what was found */
int rp_clustered_check(rp_context *ctx, const rp_statement *x, char *out, size_t len);
int rp_local_exponent_check(rp_context *ctx, const rp_statement *x, char *out, size_t len);
void rp_collapse_section(rp_context *ctx, FILE *f);
void rp_figure_statistics(rp_context *ctx, const rp_figure *fig, FILE *f);
void rp_n6r_section(rp_context *ctx, FILE *f);
void rp_readings_section(rp_context *ctx, FILE *f);

/* beyond.c: the section "Beyond the paper" (docs/reproduce.md), presets/beyond_values.tsv.
 * Columns: id, figure, statement, source (the paper or docs/theory.md), ours
 * (group{k=v}@summary|analysis:path), theory (the same, or a number), theory kind (what the
 * theory is: "Boltzmann (DSMC)", "Maxwellian", ...), tolerance ("3%" of the theory's value,
 * or an absolute "0.05"), then optional note, cause class and reason. */
typedef struct rp_beyond_row {
    char id[64], figure[64], statement[512], source[512], ours[256], theory[256], theory_kind[128];
    double tol;
    int tol_relative;
    char note[512], cause[32], reason[1024];
} rp_beyond_row;
/* 0; -1 fewer than 8 fields, -2 bad tolerance, -3 bad reference, -4 unknown cause (line modified in place) */
int rp_parse_beyond_row(char *line, rp_beyond_row *row);
/* Read and check every row into ctx->beyond_values (absent file: nothing, 0); -1 with a message. */
int rp_read_beyond_values(rp_context *ctx, char *err, size_t errlen);
/* agrees when |ours - theory| <= tol (tol x |theory| if relative), or <= tol + 2 sigma
 * (sigma = the two s.e. in quadrature; then *marginal, as when 2 sigma > tol); else differs
 * (class from cause, rp_classify). out: the verdict's detail. */
rp_verdict_class rp_beyond_verdict(double ours, double ours_se, double theory, double theory_se, double tol,
                                   int relative, const char *cause, int *marginal, char *out, size_t len);
int rp_is_beyond_figure(const rp_context *ctx, const char *figure);
/* The counts line (top of the report) and the section with its table (and tsv_path, the
 * same table; NULL: none). Nothing when there are no rows. 0, or -1 when the tsv failed. */
void rp_beyond_counts(rp_context *ctx, FILE *f);
int rp_beyond_section(rp_context *ctx, FILE *f, const char *tsv_path);

/* util */
int rp_mkdirs(const char *path);
int rp_copy_file(const char *from, const char *to);
/* An output file built in memory and put in place atomically when closed (grains_out):
 * NULL if it cannot be started; rp_out_close prints a one-line message and returns -1
 * when the file cannot be written (nothing is left under its name then). */
FILE *rp_out_open(grains_out *o, const char *path);
int rp_out_close(grains_out *o);
char *rp_read_text(const char *path);
/* The rows of a statements table (paper_values.tsv, beyond_values.tsv): every line of text
 * that is neither empty nor a '#' comment, copied NUL-terminated (at most 4095 bytes) and
 * given to row, which returns 0 or writes why it is bad; at most RP_MAX_STATEMENTS rows.
 * 0, or -1 with "path:line: why" (or the line's length, or the count) in err. */
typedef int (*rp_row_check)(char *line, void *arg, char *why, size_t whylen);
int rp_check_table_rows(const char *path, const char *text, rp_row_check row, void *arg, char *err, size_t errlen);

#endif
