/* Every command is argument parsing plus one library call: the calls give the
 * command's outputs byte for byte. grains_analyze_dir against `grains analyze`,
 * grains_model_execute against `grains model` (one replica and several), and a
 * sweep whose jobs are library calls in its workers against one that executes
 * the grains binary per job. */
#include "test_support.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "grains/analyze.h"
#include "grains/model.h"
#include "grains/output.h"
#include "grains/sweep.h"

/* The files of a folder, sorted, joined by '\n' (malloc'ed). */
static char *listing(const char *dir)
{
    struct dirent **names;
    int n = scandir(dir, &names, NULL, alphasort);
    if (n < 0) fail_msg("cannot list %s", dir);
    size_t cap = 1, len = 0;
    for (int k = 0; k < n; ++k) cap += strlen(names[k]->d_name) + 1;
    char *text = calloc(cap, 1);
    for (int k = 0; k < n; ++k) {
        if (names[k]->d_name[0] != '.') len += (size_t)sprintf(text + len, "%s\n", names[k]->d_name);
        free(names[k]);
    }
    free(names);
    return text;
}

/* Both folders hold the same files with the same bytes; summary.json compared without
 * its wall-clock fields. Returns how many files were compared. */
static int assert_same_folders(const char *a, const char *b)
{
    char *la = listing(a), *lb = listing(b);
    assert_string_equal(la, lb);
    int files = 0;
    for (char *name = la, *nl; (nl = strchr(name, '\n')); name = nl + 1) {
        *nl = '\0';
        char pa[2048], pb[2048];
        snprintf(pa, sizeof pa, "%s/%s", a, name);
        snprintf(pb, sizeof pb, "%s/%s", b, name);
        struct stat st;
        if (stat(pa, &st) != 0 || !S_ISREG(st.st_mode)) continue;
        if (!strcmp(name, "summary.json")) {
            char *sa = ts_summary_without_timing(a), *sb = ts_summary_without_timing(b);
            assert_string_equal(sa, sb);
            free(sa);
            free(sb);
        } else if (!strcmp(name, "signac_job_document.json")) {
            /* the summary's scalars: the same without the wall-clock fields */
            cJSON *ja = ts_read_json(a, name), *jb = ts_read_json(b, name);
            assert_non_null(ja);
            assert_non_null(jb);
            const char *timing[] = {"wall_seconds", "events_per_second", "collisions_per_second"};
            for (int k = 0; k < 3; ++k) {
                cJSON_DeleteItemFromObjectCaseSensitive(ja, timing[k]);
                cJSON_DeleteItemFromObjectCaseSensitive(jb, timing[k]);
            }
            char *sa = cJSON_PrintUnformatted(ja), *sb = cJSON_PrintUnformatted(jb);
            assert_string_equal(sa, sb);
            free(sa);
            free(sb);
            cJSON_Delete(ja);
            cJSON_Delete(jb);
        } else {
            size_t na, nb;
            char *ta = ts_read_file(pa, &na), *tb = ts_read_file(pb, &nb);
            assert_non_null(ta);
            assert_non_null(tb);
            if (na != nb || memcmp(ta, tb, na) != 0) fail_msg("%s and %s differ", pa, pb);
            free(ta);
            free(tb);
        }
        ++files;
    }
    free(la);
    free(lb);
    return files;
}

static void copy_file(const char *from_dir, const char *to_dir, const char *name)
{
    char from[2048], to[2048];
    snprintf(from, sizeof from, "%s/%s", from_dir, name);
    snprintf(to, sizeof to, "%s/%s", to_dir, name);
    size_t n;
    char *text = ts_read_file(from, &n);
    assert_non_null(text);
    FILE *f = fopen(to, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, n, f), n);
    fclose(f);
    free(text);
}

