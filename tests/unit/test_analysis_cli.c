/* grains analyze end to end: a synthetic data.h5 written with the output
 * helpers is analysed by the library call (grains_analyze_dir); the command's bad
 * input exits 2 and writes nothing. */
#include "test_support.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <hdf5.h>

#include "grains/analysis.h"
#include "grains/analyze.h"
#include "grains/config.h"
#include "grains/histogram.h"
#include "grains/output.h"
#include "grains/rng.h"

typedef struct fake_params {
    int box;
    int64_t n;
    double phi, eta;
} fake_params;

static const char *const box_choices[] = {"periodic", "circle", NULL};
static const grains_param_spec fake_table[] = {
    {"box", GRAINS_PARAM_CHOICE, offsetof(fake_params, box), "circle", 0, 0, box_choices, "", "box", 0, NULL},
    {"n", GRAINS_PARAM_INT, offsetof(fake_params, n), "350", 1, 1e9, NULL, "", "particles", 0, NULL},
    {"phi", GRAINS_PARAM_DOUBLE, offsetof(fake_params, phi), "0.05", 0, 1, NULL, "", "area fraction", 0, NULL},
    {"eta", GRAINS_PARAM_DOUBLE, offsetof(fake_params, eta), "0.8", 0, 1, NULL, "", "restitution", 0, NULL},
    {NULL, 0, 0, NULL, 0, 0, NULL, NULL, NULL, 0, NULL},
};

static void gaussian_histogram(grains_histogram *h, grains_rng *rng, double sigma, int n)
{
    assert_int_equal(grains_histogram_init(h, -8.0, 8.0, 320), 0);
    for (int i = 0; i < n; ++i) grains_histogram_add(h, sigma * grains_rng_gaussian(rng));
}

/* data.h5 with the whole-system histogram and, if full, rings (ring 3 left
 * empty), profiles and N_6r. Returns sigma of the whole-system histogram. */
static double write_data(const char *dir, int full, double *n6r_mean)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(f >= 0);
    fake_params p = {.box = 1, .n = 350, .phi = 0.05, .eta = 0.8};
    assert_int_equal(grains_h5_write_params(f, "run", fake_table, &p, 42), 0);
    grains_rng rng;
    grains_rng_init(&rng, 5, "test-analysis-cli");
    grains_histogram h;
    gaussian_histogram(&h, &rng, 1.0, 400000);
    assert_int_equal(grains_h5_write_histogram(f, "velocity/histogram", &h), 0);
    double sigma = sqrt(h.sum2 / (double)h.n);
    grains_histogram_free(&h);
    if (full) {
        for (int r = 0; r < 5; ++r) {
            char name[64];
            snprintf(name, sizeof name, "velocity/rings/%d", r);
            gaussian_histogram(&h, &rng, 0.5 + 0.2 * r, r == 3 ? 0 : 100000);
            assert_int_equal(grains_h5_write_histogram(f, name, &h), 0);
            grains_histogram_free(&h);
        }
        double edges[11], rho[10], v2[10], observations[10];
        for (int k = 0; k <= 10; ++k) edges[k] = 0.1 * k;
        for (int k = 0; k < 10; ++k) {
            rho[k] = 100.0 - 5.0 * k;
            v2[k] = 1.0 + 0.1 * k;
            observations[k] = 1000.0 * (k + 1);
        }
        assert_int_equal(grains_h5_write_doubles(f, "profiles/r_edges", edges, 11), 0);
        assert_int_equal(grains_h5_write_doubles(f, "profiles/density", rho, 10), 0);
        assert_int_equal(grains_h5_write_doubles(f, "profiles/v2", v2, 10), 0);
        assert_int_equal(grains_h5_write_doubles(f, "profiles/observations", observations, 10), 0);
        assert_int_equal(grains_histogram_init(&h, -0.5, 40.5, 41), 0);
        /* N_6r: 3 counts of k for k = 0..6 (a small unimodal distribution) */
        for (int k = 0; k <= 6; ++k)
            for (int i = 0; i < 3 * (k < 3 ? k + 1 : 7 - k); ++i) grains_histogram_add(&h, k);
        *n6r_mean = h.sum1 / (double)h.n;
        assert_int_equal(grains_h5_write_histogram(f, "neighbours/n6r", &h), 0);
        grains_histogram_free(&h);
    }
    H5Fclose(f);
    return sigma;
}

