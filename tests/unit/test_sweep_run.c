/* `grains sweep` end to end: the folder layout, results.tsv and summary.tsv
 * against the runs' own summaries, a local pool and MPI ranks giving the same
 * results, adding a point leaving existing runs alone, and failed runs
 * reported, the rest completed and the failures retried by a rerun. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "grains/sweep.h"

/* 2 eta x 3 phi x 2 replicas = 12 small runs */
static const char *const twelve_runs = "# 12 small runs\n"
                                       "replicas = 2\nseed = 2024\n"
                                       "n = 50\nmeasure = 5\nequilibrate = 5\n"
                                       "eta = 0.4, 0.8\n"
                                       "phi = 0.01:0.03:0.01\n";

/* ---- helpers --------------------------------------------------------------------- */

typedef struct tsv {
    size_t ncols, nrows;
    char **header;
    char ***row;
    char *text;  /* the cells point into it */
} tsv;

static void free_tsv(tsv *t)
{
    for (size_t r = 0; r < t->nrows; ++r) free(t->row[r]);
    free(t->row);
    free(t->header);
    free(t->text);
    memset(t, 0, sizeof *t);
}

static char **split(char *line, char sep, size_t *n)
{
    size_t cap = 16;
    char **cell = malloc(cap * sizeof *cell);
    *n = 0;
    for (char *p = line;;) {
        if (*n == cap) cell = realloc(cell, (cap *= 2) * sizeof *cell);
        cell[(*n)++] = p;
        char *q = strchr(p, sep);
        if (!q) break;
        *q = '\0';
        p = q + 1;
    }
    return cell;
}

static tsv read_tsv(const char *dir, const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    char *text = ts_read_file(path, NULL);
    if (!text) fail_msg("cannot read %s", path);
    tsv t = {0};
    size_t nlines;
    char **lines = split(text, '\n', &nlines);
    if (nlines && lines[nlines - 1][0] == '\0') --nlines;
    t.header = split(lines[0], '\t', &t.ncols);
    t.nrows = nlines - 1;
    t.row = malloc((t.nrows + 1) * sizeof *t.row);
    for (size_t r = 0; r < t.nrows; ++r) {
        size_t n;
        t.row[r] = split(lines[r + 1], '\t', &n);
        if (n != t.ncols) fail_msg("%s row %zu has %zu cells, the header %zu", name, r, n, t.ncols);
    }
    free(lines);
    t.text = text; /* the cells point into it: freed by free_tsv */
    return t;
}

static long column(const tsv *t, const char *name)
{
    for (size_t c = 0; c < t->ncols; ++c)
        if (!strcmp(t->header[c], name)) return (long)c;
    return -1;
}

static double cell_number(const tsv *t, size_t r, const char *name)
{
    long c = column(t, name);
    if (c < 0) fail_msg("no column '%s'", name);
    return strtod(t->row[r][c], NULL);
}

static const char *cell(const tsv *t, size_t r, const char *name)
{
    long c = column(t, name);
    if (c < 0) fail_msg("no column '%s'", name);
    return t->row[r][c];
}

static int is_timing(const char *name)
{
    const char *leaf = strrchr(name, '.');
    leaf = leaf ? leaf + 1 : name;
    return !strcmp(leaf, "wall_seconds") || !strcmp(leaf, "events_per_second") ||
           !strcmp(leaf, "collisions_per_second");
}

/* results.tsv as text without the wall-clock columns */
static char *results_without_timing(const char *dir)
{
    tsv t = read_tsv(dir, "results.tsv");
    size_t cap = 1 << 20, o = 0;
    char *out = malloc(cap);
    for (size_t r = 0; r <= t.nrows; ++r) {
        char **cells = r == 0 ? t.header : t.row[r - 1];
        for (size_t c = 0; c < t.ncols; ++c) {
            if (is_timing(t.header[c])) continue;
            size_t len = strlen(cells[c]);
            if (o + len + 2 >= cap) out = realloc(out, cap *= 2);
            memcpy(out + o, cells[c], len);
            o += len;
            out[o++] = '\t';
        }
        out[o++] = '\n';
    }
    out[o] = '\0';
    free_tsv(&t);
    return out;
}

