/* Hostile input, second pass (issue 28): numbers that only strtod would read
 * (hexadecimal, "inf", spaces), and control characters in what an error message echoes
 * (a newline in a path would split the one line of an error; an escape sequence would
 * rewrite the terminal), a hard link planted as a lock file, no file descriptor or
 * memory left (ulimit -n, ulimit -v). The CLI cases go through the command line, so GRAINS_TEST_CLI
 * runs them against another build (each failed with main dd1e399). */
#include "test_support.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "grains/config.h"
#include "grains/run.h"
#include "grains/sweep.h"
#include "grains/util.h"

/* exit 2, one line, naming `name` (and, when given, saying `said`) */
static void expect_refused(const char *args, const char *name, const char *said)
{
    char err[4096];
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2) fail_msg("grains %s: exit %d (expected 2): %s", args, rc, err);
    if (!strstr(err, name)) fail_msg("grains %s: the message does not name '%s': %s", args, name, err);
    if (said && !strstr(err, said)) fail_msg("grains %s: does not say '%s': %s", args, said, err);
    const char *nl = strchr(err, '\n');
    if (!nl || nl[1] != '\0') fail_msg("grains %s: expected one line, got: %s", args, err);
}

/* a small run in dir: finished, or (stop) stopped at its first checkpoint */
static void small_run(const char *dir, int stop)
{
    char args[2048], err[2048];
    snprintf(args, sizeof args, "run --set n=40 --set measure=%s --set equilibrate=2 --out '%s' --quiet%s",
             stop ? "2000" : "20", dir, stop ? " --stop-after-events 1" : "");
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != (stop ? 3 : 0)) fail_msg("grains %s: exit %d: %s", args, rc, err);
}

/* ---- numbers: decimal only ----------------------------------------------------------- */

static void parameters_are_decimal_numbers(void **state)
{
    (void)state;
    grains_run_params p;
    grains_run_params_defaults(&p);
    char err[GRAINS_ERR_LEN];
    /* accepted: signs, a decimal point, an exponent; an integer written as a whole real */
    const char *ok[] = {"n=16", "n=+16", "n=1e1", "n=1.6e1", "n=160E-1", "eta=0.5", "eta=.5", "eta=+5e-1",
                        "phi=1e-3", "seed=0"};
    for (size_t k = 0; k < sizeof ok / sizeof *ok; ++k)
        if (grains_params_set(grains_run_param_table, &p, ok[k], err, sizeof err) != 0)
            fail_msg("%s refused: %s", ok[k], err);
    /* refused: what strtod or strtoll also take */
    const char *bad[] = {"n=0x10", "n=0X10", "n=0x1p4", "seed=0x7", "n=inf", "n=1e", "n=.e1", "n=1 6",
                         "eta=0x1p-1", "eta=0x.8", "eta=infinity", "eta=nan(1)", "phi=1e-3f", "eta=--1"};
    for (size_t k = 0; k < sizeof bad / sizeof *bad; ++k) {
        err[0] = '\0';
        if (grains_params_set(grains_run_param_table, &p, bad[k], err, sizeof err) == 0)
            fail_msg("%s accepted", bad[k]);
        char name[32];
        snprintf(name, sizeof name, "'%.*s'", (int)(strchr(bad[k], '=') - bad[k]), bad[k]);
        if (!strstr(err, name)) fail_msg("%s: the message does not name %s: %s", bad[k], name, err);
    }
    assert_true(grains_is_decimal_number("-0.5e+3"));
    assert_false(grains_is_decimal_number(" 5"));
    assert_false(grains_is_decimal_number("5 "));
    assert_false(grains_is_decimal_number(""));
    assert_false(grains_is_decimal_number("+"));
}

static void hexadecimal_is_refused_everywhere(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("hex");
    char args[2400], out[1100], spec[1100];
    snprintf(out, sizeof out, "%s/never", base);
    snprintf(args, sizeof args, "run --set n=0x10 --out '%s'", out);
    expect_refused(args, "'n'", "decimal");
    snprintf(args, sizeof args, "run --set eta=0x1p-1 --out '%s'", out);
    expect_refused(args, "'eta'", "decimal");
    snprintf(args, sizeof args, "run --set n=20 --checkpoint-every 0x10 --out '%s'", out);
    expect_refused(args, "--checkpoint-every", NULL);
    snprintf(args, sizeof args, "model --set n=0x20 --out '%s'", out);
    expect_refused(args, "'n'", "decimal");
    /* a SPEC's values and ranges */
    snprintf(spec, sizeof spec, "%s/hex.spec", base);
    FILE *f = fopen(spec, "w");
    assert_non_null(f);
    fputs("n = 20:0x20:4\nmeasure = 2\n", f);
    fclose(f);
    snprintf(args, sizeof args, "sweep '%s' --out '%s'", spec, out);
    expect_refused(args, "n", NULL);
    f = fopen(spec, "w");
    assert_non_null(f);
    fputs("n = 20\nmeasure = 2\nseed = 0x10\n", f);
    fclose(f);
    expect_refused(args, "seed", NULL);
    snprintf(args, sizeof args, "sweep '%s' --jobs 0x2 --out '%s'", spec, out);
    expect_refused(args, "--jobs", NULL);
    assert_false(ts_exists(out));
    ts_rmtree(base);
}

