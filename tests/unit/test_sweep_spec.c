/* SPEC parsing: lists, ranges, explicit points, the size of the product,
 * statepoints and ids (MD5, canonical JSON as signac writes it), seeds that
 * depend only on a run's own parameters, and bad specs (exit 2, a one-line
 * message naming the problem, nothing written). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "grains/sweep.h"

static grains_sweep_spec *parse_ok(const char *text)
{
    char err[1024];
    grains_sweep_spec *spec = NULL;
    if (grains_sweep_spec_parse_string(text, "test", &spec, err, sizeof err) != 0)
        fail_msg("spec did not parse: %s\n%s", err, text);
    return spec;
}

/* The value a job hands the command for a name ("eta" -> "0.6"), or NULL. */
static const char *set_value(const grains_sweep_job *job, const char *name)
{
    size_t len = strlen(name);
    for (size_t k = 0; k < job->nsets; ++k)
        if (!strncmp(job->sets[k], name, len) && job->sets[k][len] == '=') return job->sets[k] + len + 1;
    return NULL;
}

static double statepoint_number(const grains_sweep_job *job, const char *name)
{
    cJSON *sp = cJSON_Parse(job->statepoint);
    assert_non_null(sp);
    double v = ts_json_number(sp, name);
    cJSON_Delete(sp);
    return v;
}

static void lists_and_ranges_make_a_product_last_fastest(void **state)
{
    (void)state;
    grains_sweep_spec *spec = parse_ok("replicas = 2\nn = 60\nmeasure = 5\n"
                                       "eta = 0.4, 0.6, 0.8   # a list\n"
                                       "phi = 0.01:0.03:0.01  # a range\n");
    assert_string_equal(grains_sweep_spec_command(spec), "run");
    assert_int_equal(grains_sweep_spec_points(spec), 9);
    assert_int_equal(grains_sweep_spec_replicas(spec), 2);
    assert_int_equal(grains_sweep_spec_size(spec), 18);
    const char *etas[] = {"0.4", "0.6", "0.8"};
    const double phis[] = {0.01, 0.02, 0.03};
    for (size_t k = 0; k < 18; ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(spec, k);
        assert_int_equal(j->point, k / 2);
        assert_int_equal(j->replica, (long)(k % 2));
        assert_string_equal(set_value(j, "eta"), etas[k / 6]);
        assert_string_equal(set_value(j, "n"), "60");
        /* the range is rounded to the written decimals: 0.03, not 0.030000000000000002 */
        assert_true(statepoint_number(j, "phi") == phis[(k / 2) % 3]);
        assert_true(statepoint_number(j, "n") == 60);
        assert_true(statepoint_number(j, "replica") == (double)(k % 2));
        char id[33];
        grains_sweep_id(j->statepoint, id);
        assert_string_equal(id, j->id);
        for (size_t m = 0; m < k; ++m) assert_string_not_equal(grains_sweep_spec_job(spec, m)->id, j->id);
    }
    assert_null(grains_sweep_spec_job(spec, 18));
    grains_sweep_spec_free(spec);
}

static void range_forms(void **state)
{
    (void)state;
    struct {
        const char *line;
        const char *name;
        size_t count;
        double first, last;
    } cases[] = {
        {"n = 50:100:25", "n", 3, 50, 100},              /* integers exact */
        {"eta = 0.8:0.4:-0.2", "eta", 3, 0.8, 0.4},      /* descending */
        {"eta = 0.1:0.25:0.1", "eta", 2, 0.1, 0.2},      /* stop off the grid: not reached */
        {"phi = 1e-3:5e-3:1e-3", "phi", 5, 1e-3, 5e-3},  /* exponents count as decimals */
        {"eta = 0.1:0.7:0.1", "eta", 7, 0.1, 0.7},       /* 0.1 + 6 * 0.1 = 0.7000000000000001 rounded */
        {"eta = 0.5:0.5:0.1", "eta", 1, 0.5, 0.5},
        {"eta = 0.2, 0.5:0.7:0.1, 0.9", "eta", 5, 0.2, 0.9}, /* ranges inside a list */
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; ++c) {
        char text[256];
        snprintf(text, sizeof text, "n = 60\n%s\n", cases[c].line);
        if (!strncmp(cases[c].line, "n =", 3)) snprintf(text, sizeof text, "%s\n", cases[c].line);
        grains_sweep_spec *spec = parse_ok(text);
        size_t n = grains_sweep_spec_size(spec);
        if (n != cases[c].count) fail_msg("'%s': %zu values, expected %zu", cases[c].line, n, cases[c].count);
        assert_true(statepoint_number(grains_sweep_spec_job(spec, 0), cases[c].name) == cases[c].first);
        assert_true(statepoint_number(grains_sweep_spec_job(spec, n - 1), cases[c].name) == cases[c].last);
        grains_sweep_spec_free(spec);
    }
    /* every interior value of a real range is the double nearest its decimal */
    grains_sweep_spec *spec = parse_ok("eta = 0.1:0.7:0.1\n");
    for (size_t k = 0; k < 7; ++k) {
        char decimal[16];
        snprintf(decimal, sizeof decimal, "0.%zu", k + 1);
        assert_true(statepoint_number(grains_sweep_spec_job(spec, k), "eta") == strtod(decimal, NULL));
    }
    grains_sweep_spec_free(spec);
}