static char *write_spec(const char *dir, const char *name, const char *text)
{
    char *path = malloc(1024);
    snprintf(path, 1024, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return path;
}

static void run_sweep(const char *prefix, const char *spec, const char *out, const char *extra)
{
    char cmd[4096], err[8192];
    snprintf(cmd, sizeof cmd, "%s '%s' sweep '%s' --out '%s' --quiet %s", prefix, GRAINS_CLI, spec, out, extra);
    int status = system(cmd);
    (void)err;
    if (status != 0) fail_msg("'%s' failed (status %d)", cmd, status);
}

static int count_entries(const char *path)
{
    char cmd[1200];
    if (snprintf(cmd, sizeof cmd, "ls -A '%s' | wc -l", path) >= (int)sizeof cmd) return -1;
    FILE *p = popen(cmd, "r");
    int n = -1;
    if (p && fscanf(p, "%d", &n) != 1) n = -1;
    if (p) pclose(p);
    return n;
}

/* ---- the local sweep every test looks at ---------------------------------------- */

typedef struct fixture {
    char base[512], local[600];
    char *spec;
    grains_sweep_spec *parsed;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    snprintf(fx->base, sizeof fx->base, "%s", ts_tmpdir("sweep-run"));
    snprintf(fx->local, sizeof fx->local, "%s/local", fx->base);
    fx->spec = write_spec(fx->base, "twelve.spec", twelve_runs);
    char err[1024];
    if (grains_sweep_spec_parse_file(fx->spec, &fx->parsed, err, sizeof err) != 0) return -1;
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' sweep '%s' --out '%s' --jobs 2 --quiet", GRAINS_CLI, fx->spec, fx->local);
    if (system(cmd) != 0) return -1;
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    grains_sweep_spec_free(fx->parsed);
    ts_rmtree(fx->base);
    free(fx->spec);
    free(fx);
    return 0;
}

static void layout_is_signac_compatible(void **state)
{
    fixture *fx = *state;
    char path[1400];
    snprintf(path, sizeof path, "%s/workspace", fx->local);
    assert_int_equal(count_entries(path), 12);
    snprintf(path, sizeof path, "%s/.signac/config", fx->local);
    char *config = ts_read_file(path, NULL);
    assert_non_null(config);
    assert_non_null(strstr(config, "schema_version = 2"));
    free(config);
    snprintf(path, sizeof path, "%s/.sweep/tmp", fx->local);
    assert_int_equal(count_entries(path), 0);
    for (size_t k = 0; k < grains_sweep_spec_size(fx->parsed); ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(fx->parsed, k);
        char run[1400], file[1500];
        snprintf(run, sizeof run, "%s/workspace/%s", fx->local, j->id);
        snprintf(file, sizeof file, "%s/statepoint.json", run);
        char *sp = ts_read_file(file, NULL);
        snprintf(file, sizeof file, "%s/signac_statepoint.json", run);
        char *signac_sp = ts_read_file(file, NULL);
        assert_non_null(sp);
        assert_non_null(signac_sp);
        assert_string_equal(sp, signac_sp);
        char id[33];
        grains_sweep_id(sp, id);
        assert_string_equal(id, j->id); /* the folder is named by its statepoint's hash */
        /* the run used the derived seed and the statepoint's parameters */
        cJSON *s = ts_read_json(run, "summary.json");
        cJSON *p = cJSON_Parse(sp);
        assert_non_null(s);
        assert_true(ts_json_number(s, "seed") == (double)j->seed);
        assert_true(ts_json_number(p, "seed") == (double)j->seed);
        assert_true(ts_json_number(s, "parameters.eta") == ts_json_number(p, "eta"));
        assert_true(ts_json_number(s, "parameters.phi") == ts_json_number(p, "phi"));
        assert_true(ts_json_number(s, "parameters.dt") == ts_json_number(p, "dt"));
        snprintf(file, sizeof file, "%s/analysis.json", run);
        assert_true(ts_exists(file));
        snprintf(file, sizeof file, "%s/data.h5", run);
        assert_true(ts_exists(file));
        cJSON_Delete(s);
        cJSON_Delete(p);
        free(sp);
        free(signac_sp);
    }
}

static void results_tsv_holds_every_run(void **state)
{
    fixture *fx = *state;
    tsv t = read_tsv(fx->local, "results.tsv");
    assert_int_equal(t.nrows, 12);
    const char *scalars[] = {"temperature", "sigma_x", "kurtosis_x", "collisions", "heatings", "power_lost",
                             "collision_rate"};
    for (size_t r = 0; r < t.nrows; ++r) {
        const grains_sweep_job *j = grains_sweep_spec_job(fx->parsed, r); /* rows in spec order */
        assert_string_equal(cell(&t, r, "id"), j->id);
        assert_true(cell_number(&t, r, "point") == (double)j->point);
        assert_true(cell_number(&t, r, "replica") == (double)j->replica);
        char run[1400];
        snprintf(run, sizeof run, "%s/workspace/%s", fx->local, j->id);
        cJSON *s = ts_read_json(run, "summary.json");
        cJSON *a = ts_read_json(run, "analysis.json");
        cJSON *p = cJSON_Parse(j->statepoint);
        assert_true(cell_number(&t, r, "eta") == ts_json_number(p, "eta"));
        assert_true(cell_number(&t, r, "phi") == ts_json_number(p, "phi"));
        assert_true(cell_number(&t, r, "seed") == (double)j->seed);
        assert_string_equal(cell(&t, r, "drive"), "none");
        for (size_t k = 0; k < sizeof scalars / sizeof *scalars; ++k) {
            double want = ts_json_number(s, scalars[k]);
            if (isnan(want)) fail_msg("summary.json has no '%s'", scalars[k]);
            if (cell_number(&t, r, scalars[k]) != want)
                fail_msg("row %zu %s: %s in results.tsv, %.17g in summary.json", r, scalars[k],
                         cell(&t, r, scalars[k]), want);
        }
        double alpha = ts_json_number(a, "alpha");
        double in_table = cell_number(&t, r, "analysis.alpha");
        assert_true(in_table == alpha || (isnan(alpha) && isnan(in_table)));
        assert_true(cell_number(&t, r, "analysis.sigma_x") == ts_json_number(a, "sigma_x"));
        cJSON_Delete(s);
        cJSON_Delete(a);
        cJSON_Delete(p);
    }
    free_tsv(&t);
}

static void summary_tsv_means_and_errors(void **state)
{
    fixture *fx = *state;
    tsv t = read_tsv(fx->local, "summary.tsv");
    assert_int_equal(t.nrows, 6);
    assert_true(column(&t, "seed") < 0 && column(&t, "replica") < 0);
    const char *fields[] = {"temperature", "sigma_x", "collisions", "analysis.alpha"};
    for (size_t r = 0; r < t.nrows; ++r) {
        assert_true(cell_number(&t, r, "point") == (double)r);
        assert_true(cell_number(&t, r, "replicas") == 2);
        for (size_t f = 0; f < sizeof fields / sizeof *fields; ++f) {
            /* computed here from the replicas' own files */
            double x[2];
            for (int rep = 0; rep < 2; ++rep) {
                const grains_sweep_job *j = grains_sweep_spec_job(fx->parsed, 2 * r + (size_t)rep);
                assert_int_equal(j->point, r);
                char run[1400];
                snprintf(run, sizeof run, "%s/workspace/%s", fx->local, j->id);
                int from_analysis = !strncmp(fields[f], "analysis.", 9);
                cJSON *doc = ts_read_json(run, from_analysis ? "analysis.json" : "summary.json");
                x[rep] = ts_json_number(doc, from_analysis ? fields[f] + 9 : fields[f]);
                cJSON_Delete(doc);
            }
            if (isnan(x[0]) || isnan(x[1])) continue; /* a fit that failed: not averaged */
            double mean = 0.5 * (x[0] + x[1]);
            double sd = sqrt((x[0] - mean) * (x[0] - mean) + (x[1] - mean) * (x[1] - mean));
            double sem = sd / sqrt(2.0);
            char name[128];
            snprintf(name, sizeof name, "%s.mean", fields[f]);
            double got_mean = cell_number(&t, r, name);
            snprintf(name, sizeof name, "%s.sem", fields[f]);
            double got_sem = cell_number(&t, r, name);
            if (fabs(got_mean - mean) > 1e-12 * fabs(mean) || fabs(got_sem - sem) > 1e-10 * fabs(sem) + 1e-300)
                fail_msg("point %zu %s: table %.17g +- %.17g, computed %.17g +- %.17g", r, fields[f], got_mean,
                         got_sem, mean, sem);
        }
        assert_true(cell_number(&t, r, "eta") == (r < 3 ? 0.4 : 0.8));
    }
    free_tsv(&t);
}

static void mpi_ranks_give_the_local_results(void **state)
{
    fixture *fx = *state;
    if (!grains_sweep_have_mpi()) {
        printf("skipped: this build of grains has no MPI (GRAINS_MPI off or Open MPI not found)\n");
        skip();
    }
    if (system("command -v mpirun >/dev/null 2>&1") != 0) fail_msg("the build has MPI but mpirun is not on PATH");
    char mpi[700];
    snprintf(mpi, sizeof mpi, "%s/mpi", fx->base);
    run_sweep("mpirun --allow-run-as-root --oversubscribe -n 3", fx->spec, mpi, "");
    char *a = results_without_timing(fx->local), *b = results_without_timing(mpi);
    assert_string_equal(a, b);
    free(a);
    free(b);
    for (size_t k = 0; k < grains_sweep_spec_size(fx->parsed); ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(fx->parsed, k);
        char ra[1400], rb[1400];
        snprintf(ra, sizeof ra, "%s/workspace/%s", fx->local, j->id);
        snprintf(rb, sizeof rb, "%s/workspace/%s", mpi, j->id);
        char *sa = ts_summary_without_timing(ra), *sb = ts_summary_without_timing(rb);
        assert_string_equal(sa, sb);
        free(sa);
        free(sb);
    }
    snprintf(mpi, sizeof mpi, "%s/mpi/workspace", fx->base);
    assert_int_equal(count_entries(mpi), 12);
    /* --isolate: each rank forks a child per run instead of running it in itself */
    snprintf(mpi, sizeof mpi, "%s/mpi-isolated", fx->base);
    run_sweep("mpirun --allow-run-as-root --oversubscribe -n 3", fx->spec, mpi, "--isolate");
    a = results_without_timing(fx->local);
    b = results_without_timing(mpi);
    assert_string_equal(a, b);
    free(a);
    free(b);
}

static void adding_a_point_keeps_existing_runs(void **state)
{
    fixture *fx = *state;
    const char *small = "seed = 5\nanalyze = no\nn = 50\nmeasure = 5\nequilibrate = 5\neta = 0.4, 0.8\n";
    const char *large = "seed = 5\nanalyze = no\nn = 50\nmeasure = 5\nequilibrate = 5\neta = 0.4, 0.6, 0.8\n";
    char *spec_small = write_spec(fx->base, "small.spec", small);
    char *spec_large = write_spec(fx->base, "large.spec", large);
    char grow[700], fresh[700];
    snprintf(grow, sizeof grow, "%s/grow", fx->base);
    snprintf(fresh, sizeof fresh, "%s/fresh", fx->base);
    run_sweep("", spec_small, grow, "--jobs 2");
    char err[1024];
    grains_sweep_spec *s = NULL, *l = NULL;
    assert_int_equal(grains_sweep_spec_parse_file(spec_small, &s, err, sizeof err), 0);
    assert_int_equal(grains_sweep_spec_parse_file(spec_large, &l, err, sizeof err), 0);
    struct stat before[2];
    char *text[2];
    for (size_t k = 0; k < 2; ++k) {
        char file[1500];
        snprintf(file, sizeof file, "%s/workspace/%s/summary.json", grow, grains_sweep_spec_job(s, k)->id);
        assert_int_equal(stat(file, &before[k]), 0);
        text[k] = ts_read_file(file, NULL);
    }
    run_sweep("", spec_large, grow, "--jobs 2");
    run_sweep("", spec_large, fresh, "--jobs 2");
    snprintf(err, sizeof err, "%s/workspace", grow);
    assert_int_equal(count_entries(err), 3);
    for (size_t k = 0; k < 2; ++k) {
        const char *id = grains_sweep_spec_job(s, k)->id;
        char file[1500], ra[1400], rb[1400];
        snprintf(file, sizeof file, "%s/workspace/%s/summary.json", grow, id);
        struct stat after;
        assert_int_equal(stat(file, &after), 0);
        /* not rerun: the very same file */
        assert_true(after.st_ino == before[k].st_ino && after.st_mtime == before[k].st_mtime);
        char *now = ts_read_file(file, NULL);
        assert_string_equal(now, text[k]);
        free(now);
        free(text[k]);
        /* and a fresh sweep of the larger spec computes the same run */
        snprintf(ra, sizeof ra, "%s/workspace/%s", grow, id);
        snprintf(rb, sizeof rb, "%s/workspace/%s", fresh, id);
        char *sa = ts_summary_without_timing(ra), *sb = ts_summary_without_timing(rb);
        assert_string_equal(sa, sb);
        free(sa);
        free(sb);
    }
    char *a = results_without_timing(grow), *b = results_without_timing(fresh);
    assert_string_equal(a, b);
    free(a);
    free(b);
    grains_sweep_spec_free(s);
    grains_sweep_spec_free(l);
    free(spec_small);
    free(spec_large);
}

static void failed_runs_are_reported_and_retried(void **state)
{
    fixture *fx = *state;
    /* a grains that fails the runs with eta = 0.6 (through the library API's grains_exe) */
    char wrapper[700];
    snprintf(wrapper, sizeof wrapper, "%s/flaky-grains", fx->base);
    FILE *f = fopen(wrapper, "w");
    assert_non_null(f);
    fprintf(f, "#!/bin/sh\ncase \"$*\" in *eta=0.6*) echo 'flaky: refusing eta=0.6' >&2; exit 3;; esac\n"
               "exec '%s' \"$@\"\n", GRAINS_CLI);
    fclose(f);
    assert_int_equal(chmod(wrapper, 0755), 0);
    char err[1024];
    grains_sweep_spec *spec = NULL;
    assert_int_equal(grains_sweep_spec_parse_string("seed = 9\nanalyze = no\nn = 50\nmeasure = 5\n"
                                                    "eta = 0.4, 0.6, 0.8\nreplicas = 2\n",
                                                    "flaky", &spec, err, sizeof err), 0);
    char dir[700], ws[800];
    snprintf(dir, sizeof dir, "%s/flaky", fx->base);
    snprintf(ws, sizeof ws, "%s/workspace", dir);
    grains_sweep_options opt = {.jobs = 2, .quiet = 1, .grains_exe = wrapper};
    assert_int_equal(grains_sweep_run(spec, dir, &opt, err, sizeof err), 1);
    assert_non_null(strstr(err, "2 of 6 runs failed"));
    assert_int_equal(count_entries(ws), 4); /* the rest were completed */
    tsv t = read_tsv(dir, "results.tsv");
    assert_int_equal(t.nrows, 4);
    for (size_t r = 0; r < t.nrows; ++r) assert_true(cell_number(&t, r, "eta") != 0.6);
    free_tsv(&t);
    /* the failed attempts are kept for inspection, with the command's message */
    char tmp[800];
    snprintf(tmp, sizeof tmp, "%s/.sweep/tmp", dir);
    assert_int_equal(count_entries(tmp), 2);
    /* a rerun with a working grains does only the two failed runs */
    opt.grains_exe = GRAINS_CLI;
    assert_int_equal(grains_sweep_run(spec, dir, &opt, err, sizeof err), 0);
    assert_int_equal(count_entries(ws), 6);
    assert_int_equal(count_entries(tmp), 0);
    t = read_tsv(dir, "results.tsv");
    assert_int_equal(t.nrows, 6);
    assert_true(cell_number(&t, 2, "eta") == 0.6 && cell_number(&t, 3, "eta") == 0.6);
    free_tsv(&t);
    grains_sweep_spec_free(spec);
}

/* mtime of DIR/workspace/<id>/statepoint.json in ns (written when the run finished) */
static long long finished_at(const char *dir, const char *id)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/workspace/%s/statepoint.json", dir, id);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    return (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
}