/* A range is held to the bound on runs before its values are made: each value costs a
 * shortest round-trip formatting, and grains reproduce's bound of a few thousand runs
 * per group was checked only after a range of 10^6 values had been expanded (42 s
 * under the sanitizers: a fuzz timeout, the input below). */
static void a_range_is_bounded_before_it_is_expanded(void **state)
{
    (void)state;
    const char *specs[] = {"eta = 0.4\ndt = 0.01, 1.031:1000000:1, 0.05\n", "n = 20:2000000:1\n",
                           "eta = 0:1:0.0000001\n"};
    for (size_t k = 0; k < sizeof specs / sizeof *specs; ++k) {
        grains_sweep_spec *spec = NULL;
        char err[512];
        double t0 = grains_now_seconds();
        int rc = grains_sweep_spec_parse_string_max(specs[k], "hostile", 1024, &spec, err, sizeof err);
        double dt = grains_now_seconds() - t0;
        if (rc == 0 || spec) fail_msg("%s: accepted", specs[k]);
        if (!strstr(err, "more than 1024 values")) fail_msg("%s: %s", specs[k], err);
        /* refused before expanding: far below a second even under the sanitizers */
        if (dt > 0.5) fail_msg("%s: refused after %.2f s", specs[k], dt);
    }
    /* the bound itself is still the bound */
    grains_sweep_spec *spec = NULL;
    char err[512];
    assert_int_equal(grains_sweep_spec_parse_string_max("n = 2:1025:1\nmeasure = 1\n", "ok", 1024, &spec, err,
                                                        sizeof err), 0);
    assert_int_equal(grains_sweep_spec_size(spec), 1024);
    grains_sweep_spec_free(spec);
}

/* ---- control characters in messages ----------------------------------------------- */

static void control_characters_are_escaped_in_messages(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("ctrl");
    char args[2400], dir[1100];
    /* a path with a newline (and a tab) that does not exist */
    snprintf(dir, sizeof dir, "%s/no\nsuch\tfolder", base);
    snprintf(args, sizeof args, "analyze '%s'", dir);
    expect_refused(args, "no\\nsuch\\tfolder", NULL);
    snprintf(args, sizeof args, "resume '%s'", dir);
    expect_refused(args, "no\\nsuch\\tfolder", NULL);
    /* a value with a newline and a terminal escape (ESC [ 2 J clears the screen) */
    snprintf(args, sizeof args, "run --set 'n=2\n0' --out '%s/x'", base);
    expect_refused(args, "'2\\n0'", NULL);
    snprintf(args, sizeof args, "run --set 'drive=\033[2J' --out '%s/x'", base);
    expect_refused(args, "\\x1b[2J", NULL);
    snprintf(args, sizeof args, "run --set 'no\rsuch=1' --out '%s/x'", base);
    expect_refused(args, "no\\rsuch", NULL);
    ts_rmtree(base);
}

static void escaping_is_exact_and_cut_cleanly(void **state)
{
    (void)state;
    char out[64];
    assert_int_equal(grains_escape_controls(out, sizeof out, "a\nb\tc\rd\x01\x7f\\e"), 20);
    assert_string_equal(out, "a\\nb\\tc\\rd\\x01\\x7f\\e");
    /* cut: never inside an escape, always terminated */
    assert_int_equal(grains_escape_controls(out, 4, "ab\ncd"), 6);
    assert_string_equal(out, "ab");
    assert_int_equal(grains_escape_controls(out, 1, "\n"), 2);
    assert_string_equal(out, "");
    assert_int_equal(grains_escape_controls(NULL, 0, "\x1b"), 4);
    /* non-ASCII bytes (UTF-8 names) are left as they are */
    assert_int_equal(grains_escape_controls(out, sizeof out, "d\xc3\xa9j\xc3\xa0"), 6);
    assert_string_equal(out, "d\xc3\xa9j\xc3\xa0");
}

/* ---- links and resource limits ---------------------------------------------------- */