static int count_lines(const char *path, int *first_is_header)
{
    char *text = ts_read_file(path, NULL);
    if (!text) return -1;
    int n = 0;
    for (char *p = text; *p; ++p) n += (*p == '\n');
    *first_is_header = text[0] == '#';
    free(text);
    return n;
}

static const char *const tables[] = {"pdf.tsv", "transform_positive.tsv", "transform_folded.tsv",
                                     "local_exponent.tsv", "fit.tsv", NULL};

/* Checks analysis.json (exponents, sigma_x, rings, N_6r, verdict) and every
 * table of a full synthetic run. */
static void test_end_to_end(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("analysis-cli");
    assert_non_null(dir);
    double n6r_mean = 0.0;
    double sigma = write_data(dir, 1, &n6r_mean);
    char err[GRAINS_ERR_LEN];
    int rc = grains_analyze_dir(dir, NULL, NULL, err, sizeof err);
    if (rc != 0) print_error("grains_analyze_dir: %s\n", err);
    assert_int_equal(rc, 0);
    cJSON *j = ts_read_json(dir, "analysis.json");
    assert_non_null(j);
    assert_float_equal(ts_json_number(j, "sigma_x"), sigma, 1e-9);
    assert_float_equal(ts_json_number(j, "kurtosis_x"), 3.0, 0.05);
    double alpha = ts_json_number(j, "alpha"), alpha_err = ts_json_number(j, "alpha_err");
    assert_true(alpha_err > 0.0 && alpha_err < 0.05);
    assert_true(fabs(alpha - 2.0) <= 3.0 * alpha_err);
    assert_true(isfinite(ts_json_number(j, "alpha_1")) && isfinite(ts_json_number(j, "alpha_2")));
    assert_true(isfinite(ts_json_number(j, "v_c")) && isfinite(ts_json_number(j, "v_c_err")));
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(j, "one_exponent_enough")));
    assert_string_equal(cJSON_GetObjectItem(j, "verdict")->valuestring, "one exponent");
    /* run parameters carried over */
    assert_float_equal(ts_json_number(j, "source.phi"), 0.05, 1e-15);
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "source"), "box")->valuestring, "circle");

    const cJSON *rings = cJSON_GetObjectItem(j, "rings");
    assert_int_equal(cJSON_GetArraySize(rings), 5);
    for (int r = 0; r < 5; ++r) {
        const cJSON *ring = cJSON_GetArrayItem(rings, r);
        assert_float_equal(ts_json_number(ring, "ring"), r, 0);
        if (r == 3) { /* empty: reported, not analysed */
            assert_float_equal(ts_json_number(ring, "n_values"), 0, 0);
            assert_true(isnan(ts_json_number(ring, "alpha")));
            continue;
        }
        assert_float_equal(ts_json_number(ring, "sigma_x"), 0.5 + 0.2 * r, 0.01);
        double a = ts_json_number(ring, "alpha"), e = ts_json_number(ring, "alpha_err");
        assert_true(e > 0.0 && fabs(a - 2.0) <= 3.0 * e);
    }
    assert_float_equal(ts_json_number(j, "n6r.mean"), n6r_mean, 1e-12);
    assert_true(isfinite(ts_json_number(j, "n6r.bimodality_coefficient")));
    assert_false(cJSON_IsTrue(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "n6r"), "bimodal")));
    cJSON_Delete(j);

    char path[1200];
    int header;
    for (int r = -1; r < 5; ++r) {
        if (r == 3) continue;
        for (const char *const *t = tables; *t; ++t) {
            if (r < 0) snprintf(path, sizeof path, "%s/%s", dir, *t);
            else snprintf(path, sizeof path, "%s/ring%d_%s", dir, r, *t);
            int lines = count_lines(path, &header);
            if (lines < 10) print_error("%s: %d lines\n", path, lines);
            assert_true(lines >= 10);
            assert_true(header);
        }
    }
    snprintf(path, sizeof path, "%s/pdf.tsv", dir);
    assert_int_equal(count_lines(path, &header), 320 + 1); /* every bin and the header */
    snprintf(path, sizeof path, "%s/ring3_pdf.tsv", dir);
    assert_false(ts_exists(path));
    snprintf(path, sizeof path, "%s/profiles.tsv", dir);
    assert_int_equal(count_lines(path, &header), 10 + 1);
    assert_true(header);
    {
        /* row k: density_err = density / sqrt(observations), count = observations */
        char *text = ts_read_file(path, NULL);
        assert_non_null(text);
        int k = 0;
        for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
            if (line[0] == '#') continue;
            double lo, hi, mid, rho, err, v2, cnt;
            assert_int_equal(sscanf(line, "%lf %lf %lf %lf %lf %lf %lf", &lo, &hi, &mid, &rho, &err, &v2, &cnt), 7);
            assert_float_equal(cnt, 1000.0 * (k + 1), 0);
            assert_float_equal(err, rho / sqrt(cnt), 1e-5 * rho / sqrt(cnt)); /* printed to 6 digits */
            ++k;
        }
        assert_int_equal(k, 10);
        free(text);
    }
    snprintf(path, sizeof path, "%s/n6r.tsv", dir);
    assert_int_equal(count_lines(path, &header), 41 + 1);
    assert_true(header);
    ts_rmtree(dir);
}

