/* grains reproduce end to end at tiny statistics: one figure (the model against
 * q, cheap) makes its PNG, tables and report entry; the report's numbers come from
 * the run outputs (editing a finished run's analysis.json changes the report on a
 * rerun, which reuses the runs); bad input exits 2 and writes nothing. */
#include "test_support.h"

#include <hdf5.h>

#include "grains/analyze.h"
#include "../../src/reproduce/reproduce_internal.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PRESETS GRAINS_SOURCE_DIR "/presets"

static char command[8192];

static int reproduce(const char *out, const char *extra, char *err, size_t errlen)
{
    snprintf(command, sizeof command,
             "reproduce --presets %s --figure diff_f --quick --scale 0.1 --jobs 2 --quiet %s --out %s", PRESETS, extra,
             out);
    return ts_run_cli(command, err, errlen);
}

/* The report's row for a statement id, from report/values.tsv (static storage). */
static const char *report_row(const char *out, const char *id)
{
    static char row[4096];
    char path[4096];
    snprintf(path, sizeof path, "%s/report/values.tsv", out);
    char *text = ts_read_file(path, NULL);
    if (!text) return NULL;
    const char *found = NULL;
    size_t idlen = strlen(id);
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n"))
        if (!strncmp(line, id, idlen) && line[idlen] == '\t') {
            snprintf(row, sizeof row, "%s", line);
            found = row;
        }
    free(text);
    return found;
}

/* The workspace folder of replica `replica` of the model run with H = 100 (q = 50). */
static int find_run(const char *out, double H, int replica, char *dir, size_t len)
{
    char ws[4096];
    snprintf(ws, sizeof ws, "%s/workspace", out);
    DIR *d = opendir(ws);
    if (!d) return -1;
    struct dirent *e;
    int found = -1;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char run[4352];
        snprintf(run, sizeof run, "%s/%s", ws, e->d_name);
        cJSON *sp = ts_read_json(run, "statepoint.json");
        if (sp && ts_json_number(sp, "H") == H && ts_json_number(sp, "replica") == replica) {
            snprintf(dir, len, "%.4000s", run);
            found = 0;
        }
        cJSON_Delete(sp);
    }
    closedir(d);
    return found;
}

/* Overwrite numbers of a run's analysis.json (version: its analysis_version; 0 keeps it). */
static void edit_analysis_version(const char *run, double alpha, double alpha_err, double alpha_sys, int version)
{
    cJSON *analysis = ts_read_json(run, "analysis.json");
    assert_non_null(analysis);
    cJSON_ReplaceItemInObject(analysis, "alpha", cJSON_CreateNumber(alpha));
    cJSON_ReplaceItemInObject(analysis, "alpha_err", cJSON_CreateNumber(alpha_err));
    cJSON_ReplaceItemInObject(analysis, "alpha_sys", cJSON_CreateNumber(alpha_sys));
    if (version) cJSON_ReplaceItemInObject(analysis, "analysis_version", cJSON_CreateNumber(version));
    char *text = cJSON_Print(analysis);
    cJSON_Delete(analysis);
    char path[4200];
    snprintf(path, sizeof path, "%.4000s/analysis.json", run);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    free(text);
}

static void edit_analysis(const char *run, double alpha, double alpha_err, double alpha_sys)
{
    edit_analysis_version(run, alpha, alpha_err, alpha_sys, 0);
}

/* Overwrite a run's two-regime verdict and exponents (no fit-range systematic). */
static void edit_regimes(const char *run, const char *verdict, double alpha_1, double alpha_2)
{
    cJSON *analysis = ts_read_json(run, "analysis.json");
    assert_non_null(analysis);
    cJSON_ReplaceItemInObject(analysis, "verdict", cJSON_CreateString(verdict));
    cJSON_ReplaceItemInObject(analysis, "alpha_1", cJSON_CreateNumber(alpha_1));
    cJSON_ReplaceItemInObject(analysis, "alpha_2", cJSON_CreateNumber(alpha_2));
    cJSON_ReplaceItemInObject(analysis, "alpha_1_sys", cJSON_CreateNumber(0.0));
    cJSON_ReplaceItemInObject(analysis, "alpha_2_sys", cJSON_CreateNumber(0.0));
    char *text = cJSON_Print(analysis);
    cJSON_Delete(analysis);
    char path[4200];
    snprintf(path, sizeof path, "%.4000s/analysis.json", run);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    free(text);
}

