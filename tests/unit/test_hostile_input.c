/* Hostile or careless numbers (issue 15): extreme integers in sweep ranges and run
 * lengths, settings that cannot work or cannot finish. Each must give exit 2 and
 * one line naming the parameter, in well under a second, never a signal or a hang. */
#include "test_support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void expect_refused(const char *args, const char *name)
{
    char err[4096];
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2) fail_msg("grains %s: exit %d (expected 2): %s", args, rc, err);
    if (!strstr(err, name)) fail_msg("grains %s: the message does not name '%s': %s", args, name, err);
    const char *nl = strchr(err, '\n');
    if (!nl || nl[1] != '\0') fail_msg("grains %s: expected one line, got: %s", args, err);
}

static void write_spec(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void sweep_ranges_with_extreme_integers(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("extreme");
    char spec[1100], cmd[2400];
    snprintf(spec, sizeof spec, "%s/spec", base);
    /* (stop - start) / step = LLONG_MIN / -1 raised SIGFPE; stop - start overflowed */
    const char *ranges[] = {
        "n = 0:-9223372036854775808:-1\n",
        "n = -9223372036854775808:9223372036854775807:1\n",
        "n = 9223372036854775807:-9223372036854775808:-1\n",
        "n = -9223372036854775808:9223372036854775807:9223372036854775807\n",
        "eta = 0:1e308:1e-308\n",
        "eta = -1e308:1e308:1e-300\n",
        /* products of counts: 1000 x 1000 x 1000 points, and replicas on top */
        "n = 1:1000:1\nphi = 1:1000:1\neta = 1:1000:1\n",
        "replicas = 1000\nn = 1:1000:1\nphi = 1:1000:1\n",
    };
    for (size_t k = 0; k < sizeof ranges / sizeof *ranges; ++k) {
        write_spec(spec, ranges[k]);
        snprintf(cmd, sizeof cmd, "sweep '%s' --list", spec);
        expect_refused(cmd, "spec");
    }
    /* the widest integer range that fits still works exactly */
    write_spec(spec, "seed = 1\nn = 9223372036854775800:9223372036854775807:7\n");
    snprintf(cmd, sizeof cmd, "sweep '%s' --list", spec);
    char err[4096];
    int rc = ts_run_cli(cmd, err, sizeof err);
    assert_int_equal(rc, 2); /* n above its range [2, 1e8]: refused by the table, not by a signal */
    assert_non_null(strstr(err, "'n'"));
    ts_rmtree(base);
}

static void run_lengths_beyond_64_bit_counts(void **state)
{
    (void)state;
    expect_refused("run --set n=100000000 --set measure=1e12 --out /tmp/never", "measure");
    expect_refused("run --set n=100000000 --set equilibrate=1e12 --out /tmp/never", "equilibrate");
    expect_refused("model --set n=100000000 --set measure=1e12 --out /tmp/never", "measure");
    expect_refused("run --set n=10000000 --set snapshot_every=1 --set max_snapshots=1000000 --out /tmp/never",
                   "max_snapshots");
    assert_false(ts_exists("/tmp/never"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sweep_ranges_with_extreme_integers),
        cmocka_unit_test(run_lengths_beyond_64_bit_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