static void points_are_crossed_with_lists_and_override_the_base(void **state)
{
    (void)state;
    grains_sweep_spec *spec = parse_ok("command = run\nseed = 3\nn = 60\nphi = 0.02\n"
                                       "eta = 0.4, 0.8\n"
                                       "[points]\n"
                                       "n = 100, phi = 1e-3\n"
                                       "n = 200,phi=2e-3   # spaces are optional\n"
                                       "measure = 7\n");
    assert_int_equal(grains_sweep_spec_points(spec), 6);
    struct { double n, phi, eta, measure; } expect[] = {
        {100, 1e-3, 0.4, 100}, {100, 1e-3, 0.8, 100}, {200, 2e-3, 0.4, 100},
        {200, 2e-3, 0.8, 100}, {60, 0.02, 0.4, 7},    {60, 0.02, 0.8, 7},
    };
    for (size_t k = 0; k < 6; ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(spec, k);
        assert_true(statepoint_number(j, "n") == expect[k].n);
        assert_true(statepoint_number(j, "phi") == expect[k].phi);
        assert_true(statepoint_number(j, "eta") == expect[k].eta);
        assert_true(statepoint_number(j, "measure") == expect[k].measure);
    }
    grains_sweep_spec_free(spec);
    /* a model sweep validates through the model's table */
    spec = parse_ok("command = model\nn = 100\nq = 0.5, 2\nkernel = maxwell, hard-disk\n");
    assert_string_equal(grains_sweep_spec_command(spec), "model");
    assert_int_equal(grains_sweep_spec_size(spec), 4);
    cJSON *sp = cJSON_Parse(grains_sweep_spec_job(spec, 3)->statepoint);
    assert_string_equal(cJSON_GetObjectItem(sp, "kernel")->valuestring, "hard-disk");
    assert_string_equal(cJSON_GetObjectItem(sp, "command")->valuestring, "model");
    assert_true(ts_json_number(sp, "q") == 2.0);
    cJSON_Delete(sp);
    grains_sweep_spec_free(spec);
}

static void md5_matches_rfc1321_and_md5sum(void **state)
{
    (void)state;
    struct { const char *text, *digest; } vectors[] = {
        {"", "d41d8cd98f00b204e9800998ecf8427e"},
        {"a", "0cc175b9c0f1b6a831c399e269772661"},
        {"abc", "900150983cd24fb0d6963f7d28e17f72"},
        {"message digest", "f96b697d7cb7938d525a2f31aaf161d0"},
        {"abcdefghijklmnopqrstuvwxyz", "c3fcd3d76192e4007dfb496cca67e13b"},
        {"12345678901234567890123456789012345678901234567890123456789012345678901234567890",
         "57edf4a22be3c955ac49da2e2107b67a"},
    };
    for (size_t k = 0; k < sizeof vectors / sizeof *vectors; ++k) {
        char id[33];
        grains_sweep_id(vectors[k].text, id);
        assert_string_equal(id, vectors[k].digest);
    }
    /* statepoints of every length around the 55/56/64-byte padding edges, against md5sum */
    grains_sweep_spec *spec = parse_ok("n = 60\neta = 0.4, 0.45\n");
    const char *sp = grains_sweep_spec_job(spec, 1)->statepoint;
    for (size_t cut = 50; cut < 140; cut += 7) {
        char text[256];
        snprintf(text, sizeof text, "%.*s", (int)cut, sp);
        char path[256], cmd[512], expect[64] = "", id[33];
        snprintf(path, sizeof path, "%s/md5-%ld.txt", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (long)getpid());
        FILE *f = fopen(path, "w");
        assert_non_null(f);
        fputs(text, f);
        fclose(f);
        snprintf(cmd, sizeof cmd, "md5sum '%s'", path);
        FILE *p = popen(cmd, "r");
        assert_non_null(p);
        assert_int_equal(fscanf(p, "%32s", expect), 1);
        pclose(p);
        unlink(path);
        grains_sweep_id(text, id);
        assert_string_equal(id, expect);
    }
    grains_sweep_spec_free(spec);
}

