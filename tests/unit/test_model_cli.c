/* `grains model`: q, outputs, determinism, replicas (through its library call,
 * grains_model_execute), and the command's bad input. The model: van Zon & MacKintosh, section "a simple model
 * without spatial degrees of freedom" (q = H/(2C)). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analysis.h"
#include "grains/analyze.h"
#include "grains/model.h"
#include "grains/output.h"

/* A model run by the library call the command makes (grains_model_execute; that the
 * two give the same files is test_library_calls.c's job). args: "--set n=v", "--replicas
 * K", "--jobs J" separated by spaces, as on the command line. */
static cJSON *run_ok(const char *dir, const char *args)
{
    grains_model_params p;
    char err[GRAINS_ERR_LEN], words[2048];
    assert_int_equal(grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err), 0);
    /* --force: some tests run one model after another into the same folder */
    grains_model_exec_options o = {.replicas = 1, .jobs = 1, .force = 1};
    snprintf(words, sizeof words, "%s", args);
    char *save = NULL;
    for (char *w = strtok_r(words, " ", &save); w; w = strtok_r(NULL, " ", &save)) {
        char *value = strtok_r(NULL, " ", &save);
        assert_non_null(value);
        if (!strcmp(w, "--set")) {
            if (grains_params_set(grains_model_param_table, &p, value, err, sizeof err) != 0) fail_msg("%s", err);
        } else if (!strcmp(w, "--replicas")) {
            o.replicas = atol(value);
        } else if (!strcmp(w, "--jobs")) {
            o.jobs = atol(value);
        } else {
            fail_msg("run_ok: unknown word '%s'", w);
        }
    }
    if (grains_model_resolve(&p, err, sizeof err) != 0) fail_msg("%s: %s", args, err);
    int rc = grains_model_execute(&p, dir, &o, err, sizeof err);
    if (rc != 0) fail_msg("grains_model_execute(%s) -> %d: %s", args, rc, err);
    cJSON *s = ts_read_json(dir, "summary.json");
    assert_non_null(s);
    return s;
}

/* The paper defines q = N_H/N_C = H/(2C): 2C particles collide and H are
 * heated per step. Given q the command picks H and C; given H and C it
 * reports their ratio; the summary's q is the measured heatings/(2 collisions). */
static void test_q_is_heatings_per_two_collisions(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("model-q");
    cJSON *s = run_ok(dir, "--set q=0.08 --set measure=20 --set equilibrate=5");
    assert_true(fabs(ts_json_number(s, "q") - 0.08) < 1e-12);
    double h = ts_json_number(s, "parameters.H"), c = ts_json_number(s, "parameters.C");
    assert_true(fabs(h / (2.0 * c) - 0.08) < 1e-12);
    assert_true(fabs(ts_json_number(s, "heatings") / (2.0 * ts_json_number(s, "collisions")) - 0.08) < 1e-12);
    cJSON_Delete(s);
    ts_rmtree(dir);

    dir = ts_tmpdir("model-q");
    s = run_ok(dir, "--set H=3 --set C=7 --set measure=20 --set equilibrate=5");
    assert_true(fabs(ts_json_number(s, "q") - 3.0 / 14.0) < 1e-12);
    assert_true(fabs(ts_json_number(s, "parameters.q") - 3.0 / 14.0) < 1e-12);
    /* measure = 20 collisions per particle = 20 N / 2 pair collisions, N = 500 */
    assert_true(ts_json_number(s, "collisions") >= 5000.0);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

/* Same seed -> bit-identical results (the summary minus wall-clock fields,
 * and the histogram counts), whatever the number of jobs; another seed
 * differs. Replicas sum their histograms. */
static char *summary_without_clock(const char *dir)
{
    cJSON *s = ts_read_json(dir, "summary.json");
    assert_non_null(s);
    cJSON_DeleteItemFromObject(s, "wall_seconds");
    cJSON_DeleteItemFromObject(s, "collisions_per_second");
    char *text = cJSON_PrintUnformatted(s);
    cJSON_Delete(s);
    return text;
}

static void read_counts(const char *dir, grains_histogram *h)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_int_equal(grains_h5_read_histogram(f, "velocity/histogram", h), 0);
    H5Fclose(f);
}