/* --tables: only the tables named are written (for the whole system and every ring), an
 * earlier analysis's copy of the others is removed, analysis.json is the same but for
 * options.tables and files; an unknown name is bad input (exit 2, nothing written). */
static void test_table_selection(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("analysis-tables");
    double n6r_mean = 0.0;
    write_data(dir, 1, &n6r_mean);
    char err[GRAINS_ERR_LEN], path[1200], args[1400];
    assert_int_equal(grains_analyze_dir(dir, NULL, NULL, err, sizeof err), 0);
    char *all = ts_read_file((snprintf(path, sizeof path, "%s/analysis.json", dir), path), NULL);
    assert_non_null(all);
    snprintf(args, sizeof args, "analyze '%s' --quiet --tables fit,n6r", dir);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    cJSON *j = ts_read_json(dir, "analysis.json");
    assert_non_null(j);
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "options"), "tables")->valuestring, "fit,n6r");
    const cJSON *files = cJSON_GetObjectItem(j, "files"), *f;
    int nfiles = 0;
    cJSON_ArrayForEach(f, files) {
        const char *name = f->valuestring, *base = strncmp(name, "ring", 4) ? name : name + 6;
        assert_true(!strcmp(base, "fit.tsv") || !strcmp(base, "n6r.tsv"));
        ++nfiles;
    }
    assert_int_equal(nfiles, 1 + 4 + 1); /* fit.tsv, ring{0,1,2,4}_fit.tsv, n6r.tsv */
    const char *gone[] = {"pdf.tsv", "ring2_pdf.tsv", "transform_folded.tsv", "local_exponent.tsv", "profiles.tsv"};
    for (size_t k = 0; k < sizeof gone / sizeof *gone; ++k) {
        snprintf(path, sizeof path, "%s/%s", dir, gone[k]);
        if (ts_exists(path)) fail_msg("%s is left from the earlier analysis", gone[k]);
    }
    snprintf(path, sizeof path, "%s/ring2_fit.tsv", dir);
    assert_true(ts_exists(path));
    /* the numbers are those of the full analysis */
    cJSON *full = cJSON_Parse(all);
    assert_non_null(full);
    assert_float_equal(ts_json_number(j, "alpha"), ts_json_number(full, "alpha"), 0);
    assert_float_equal(ts_json_number(j, "n6r.mean"), ts_json_number(full, "n6r.mean"), 0);
    cJSON_Delete(full);
    cJSON_Delete(j);
    free(all);
    snprintf(args, sizeof args, "analyze '%s' --quiet --tables fit,pdfs", dir);
    snprintf(path, sizeof path, "%s/analysis.json", dir);
    unlink(path);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2 || !strstr(err, "'pdfs' is not a table")) fail_msg("--tables fit,pdfs: exit %d: %s", rc, err);
    assert_false(ts_exists(path));
    ts_rmtree(dir);
}