/* The summary counts at the top of index.html are the classes of values.tsv's rows. */
static void check_counts(const char *out)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/report/index.html", out);
    char *html = ts_read_file(path, NULL);
    assert_non_null(html);
    const char *summary = strstr(html, "statements:</b> ");
    assert_non_null(summary);
    int n[4] = {-1, -1, -1, -1};
    assert_int_equal(sscanf(summary, "statements:</b> %d agree, %d differ (explained), %d differ (unexplained), %d not "
                                     "evaluated", &n[0], &n[1], &n[2], &n[3]), 4);
    /* before the table */
    assert_true(summary < strstr(html, "<table>"));
    free(html);
    snprintf(path, sizeof path, "%s/report/values.tsv", out);
    char *text = ts_read_file(path, NULL);
    assert_non_null(text);
    int rows[4] = {0};
    const char *names[4] = {"\tagrees\t", "\tdiffers, explained\t", "\tdiffers, unexplained\t", "\tnot evaluated\t"};
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '#') continue;
        int matched = 0;
        for (int k = 0; k < 4; ++k)
            if (strstr(line, names[k])) { ++rows[k]; ++matched; }
        assert_int_equal(matched, 1);
    }
    free(text);
    for (int k = 0; k < 4; ++k) assert_int_equal(rows[k], n[k]);
    assert_true(n[0] + n[1] + n[2] + n[3] > 50); /* every statement of paper_values.tsv */
}

