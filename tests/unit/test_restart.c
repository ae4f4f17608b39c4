/* Checkpoint and restart: a run interrupted (once in the equilibration, once in the
 * measurement) and resumed gives output bit-identical to an uninterrupted run with the
 * same seed, for every drive and for mixtures; SIGTERM writes a checkpoint and exits with
 * status 3; after kill -9 the newest periodic checkpoint resumes to the same result. */
#include "test_support.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static void assert_same_file(const char *a, const char *b, const char *name)
{
    char pa[1200], pb[1200];
    snprintf(pa, sizeof pa, "%s/%s", a, name);
    snprintf(pb, sizeof pb, "%s/%s", b, name);
    size_t la, lb;
    char *da = ts_read_file(pa, &la), *db = ts_read_file(pb, &lb);
    if (!da || !db) fail_msg("missing %s", name);
    if (la != lb || memcmp(da, db, la) != 0) fail_msg("%s differs between %s and %s", name, a, b);
    free(da);
    free(db);
}

static void compare_runs(const char *a, const char *b)
{
    char *sa = ts_summary_without_timing(a), *sb = ts_summary_without_timing(b);
    assert_string_equal(sa, sb);
    free(sa);
    free(sb);
    assert_same_file(a, b, "data.h5");
    assert_same_file(a, b, "snapshots.xyz");
    /* no checkpoint left once complete */
    char p[1200];
    snprintf(p, sizeof p, "%s/checkpoint-0.h5", b);
    assert_false(ts_exists(p));
    snprintf(p, sizeof p, "%s/checkpoint-1.h5", b);
    assert_false(ts_exists(p));
}

static void every_drive_resumes_bit_for_bit(void **state)
{
    (void)state;
    const char *configs[] = {
        "--set n=200 --set phi=0.05 --set eta=0.9 --set measure=200",
        "--set n=150 --set drive=uniform --set eta=0.5 --set measure=10 --set init_temperature=0.05",
        "--set n=150 --set drive=central-disc --set eta=0.8 --set measure=10 --set init_temperature=0.05",
        "--set n=200 --set drive=two-point --set dt=0.02 --set eta=0.5 --set measure=100",
        "--set n=200 --set box=circle --set drive=wall --set eta=0.8 --set measure=200 --set snapshot_every=1",
        "--set n=200 --set box=circle --set drive=wall-gaussian --set eta=0.8 --set measure=200",
        /* mixtures: the species' observer, the kicks rule (restored from the parameters) */
        "--set n=200 --set n2=80 --set mass2=3 --set size2=1.6 --set phi=0.1 --set eta=0.9 --set measure=200",
        "--set n=150 --set n2=50 --set mass2=4 --set drive=uniform --set kicks=momentum --set eta=0.5 --set measure=10 "
        "--set init_temperature=0.05 --set snapshot_every=0.5",
    };
    for (size_t k = 0; k < sizeof configs / sizeof *configs; ++k) {
        const char *base = ts_tmpdir("restart");
        char a[600], b[600], cmd[2048], err[4096];
        snprintf(a, sizeof a, "%s/a", base);
        snprintf(b, sizeof b, "%s/b", base);
        snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", a, configs[k]);
        assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
        /* stop at the very first progress tick: still equilibrating */
        snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s --stop-after-events 1", b, configs[k]);
        int rc = ts_run_cli(cmd, err, sizeof err);
        if (rc != 3) fail_msg("%s: expected exit 3, got %d: %s", configs[k], rc, err);
        assert_non_null(strstr(err, "grains resume"));
        char p[1200];
        snprintf(p, sizeof p, "%s/summary.json", b);
        assert_false(ts_exists(p));
        /* resume, stopping again later (in the measurement for these lengths), then finish */
        cJSON *sa = ts_read_json(a, "summary.json");
        double events = ts_json_number(sa, "events");
        cJSON_Delete(sa);
        snprintf(cmd, sizeof cmd, "resume --quiet '%s' --stop-after-events %.0f", b, events * 1.5 + 1);
        rc = ts_run_cli(cmd, err, sizeof err);
        if (rc != 3 && rc != 0) fail_msg("%s: second leg exit %d: %s", configs[k], rc, err);
        if (rc == 3) {
            snprintf(cmd, sizeof cmd, "resume --quiet '%s'", b);
            rc = ts_run_cli(cmd, err, sizeof err);
            if (rc != 0) fail_msg("%s: resume exit %d: %s", configs[k], rc, err);
        }
        compare_runs(a, b);
        ts_rmtree(base);
    }
}

/* start `grains ARGS` in the background; returns its pid */
static pid_t spawn_cli(const char *args)
{
    pid_t pid = fork();
    if (pid == 0) {
        char cmd[2048];
        snprintf(cmd, sizeof cmd, "exec '%s' %s 2>/dev/null", GRAINS_CLI, args);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

static int wait_for_checkpoint(const char *dir, double seconds)
{
    char p0[1200], p1[1200];
    snprintf(p0, sizeof p0, "%s/checkpoint-0.h5", dir);
    snprintf(p1, sizeof p1, "%s/checkpoint-1.h5", dir);
    for (int k = 0; k < (int)(seconds * 100); ++k) {
        if (ts_exists(p0) || ts_exists(p1)) return 1;
        usleep(10000);
    }
    return 0;
}

static void sigterm_and_kill9(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("signals");
    const char *config = "--set n=1000 --set box=circle --set drive=wall --set eta=0.8 --set measure=300";
    char a[600], b[600], c[600], cmd[2048], err[4096];
    snprintf(a, sizeof a, "%s/a", base);
    snprintf(b, sizeof b, "%s/b", base);
    snprintf(c, sizeof c, "%s/c", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", a, config);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);

    /* SIGTERM: a checkpoint, exit 3; resume completes identically */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", b, config);
    pid_t pid = spawn_cli(cmd);
    char p[1200];
    snprintf(p, sizeof p, "%s", b);
    for (int k = 0; k < 500 && !ts_exists(p); ++k) usleep(10000);
    usleep(200000);
    kill(pid, SIGTERM);
    int status;
    waitpid(pid, &status, 0);
    assert_true(WIFEXITED(status));
    if (WEXITSTATUS(status) == 0) {
        print_message("the run finished before SIGTERM arrived; signal path not exercised\n");
    } else {
        assert_int_equal(WEXITSTATUS(status), 3);
        assert_true(wait_for_checkpoint(b, 0.1));
        snprintf(cmd, sizeof cmd, "resume --quiet '%s'", b);
        assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    }
    compare_runs(a, b);

    /* kill -9 after a periodic checkpoint: resume from it */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s --checkpoint-every 0.05", c, config);
    pid = spawn_cli(cmd);
    int have = wait_for_checkpoint(c, 20.0);
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    assert_true(have);
    snprintf(p, sizeof p, "%s/summary.json", c);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        /* on a loaded machine this process may wake only after the run has finished */
        print_message("the run finished before SIGKILL arrived; kill -9 path not exercised\n");
    } else {
        assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
        assert_false(ts_exists(p));
        snprintf(cmd, sizeof cmd, "resume --quiet '%s'", c);
        int rc = ts_run_cli(cmd, err, sizeof err);
        if (rc != 0) fail_msg("resume after kill -9: exit %d: %s", rc, err);
    }
    compare_runs(a, c);
    /* nothing to resume in a finished run */
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", c);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 2);
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_drive_resumes_bit_for_bit),
        cmocka_unit_test(sigterm_and_kill9),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
