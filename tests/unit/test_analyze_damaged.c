/* A data.h5 whose histogram attributes are not counts (NaN, negative, fractional,
 * beyond 2^64) or whose range is not finite is refused by grains analyze (exit 2,
 * "unreadable"): fuzz/fuzz_analyze.c found the cast of such a double to uint64_t,
 * which is undefined behaviour. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <hdf5.h>

#include "grains/histogram.h"
#include "grains/output.h"

/* DIR/data.h5 with a good velocity histogram, then attribute name set to value. */
static void write_data(const char *dir, const char *name, double value)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = grains_h5_create(path);
    assert_true(f >= 0);
    grains_histogram h;
    assert_int_equal(grains_histogram_init(&h, -5.0, 5.0, 50), 0);
    for (int k = 0; k < 5000; ++k) grains_histogram_add(&h, 4.0 * sin(k * 0.37));
    assert_int_equal(grains_h5_write_histogram(f, "velocity/histogram", &h), 0);
    grains_histogram_free(&h);
    if (name) {
        hid_t ds = H5Dopen2(f, "velocity/histogram", H5P_DEFAULT);
        assert_true(ds >= 0);
        assert_true(H5Adelete(ds, name) >= 0);
        assert_int_equal(grains_h5_set_attr_double(ds, name, value), 0);
        H5Dclose(ds);
    }
    char err[512];
    assert_int_equal(grains_h5_commit(f, 1, path, err, sizeof err), 0);
}

static int read_back(const char *dir)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    grains_histogram h;
    int rc = grains_h5_read_histogram(f, "velocity/histogram", &h);
    if (rc == 0) grains_histogram_free(&h);
    H5Fclose(f);
    return rc;
}

static void histogram_attributes_that_are_not_counts_are_refused(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("analyze_damaged");
    char cmd[1400], err[4096];
    /* intact: read and analysed */
    write_data(dir, NULL, 0.0);
    assert_int_equal(read_back(dir), 0);
    snprintf(cmd, sizeof cmd, "analyze --quiet '%s'", dir);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);

    static const struct { const char *name; double value; } bad[] = {
        {"n", NAN}, {"n", -1.0}, {"n", 0.5}, {"n", 1e30}, {"underflow", -INFINITY}, {"overflow", NAN},
        {"lo", -INFINITY}, {"hi", NAN},
    };
    for (size_t k = 0; k < sizeof bad / sizeof *bad; ++k) {
        ts_rmtree(dir);
        dir = ts_tmpdir("analyze_damaged");
        write_data(dir, bad[k].name, bad[k].value);
        if (read_back(dir) == 0) fail_msg("%s = %g was read as a histogram", bad[k].name, bad[k].value);
        snprintf(cmd, sizeof cmd, "analyze --quiet '%s'", dir);
        assert_int_equal(ts_run_cli(cmd, err, sizeof err), 2);
        assert_non_null(strstr(err, "unreadable"));
        char json[1300];
        snprintf(json, sizeof json, "%s/analysis.json", dir);
        assert_false(ts_exists(json));
    }
    ts_rmtree(dir);
}

int main(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(histogram_attributes_that_are_not_counts_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