static void end_to_end_and_values_from_runs(void **state)
{
    (void)state;
    const char *out = ts_tmpdir("reproduce");
    char err[4096];
    int rc = reproduce(out, "", err, sizeof err);
    if (rc != 0) fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
    char path[4096];
    const char *files[] = {"figures/diff_f/diff_f.png", "figures/diff_f/diff_f.pdf", "figures/diff_f/diff_f.gp",
                           "figures/diff_f/diff_f_plot.gp", "figures/diff_f/data/b_main_0.tsv",
                           "figures/diff_f/data/a_main_12.tsv", "report/index.html", "report/values.tsv",
                           /* each group's sweep tables, kept apart */
                           "figures/diff_f/runs/main.results.tsv", "figures/diff_f/runs/main.summary.tsv"};
    for (size_t k = 0; k < sizeof files / sizeof *files; ++k) {
        snprintf(path, sizeof path, "%s/%s", out, files[k]);
        if (!ts_exists(path)) fprintf(stderr, "missing %s\n", path);
        assert_true(ts_exists(path));
    }
    /* the legend names each model curve by its q: the spec gives H and C, so q is
     * the resolved parameter of the run's summary.json (it read "q = ?") */
    snprintf(path, sizeof path, "%s/figures/diff_f/diff_f_plot.gp", out);
    char *script = ts_read_file(path, NULL);
    assert_non_null(script);
    const char *titles[] = {"title \"q = 50\"", "title \"q = 5\"", "title \"q = 1\"", "title \"q = 0.5\"",
                            "title \"q = 0.05\"", "title \"q = 0.005\"", "title \"q = 0.0005\""};
    for (size_t k = 0; k < sizeof titles / sizeof *titles; ++k) {
        if (!strstr(script, titles[k])) fprintf(stderr, "the plot script lacks %s\n", titles[k]);
        assert_non_null(strstr(script, titles[k]));
    }
    assert_null(strstr(script, "= ?"));
    /* error bars from the replicas (column 3 of the figure table), a dense curve marked
     * at every s-th row: the smallest s that leaves at most 150 marks */
    const char *b0 = strstr(script, "'data/b_main_0.tsv' ");
    assert_non_null(b0);
    b0 += strlen("'data/b_main_0.tsv' ");
    if (!strncmp(b0, "every ", 6)) b0 = strchr(b0 + 6, ' ') + 1; /* "every S::F " */
    assert_true(!strncmp(b0, "using 1:2:3 with yerrorbars", 27));
    const char *pdf_mark = strstr(script, "'data/a_main_0.tsv' every ");
    assert_non_null(pdf_mark); /* the pdf panel's curve: a bin every 0.01 sigma */
    int step = 0, offset = -1;
    assert_int_equal(sscanf(pdf_mark, "'data/a_main_0.tsv' every %d::%d ", &step, &offset), 2);
    snprintf(path, sizeof path, "%s/figures/diff_f/data/a_main_0.tsv", out);
    char *pdf_table = ts_read_file(path, NULL);
    assert_non_null(pdf_table);
    int table_rows = 0;
    for (const char *q = pdf_table; q && *q; q = strchr(q, '\n') ? strchr(q, '\n') + 1 : NULL)
        table_rows += *q != '#' && *q != '\n';
    free(pdf_table);
    if (!(table_rows > 150 && step >= 2 && (table_rows + step - 1) / step <= 150 &&
          (table_rows + step - 2) / (step - 1) > 150 && offset >= 0 && offset < step))
        fail_msg("a_main_0.tsv: %d rows marked every %d::%d", table_rows, step, offset);
    free(script);
    /* the figure plots one curve per point, the mean over its replicas: 7 curves, not 14 */
    snprintf(path, sizeof path, "%s/figures/diff_f/data/b_main_1.tsv", out);
    assert_false(ts_exists(path));
    snprintf(path, sizeof path, "%s/figures/diff_f/data/b_main_0.tsv", out);
    char *curve = ts_read_file(path, NULL);
    assert_non_null(curve);
    assert_non_null(strstr(curve, "the mean over 2 independent replicas"));
    assert_non_null(strstr(curve, "\ty_sem\treplicas\t"));
    free(curve);
    /* no top-level table that would hold only the last group's runs */
    snprintf(path, sizeof path, "%s/results.tsv", out);
    assert_false(ts_exists(path));
    snprintf(path, sizeof path, "%s/report/index.html", out);
    char *html = ts_read_file(path, NULL);
    assert_non_null(html);
    assert_non_null(strstr(html, "quick run"));
    assert_non_null(strstr(html, "figures/diff_f/diff_f.png"));
    assert_non_null(strstr(html, "fig:diff_f"));
    free(html);
    check_counts(out);

    /* the report's alpha at q = 50 is the mean over that point's two replicas */
    char run0[4096], run1[4096];
    assert_int_equal(find_run(out, 100, 0, run0, sizeof run0), 0);
    assert_int_equal(find_run(out, 100, 1, run1, sizeof run1), 0);
    cJSON *a0 = ts_read_json(run0, "analysis.json"), *a1 = ts_read_json(run1, "analysis.json");
    assert_non_null(a0);
    assert_non_null(a1);
    double alpha = 0.5 * (ts_json_number(a0, "alpha") + ts_json_number(a1, "alpha"));
    cJSON_Delete(a0);
    cJSON_Delete(a1);
    assert_true(isfinite(alpha));
    const char *row = report_row(out, "model_gaussian_q50");
    assert_non_null(row);
    char expect[128];
    snprintf(expect, sizeof expect, "\t%.3g ± ", alpha);
    if (!strstr(row, expect)) fprintf(stderr, "row '%s' lacks '%s'\n", row, expect);
    assert_non_null(strstr(row, expect));
    assert_non_null(strstr(row, "mean ± s.e. over 2 replicas"));

    /* edit the finished runs (alpha 1.2 and 1.3: mean 1.25, s.e. 0.05; no fit-range
     * systematic); the rerun reuses them and the report follows */
    edit_analysis(run0, 1.2, 0.01, 0.0);
    edit_analysis(run1, 1.3, 0.01, 0.0);
    assert_int_equal(reproduce(out, "", err, sizeof err), 0);
    row = report_row(out, "model_gaussian_q50");
    assert_non_null(row);
    if (!strstr(row, "\t1.25 ± 0.05\t")) fprintf(stderr, "row '%s'\n", row);
    assert_non_null(strstr(row, "\t1.25 ± 0.05\t"));
    /* against the paper's 2.0 ± 0.1: 0.75 / sqrt(0.05^2 + 0.1^2) = 6.7 sigma */
    assert_non_null(strstr(row, "differs, explained (theory): the exact steady kurtosis"));
    assert_non_null(strstr(row, " — by -0.75 (-38%, 6.7 σ)\tdiffers, explained\ttheory\t"));
    cJSON *again = ts_read_json(run0, "analysis.json");
    assert_true(ts_json_number(again, "alpha") == 1.2); /* reused, not rerun */
    cJSON_Delete(again);
    /* within twice the combined uncertainty it agrees: 1.85 +- 0.05 against 2.0 +- 0.1 */
    edit_analysis(run0, 1.8, 0.01, 0.0);
    edit_analysis(run1, 1.9, 0.01, 0.0);
    assert_int_equal(reproduce(out, "", err, sizeof err), 0);
    row = report_row(out, "model_gaussian_q50");
    /* 0.15 / sqrt(0.05^2 + 0.1^2) = 1.3 sigma: within one sigma of the 2 sigma threshold, marginal */
    if (!strstr(row, "\t1.85 ± 0.05\tagrees [marginal: 1.3 σ, threshold 2 σ]\tagrees\t")) fprintf(stderr, "row '%s'\n", row);
    assert_non_null(strstr(row, "\t1.85 ± 0.05\tagrees [marginal: 1.3 σ, threshold 2 σ]\tagrees\t"));
    assert_non_null(strstr(row, "\tmarginal"));
    /* "one exponent" (model_one_exponent_q50, uncertainty 0.14): both replicas say two
     * regimes with alpha_1 - alpha_2 = 0.1 and 0.2 (mean 0.15, s.e. 0.05): within
     * 2 sqrt(0.05^2 + 0.14^2) = 0.30 of none, so it agrees; with 0.5 and 0.6 (mean 0.55)
     * it does not: 0.55 / sqrt(0.05^2 + 0.14^2) = 3.7 sigma */
    edit_regimes(run0, "two regimes", 1.9, 1.8);
    edit_regimes(run1, "two regimes", 2.0, 1.8);
    assert_int_equal(reproduce(out, "", err, sizeof err), 0);
    row = report_row(out, "model_one_exponent_q50");
    assert_non_null(row);
    if (!strstr(row, "α₁ - α₂ = 0.15 ± 0.05 ± 0")) fprintf(stderr, "row '%s'\n", row);
    assert_non_null(strstr(row, "α₁ - α₂ = 0.15 ± 0.05 ± 0"));
    assert_non_null(strstr(row, "\tagrees: our crossover"));
    edit_regimes(run0, "two regimes", 2.3, 1.8);
    edit_regimes(run1, "two regimes", 2.4, 1.8);
    assert_int_equal(reproduce(out, "", err, sizeof err), 0);
    row = report_row(out, "model_one_exponent_q50");
    if (!strstr(row, "beyond the figure's reading")) fprintf(stderr, "row '%s'\n", row);
    assert_non_null(strstr(row, "(ours: two regimes, α₁ - α₂ = 0.55, beyond the figure's reading: 3.7 σ)"));
    assert_null(strstr(row, "\tagrees\t"));
    snprintf(path, sizeof path, "%s/report/index.html", out);
    html = ts_read_file(path, NULL);
    assert_non_null(strstr(html, "14 reused"));
    free(html);
    /* a finished run analysed by an older analysis version (grains/analyze.h) is analysed
     * again from its data.h5, not reused: the edited alpha is gone */
    cJSON *current = ts_read_json(run1, "analysis.json");
    assert_true(ts_json_number(current, "analysis_version") == GRAINS_ANALYSIS_VERSION);
    cJSON_Delete(current);
    edit_analysis_version(run0, 7.5, 0.01, 0.0, GRAINS_ANALYSIS_VERSION - 1);
    edit_analysis(run1, 7.5, 0.01, 0.0);
    assert_int_equal(reproduce(out, "", err, sizeof err), 0);
    cJSON *fresh = ts_read_json(run0, "analysis.json"), *kept = ts_read_json(run1, "analysis.json");
    assert_true(ts_json_number(fresh, "analysis_version") == GRAINS_ANALYSIS_VERSION);
    assert_true(ts_json_number(fresh, "alpha") != 7.5 && isfinite(ts_json_number(fresh, "alpha")));
    assert_true(ts_json_number(kept, "alpha") == 7.5); /* current version: reused */
    cJSON_Delete(fresh);
    cJSON_Delete(kept);
    check_counts(out);

    /* every run of an older analysis version: all 14 analysed again, two at a time in
     * forked children, each to the bytes the sweep's own analysis wrote (saved first);
     * one whose data.h5 is damaged fails with the child's message, the rest are kept */
    static char runs[14][4096];
    char *original[14];
    {
        char ws[4200];
        snprintf(ws, sizeof ws, "%s/workspace", out);
        DIR *d = opendir(ws);
        assert_non_null(d);
        struct dirent *e;
        int n = 0;
        while ((e = readdir(d)))
            if (e->d_name[0] != '.' && n < 14) snprintf(runs[n++], sizeof runs[0], "%.2000s/%.1000s", ws, e->d_name);
        closedir(d);
        assert_int_equal(n, 14);
    }
    for (int k = 0; k < 14; ++k) {
        snprintf(path, sizeof path, "%.4000s/analysis.json", runs[k]);
        if (!strcmp(runs[k], run1)) {
            /* edited above: analyse it afresh for its reference bytes, with the tables the
             * reproduction keeps (its analysis.json names them) */
            grains_analyze_options ao = grains_analyze_defaults();
            ao.skip_tables = RP_ANALYZE_SKIP_TABLES;
            assert_int_equal(grains_analyze_dir(runs[k], &ao, NULL, err, sizeof err), 0);
        }
        original[k] = ts_read_file(path, NULL);
        assert_non_null(original[k]);
        edit_analysis_version(runs[k], 7.5, 0.01, 0.0, GRAINS_ANALYSIS_VERSION - 1);
    }
    snprintf(command, sizeof command,
             "reproduce --presets %s --figure diff_f --quick --scale 0.1 --jobs 2 --out %s", PRESETS, out);
    assert_int_equal(ts_run_cli(command, err, sizeof err), 0);
    if (!strstr(err, "reproduce: diff_f/main: 14 finished runs analysed again")) fprintf(stderr, "%s\n", err);
    assert_non_null(strstr(err, "reproduce: diff_f/main: 14 finished runs analysed again"));
    for (int k = 0; k < 14; ++k) {
        snprintf(path, sizeof path, "%.4000s/analysis.json", runs[k]);
        char *again = ts_read_file(path, NULL);
        assert_non_null(again);
        if (strcmp(again, original[k])) fprintf(stderr, "%s differs from the sweep's analysis\n", path);
        assert_string_equal(again, original[k]);
        free(again);
    }
    /* the group's sweep table is written from the runs as analysed again (it was
     * aggregated before the re-analysis and kept the edited alpha = 7.5) */
    snprintf(path, sizeof path, "%s/figures/diff_f/runs/main.results.tsv", out);
    char *table = ts_read_file(path, NULL);
    assert_non_null(table);
    assert_null(strstr(table, "\t7.5\t"));
    assert_null(strstr(table, "\t7.5\n"));
    free(table);
    for (int k = 0; k < 14; ++k) edit_analysis_version(runs[k], 7.5, 0.01, 0.0, GRAINS_ANALYSIS_VERSION - 1);
    /* a data.h5 still of its run (checksummed HDF5, the run's seed: the sweep keeps the
     * run; a file that is not HDF5 at all makes it run again) that analyze refuses */
    snprintf(path, sizeof path, "%.4000s/data.h5", runs[3]);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t h5 = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(h5 >= 0);
    assert_true(H5Ldelete(h5, "velocity/histogram", H5P_DEFAULT) >= 0);
    H5Fclose(h5);
    assert_int_equal(reproduce(out, "", err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/report/index.html", out);
    html = ts_read_file(path, NULL);
    assert_non_null(html);
    if (!strstr(html, "analysing again (older analysis version): ")) fprintf(stderr, "no failure in the report\n");
    assert_non_null(strstr(html, "analysing again (older analysis version): "));
    assert_non_null(strstr(html, "holds none of the datasets grains analyze reads")); /* a model run: nothing else */
    free(html);
    for (int k = 0; k < 14; ++k) {
        if (k != 3) {
            snprintf(path, sizeof path, "%.4000s/analysis.json", runs[k]);
            char *again = ts_read_file(path, NULL);
            assert_non_null(again);
            assert_string_equal(again, original[k]);
            free(again);
        }
        free(original[k]);
    }
    ts_rmtree(out);
}

static void bad_input_exits_2_and_writes_nothing(void **state)
{
    (void)state;
    const char *out = ts_tmpdir("reproduce-bad");
    ts_rmtree(out);
    const char *cases[] = {
        "reproduce --presets " PRESETS " --figure no_such_figure --out %s",
        "reproduce --presets " PRESETS " --bogus --out %s",
        "reproduce --presets " PRESETS " --scale -1 --out %s",
        "reproduce --presets " PRESETS " --jobs 0 --out %s",
        "reproduce --presets /nonexistent/presets --out %s",
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k) {
        char err[4096];
        snprintf(command, sizeof command, cases[k], out);
        err[0] = '\0';
        int rc = ts_run_cli(command, err, sizeof err);
        if (rc != 2) fprintf(stderr, "%s -> %d\n", command, rc);
        assert_int_equal(rc, 2);
        assert_false(ts_exists(out));
        /* one line */
        char *nl = strchr(err, '\n');
        assert_non_null(nl);
        assert_true(nl[1] == '\0');
    }
    char err[256];
    assert_int_equal(ts_run_cli("reproduce --out", err, sizeof err), 2);

    /* A group of more runs than a group holds (RP_MAX_GROUP_RUNS = 512) is refused before
     * anything runs; it was cut to its first 128 runs without a word (the full
     * clustering diagram's 216 lost its top rows). diff_f's figure with 150 points x 4
     * replicas = 600 model runs. */
    const char *presets = ts_tmpdir("reproduce-big-group");
    ts_rmtree(presets);
    char path[1024];
    snprintf(path, sizeof path, "mkdir -p %s/diff_f && cp %s/diff_f/figure.conf %s/diff_f/ && "
             "printf 'diff_f\\n' > %s/figures.list", presets, PRESETS, presets, presets);
    assert_int_equal(system(path), 0);
    snprintf(path, sizeof path, "%s/diff_f/main.spec", presets);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "command = model\nn = 50\nmeasure = 10\nreplicas = 4\neta = 0.4\n[points]\n");
    for (int k = 1; k <= 150; ++k) fprintf(f, "H = %d, C = 1\n", k);
    fclose(f);
    snprintf(command, sizeof command, "reproduce --presets %s --out %s", presets, out);
    char why[4096] = "";
    assert_int_equal(ts_run_cli(command, why, sizeof why), 2);
    assert_non_null(strstr(why, "more than 512 runs"));
    assert_false(ts_exists(out));
    ts_rmtree(presets);
}

/* A preset folder of its own (the repository's diff_f and paper_values.tsv), edited by
 * the cases below. */
static void copy_presets(const char *presets)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s' && cp -r '%s/diff_f' '%s/paper_values.tsv' '%s/' && "
             "echo diff_f > '%s/figures.list'", presets, presets, PRESETS, PRESETS, presets, presets);
    assert_int_equal(system(cmd), 0);
}