static void test_same_seed_is_bit_identical(void **state)
{
    (void)state;
    const char *args = "--set eta=0.5 --set q=0.05 --set measure=200 --set equilibrate=20 --set seed=77";
    const char *a = ts_tmpdir("model-det-a"), *b = ts_tmpdir("model-det-b");
    const char *c = ts_tmpdir("model-det-c"), *d = ts_tmpdir("model-det-d");
    const char *e = ts_tmpdir("model-det-e");
    char buf[1024];
    cJSON_Delete(run_ok(a, args));
    cJSON_Delete(run_ok(b, args));
    snprintf(buf, sizeof buf, "%s --replicas 3 --jobs 1", args);
    cJSON_Delete(run_ok(c, buf));
    snprintf(buf, sizeof buf, "%s --replicas 3 --jobs 2", args);
    cJSON_Delete(run_ok(d, buf));
    cJSON_Delete(run_ok(e, "--set eta=0.5 --set q=0.05 --set measure=200 --set equilibrate=20 --set seed=78"));

    char *sa = summary_without_clock(a), *sb = summary_without_clock(b);
    char *sc = summary_without_clock(c), *sd = summary_without_clock(d), *se = summary_without_clock(e);
    assert_string_equal(sa, sb);
    assert_string_equal(sc, sd);
    assert_string_not_equal(sa, se);
    assert_string_not_equal(sa, sc);

    grains_histogram ha, hb, hc, hd;
    read_counts(a, &ha);
    read_counts(b, &hb);
    read_counts(c, &hc);
    read_counts(d, &hd);
    assert_int_equal(ha.nbins, hb.nbins);
    assert_memory_equal(ha.counts, hb.counts, (size_t)ha.nbins * sizeof(uint64_t));
    assert_int_equal(hc.nbins, hd.nbins);
    assert_memory_equal(hc.counts, hd.counts, (size_t)hc.nbins * sizeof(uint64_t));
    /* +-40 sigma_x in bins of 0.01 sigma_x */
    assert_int_equal(ha.nbins, 8000);
    double sigma = sqrt(grains_histogram_mean_square(&ha));
    assert_true(ha.hi > 30.0 * sigma && ha.hi < 50.0 * sigma && ha.lo == -ha.hi);
    /* replica 0 is the plain run and shares its range: 3 replicas = 3 times the entries */
    assert_true(hc.lo == ha.lo && hc.hi == ha.hi);
    assert_int_equal(hc.n, 3 * ha.n);
    uint64_t total = 0;
    for (int64_t k = 0; k < hc.nbins; ++k) {
        assert_true(hc.counts[k] >= ha.counts[k]);
        total += hc.counts[k];
    }
    assert_int_equal(total + hc.underflow + hc.overflow, hc.n);

    cJSON *s = ts_read_json(c, "summary.json");
    assert_true(ts_json_number(s, "replicas") == 3.0);
    assert_true(ts_json_number(s, "seed") == 77.0);
    cJSON_Delete(s);
    free(sa); free(sb); free(sc); free(sd); free(se);
    grains_histogram_free(&ha); grains_histogram_free(&hb);
    grains_histogram_free(&hc); grains_histogram_free(&hd);
    ts_rmtree(a); ts_rmtree(b); ts_rmtree(c); ts_rmtree(d); ts_rmtree(e);
}

/* data.h5 has the engine's layout: the parameters and the seed as root
 * attributes, velocity/histogram, timeseries/{step,energy,collisions,heatings};
 * and the energy account closes over a long run: E_end - E_start = in - lost
 * to 1e-9 relative (the heating term is the exact change of sum v^2/2 in the
 * CM frame, the loss the sum of collision_rule values). */