/* grains_sweep_run_tasks: the runs of two SPECs in one pool, started in the order given
 * (one worker: finished in that order), no tables written until the caller aggregates
 * each spec; a second call finds everything finished. */
static void tasks_of_two_specs_share_one_pool(void **state)
{
    fixture *fx = *state;
    char err[1024];
    grains_sweep_spec *a = NULL, *b = NULL;
    assert_int_equal(grains_sweep_spec_parse_string("seed = 1\nanalyze = no\nn = 50\nmeasure = 5\neta = 0.4, 0.8\n",
                                                    "a", &a, err, sizeof err), 0);
    assert_int_equal(grains_sweep_spec_parse_string("seed = 2\nanalyze = no\nn = 50\nmeasure = 5\neta = 0.6\n"
                                                    "replicas = 2\n", "b", &b, err, sizeof err), 0);
    const grains_sweep_task tasks[] = {{b, 1}, {a, 1}, {b, 0}, {a, 0}};
    char dir[700], ws[800];
    snprintf(dir, sizeof dir, "%s/tasks", fx->base);
    snprintf(ws, sizeof ws, "%s/workspace", dir);
    grains_sweep_options opt = {.jobs = 1, .quiet = 1};
    assert_int_equal(grains_sweep_run_tasks(tasks, 4, dir, &opt, err, sizeof err), 0);
    assert_int_equal(count_entries(ws), 4);
    long long previous = 0;
    for (int k = 0; k < 4; ++k) {
        long long t = finished_at(dir, grains_sweep_spec_job(tasks[k].spec, tasks[k].job)->id);
        assert_true(t > previous);
        previous = t;
    }
    char path[800];
    snprintf(path, sizeof path, "%s/results.tsv", dir);
    assert_false(ts_exists(path));
    assert_int_equal(grains_sweep_aggregate(a, dir, err, sizeof err), 0);
    tsv t = read_tsv(dir, "results.tsv");
    assert_int_equal(t.nrows, 2);
    assert_true(cell_number(&t, 0, "eta") == 0.4 && cell_number(&t, 1, "eta") == 0.8);
    free_tsv(&t);
    /* with two workers, everything already finished: nothing runs again */
    long long before = finished_at(dir, grains_sweep_spec_job(a, 0)->id);
    opt.jobs = 2;
    assert_int_equal(grains_sweep_run_tasks(tasks, 4, dir, &opt, err, sizeof err), 0);
    assert_true(finished_at(dir, grains_sweep_spec_job(a, 0)->id) == before);
    grains_sweep_spec_free(a);
    grains_sweep_spec_free(b);
}

