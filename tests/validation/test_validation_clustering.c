/* The clustering verdict is stable (ctest -L validation; about 9 runs of N = 350 under
 * wall heating, a few CPU seconds each): a clearly uniform, a clearly mixed and a
 * clearly clustered state keep their analysis.json cluster.class with another seed and
 * with twice the statistics; the uniform elastic gas in the same circle has no disk
 * denser than the homogeneous reference allows for (docs/analysis.md, "Clustering"). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* run + analyze; returns analysis.json */
static cJSON *run_state(const char *sets, const char *tag)
{
    const char *dir = ts_tmpdir(tag);
    char args[2048], err[512];
    snprintf(args, sizeof args, "run --set box=circle --set n=350 --set equilibrate=100 %s --out %s --quiet", sets, dir);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 0) print_error("%s: %s\n", args, err);
    assert_int_equal(rc, 0);
    snprintf(args, sizeof args, "analyze %s --quiet", dir);
    assert_int_equal(ts_run_cli(args, NULL, 0), 0);
    cJSON *j = ts_read_json(dir, "analysis.json");
    assert_non_null(j);
    ts_rmtree(dir);
    return j;
}

static void same_class(const char *state_sets, const char *expected)
{
    const char *variants[] = {"--set seed=1 --set measure=1000", "--set seed=2 --set measure=1000",
                              "--set seed=1 --set measure=2000"};
    for (int v = 0; v < 3; ++v) {
        char sets[1024];
        snprintf(sets, sizeof sets, "--set drive=wall --set tc=1e-5 %s %s", state_sets, variants[v]);
        cJSON *j = run_state(sets, "validation_clustering");
        const cJSON *c = cJSON_GetObjectItem(cJSON_GetObjectItem(j, "cluster"), "class");
        printf("%s %s: %s (largest %.3f +- %.3f sd, dense %.3f, reference %.4f, centre %.2f; n6r.bimodal %s)\n",
               state_sets, variants[v], c->valuestring, ts_json_number(j, "cluster.largest_fraction"),
               ts_json_number(j, "cluster.largest_fraction_sd"), ts_json_number(j, "cluster.dense_fraction"),
               ts_json_number(j, "cluster.dense_reference"), ts_json_number(j, "cluster.centre_density_ratio"),
               cJSON_IsTrue(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "n6r"), "bimodal")) ? "true" : "false");
        assert_string_equal(c->valuestring, expected);
        cJSON_Delete(j);
    }
}

static void uniform_state_is_stable(void **state)
{
    (void)state;
    same_class("--set phi=0.02 --set eta=0.95", "uniform gas");
}

static void mixed_state_is_stable(void **state)
{
    (void)state;
    same_class("--set phi=0.1 --set eta=0.7", "gas beside a cluster");
}

static void clustered_state_is_stable(void **state)
{
    (void)state;
    /* read as a uniform gas by the bimodality of P(N_6r) alone in issue 16 */
    same_class("--set phi=0.2 --set eta=0.5", "mostly cluster");
}

/* The elastic gas (eta = 1, no drive) is the homogeneous reference itself: its fraction
 * of disks with N_6r >= 16 stays below the binomial tail (hard cores narrow the
 * distribution), its mean N_6r within 3% of the reference's, and it is a uniform gas. */
static void elastic_gas_is_below_the_reference(void **state)
{
    (void)state;
    cJSON *j = run_state("--set drive=none --set eta=1 --set phi=0.2 --set measure=1000", "validation_elastic");
    double dense = ts_json_number(j, "cluster.dense_fraction"), ref = ts_json_number(j, "cluster.dense_reference");
    double mean = ts_json_number(j, "n6r.mean"), ref_mean = ts_json_number(j, "cluster.n6r_reference_mean");
    printf("elastic phi = 0.2: dense %.5f (reference %.5f), mean N_6r %.3f (reference %.3f), variance %.3f\n", dense,
           ref, mean, ref_mean, ts_json_number(j, "n6r.variance"));
    assert_true(dense <= ref);
    assert_true(fabs(mean / ref_mean - 1.0) < 0.03);
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "cluster"), "class")->valuestring, "uniform gas");
    cJSON_Delete(j);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(uniform_state_is_stable),
        cmocka_unit_test(mixed_state_is_stable),
        cmocka_unit_test(clustered_state_is_stable),
        cmocka_unit_test(elastic_gas_is_below_the_reference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