static void test_outputs_and_long_run_energy_account(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("model-out");
    cJSON *s = run_ok(dir, "--set eta=0.3 --set q=0.5 --set measure=20000 --set equilibrate=50 --set seed=5");
    double e0 = ts_json_number(s, "energy_start"), e1 = ts_json_number(s, "energy_end");
    double in = ts_json_number(s, "energy_in"), lost = ts_json_number(s, "energy_lost");
    print_message("E1-E0 = %.12g, in-lost = %.12g (in = %.6g)\n", e1 - e0, in - lost, in);
    assert_true(in > 1e3 * e1);
    assert_true(fabs((e1 - e0) - (in - lost)) <= 1e-9 * fmax(e0, e1));
    const char *fields[] = {"q", "temperature", "sigma_x", "kurtosis_x", "collisions", "heatings",
                            "power_in", "power_lost", "wall_seconds", "collisions_per_second",
                            "energy_start", "energy_end"};
    for (size_t k = 0; k < sizeof fields / sizeof fields[0]; ++k)
        assert_true(isfinite(ts_json_number(s, fields[k])));
    /* <v^2>/2 = sigma_x^2 (2D, two equal components) */
    double t = ts_json_number(s, "temperature"), sx = ts_json_number(s, "sigma_x");
    assert_true(fabs(t - sx * sx) < 1e-9 * t);
    cJSON_Delete(s);

    char path[1024];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    double v;
    assert_int_equal(grains_h5_get_attr_double(f, "/", "eta", &v), 0);
    assert_true(v == 0.3);
    assert_int_equal(grains_h5_get_attr_double(f, "/", "n", &v), 0);
    assert_true(v == 500.0);
    assert_true(H5Aexists_by_name(f, "/", "seed", H5P_DEFAULT) > 0);
    assert_true(H5Aexists_by_name(f, "/", "kernel", H5P_DEFAULT) > 0);
    uint64_t *step, *coll, *heat;
    double *energy;
    size_t n1, n2, n3, n4;
    assert_int_equal(grains_h5_read_u64s(f, "timeseries/step", &step, &n1), 0);
    assert_int_equal(grains_h5_read_doubles(f, "timeseries/energy", &energy, &n2), 0);
    assert_int_equal(grains_h5_read_u64s(f, "timeseries/collisions", &coll, &n3), 0);
    assert_int_equal(grains_h5_read_u64s(f, "timeseries/heatings", &heat, &n4), 0);
    assert_true(n1 > 100 && n1 == n2 && n1 == n3 && n1 == n4);
    assert_true(fabs(energy[n2 - 1] - e1) <= 1e-9 * e1);
    free(step); free(energy); free(coll); free(heat);
    H5Fclose(f);
    /* no temporary file is left behind */
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -q tmp", dir);
    assert_int_not_equal(system(cmd), 0);
    ts_rmtree(dir);
}

/* summary.json carries the exact steady values beside the measured ones where
 * they are exact (maxwell kernel, H > 0, eta < 1) and nothing where not; they
 * equal the library's grains_model_moments_exact. With replicas the kurtosis
 * has an error from their spread. */
static void test_summary_exact_fields(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("model-exact");
    cJSON *s = run_ok(dir, "--set n=50 --set eta=0.4 --set q=0.5 --set measure=2000 --set equilibrate=20 "
                           "--replicas 4 --jobs 2");
    grains_model_params p;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err), 0);
    p.n = 50;
    p.eta = 0.4;
    p.q = 0.5;
    assert_int_equal(grains_model_resolve(&p, err, sizeof err), 0);
    grains_model_moments m;
    assert_int_equal(grains_model_moments_exact(&p, &m), 0);
    /* (cJSON prints 15 digits when they read back within one ulp-ish) */
    assert_true(fabs(ts_json_number(s, "kurtosis_x_exact") - m.kurtosis_x) < 1e-14 * m.kurtosis_x);
    assert_true(fabs(ts_json_number(s, "temperature_exact") - m.temperature) < 1e-14 * m.temperature);
    assert_true(fabs(ts_json_number(s, "a2_exact") - (m.kurtosis_x / 3 - 1)) < 1e-15);
    assert_true(fabs(grains_stretched_kurtosis(ts_json_number(s, "alpha_equivalent_exact")) - m.kurtosis_x) <
                1e-9);
    assert_true(fabs(grains_stretched_kurtosis(ts_json_number(s, "alpha_equivalent")) -
                     ts_json_number(s, "kurtosis_x")) < 1e-9);
    double k = ts_json_number(s, "kurtosis_x"), ke = ts_json_number(s, "kurtosis_x_err");
    print_message("kurtosis %.4f +- %.4f, exact %.4f\n", k, ke, m.kurtosis_x);
    assert_true(ke > 0 && ke < 0.05 * k);
    assert_true(fabs(k - m.kurtosis_x) < 5 * ke);
    cJSON_Delete(s);
    const char *none[] = {"--set kernel=hard-disk", "--set eta=1", "--set H=0 --set C=1"};
    for (int c = 0; c < 3; ++c) {
        char args[256];
        snprintf(args, sizeof args, "--set n=50 --set measure=20 --set equilibrate=2 %s", none[c]);
        s = run_ok(dir, args);
        assert_null(cJSON_GetObjectItemCaseSensitive(s, "kurtosis_x_exact"));
        assert_null(cJSON_GetObjectItemCaseSensitive(s, "temperature_exact"));
        assert_null(cJSON_GetObjectItemCaseSensitive(s, "kurtosis_x_err")); /* one replica */
        cJSON_Delete(s);
    }
    ts_rmtree(dir);
}

