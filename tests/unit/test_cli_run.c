/* `grains run` as a user meets it: outputs, reproducibility from the seed, and bad
 * input (exit 2, a message naming the problem, no output directory). */
#include "test_support.h"

#include <sys/stat.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *run_to(const char *tag, const char *args)
{
    const char *base = ts_tmpdir(tag);
    char *dir = malloc(1024), cmd[2048], err[4096];
    snprintf(dir, 1024, "%s/out", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", dir, args);
    int rc = ts_run_cli(cmd, err, sizeof err);
    if (rc != 0) fail_msg("grains %s exited %d: %s", cmd, rc, err);
    return dir;
}

static void same_seed_same_bytes_other_seed_other_result(void **state)
{
    (void)state;
    const char *configs[] = {
        "--set n=200 --set phi=0.05 --set measure=20 --set seed=5",
        "--set n=150 --set box=circle --set phi=0.1 --set eta=0.9 --set measure=20 --set seed=5",
        "--set n=200 --set drive=uniform --set eta=0.5 --set measure=5 --set seed=5",
        "--set n=200 --set drive=two-point --set dt=0.05 --set eta=0.5 --set measure=5 --set seed=5",
        "--set n=150 --set box=circle --set drive=wall --set eta=0.8 --set measure=10 --set seed=5",
    };
    for (size_t k = 0; k < sizeof configs / sizeof *configs; ++k) {
        char *a = run_to("det-a", configs[k]);
        char *b = run_to("det-b", configs[k]);
        char other[1024];
        snprintf(other, sizeof other, "%s --set seed=6", configs[k]);
        char *c = run_to("det-c", other);
        char *sa = ts_summary_without_timing(a), *sb = ts_summary_without_timing(b), *sc = ts_summary_without_timing(c);
        assert_string_equal(sa, sb);
        assert_string_not_equal(sa, sc);
        char pa[1100], pb[1100], pc[1100];
        snprintf(pa, sizeof pa, "%s/data.h5", a);
        snprintf(pb, sizeof pb, "%s/data.h5", b);
        snprintf(pc, sizeof pc, "%s/data.h5", c);
        size_t la, lb, lc;
        char *da = ts_read_file(pa, &la), *db = ts_read_file(pb, &lb), *dc = ts_read_file(pc, &lc);
        assert_non_null(da);
        assert_non_null(db);
        assert_int_equal(la, lb);
        assert_memory_equal(da, db, la);
        assert_true(la != lc || memcmp(da, dc, la) != 0);
        /* the seed and every parameter are recorded */
        cJSON *s = ts_read_json(a, "summary.json");
        assert_true(ts_json_number(s, "seed") == 5);
        assert_true(ts_json_number(s, "parameters.seed") == 5);
        assert_false(isnan(ts_json_number(s, "parameters.phi")));
        assert_true(ts_json_number(s, "overlaps") == 0);
        cJSON_Delete(s);
        free(da); free(db); free(dc); free(sa); free(sb); free(sc);
        free(a); free(b); free(c);
    }
}

typedef struct bad_case {
    const char *args;     /* after `run --quiet --out DIR` */
    const char *expect;   /* a substring of the message */
} bad_case;

static void bad_input_is_rejected_cleanly(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("bad");
    char cfg_unknown[600], cfg_section[600], cfg_value[600];
    snprintf(cfg_unknown, sizeof cfg_unknown, "%s/unknown.conf", base);
    snprintf(cfg_section, sizeof cfg_section, "%s/section.conf", base);
    snprintf(cfg_value, sizeof cfg_value, "%s/value.conf", base);
    FILE *f = fopen(cfg_unknown, "w");
    fprintf(f, "# a comment\n[engine]\nn = 100\nfriction = 0.3\n");
    fclose(f);
    f = fopen(cfg_section, "w");
    fprintf(f, "[engine\nn = 100\n");
    fclose(f);
    f = fopen(cfg_value, "w");
    fprintf(f, "n = 100\nphi 0.1\n");
    fclose(f);
    /* the shared reader's rules (grains/keyvalue.h): no key twice, no NUL byte,
     * only regular files (a FIFO without a writer must not hang) */
    char cfg_twice[600], cfg_nul[600], cfg_fifo[600];
    snprintf(cfg_twice, sizeof cfg_twice, "%s/twice.conf", base);
    snprintf(cfg_nul, sizeof cfg_nul, "%s/nul.conf", base);
    snprintf(cfg_fifo, sizeof cfg_fifo, "%s/fifo.conf", base);
    f = fopen(cfg_twice, "w");
    fprintf(f, "n = 100\n[more]\nn = 200\n");
    fclose(f);
    f = fopen(cfg_nul, "w");
    fwrite("n = 100\nphi = 0.1\0\nn = 3\n", 1, 26, f);
    fclose(f);
    assert_int_equal(mkfifo(cfg_fifo, 0600), 0);
    char a4[700], a5[700], a6[700], a7[700];
    snprintf(a4, sizeof a4, "'%s'", cfg_twice);
    snprintf(a5, sizeof a5, "'%s'", cfg_nul);
    snprintf(a6, sizeof a6, "'%s'", cfg_fifo);
    snprintf(a7, sizeof a7, "'%s'", base);
    char a1[700], a2[700], a3[700];
    snprintf(a1, sizeof a1, "'%s'", cfg_unknown);
    snprintf(a2, sizeof a2, "'%s'", cfg_section);
    snprintf(a3, sizeof a3, "'%s'", cfg_value);
    const bad_case cases[] = {
        {"--set n=1", "'n'"},
        {"--set n=abc", "'n'"},
        {"--set n=12.5", "'n'"},
        {"--set phi=0", "'phi'"},
        {"--set phi=0.95", "'phi'"},
        {"--set phi=-0.1", "'phi'"},
        {"--set eta=1.5", "'eta'"},
        {"--set eta=-0.1", "'eta'"},
        {"--set eta=nan", "'eta'"},
        {"--set box=square", "'box'"},
        {"--set drive=magic", "'drive'"},
        {"--set drive=wall", "'drive'"},
        {"--set drive=uniform --set box=circle", "'drive'"},
        {"--set drive=wall --set box=circle --set h=0", "'h'"},
        {"--set drive=central-disc --set heat_radius=5", "'heat_radius'"},
        {"--set bogus=1", "'bogus'"},
        {"--set n", "expected 'name = value'"},
        {"--set =3", "missing parameter name"},
        {"--set size=-2", "'size'"},
        {"--set measure=0", "'measure'"},
        {"--set sample_dt=0", "'sample_dt'"},
        {"--set tc=-1", "'tc'"},
        {"--set wall_kick=sideways --set box=circle --set drive=wall", "'wall_kick'"},
        {"--set wall_kick=vector-abs --set drive=uniform", "'wall_kick'"},
        {"--set init_angular_momentum=zero", "'init_angular_momentum'"},
        {"--set seed=-5", "'seed'"},
        {"--set n=3 --set phi=0.5", "box too small"},
        {"--set n=40 --set phi=0.9 --set box=circle", "'phi'"},
        {"--frobnicate", "unknown option"},
        {"--set", "needs a value"},
        {a1, "unknown parameter 'friction'"},
        {a2, "malformed section header"},
        {a3, "expected 'name = value'"},
        {"/nonexistent/grains.conf", "cannot open"},
        {a4, "twice.conf:3: 'n' is already set at line 1"},
        {a5, "nul.conf:2: NUL byte"},
        {a6, "is a FIFO, not a regular file"},
        {a7, "is a directory, not a regular file"},
        {"/dev/zero", "is a character device, not a regular file"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k) {
        char dir[700], cmd[2048], err[4096];
        snprintf(dir, sizeof dir, "%s/out%zu", base, k);
        snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", dir, cases[k].args);
        int rc = ts_run_cli(cmd, err, sizeof err);
        if (rc != 2) fail_msg("case %zu (%s): exit %d, expected 2 (%s)", k, cases[k].args, rc, err);
        if (!strstr(err, cases[k].expect))
            fail_msg("case %zu (%s): message '%s' does not name '%s'", k, cases[k].args, err, cases[k].expect);
        /* one line */
        char *nl = strchr(err, '\n');
        assert_true(nl == NULL || nl[1] == '\0');
        if (ts_exists(dir)) fail_msg("case %zu (%s): output directory was created", k, cases[k].args);
    }
    /* no --out at all */
    char err[4096];
    assert_int_equal(ts_run_cli("run --set n=10", err, sizeof err), 2);
    assert_non_null(strstr(err, "--out"));
    ts_rmtree(base);
}

static void outputs_are_complete_and_help_works(void **state)
{
    (void)state;
    char *dir = run_to("out", "--set n=100 --set measure=5");
    char p[1100];
    snprintf(p, sizeof p, "%s/summary.json", dir);
    assert_true(ts_exists(p));
    snprintf(p, sizeof p, "%s/data.h5", dir);
    assert_true(ts_exists(p));
    /* no temporary files left behind */
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "ls -A '%s' | grep -q tmp", dir);
    assert_int_not_equal(system(cmd), 0);
    cJSON *s = ts_read_json(dir, "summary.json");
    const char *fields[] = {"wall_seconds", "events_per_second", "collisions_per_second", "time", "collisions",
                            "wall_collisions", "collision_rate", "temperature", "sigma_x", "kurtosis_x",
                            "pressure", "energy_start", "energy_end", "overlaps", "heatings", "q",
                            "power_in", "power_lost"};
    for (size_t k = 0; k < sizeof fields / sizeof *fields; ++k)
        if (isnan(ts_json_number(s, fields[k]))) fail_msg("summary.json lacks '%s'", fields[k]);
    assert_non_null(cJSON_GetObjectItem(s, "grains_version"));
    assert_non_null(cJSON_GetObjectItem(s, "git_revision"));
    cJSON_Delete(s);
    free(dir);
    char err[256];
    assert_int_equal(ts_run_cli("run --help >/dev/null", err, sizeof err), 0);
    assert_int_equal(ts_run_cli("nosuchcommand", err, sizeof err), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_seed_same_bytes_other_seed_other_result),
        cmocka_unit_test(bad_input_is_rejected_cleanly),
        cmocka_unit_test(outputs_are_complete_and_help_works),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