static void model_sweeps_run_the_model(void **state)
{
    fixture *fx = *state;
    char *spec = write_spec(fx->base, "model.spec",
                            "command = model\nanalyze = no\nreplicas = 2\nn = 100\nmeasure = 20\nq = 0.5, 2\n");
    char dir[700];
    snprintf(dir, sizeof dir, "%s/model", fx->base);
    run_sweep("", spec, dir, "--jobs 2");
    grains_sweep_spec *parsed = NULL;
    char err[1024];
    assert_int_equal(grains_sweep_spec_parse_file(spec, &parsed, err, sizeof err), 0);
    tsv t = read_tsv(dir, "results.tsv");
    assert_int_equal(t.nrows, 4);
    for (size_t r = 0; r < 4; ++r) {
        const grains_sweep_job *j = grains_sweep_spec_job(parsed, r);
        char run[1400];
        snprintf(run, sizeof run, "%s/workspace/%s", dir, j->id);
        cJSON *s = ts_read_json(run, "summary.json");
        assert_non_null(s);
        assert_string_equal(cJSON_GetObjectItem(s, "command")->valuestring, "model");
        assert_true(ts_json_number(s, "parameters.q") == (r < 2 ? 0.5 : 2.0));
        assert_true(ts_json_number(s, "seed") == (double)j->seed);
        assert_true(cell_number(&t, r, "temperature") == ts_json_number(s, "temperature"));
        assert_string_equal(cell(&t, r, "kernel"), "maxwell");
        cJSON_Delete(s);
    }
    /* replicas differ (own seeds), and summary.tsv averages them */
    assert_true(cell_number(&t, 0, "temperature") != cell_number(&t, 1, "temperature"));
    tsv m = read_tsv(dir, "summary.tsv");
    assert_int_equal(m.nrows, 2);
    double mean = 0.5 * (cell_number(&t, 2, "temperature") + cell_number(&t, 3, "temperature"));
    assert_true(fabs(cell_number(&m, 1, "temperature.mean") - mean) <= 1e-12 * fabs(mean));
    free_tsv(&t);
    free_tsv(&m);
    grains_sweep_spec_free(parsed);
    free(spec);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(layout_is_signac_compatible),
        cmocka_unit_test(results_tsv_holds_every_run),
        cmocka_unit_test(summary_tsv_means_and_errors),
        cmocka_unit_test(mpi_ranks_give_the_local_results),
        cmocka_unit_test(adding_a_point_keeps_existing_runs),
        cmocka_unit_test(failed_runs_are_reported_and_retried),
        cmocka_unit_test(tasks_of_two_specs_share_one_pool),
        cmocka_unit_test(model_sweeps_run_the_model),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