/* A hard link planted as the lock file: O_NOFOLLOW does not see it, and the pid the
 * holder writes into its lock file went into the linked file. */
static void a_hard_linked_lock_file_is_not_written(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("hardlock");
    char dir[1100], lock[1200], victim[1200], args[2600], err[2048];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(lock, sizeof lock, "%s/.grains.lock", dir);
    snprintf(victim, sizeof victim, "%s/victim", base);
    small_run(dir, 0);
    ts_write_text(victim, "not grains' file\n");
    assert_int_equal(link(victim, lock), 0);
    snprintf(args, sizeof args, "analyze '%s' --quiet", dir);
    int rc = ts_run_cli(args, err, sizeof err);
    char *got = ts_read_file(victim, NULL);
    if (!got || strcmp(got, "not grains' file\n")) fail_msg("analyze wrote into the linked file: %s", got);
    free(got);
    if (rc == 0 || !strstr(err, "hard link")) fail_msg("analyze: exit %d: %s", rc, err);
    snprintf(args, sizeof args, "run --force --set n=40 --set measure=20 --set equilibrate=2 --out '%s' --quiet", dir);
    rc = ts_run_cli(args, err, sizeof err);
    got = ts_read_file(victim, NULL);
    if (!got || strcmp(got, "not grains' file\n")) fail_msg("run wrote into the linked file: %s", got);
    free(got);
    if (rc == 0 || !strstr(err, "hard link")) fail_msg("run --force: exit %d: %s", rc, err);
    ts_rmtree(base);
}

/* No file descriptor left (ulimit -n): the machine's fault, exit 1 with the cause;
 * before, analyze and resume called the folder bad input (exit 2, "cannot open"). */
static void a_shortage_of_file_descriptors_exits_1(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("nofile");
    char dir[1100], stopped[1100], errfile[1200];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(stopped, sizeof stopped, "%s/stopped", base);
    snprintf(errfile, sizeof errfile, "%s/stderr", base);
    small_run(dir, 0);
    small_run(stopped, 1);
    const char *cmds[] = {"analyze", "resume"};
    for (int k = 0; k < 2; ++k) {
        /* 0, 1, 2 and one more: the lock's (analyze) or the identity's (resume) */
        /* stderr opened, and descriptors the test inherited closed, before the limit */
        int rc = ts_sh("exec 2>'%s' 3>&- 4>&- 5>&- 6>&- 7>&- 8>&- 9>&-; ulimit -n 4; exec '%s' %s '%s' --quiet", errfile,
                        ts_cli(), cmds[k], k ? stopped : dir);
        char *err = ts_read_file(errfile, NULL);
        if (rc != 1 || !err || !strstr(err, "Too many open files"))
            fail_msg("%s under ulimit -n 4: exit %d (expected 1, Too many open files): %s", cmds[k], rc, err);
        free(err);
    }
    ts_rmtree(base);
}

/* No memory for the disks asked for (ulimit -v): a failure of the machine, exit 1 and
 * nothing made; before, "out of memory for 1000000 disks" came with exit 2 (bad input)
 * or exit 1, depending on which allocation failed first. */
static void a_shortage_of_memory_exits_1(void **state)
{
    (void)state;
#ifdef __SANITIZE_ADDRESS__
    skip(); /* the sanitizer build reserves terabytes of address space: no ulimit -v */
#endif
    const char *base = ts_tmpdir("nomem");
    char dir[1100], errfile[1200];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(errfile, sizeof errfile, "%s/stderr", base);
    const long limits_kb[] = {60000, 100000, 200000};
    for (int k = 0; k < 3; ++k) {
        int rc = ts_sh("exec 2>'%s'; ulimit -v %ld; exec '%s' run --set n=1000000 --set measure=1 --out '%s' --quiet",
                        errfile, limits_kb[k], ts_cli(), dir);
        char *err = ts_read_file(errfile, NULL);
        if (rc != 1 || !err || !strstr(err, "out of memory"))
            fail_msg("ulimit -v %ld: exit %d (expected 1, out of memory): %s", limits_kb[k], rc, err);
        free(err);
        assert_false(ts_exists(dir));
    }
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(parameters_are_decimal_numbers),
        cmocka_unit_test(hexadecimal_is_refused_everywhere),
        cmocka_unit_test(a_range_is_bounded_before_it_is_expanded),
        cmocka_unit_test(control_characters_are_escaped_in_messages),
        cmocka_unit_test(escaping_is_exact_and_cut_cleanly),
        cmocka_unit_test(a_hard_linked_lock_file_is_not_written),
        cmocka_unit_test(a_shortage_of_file_descriptors_exits_1),
        cmocka_unit_test(a_shortage_of_memory_exits_1),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