static void append(const char *path, const char *text)
{
    FILE *f = fopen(path, "a");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* Exit 2, one line naming `names` (the file) and `what`, and no --out folder. */
static void refused_before_running(const char *presets, const char *out, const char *names, const char *what)
{
    char err[4096];
    snprintf(command, sizeof command, "reproduce --presets %s --quick --scale 0.1 --jobs 2 --out %s", presets, out);
    int rc = ts_run_cli(command, err, sizeof err);
    if (rc != 2 || !strstr(err, names) || !strstr(err, what))
        fprintf(stderr, "status %d, '%s' (wanted 2 and a line naming %s and %s)\n", rc, err, names, what);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(err, names));
    assert_non_null(strstr(err, what));
    char *nl = strchr(err, '\n');
    assert_non_null(nl);
    assert_true(nl[1] == '\0');
    assert_false(ts_exists(out));
}

/* Bad presets are refused before anything runs or is written: a layout no figure can
 * have (gnuplot failed on 99999,99999 after the runs, and the command exited 0), a
 * layout with fewer cells than panels, a figures.list naming no figure, a missing,
 * unreadable or malformed paper_values.tsv (read only when the report was written). */
static void bad_presets_are_refused_before_running(void **state)
{
    (void)state;
    const char *tmp = ts_tmpdir("reproduce-presets");
    char presets[1024], out[1024], path[1200];
    snprintf(presets, sizeof presets, "%s/presets", tmp);
    snprintf(out, sizeof out, "%s/out", tmp);
    const char *layouts[] = {"99999,99999", "0,2", "1,7", "2", "1,2x", "1,1"};
    const char *why[] = {"layout '99999,99999'", "layout '0,2'", "layout '1,7'", "layout '2'", "layout '1,2x'",
                         "room for 1 panels, the figure has 2"};
    for (size_t k = 0; k < sizeof layouts / sizeof *layouts; ++k) {
        copy_presets(presets);
        snprintf(path, sizeof path, "%s/diff_f/figure.conf", presets);
        char line[64];
        snprintf(line, sizeof line, "layout = %s\n", layouts[k]);
        append(path, line);
        refused_before_running(presets, out, "diff_f/figure.conf:", why[k]);
    }
    /* figures.list with comments only, or none at all */
    copy_presets(presets);
    snprintf(path, sizeof path, "%s/figures.list", presets);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("# no figure\n\n", f);
    fclose(f);
    refused_before_running(presets, out, "figures.list", "names no figure");
    snprintf(command, sizeof command, "reproduce --presets %s --list", presets);
    assert_int_equal(ts_run_cli(command, NULL, 0), 2);
    /* paper_values.tsv: missing, not a regular file, a row of too few fields */
    copy_presets(presets);
    snprintf(path, sizeof path, "%s/paper_values.tsv", presets);
    assert_int_equal(unlink(path), 0);
    refused_before_running(presets, out, "paper_values.tsv", "cannot read");
    assert_int_equal(mkdir(path, 0700), 0);
    refused_before_running(presets, out, "paper_values.tsv", "cannot read");
    copy_presets(presets);
    append(path, "an_id\tdiff_f\ttoo few fields\n");
    refused_before_running(presets, out, "paper_values.tsv:", "fewer than 7 tab-separated fields");
    /* the copy itself is good: it runs. With a second figure of the same runs whose
     * gnuplot fails (an xrange gnuplot cannot read), both go through gnuplot at once
     * (--jobs 2): each gets its own outcome, said in the order of figures.list */
    copy_presets(presets);
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "cp -r '%s/diff_f' '%s/bad_range' && sed -i 's/^panel = transform /panel = transform "
             "xrange=[0:1:2:3] /' '%s/bad_range/figure.conf' && printf 'bad_range\\ndiff_f\\n' > '%s/figures.list'",
             presets, presets, presets, presets);
    assert_int_equal(system(cmd), 0);
    snprintf(command, sizeof command, "reproduce --presets %s --quick --scale 0.02 --jobs 2 --out %s", presets, out);
    char err[16384];
    int rc = ts_run_cli(command, err, sizeof err);
    if (rc) fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
    /* (at this tiny scale the model at q = 5e-4 has an empty curve: said too) */
    const char *bad = strstr(err, "reproduce: figure bad_range NOT made: ");
    const char *good = strstr(err, "reproduce: figure diff_f made");
    if (!bad || !good) fprintf(stderr, "%s\n", err);
    assert_non_null(bad);
    assert_non_null(good);
    assert_true(bad < good);
    const char *failed = strstr(bad, "gnuplot failed (see ");
    assert_non_null(failed);
    assert_true(failed < strchr(bad, '\n'));
    assert_null(strstr(good, "gnuplot"));
    snprintf(path, sizeof path, "%s/figures/diff_f/diff_f.png", out);
    assert_true(ts_exists(path));
    snprintf(path, sizeof path, "%s/figures/bad_range/gnuplot.log", out);
    char *log = ts_read_file(path, NULL);
    assert_non_null(log);
    assert_true(strlen(log) > 0);
    free(log);
    ts_rmtree(tmp);
}