/* The contract: `grains analyze` reads the model's data.h5 unchanged. */
static void test_analyze_reads_model_output(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("model-analyze");
    cJSON_Delete(run_ok(dir, "--set eta=0.4 --set q=0.5 --set measure=2000 --set equilibrate=20"));
    char err[GRAINS_ERR_LEN];
    int rc = grains_analyze_dir(dir, NULL, NULL, err, sizeof err);
    if (rc != 0) fail_msg("grains_analyze_dir -> %d: %s", rc, err);
    cJSON *a = ts_read_json(dir, "analysis.json");
    assert_non_null(a);
    cJSON_Delete(a);
    ts_rmtree(dir);
}

/* Bad values: exit 2, one line naming the parameter, no output directory. */
static void test_bad_input_exits_2_naming_the_parameter(void **state)
{
    (void)state;
    const struct { const char *args; const char *name; } cases[] = {
        {"--set eta=1.5", "eta"},
        {"--set eta=abc", "eta"},
        {"--set n=12.5", "n"},
        {"--set n=1", "n"},
        {"--set kernel=soft", "kernel"},
        {"--set q=-1", "q"},
        {"--set q=0.5 --set H=2", "q"},
        {"--set h=nan", "h"},
        {"--set measure=0", "measure"},
        {"--set bogus=1", "bogus"},
        {"--set C=0", "C"},
        {"--set measure=1e12", "sample_every"},
        {"--set seed=x", "seed"},
        {"--replicas 0", "--replicas"},
        {"--jobs two", "--jobs"},
    };
    const char *base = ts_tmpdir("model-bad");
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        char out[1024], cmd[2048], err[4096];
        snprintf(out, sizeof out, "%s/out%zu", base, k);
        snprintf(cmd, sizeof cmd, "model %s --out '%s'", cases[k].args, out);
        int rc = ts_run_cli(cmd, err, sizeof err);
        print_message("%s -> %d: %s", cases[k].args, rc, err);
        assert_int_equal(rc, 2);
        assert_non_null(strstr(err, cases[k].name));
        char *nl = strchr(err, '\n');
        assert_true(nl == NULL || nl[1] == '\0'); /* one line */
        assert_false(ts_exists(out));
    }
    /* a bad line in a parameter file names the file, line and parameter */
    char file[1024], out[1024], cmd[2600], err[4096];
    snprintf(file, sizeof file, "%s/bad.conf", base);
    FILE *f = fopen(file, "w");
    fprintf(f, "# model\nn = 100\neta = -0.2\n");
    fclose(f);
    snprintf(out, sizeof out, "%s/outfile", base);
    snprintf(cmd, sizeof cmd, "model '%s' --out '%s'", file, out);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 2);
    assert_non_null(strstr(err, "eta"));
    assert_non_null(strstr(err, ":3"));
    assert_false(ts_exists(out));
    /* missing --out */
    assert_int_equal(ts_run_cli("model --set n=10", err, sizeof err), 2);
    assert_non_null(strstr(err, "--out"));
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_q_is_heatings_per_two_collisions),
        cmocka_unit_test(test_same_seed_is_bit_identical),
        cmocka_unit_test(test_outputs_and_long_run_energy_account),
        cmocka_unit_test(test_bad_input_exits_2_naming_the_parameter),
        cmocka_unit_test(test_summary_exact_fields),
        cmocka_unit_test(test_analyze_reads_model_output),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