/* The canonical JSON is what Python's json.dumps(sp, sort_keys=True) writes,
 * so signac computes the same job ids. Checked with python3 when present. */
static void statepoint_is_pythons_canonical_json(void **state)
{
    (void)state;
    grains_sweep_spec *spec = parse_ok("n = 60\ninit_temperature = 1e-05, 0.0001, 1e16, 1e15, 123456.789, 2.5e-300, 7\n"
                                       "tc = 0.1:0.3:0.1\n");
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) {
        const char *sp = grains_sweep_spec_job(spec, k)->statepoint;
        assert_true(sp[0] == '{' && strstr(sp, "\"n\": 60, ") && strstr(sp, "\"command\": \"run\""));
    }
    const char *first = grains_sweep_spec_job(spec, 0)->statepoint;
    assert_non_null(strstr(first, "\"init_temperature\": 1e-05, "));
    assert_non_null(strstr(first, "\"tc\": 0.1, ")); /* wall_kick sorts after it */
    assert_non_null(strstr(grains_sweep_spec_job(spec, 2)->statepoint, "\"tc\": 0.3, "));
    assert_non_null(strstr(grains_sweep_spec_job(spec, 6)->statepoint, "\"init_temperature\": 1e+16, "));
    assert_non_null(strstr(grains_sweep_spec_job(spec, 9)->statepoint, "\"init_temperature\": 1000000000000000.0, "));
    if (system("python3 -c 'import json' >/dev/null 2>&1") != 0) {
        printf("python3 not available: the byte-for-byte check against json.dumps is skipped\n");
        grains_sweep_spec_free(spec);
        return;
    }
    char path[256];
    snprintf(path, sizeof path, "%s/sp-%ld.txt", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (long)getpid());
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) fprintf(f, "%s\n", grains_sweep_spec_job(spec, k)->statepoint);
    fclose(f);
    char cmd[600];
    snprintf(cmd, sizeof cmd,
             "python3 -c 'import json,sys,hashlib\nfor l in open(sys.argv[1]):\n"
             " s=json.dumps(json.loads(l),sort_keys=True); print(s); print(hashlib.md5(s.encode()).hexdigest())' '%s'",
             path);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    char line[4096];
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(spec, k);
        assert_non_null(fgets(line, sizeof line, p));
        line[strcspn(line, "\n")] = '\0';
        assert_string_equal(line, j->statepoint);
        assert_non_null(fgets(line, sizeof line, p));
        line[strcspn(line, "\n")] = '\0';
        assert_string_equal(line, j->id);
    }
    pclose(p);
    unlink(path);
    grains_sweep_spec_free(spec);
}

static const grains_sweep_job *find_job(const grains_sweep_spec *spec, const char *id)
{
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k)
        if (!strcmp(grains_sweep_spec_job(spec, k)->id, id)) return grains_sweep_spec_job(spec, k);
    return NULL;
}