/* On a real run: every sample counts every disk once in the radial profile, so the
 * profile's counts add up to n x samples exactly (a per-sample mean in their place,
 * as before, made the density errors sqrt(samples) too large); and the density
 * variation within the rings is recomputed from the profile table. */
static void test_profile_counts_of_a_run(void **state)
{
    (void)state;
    const char *sets[] = {"box=circle", "drive=wall", "n=120", "phi=0.05", "eta=0.9", "equilibrate=5",
                          "measure=20", NULL};
    const char *dir;
    cJSON *s = ts_run_engine(sets, "analysis-profile", &dir);
    assert_non_null(s);
    double samples = ts_json_number(s, "samples");
    assert_true(samples > 10);
    char err[GRAINS_ERR_LEN], path[1200];
    assert_int_equal(grains_analyze_dir(dir, NULL, NULL, err, sizeof err), 0);
    snprintf(path, sizeof path, "%s/profiles.tsv", dir);
    char *text = ts_read_file(path, NULL);
    assert_non_null(text);
    double total = 0.0;
    /* the density variation within each ring, recomputed here from the table: 5 rings
     * of 4 sub-rings, positions over the area a centre reaches (r <= R - r_disk) */
    double reach = 1.0 - sqrt(0.05 / 120.0), obs[5][4] = {{0}}, area[5][4] = {{0}};
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '#') continue;
        double lo, hi, mid, rho, err, v2, cnt;
        assert_int_equal(sscanf(line, "%lf %lf %lf %lf %lf %lf %lf", &lo, &hi, &mid, &rho, &err, &v2, &cnt), 7);
        total += cnt;
        int sub = (int)(mid * 20.0);
        double a = fmin(hi, reach), b = fmin(lo, reach);
        obs[sub / 4][sub % 4] += cnt;
        area[sub / 4][sub % 4] += a * a - b * b;
    }
    free(text);
    assert_float_equal(total, 120.0 * samples, 0);
    cJSON *an = ts_read_json(dir, "analysis.json");
    assert_non_null(an);
    const cJSON *rings = cJSON_GetObjectItem(an, "rings");
    double largest = 0.0;
    for (int k = 0; k < 5; ++k) {
        double o = 0.0, ar = 0.0, hi = 0.0, lo = INFINITY;
        for (int j = 0; j < 4; ++j) {
            o += obs[k][j];
            ar += area[k][j];
            hi = fmax(hi, obs[k][j] / area[k][j]);
            lo = fmin(lo, obs[k][j] / area[k][j]);
        }
        double want = (hi - lo) / (o / ar);
        double got = ts_json_number(cJSON_GetArrayItem(rings, k), "density_variation");
        assert_float_equal(got, want, 1e-9 * want);
        largest = fmax(largest, want);
    }
    assert_float_equal(ts_json_number(an, "ring_density_variation_max"), largest, 1e-9 * largest);
    cJSON_Delete(an);
    cJSON_Delete(s);
}

/* Checks that a file with only the whole-system histogram is analysed and the
 * absent datasets are listed, with no ring, profile or N_6r tables. */
static void test_missing_optional_datasets(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("analysis-cli-min");
    double unused;
    write_data(dir, 0, &unused);
    char err[GRAINS_ERR_LEN], path[1200];
    grains_analyze_options o = grains_analyze_defaults();
    o.fit_min = 0.5;
    o.fit_max = 3;
    assert_int_equal(grains_analyze_dir(dir, &o, NULL, err, sizeof err), 0);
    cJSON *j = ts_read_json(dir, "analysis.json");
    assert_non_null(j);
    assert_true(isfinite(ts_json_number(j, "alpha")));
    assert_true(ts_json_number(j, "fit_u_min") >= 0.5 && ts_json_number(j, "fit_u_max") <= 3.0);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(j, "rings")), 0);
    /* 5 rings, profiles, neighbours/n6r, neighbours/largest_cluster */
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(j, "missing")), 5 + 3);
    assert_null(cJSON_GetObjectItem(j, "n6r"));
    assert_null(cJSON_GetObjectItem(j, "cluster"));
    cJSON_Delete(j);
    snprintf(path, sizeof path, "%s/ring0_pdf.tsv", dir);
    assert_false(ts_exists(path));
    snprintf(path, sizeof path, "%s/n6r.tsv", dir);
    assert_false(ts_exists(path));
    ts_rmtree(dir);
}