static void analyze_dir_is_the_command(void **state)
{
    (void)state;
    const char *sets[] = {"box=circle", "drive=wall", "n=120", "phi=0.05", "eta=0.9", "equilibrate=5",
                          "measure=20", NULL};
    const char *run_dir;
    cJSON_Delete(ts_run_engine(sets, "lib-analyze-run", &run_dir));
    const char *by_call = ts_tmpdir("lib-analyze-call"), *by_cli = ts_tmpdir("lib-analyze-cli");
    copy_file(run_dir, by_call, "data.h5");
    copy_file(run_dir, by_cli, "data.h5");
    char err[GRAINS_ERR_LEN], args[1200];
    grains_analyze_summary s;
    assert_int_equal(grains_analyze_dir(by_call, NULL, &s, err, sizeof err), 0);
    snprintf(args, sizeof args, "analyze '%s' --quiet", by_cli);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    /* analysis.json, data.h5 and every table (rings, profiles, N_6r among them) */
    assert_true(assert_same_folders(by_call, by_cli) > 20);
    /* the summary holds what analysis.json says */
    cJSON *j = ts_read_json(by_call, "analysis.json");
    assert_true(s.have_fit && s.have_cluster);
    assert_true(s.sigma_x == ts_json_number(j, "sigma_x") && s.alpha == ts_json_number(j, "alpha"));
    assert_string_equal(s.cluster_class, cJSON_GetObjectItem(cJSON_GetObjectItem(j, "cluster"), "class")->valuestring);
    cJSON_Delete(j);
    /* bad input: 2 and nothing written */
    const char *empty = ts_tmpdir("lib-analyze-empty");
    assert_int_equal(grains_analyze_dir(empty, NULL, NULL, err, sizeof err), 2);
    assert_non_null(strstr(err, "data.h5"));
    grains_analyze_options o = grains_analyze_defaults();
    o.fit_max = -1;
    assert_int_equal(grains_analyze_dir(by_call, &o, NULL, err, sizeof err), 2);
    assert_non_null(strstr(err, "fit_max"));
    ts_rmtree(run_dir);
    ts_rmtree(by_call);
    ts_rmtree(by_cli);
    ts_rmtree(empty);
}

static void model_execute_is_the_command(void **state)
{
    (void)state;
    for (long replicas = 1; replicas <= 3; replicas += 2) {
        grains_model_params p;
        char err[GRAINS_ERR_LEN];
        assert_int_equal(grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err), 0);
        assert_int_equal(grains_params_set(grains_model_param_table, &p, "measure=20", err, sizeof err), 0);
        assert_int_equal(grains_params_set(grains_model_param_table, &p, "equilibrate=5", err, sizeof err), 0);
        assert_int_equal(grains_model_resolve(&p, err, sizeof err), 0);
        const char *by_call = ts_tmpdir("lib-model-call"), *by_cli = ts_tmpdir("lib-model-cli");
        grains_model_exec_options o = {.replicas = replicas, .jobs = 2};
        assert_int_equal(grains_model_execute(&p, by_call, &o, err, sizeof err), 0);
        char args[1200];
        snprintf(args, sizeof args, "model --set measure=20 --set equilibrate=5 --replicas %ld --jobs 2 --out '%s' "
                 "--force --quiet", replicas, by_cli);
        if (ts_run_cli(args, err, sizeof err) != 0) fail_msg("grains %s: %s", args, err);
        assert_int_equal(assert_same_folders(by_call, by_cli), 3); /* data.h5, run_identity.json, summary.json */
        /* the folder now holds a run: refused unless forced */
        assert_int_equal(grains_model_execute(&p, by_call, &o, err, sizeof err), 2);
        assert_non_null(strstr(err, "--force"));
        o.force = 1;
        assert_int_equal(grains_model_execute(&p, by_call, &o, err, sizeof err), 0);
        ts_rmtree(by_call);
        ts_rmtree(by_cli);
    }
}

static void sweep_jobs_in_process_match_executed_jobs(void **state)
{
    (void)state;
    grains_sweep_spec *spec = NULL;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_sweep_spec_parse_string("seed = 7\nn = 50\nmeasure = 5\nequilibrate = 5\n"
                                                    "eta = 0.5, 0.9\n",
                                                    "lib", &spec, err, sizeof err),
                     0);
    const char *in_process = ts_tmpdir("lib-sweep-call"), *executed = ts_tmpdir("lib-sweep-exec");
    grains_sweep_options o = {.jobs = 2, .quiet = 1};
    assert_int_equal(grains_sweep_run(spec, in_process, &o, err, sizeof err), 0);
    o.grains_exe = GRAINS_CLI;
    assert_int_equal(grains_sweep_run(spec, executed, &o, err, sizeof err), 0);
    int runs = 0;
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) {
        char a[1200], b[1200];
        snprintf(a, sizeof a, "%s/workspace/%s", in_process, grains_sweep_spec_job(spec, k)->id);
        snprintf(b, sizeof b, "%s/workspace/%s", executed, grains_sweep_spec_job(spec, k)->id);
        assert_true(assert_same_folders(a, b) > 20); /* the run's files and the analysis's */
        ++runs;
    }
    assert_int_equal(runs, 2);
    grains_sweep_spec_free(spec);
    ts_rmtree(in_process);
    ts_rmtree(executed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(analyze_dir_is_the_command),
        cmocka_unit_test(model_execute_is_the_command),
        cmocka_unit_test(sweep_jobs_in_process_match_executed_jobs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