static void list_names_every_figure(void **state)
{
    (void)state;
    const char *out = ts_tmpdir("reproduce-list");
    char path[4096];
    snprintf(path, sizeof path, "%s/list.txt", out);
    snprintf(command, sizeof command, "reproduce --presets %s --list > %s", PRESETS, path);
    assert_int_equal(ts_run_cli(command, NULL, 0), 0);
    char *text = ts_read_file(path, NULL);
    assert_non_null(text);
    const char *names[] = {"cluster", "densityhist", "uniform_phi", "uniform_eta", "profile_phi", "profile_eta",
                           "boundaryexample", "boundary2", "diffN", "rouyer", "2point", "collapse", "diff_f",
                           "diffeta", "fcompare", "clustering_diagram", "central_disc", "wall_gaussian"};
    for (size_t k = 0; k < sizeof names / sizeof *names; ++k) {
        char line[80];
        snprintf(line, sizeof line, "%s\n", names[k]);
        assert_non_null(strstr(text, line));
    }
    free(text);
    ts_rmtree(out);
}

/* Groups that other groups reference (fcompare's simulations, whose q the model group
 * reads) run first, in a pool of their own; every other group, plain or referencing,
 * then shares one pool: a plain group that nobody references (here "extra") must not
 * run beside the referenced ones with the referencing group left to run alone after
 * them (the full reproduction's fcompare/model took 63 s of 597 that way, one core
 * mostly idle). The order shows in the messages: a group's line comes just before
 * the pool that runs it, and the pool prints a line per finished run. */