static void seeds_depend_only_on_the_run(void **state)
{
    (void)state;
    grains_sweep_spec *a = parse_ok("seed = 11\nreplicas = 3\nn = 60\neta = 0.4, 0.8\n");
    grains_sweep_spec *b = parse_ok("seed = 11\nreplicas = 4\nn = 60\neta = 0.4, 0.6, 0.8\nphi = 0.02\n");
    grains_sweep_spec *c = parse_ok("seed = 12\nreplicas = 3\nn = 60\neta = 0.4, 0.8\n");
    /* phi = 0.02 is the default, so b holds every run of a, with the same seed */
    for (size_t k = 0; k < grains_sweep_spec_size(a); ++k) {
        const grains_sweep_job *ja = grains_sweep_spec_job(a, k);
        const grains_sweep_job *jb = find_job(b, ja->id);
        if (!jb) fail_msg("run %s of the smaller sweep is missing from the larger", ja->id);
        assert_int_equal(ja->seed, jb->seed);
        assert_string_equal(ja->statepoint, jb->statepoint);
        /* another sweep seed gives other run seeds */
        assert_true(ja->seed != grains_sweep_spec_job(c, k)->seed);
        assert_null(find_job(c, ja->id));
        assert_true(ja->seed >= 0 && ja->seed < (INT64_C(1) << 48));
        for (size_t m = 0; m < k; ++m) assert_true(grains_sweep_spec_job(a, m)->seed != ja->seed);
    }
    assert_int_equal(grains_sweep_spec_size(b), 12);
    grains_sweep_spec_free(a);
    grains_sweep_spec_free(b);
    grains_sweep_spec_free(c);
}

typedef struct bad_spec {
    const char *text;
    const char *expect; /* a substring of the one-line message */
} bad_spec;

static void bad_specs_exit_2_write_nothing(void **state)
{
    (void)state;
    const bad_spec cases[] = {
        {"n = 60\nbogus = 1\n", "unknown parameter 'bogus'"},
        {"n = 60\neta = 0.4, 1.5\n", "parameter 'eta': 1.5 is out of range"},
        {"n = 60\neta = 0.4,,0.6\n", "empty item"},
        {"n = 60\neta = 0.4,\n", "empty item"},
        {"n = 60\neta = 0.1:0.5\n", "not start:stop:step"},
        {"n = 60\neta = 0.1:0.5:0\n", "step is 0"},
        {"n = 60\neta = 0.5:0.1:0.1\n", "empty"},
        {"n = 60\neta = a:b:c\n", "must be numbers"},
        {"n = 60.5\n", "parameter 'n': '60.5' is not an integer"},
        {"n = 10:20:2.5\n", "parameter 'n'"},
        {"replicas = 0\nn = 60\n", "replicas"},
        {"seed = 1, 2\nn = 60\n", "'seed' takes one value"},
        {"command = simulate\n", "command 'simulate'"},
        {"analyze = maybe\n", "analyze"},
        {"n = 60\nn = 70\n", "'n' is already set"},
        {"[runs]\nn = 60\n", "unknown section '[runs]'"},
        {"n 60\n", "expected 'name = value'"},
        {"n = 60\n[points]\nn = 100, phi\n", "expected 'name = value'"},
        {"n = 60\n[points]\nn = 100,, phi = 0.01\n", "stray comma"},
        {"n = 60\n[points]\nphi = 0.01:0.02:0.01\n", "single values"},
        {"eta = 0.4, 0.6\n[points]\neta = 0.5\n", "'eta' is varied"},
        {"n = 60\n[points]\nreplicas = 2\n", "whole sweep"},
        {"n = 60\n[points]\nphi = 0.01, phi = 0.02\n", "set twice"},
        {"n = 60\n[points]\n", "lists no point"},
        {"n = 60\ndrive = wall\nbox = circle, periodic\n", "point 2 (box=periodic): parameter 'drive'"},
        {"command = model\nn = 100\nphi = 0.1\n", "unknown parameter 'phi' of grains model"},
        {"n = 60\neta = 0.4, 0.4\n", "same parameters"},
    };
    char *dir = strdup(ts_tmpdir("sweep-bad"));
    for (size_t c = 0; c < sizeof cases / sizeof *cases; ++c) {
        char spec[600], out[600], args[1400], err[4096];
        snprintf(spec, sizeof spec, "%s/bad%zu.spec", dir, c);
        snprintf(out, sizeof out, "%s/out%zu", dir, c);
        FILE *f = fopen(spec, "w");
        assert_non_null(f);
        fputs(cases[c].text, f);
        fclose(f);
        snprintf(args, sizeof args, "sweep '%s' --out '%s' --quiet", spec, out);
        int rc = ts_run_cli(args, err, sizeof err);
        if (rc != 2) fail_msg("case %zu (%s): exit %d, expected 2; stderr: %s", c, cases[c].text, rc, err);
        if (!strstr(err, cases[c].expect)) fail_msg("case %zu: message '%s' lacks '%s'", c, err, cases[c].expect);
        if (strchr(err, '\n') != err + strlen(err) - 1) fail_msg("case %zu: not one line: '%s'", c, err);
        char file[32];
        snprintf(file, sizeof file, "bad%zu.spec", c);
        if (!strstr(err, file)) fail_msg("case %zu: the message does not name the file: '%s'", c, err);
        if (ts_exists(out)) fail_msg("case %zu: '%s' was written", c, out);
    }
    /* the command line itself */
    const char *bad_args[] = {"sweep", "sweep '%s/none.spec' --out '%s/x'", "sweep --jobs 0 a.spec --out x",
                              "sweep a.spec b.spec --out x", "sweep --frobnicate"};
    for (size_t c = 0; c < sizeof bad_args / sizeof *bad_args; ++c) {
        char args[1400], err[4096];
        snprintf(args, sizeof args, bad_args[c], dir, dir);
        assert_int_equal(ts_run_cli(args, err, sizeof err), 2);
        assert_true(strlen(err) > 0);
    }
    char x[700];
    snprintf(x, sizeof x, "%s/x", dir);
    assert_false(ts_exists(x));
    ts_rmtree(dir);
    free(dir);
}

