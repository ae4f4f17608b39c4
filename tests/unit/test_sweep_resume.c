/* Resuming a sweep: a worker killed with SIGKILL, and the whole sweep (its
 * process group) killed mid-way. The next invocation completes the sweep;
 * every run exists exactly once and the results equal those of an
 * uninterrupted sweep, bit for bit (wall-clock fields aside). A finished run
 * whose summary.json, analysis.json or data.h5 is damaged is run again, said on
 * stderr. */
#include "test_support.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "grains/sweep.h"

/* 8 runs of about a third of a second each, so that a kill lands mid-way */
static const char *const eight_runs = "seed = 77\nreplicas = 2\nanalyze = no\n"
                                      "n = 100\nmeasure = 60\nequilibrate = 5\ndrive = uniform\n"
                                      "eta = 0.7, 0.9\nphi = 0.01, 0.02\n";

/* ---- processes ------------------------------------------------------------------ */

static pid_t parent_of(pid_t pid)
{
    char path[64], buf[1024];
    snprintf(path, sizeof path, "/proc/%ld/stat", (long)pid);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    char *close_paren = strrchr(buf, ')'); /* the command name may hold spaces */
    char state;
    long ppid;
    if (!close_paren || sscanf(close_paren + 2, "%c %ld", &state, &ppid) != 2 || state == 'Z') return -1;
    return (pid_t)ppid;
}

static int children_of(pid_t parent, pid_t *out, int max)
{
    DIR *d = opendir("/proc");
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) && n < max) {
        char *end;
        long pid = strtol(e->d_name, &end, 10);
        if (*end == '\0' && pid > 0 && parent_of((pid_t)pid) == parent) out[n++] = (pid_t)pid;
    }
    if (d) closedir(d);
    return n;
}

/* Live processes whose command line mentions text (orphans would). */
static int processes_mentioning(const char *text)
{
    DIR *d = opendir("/proc");
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        char *end;
        long pid = strtol(e->d_name, &end, 10);
        if (*end != '\0' || pid <= 0 || pid == (long)getpid()) continue;
        char path[64], buf[8192];
        snprintf(path, sizeof path, "/proc/%ld/cmdline", pid);
        FILE *f = fopen(path, "r");
        if (!f) continue;
        size_t len = fread(buf, 1, sizeof buf - 1, f);
        fclose(f);
        for (size_t k = 0; k < len; ++k)
            if (buf[k] == '\0') buf[k] = ' ';
        buf[len] = '\0';
        if (strstr(buf, text)) ++n;
    }
    if (d) closedir(d);
    return n;
}

/* `grains sweep SPEC --out DIR --jobs 2` in its own process group, stderr to a file. */
static pid_t start_sweep(const char *spec, const char *out, const char *errfile)
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        setpgid(0, 0);
        int fd = open(errfile, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) dup2(fd, STDERR_FILENO);
        execl(GRAINS_CLI, "grains", "sweep", spec, "--out", out, "--jobs", "2", (char *)NULL);
        _exit(127);
    }
    setpgid(pid, pid);
    return pid;
}

static int wait_status(pid_t pid)
{
    int status;
    while (waitpid(pid, &status, 0) < 0) {}
    return status;
}

static void sleep_ms(long ms)
{
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

static int count_entries(const char *path)
{
    DIR *d = opendir(path);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) ++n;
    closedir(d);
    return n;
}

/* ---- comparing with the uninterrupted sweep -------------------------------------- */

/* Every run of spec exactly once in dir, nothing else, no temporary folder
 * left, and each run equal to the reference sweep's. */