static void referencing_groups_share_the_main_pool(void **state)
{
    (void)state;
    const char *tmp = ts_tmpdir("reproduce-stages");
    char presets[1024], out[1024], cmd[8192];
    snprintf(presets, sizeof presets, "%s/presets", tmp);
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && cp -r '%s/fcompare' '%s/paper_values.tsv' '%s/' && "
             "echo fcompare > '%s/figures.list' && "
             "sed 's/^eta = 0.4/eta = 0.5/' '%s/fcompare/sim_uniform.spec' > '%s/fcompare/extra.spec'",
             presets, PRESETS, PRESETS, presets, presets, presets, presets);
    assert_int_equal(system(cmd), 0);
    static char err[1 << 16];
    snprintf(command, sizeof command, "reproduce --presets %s --quick --scale 0.02 --jobs 2 --out %s", presets, out);
    int rc = ts_run_cli(command, err, sizeof err);
    if (rc != 0) fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
    const char *sims = strstr(err, "reproduce: fcompare/sim_wall:");
    const char *extra = strstr(err, "reproduce: fcompare/extra:");
    const char *model = strstr(err, "reproduce: fcompare/model:");
    assert_non_null(sims);
    assert_non_null(extra);
    assert_non_null(model);
    /* the referenced simulations ran (their pool's lines) before extra's line */
    assert_true(sims < extra);
    const char *done = strstr(sims, "runs done");
    assert_non_null(done);
    assert_true(done < extra);
    /* extra and model in one pool: no run finished between their lines */
    assert_true(extra < model);
    const char *between = strstr(extra, "runs done");
    assert_true(between == NULL || between > model);
    ts_rmtree(tmp);
}