/* Runs analyze with args on dir and checks: exit 2, one line on stderr,
 * neither analysis.json nor any table written. */
static void expect_bad_input(const char *dir, const char *args)
{
    char err[2048];
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2) print_error("'%s' gave %d: %s\n", args, rc, err);
    assert_int_equal(rc, 2);
    int lines = 0;
    for (const char *p = err; *p; ++p) lines += (*p == '\n');
    assert_int_equal(lines, 1);
    if (dir) {
        char path[1200];
        snprintf(path, sizeof path, "%s/analysis.json", dir);
        assert_false(ts_exists(path));
        snprintf(path, sizeof path, "%s/pdf.tsv", dir);
        assert_false(ts_exists(path));
    }
}

/* Checks missing DIR, no data.h5, a file that is not HDF5, a histogram without
 * its attributes, bad options and an empty fit range. */
static void test_bad_input(void **state)
{
    (void)state;
    char args[1400], path[1200];
    expect_bad_input(NULL, "analyze");
    expect_bad_input(NULL, "analyze /nonexistent/grains-analysis-dir");

    const char *empty = ts_tmpdir("analysis-bad-empty");
    snprintf(args, sizeof args, "analyze '%s'", empty);
    expect_bad_input(empty, args);

    const char *garbage = ts_tmpdir("analysis-bad-garbage");
    snprintf(path, sizeof path, "%s/data.h5", garbage);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("not an HDF5 file\n", f);
    fclose(f);
    snprintf(args, sizeof args, "analyze '%s'", garbage);
    expect_bad_input(garbage, args);

    const char *broken = ts_tmpdir("analysis-bad-broken");
    snprintf(path, sizeof path, "%s/data.h5", broken);
    hid_t h5 = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    uint64_t counts[4] = {1, 2, 3, 4};
    assert_int_equal(grains_h5_write_u64s(h5, "velocity/histogram", counts, 4), 0); /* no attributes */
    H5Fclose(h5);
    snprintf(args, sizeof args, "analyze '%s'", broken);
    expect_bad_input(broken, args);

    const char *good = ts_tmpdir("analysis-bad-options");
    double unused;
    write_data(good, 0, &unused);
    snprintf(args, sizeof args, "analyze '%s' --fit-min abc", good);
    expect_bad_input(good, args);
    snprintf(args, sizeof args, "analyze '%s' --fit-min 3 --fit-max 1", good);
    expect_bad_input(good, args);
    snprintf(args, sizeof args, "analyze '%s' --bogus", good);
    expect_bad_input(good, args);
    /* a cluster threshold of 0 or less put every sample in a cluster (was accepted) */
    const char *thresholds[] = {"-5", "0", "1e308"};
    for (int k = 0; k < 3; ++k) {
        snprintf(args, sizeof args, "analyze '%s' --cluster-threshold %s", good, thresholds[k]);
        expect_bad_input(good, args);
    }
    snprintf(args, sizeof args, "analyze '%s' --fit-max", good);
    expect_bad_input(good, args);
    snprintf(args, sizeof args, "analyze '%s' '%s'", good, empty);
    expect_bad_input(good, args);

    ts_rmtree(empty);
    ts_rmtree(garbage);
    ts_rmtree(broken);
    ts_rmtree(good);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_end_to_end),
        cmocka_unit_test(test_table_selection),
        cmocka_unit_test(test_profile_counts_of_a_run),
        cmocka_unit_test(test_missing_optional_datasets),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