static void assert_complete_and_equal(const grains_sweep_spec *spec, const char *dir, const char *reference)
{
    char ws[800], tmp[800];
    snprintf(ws, sizeof ws, "%s/workspace", dir);
    snprintf(tmp, sizeof tmp, "%s/.sweep/tmp", dir);
    assert_int_equal(count_entries(ws), (int)grains_sweep_spec_size(spec));
    assert_int_equal(count_entries(tmp), 0);
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(spec, k);
        char a[1000], b[1000], fa[1100], fb[1100];
        snprintf(a, sizeof a, "%s/workspace/%s", dir, j->id);
        snprintf(b, sizeof b, "%s/workspace/%s", reference, j->id);
        char *sa = ts_summary_without_timing(a), *sb = ts_summary_without_timing(b);
        assert_string_equal(sa, sb);
        free(sa);
        free(sb);
        snprintf(fa, sizeof fa, "%s/data.h5", a);
        snprintf(fb, sizeof fb, "%s/data.h5", b);
        size_t la, lb;
        char *da = ts_read_file(fa, &la), *db = ts_read_file(fb, &lb);
        assert_non_null(da);
        assert_non_null(db);
        assert_int_equal(la, lb);
        assert_memory_equal(da, db, la);
        free(da);
        free(db);
    }
    /* results.tsv: the same rows, in the same order */
    char ra[900], rb[900];
    snprintf(ra, sizeof ra, "%s/results.tsv", dir);
    snprintf(rb, sizeof rb, "%s/results.tsv", reference);
    char *ta = ts_read_file(ra, NULL), *tb = ts_read_file(rb, NULL);
    assert_non_null(ta);
    assert_non_null(tb);
    char *la = ta, *lb = tb;
    size_t rows = 0;
    while (*la && *lb) {
        char *ea = strchr(la, '\n'), *eb = strchr(lb, '\n');
        /* the first three cells (id, point, replica) identify the row */
        size_t ka = strcspn(la, "\t"), kb = strcspn(lb, "\t");
        assert_int_equal(ka, kb);
        assert_memory_equal(la, lb, ka);
        ++rows;
        la = ea ? ea + 1 : la + strlen(la);
        lb = eb ? eb + 1 : lb + strlen(lb);
    }
    assert_int_equal(rows, grains_sweep_spec_size(spec) + 1);
    free(ta);
    free(tb);
}

typedef struct fixture {
    char base[512], reference[600], spec[600];
    grains_sweep_spec *parsed;
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    snprintf(fx->base, sizeof fx->base, "%s", ts_tmpdir("sweep-resume"));
    snprintf(fx->reference, sizeof fx->reference, "%s/reference", fx->base);
    snprintf(fx->spec, sizeof fx->spec, "%s/eight.spec", fx->base);
    FILE *f = fopen(fx->spec, "w");
    if (!f) return -1;
    fputs(eight_runs, f);
    fclose(f);
    char err[1024], cmd[2048];
    if (grains_sweep_spec_parse_file(fx->spec, &fx->parsed, err, sizeof err) != 0) return -1;
    snprintf(cmd, sizeof cmd, "'%s' sweep '%s' --out '%s' --jobs 2 --quiet", GRAINS_CLI, fx->spec, fx->reference);
    if (system(cmd) != 0) return -1;
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    grains_sweep_spec_free(fx->parsed);
    ts_rmtree(fx->base);
    free(fx);
    return 0;
}

static void rerun(const fixture *fx, const char *dir, char *err, size_t errlen)
{
    char args[2048];
    snprintf(args, sizeof args, "sweep '%s' --out '%s' --jobs 2", fx->spec, dir);
    int rc = ts_run_cli(args, err, errlen);
    if (rc != 0) fail_msg("the rerun exited %d: %s", rc, err);
}

static void killed_worker_is_completed_by_the_next_sweep(void **state)
{
    fixture *fx = *state;
    char dir[700], errfile[700], ws[800];
    int status = 0;
    char *err = NULL;
    /* A worker found alive may already have finished its run (under the sanitizers its
     * exit, with the leak check, takes a while): then the kill misses, and every run
     * is in place. That says nothing about recovery, so the
     * scenario is tried again in a fresh folder, a few times at most. */
    for (int attempt = 0; attempt < 5; ++attempt) {
        snprintf(dir, sizeof dir, "%s/killed-worker-%d", fx->base, attempt);
        snprintf(errfile, sizeof errfile, "%s/killed-worker-%d.stderr", fx->base, attempt);
        snprintf(ws, sizeof ws, "%s/workspace", dir);
        pid_t sweep = start_sweep(fx->spec, dir, errfile);
        /* once a run has finished, kill -9 a worker that is running another */
        pid_t victim = 0;
        for (int tries = 0; tries < 6000 && !victim; ++tries) {
            sleep_ms(10);
            if (count_entries(ws) < 1) continue;
            /* a worker is forked per run and runs it in itself (library calls); one seen
             * in /proc may be gone (reaped) by the time of the kill: look again */
            pid_t workers[8];
            int nw = children_of(sweep, workers, 8);
            for (int k = 0; k < nw && !victim; ++k)
                if (kill(workers[k], SIGKILL) == 0) victim = workers[k];
        }
        if (!victim) fail_msg("no busy worker found");
        status = wait_status(sweep);
        free(err);
        err = ts_read_file(errfile, NULL);
        /* all 8 runs in place: the kill landed after the victim's run was finished */
        if (count_entries(ws) != 8) break;
    }
    /* the sweep finished the other runs, reported the killed one and failed */
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 1) fail_msg("sweep status %d; stderr:\n%s", status, err);
    assert_non_null(strstr(err, "worker killed by signal 9"));
    assert_non_null(strstr(err, "1 of 8 runs failed"));
    assert_int_equal(count_entries(ws), 7);
    free(err);
    /* the killed worker's run died with it: nothing still writes into DIR */
    int orphans = 1;
    for (int tries = 0; tries < 200 && orphans; ++tries) {
        orphans = processes_mentioning(dir);
        if (orphans) sleep_ms(10);
    }
    assert_int_equal(orphans, 0);
    char msg[8192];
    rerun(fx, dir, msg, sizeof msg);
    assert_non_null(strstr(msg, "7 of 8 runs already finished"));
    assert_complete_and_equal(fx->parsed, dir, fx->reference);
}