/* A run's local_exponent.tsv with the local exponent `alpha` at u = 0.3, 0.5, 0.9 and 9 at
 * u = 2 (outside the window 0.25-1 of the check below). */
static void write_local_exponent(const char *run, double alpha)
{
    char path[4200];
    snprintf(path, sizeof path, "%.4000s/local_exponent.tsv", run);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "# u\tx=ln(u)\tcount\tbins_merged\ty\ty_err\talpha=-dy/dx\talpha_err\thalf_window\n");
    const double u[] = {0.3, 0.5, 0.9, 2.0};
    for (int k = 0; k < 4; ++k)
        fprintf(f, "%g\t%g\t100\t1\t1\t0.1\t%g\t0.1\t6\n", u[k], log(u[k]), k < 3 ? alpha : 9.0);
    fclose(f);
}

/* A cause with a check (column 13, local_exponent:LO-HI) holds only where the row's own
 * runs pass it: the replicas' mean local exponent over the window, 1.5 and 1.7 (mean 1.6,
 * s.e. 0.1), is within 2 sqrt(0.1^2 + 0.1^2) = 0.28 of a paper value of 1.8, not of 2.0;
 * ours (alpha 1.2 and 1.3) differs from both. An unknown check is refused. */
static void a_cause_check_decides_on_the_rows_runs(void **state)
{
    (void)state;
    const char *tmp = ts_tmpdir("reproduce-check");
    char presets[1024], out[1024], path[1200], err[4096];
    snprintf(presets, sizeof presets, "%s/presets", tmp);
    snprintf(out, sizeof out, "%s/out", tmp);
    copy_presets(presets);
    snprintf(path, sizeof path, "%s/paper_values.tsv", presets);
    append(path, "chk_holds\tdiff_f\tcheck\t1.8\t0.1\tvalue\tmain{H=100}@analysis:alpha\t\tdefect\tthe estimator\t\t"
                 "cmd\tlocal_exponent:0.25-1\n"
                 "chk_fails\tdiff_f\tcheck\t2.0\t0.1\tvalue\tmain{H=100}@analysis:alpha\t\tdefect\tthe estimator\t\t"
                 "cmd\tlocal_exponent:0.25-1\n");
    snprintf(command, sizeof command, "reproduce --presets %s --quick --scale 0.1 --jobs 2 --quiet --out %s", presets,
             out);
    assert_int_equal(ts_run_cli(command, err, sizeof err), 0);
    char run0[4096], run1[4096];
    assert_int_equal(find_run(out, 100, 0, run0, sizeof run0), 0);
    assert_int_equal(find_run(out, 100, 1, run1, sizeof run1), 0);
    edit_analysis(run0, 1.2, 0.01, 0.0);
    edit_analysis(run1, 1.3, 0.01, 0.0);
    write_local_exponent(run0, 1.5);
    write_local_exponent(run1, 1.7);
    assert_int_equal(ts_run_cli(command, err, sizeof err), 0);
    const char *row = report_row(out, "chk_holds");
    assert_non_null(row);
    if (!strstr(row, "within the reading")) fprintf(stderr, "row '%s'\n", row);
    assert_non_null(strstr(row, "differs, explained (defect): the estimator"));
    assert_non_null(strstr(row, "mean local exponent over u = 0.25-1 is 1.6 ± 0.1 over 2 replicas against the "
                                "paper's 1.8, within the reading (2 σ = 0.28)"));
    row = report_row(out, "chk_fails");
    assert_non_null(row);
    if (!strstr(row, "outside the reading")) fprintf(stderr, "row '%s'\n", row);
    assert_non_null(strstr(row, "differs, unexplained: cause 'defect', but diagnostic (not our value): the mean local "
                                "exponent over u = 0.25-1 is 1.6 ± 0.1 over 2 replicas against the paper's 2.0, "
                                "outside the reading"));
    assert_non_null(strstr(row, "\tdiffers, unexplained\tdefect\t"));
    check_counts(out);
    ts_rmtree(out);
    copy_presets(presets);
    append(path, "chk_bad\tdiff_f\tcheck\t1.8\t0.1\tvalue\tmain{H=100}@analysis:alpha\t\tdefect\tr\t\tcmd\t"
                 "local_exponent:1-0.5\n");
    refused_before_running(presets, out, "paper_values.tsv:", "unknown check 'local_exponent:1-0.5'");
    ts_rmtree(tmp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(end_to_end_and_values_from_runs),
        cmocka_unit_test(bad_input_exits_2_and_writes_nothing),
        cmocka_unit_test(bad_presets_are_refused_before_running),
        cmocka_unit_test(a_cause_check_decides_on_the_rows_runs),
        cmocka_unit_test(list_names_every_figure),
        cmocka_unit_test(referencing_groups_share_the_main_pool),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