/* A caller's smaller limit refuses the SPEC before any run is built, naming the limit
 * (reproduce's presets: a range of 1e5 values used to build every run first). */
static void a_smaller_run_limit_refuses_before_building(void **state)
{
    (void)state;
    const char *text = "replicas = 3\nn = 100\nphi = 0.01, 0.02\n"; /* 6 runs */
    grains_sweep_spec *spec = NULL;
    char err[1024] = "";
    assert_int_equal(grains_sweep_spec_parse_string_max(text, "limited", 5, &spec, err, sizeof err), -1);
    assert_null(spec);
    assert_non_null(strstr(err, "more than 5 runs"));
    assert_int_equal(grains_sweep_spec_parse_string_max(text, "limited", 6, &spec, err, sizeof err), 0);
    assert_int_equal(grains_sweep_spec_size(spec), 6);
    grains_sweep_spec_free(spec);
    /* a range of 1e5 values: refused at once against a limit of 1024 */
    assert_int_equal(grains_sweep_spec_parse_string_max("tc = 1:100000:1\n", "wide", 1024, &spec, err, sizeof err),
                     -1);
    assert_non_null(strstr(err, "more than 1024 runs"));
}

/* The run parameters of issue 26 (beta, inertia, init_rotational_temperature,
 * restitution_law, viscoelastic_delta) at their defaults are not in a run's statepoint: a
 * point of the paper's model keeps the id and seed it had before they existed (the id
 * below is base dd1e399's for this spec: grains sweep --list); given, they are in it. */
static void added_parameters_keep_old_ids(void **state)
{
    (void)state;
    grains_sweep_spec *spec = parse_ok("n = 100\neta = 0.8\nmeasure = 5\n");
    const grains_sweep_job *j = grains_sweep_spec_job(spec, 0);
    assert_string_equal(j->id, "e2485fff7af3bf6dfae8894638e3300f");
    cJSON *sp = cJSON_Parse(j->statepoint);
    assert_null(cJSON_GetObjectItemCaseSensitive(sp, "beta"));
    assert_null(cJSON_GetObjectItemCaseSensitive(sp, "restitution_law"));
    cJSON_Delete(sp);
    grains_sweep_spec_free(spec);
    spec = parse_ok("n = 100\neta = 0.8\nmeasure = 5\nbeta = 0\nrestitution_law = viscoelastic\n");
    j = grains_sweep_spec_job(spec, 0);
    assert_string_not_equal(j->id, "e2485fff7af3bf6dfae8894638e3300f");
    assert_true(statepoint_number(j, "beta") == 0.0);
    assert_true(statepoint_number(j, "init_rotational_temperature") == 1.0); /* resolved for rough disks */
    grains_sweep_spec_free(spec);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lists_and_ranges_make_a_product_last_fastest),
        cmocka_unit_test(added_parameters_keep_old_ids),
        cmocka_unit_test(range_forms),
        cmocka_unit_test(points_are_crossed_with_lists_and_override_the_base),
        cmocka_unit_test(md5_matches_rfc1321_and_md5sum),
        cmocka_unit_test(statepoint_is_pythons_canonical_json),
        cmocka_unit_test(seeds_depend_only_on_the_run),
        cmocka_unit_test(bad_specs_exit_2_write_nothing),
        cmocka_unit_test(a_smaller_run_limit_refuses_before_building),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