static void interrupted_sweep_is_completed_by_the_next_sweep(void **state)
{
    fixture *fx = *state;
    char dir[700], errfile[700], ws[800];
    snprintf(dir, sizeof dir, "%s/interrupted", fx->base);
    snprintf(errfile, sizeof errfile, "%s/interrupted.stderr", fx->base);
    snprintf(ws, sizeof ws, "%s/workspace", dir);
    pid_t sweep = start_sweep(fx->spec, dir, errfile);
    int done = 0;
    for (int tries = 0; tries < 6000 && done < 2; ++tries) {
        sleep_ms(5);
        done = count_entries(ws);
    }
    assert_int_equal(kill(-sweep, SIGKILL), 0); /* the whole process group, as a lost node or ^\ would */
    int status = wait_status(sweep);
    assert_true(WIFSIGNALED(status));
    int finished = count_entries(ws);
    if (finished >= 8) fail_msg("the sweep finished before it was killed; make the runs longer");
    assert_true(finished >= 2);
    for (int tries = 0; tries < 200 && processes_mentioning(dir); ++tries) sleep_ms(10);
    char msg[8192];
    rerun(fx, dir, msg, sizeof msg);
    char expect[64];
    snprintf(expect, sizeof expect, "%d of 8 runs already finished", finished);
    assert_non_null(strstr(msg, expect));
    assert_complete_and_equal(fx->parsed, dir, fx->reference);
    /* and a third invocation has nothing left to do */
    rerun(fx, dir, msg, sizeof msg);
    assert_non_null(strstr(msg, "8 of 8 runs already finished"));
    assert_complete_and_equal(fx->parsed, dir, fx->reference);
}

static void concurrent_sweeps_in_one_folder_are_refused(void **state)
{
    fixture *fx = *state;
    char dir[700], errfile[700], ws[800];
    snprintf(dir, sizeof dir, "%s/concurrent", fx->base);
    snprintf(errfile, sizeof errfile, "%s/concurrent.stderr", fx->base);
    snprintf(ws, sizeof ws, "%s/workspace", dir);
    pid_t sweep = start_sweep(fx->spec, dir, errfile);
    for (int tries = 0; tries < 6000 && count_entries(ws) < 0; ++tries) sleep_ms(5);
    sleep_ms(20);
    char args[2048], err[4096];
    snprintf(args, sizeof args, "sweep '%s' --out '%s' --quiet", fx->spec, dir);
    int rc = ts_run_cli(args, err, sizeof err);
    int status = wait_status(sweep);
    assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    if (rc != 1 || !strstr(err, "another grains sweep is running")) fail_msg("second sweep: exit %d, %s", rc, err);
    assert_complete_and_equal(fx->parsed, dir, fx->reference);
}

/* kill -9 of the whole sweep at pseudo-random moments, three invocations in a row
 * (a kill may land while a run is renamed into place or the tables are written);
 * the fourth completes it: every run once, equal to the uninterrupted sweep. */
static void sweep_killed_at_random_moments(void **state)
{
    fixture *fx = *state;
    char dir[700], errfile[700];
    snprintf(dir, sizeof dir, "%s/random-kills", fx->base);
    snprintf(errfile, sizeof errfile, "%s/random-kills.stderr", fx->base);
    uint64_t x = 0x2545F4914F6CDD1Dull;
    for (int k = 0; k < 3; ++k) {
        pid_t sweep = start_sweep(fx->spec, dir, errfile);
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        sleep_ms(50 + (long)(x % 700));
        kill(-sweep, SIGKILL);
        int status = wait_status(sweep);
        assert_true(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 0));
        for (int tries = 0; tries < 200 && processes_mentioning(dir); ++tries) sleep_ms(10);
    }
    char msg[8192];
    rerun(fx, dir, msg, sizeof msg);
    assert_complete_and_equal(fx->parsed, dir, fx->reference);
}

static void truncate_file(const char *path)
{
    size_t len;
    char *text = ts_read_file(path, &len);
    assert_non_null(text);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fwrite(text, 1, len / 2, f);
    fclose(f);
    free(text);
}

/* Issue 15: a truncated summary.json or analysis.json of a finished run was counted
 * as finished and dropped from results.tsv, or read as nan, without a word. */
static void damaged_finished_runs_are_run_again(void **state)
{
    fixture *fx = *state;
    char dir[700], cmd[2400], path[1200], msg[8192];
    snprintf(dir, sizeof dir, "%s/damaged", fx->base);
    snprintf(cmd, sizeof cmd, "cp -r '%s' '%s'", fx->reference, dir);
    assert_int_equal(system(cmd), 0);
    const grains_sweep_job *j0 = grains_sweep_spec_job(fx->parsed, 0), *j5 = grains_sweep_spec_job(fx->parsed, 5);
    snprintf(path, sizeof path, "%s/workspace/%s/summary.json", dir, j0->id);
    truncate_file(path);
    snprintf(path, sizeof path, "%s/workspace/%s/data.h5", dir, j5->id);
    assert_int_equal(unlink(path), 0);
    rerun(fx, dir, msg, sizeof msg);
    char expect[300];
    snprintf(expect, sizeof expect, "run %s (point 1, replica 0) is damaged: summary.json is damaged", j0->id);
    if (!strstr(msg, expect)) fail_msg("'%s' not said in:\n%s", expect, msg);
    snprintf(expect, sizeof expect, "run %s (point 3, replica 1) is damaged: data.h5 is missing", j5->id);
    if (!strstr(msg, expect)) fail_msg("'%s' not said in:\n%s", expect, msg);
    assert_non_null(strstr(msg, "running it again"));
    assert_non_null(strstr(msg, "6 of 8 runs already finished"));
    assert_complete_and_equal(fx->parsed, dir, fx->reference);

    /* with the analysis: a truncated analysis.json is redone too, not read as nan */
    char spec[700], out[700];
    snprintf(spec, sizeof spec, "%s/analyzed.spec", fx->base);
    snprintf(out, sizeof out, "%s/analyzed", fx->base);
    FILE *f = fopen(spec, "w");
    fputs("seed = 3\nn = 100\nmeasure = 20\nequilibrate = 5\ndrive = uniform\neta = 0.7, 0.9\n", f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "sweep '%s' --out '%s' --jobs 2 --quiet", spec, out);
    assert_int_equal(ts_run_cli(cmd, msg, sizeof msg), 0);
    grains_sweep_spec *parsed;
    assert_int_equal(grains_sweep_spec_parse_file(spec, &parsed, msg, sizeof msg), 0);
    const grains_sweep_job *j1 = grains_sweep_spec_job(parsed, 1);
    char results[900];
    snprintf(results, sizeof results, "%s/results.tsv", out);
    char *before = ts_read_file(results, NULL);
    snprintf(path, sizeof path, "%s/workspace/%s/analysis.json", out, j1->id);
    truncate_file(path);
    snprintf(cmd, sizeof cmd, "sweep '%s' --out '%s' --jobs 2", spec, out);
    assert_int_equal(ts_run_cli(cmd, msg, sizeof msg), 0);
    snprintf(expect, sizeof expect, "run %s (point 2, replica 0) is damaged: analysis.json is damaged", j1->id);
    if (!strstr(msg, expect)) fail_msg("'%s' not said in:\n%s", expect, msg);
    snprintf(cmd, sizeof cmd, "%s/workspace/%s", out, j1->id);
    cJSON *a = ts_read_json(cmd, "analysis.json");
    assert_non_null(a);
    cJSON_Delete(a);
    /* the same rows and columns as before the damage (no nan where there were numbers) */
    char *after = ts_read_file(results, NULL);
    size_t lines_before = 0, lines_after = 0, nan_before = 0, nan_after = 0;
    for (const char *p = before; *p; ++p) lines_before += *p == '\n', nan_before += !strncmp(p, "nan", 3);
    for (const char *p = after; *p; ++p) lines_after += *p == '\n', nan_after += !strncmp(p, "nan", 3);
    assert_int_equal(lines_after, 3);
    assert_int_equal(lines_before, lines_after);
    assert_int_equal(nan_before, nan_after);
    assert_int_equal(strcspn(before, "\n"), strcspn(after, "\n"));
    free(before);
    free(after);
    grains_sweep_spec_free(parsed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(killed_worker_is_completed_by_the_next_sweep),
        cmocka_unit_test(interrupted_sweep_is_completed_by_the_next_sweep),
        cmocka_unit_test(concurrent_sweeps_in_one_folder_are_refused),
        cmocka_unit_test(damaged_finished_runs_are_run_again),
        cmocka_unit_test(sweep_killed_at_random_moments),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
