/* Hostile surroundings (issue 28): links planted where outputs go, two writers of one
 * run folder, files of another run, declarations of data.h5 that its data do not
 * bear out, a file size limit, temporaries of killed writers, numbers at the edges of
 * a double, paths near PATH_MAX. Every case goes through the command line, so
 * GRAINS_TEST_CLI=/path/to/older/grains runs it against another build (each case
 * failed with the build the issue was filed on). */
#include "test_support.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#include "grains/output.h"

static void expect_text(const char *path, const char *text)
{
    char *got = ts_read_file(path, NULL);
    if (!got) fail_msg("%s is gone", path);
    if (strcmp(got, text)) fail_msg("%s was written through a link (now %.60s)", path, got);
    free(got);
}

/* A finished run with snapshots (n = 40) in a fresh folder under base. */
static void small_run(const char *dir, const char *extra)
{
    char args[2048], err[2048];
    snprintf(args, sizeof args, "run --set n=40 --set measure=20 --set equilibrate=2 --set snapshot_every=2 %s "
             "--out '%s' --quiet", extra ? extra : "", dir);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 0) fail_msg("grains %s: exit %d: %s", args, rc, err);
}

/* ---- links ------------------------------------------------------------------ */

/* `sh -c 'ln -s VICTIM DIR/.NAME.tmp.$$ && exec grains ...'`: the link sits at the very
 * temporary name the process (same pid after exec) would have opened. */
static void planted_links_are_never_followed(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("links");
    char dir[1024], victim[1100], cmd[4096];
    snprintf(dir, sizeof dir, "%s/run", base);
    small_run(dir, NULL);
    const char *tmp_names[] = {".analysis.json.tmp", ".movie.mp4.tmp", ".last_frame.png.tmp"};
    const char *commands[] = {"analyze '%s' --quiet", "movie '%s' --quiet", "movie '%s' --quiet"};
    for (int k = 0; k < 3; ++k) {
        snprintf(victim, sizeof victim, "%s/victim%d", base, k);
        ts_write_text(victim, "precious\n");
        char what[1200];
        snprintf(what, sizeof what, commands[k], dir);
        snprintf(cmd, sizeof cmd, "cd '%s' && ln -s '%s' '%s/%s.'$$ && exec '%s' %s 2>/dev/null", base, victim, dir,
                 tmp_names[k], ts_cli(), what);
        int rc = ts_sh("%s", cmd);
        expect_text(victim, "precious\n");
        assert_int_equal(rc, 0);
    }
    /* links at the final names are replaced, not written through */
    snprintf(victim, sizeof victim, "%s/victim-final", base);
    ts_write_text(victim, "precious\n");
    assert_int_equal(ts_sh("ln -sf '%s' '%s/analysis.json' && ln -sf '%s' '%s/movie.mp4'", victim, dir, victim, dir), 0);
    char args[1200], err[1024];
    snprintf(args, sizeof args, "analyze '%s' --quiet", dir);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    snprintf(args, sizeof args, "movie '%s' --quiet", dir);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    expect_text(victim, "precious\n");
    ts_rmtree(base);
}

/* ---- two writers -------------------------------------------------------------- */

static pid_t spawn_sh(const char *cmd)
{
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

static int wait_status(pid_t pid)
{
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void sleep_ms(int ms)
{
    struct timespec t = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

static void second_writer_is_refused_naming_the_holder(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("writers");
    char dir[1024], cmd[3000], args[1200], err[2048], path[1200];
    snprintf(dir, sizeof dir, "%s/run", base);
    /* a long run, stopped by SIGTERM below (it writes a checkpoint and exits 3) */
    snprintf(cmd, sizeof cmd, "exec '%s' run --set n=300 --set measure=1e7 --out '%s' --quiet 2>/dev/null", ts_cli(),
             dir);
    pid_t first = spawn_sh(cmd);
    snprintf(path, sizeof path, "%s/run_identity.json", dir);
    for (int k = 0; k < 1000 && !ts_exists(path); ++k) sleep_ms(10);
    assert_true(ts_exists(path));
    char pid_text[32];
    snprintf(pid_text, sizeof pid_text, "pid %ld", (long)first);

    snprintf(args, sizeof args, "run --set n=20 --set measure=2 --out '%s' --quiet", dir);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2 || !strstr(err, pid_text)) fail_msg("second run: exit %d (expected 2 naming %s): %s", rc, pid_text, err);
    snprintf(args, sizeof args, "resume '%s' --quiet", dir);
    rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2 || !strstr(err, pid_text)) fail_msg("resume of a running run: exit %d (expected 2): %s", rc, err);
    snprintf(args, sizeof args, "run --set n=20 --set measure=2 --out '%s' --force --quiet", dir);
    rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2) fail_msg("--force into a running run: exit %d (expected 2): %s", rc, err);
    /* the first run is untouched by them: it still owns the folder and continues */
    kill(first, SIGTERM);
    assert_int_equal(wait_status(first), 3);
    char *identity = ts_read_file(path, NULL);
    assert_non_null(identity);
    assert_non_null(strstr(identity, "n=300"));
    free(identity);
    ts_rmtree(base);
}

/* grains analyze is a writer of the run folder too: refused while another process
 * holds its lock (here util-linux flock(1), the same flock(2) lock, with a pid in the
 * file as grains writes it) */
static void analysis_waits_for_no_one(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("analock");
    char dir[1024], args[1200], err[2048];
    snprintf(dir, sizeof dir, "%s/run", base);
    small_run(dir, NULL);
    char cmd[3000];
    snprintf(cmd, sizeof cmd, "echo 4242 > '%s/.grains.lock' && exec flock -o '%s/.grains.lock' sleep 30", dir, dir);
    pid_t holder = spawn_sh(cmd);
    char lock_path[1200];
    snprintf(lock_path, sizeof lock_path, "%s/.grains.lock", dir);
    sleep_ms(300);
    snprintf(args, sizeof args, "analyze '%s' --quiet", dir);
    int rc = ts_run_cli(args, err, sizeof err);
    kill(holder, SIGKILL);
    wait_status(holder);
    if (rc != 2 || !strstr(err, "pid 4242")) fail_msg("analyze under a held lock: exit %d (expected 2): %s", rc, err);
    /* the lock of a dead holder is free: a stale lock file does not stop anyone */
    assert_true(ts_exists(lock_path));
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    ts_rmtree(base);
}

static void two_started_together_one_runs(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("together");
    char dir[1024], cmd[2][3000], path[1200];
    snprintf(dir, sizeof dir, "%s/run", base);
    for (int round = 0; round < 4; ++round) {
        ts_rmtree(dir);
        for (int k = 0; k < 2; ++k)
            snprintf(cmd[k], sizeof cmd[k],
                     "exec '%s' run --set n=%d --set measure=30 --set seed=%d --out '%s' --quiet 2>/dev/null", ts_cli(),
                     k ? 60 : 50, k + 1, dir);
        pid_t a = spawn_sh(cmd[0]), b = spawn_sh(cmd[1]);
        int ra = wait_status(a), rb = wait_status(b);
        if (!((ra == 0 && rb == 2) || (ra == 2 && rb == 0))) fail_msg("round %d: exit %d and %d (expected 0 and 2)", round, ra, rb);
        /* the folder holds the winner's run, whole, with its own identity */
        cJSON *s = ts_read_json(dir, "summary.json");
        assert_non_null(s);
        double n = ts_json_number(s, "parameters.n");
        assert_true(n == (ra == 0 ? 50 : 60));
        cJSON_Delete(s);
        snprintf(path, sizeof path, "%s/run_identity.json", dir);
        char *identity = ts_read_file(path, NULL);
        assert_non_null(identity);
        assert_non_null(strstr(identity, ra == 0 ? "n=50" : "n=60"));
        free(identity);
        assert_int_equal(ts_sh("ls -A '%s' | grep -q -e '\\.tmp\\.' -e '\\.grains\\.lock'", dir), 1);
    }
    ts_rmtree(base);
}

/* ---- files of another run ------------------------------------------------------- */

static void sweep_reruns_a_run_whose_summary_is_another_runs(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("foreign");
    char spec[1100], out[1100], args[2400], err[4096];
    snprintf(spec, sizeof spec, "%s/spec", base);
    snprintf(out, sizeof out, "%s/sweep", base);
    ts_write_text(spec, "command = run\nn = 20, 40\nmeasure = 5\nequilibrate = 1\n");
    snprintf(args, sizeof args, "sweep '%s' --out '%s' --quiet", spec, out);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    /* the n = 40 run's summary.json copied over the n = 20 run's */
    assert_int_equal(ts_sh("cd '%s/workspace' && for d in *; do grep -q '\"n\": 20' $d/statepoint.json && a=$d; "
                            "grep -q '\"n\": 40' $d/statepoint.json && b=$d; done; cp $b/summary.json $a/summary.json && "
                            "echo $a > '%s/victim_id'", out, base), 0);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    if (!strstr(err, "another run")) fail_msg("the foreign summary.json was not named: %s", err);
    char id_path[1200];
    snprintf(id_path, sizeof id_path, "%s/victim_id", base);
    char *id = ts_read_file(id_path, NULL);
    id[strcspn(id, "\n")] = '\0';
    char run_dir[1400];
    snprintf(run_dir, sizeof run_dir, "%s/workspace/%s", out, id);
    free(id);
    cJSON *s = ts_read_json(run_dir, "summary.json");
    assert_non_null(s);
    assert_true(ts_json_number(s, "parameters.n") == 20);
    cJSON_Delete(s);
    ts_rmtree(base);
}

/* The same for an analysed sweep's analysis.json and for data.h5, each copied from
 * the other point's run (same parameters but n and seed) */
static void sweep_reruns_a_run_whose_analysis_or_data_is_another_runs(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("foreign2");
    char spec[1100], out[1100], args[2400], err[4096];
    snprintf(spec, sizeof spec, "%s/spec", base);
    snprintf(out, sizeof out, "%s/sweep", base);
    ts_write_text(spec, "command = run\nanalyze = yes\nn = 20, 40\nmeasure = 5\nequilibrate = 1\n");
    snprintf(args, sizeof args, "sweep '%s' --out '%s' --quiet", spec, out);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 0) fail_msg("sweep: exit %d: %s", rc, err);
    const char *files[] = {"analysis.json", "data.h5"};
    for (int k = 0; k < 2; ++k) {
        assert_int_equal(ts_sh("cd '%s/workspace' && for d in *; do grep -q '\"n\": 20' $d/statepoint.json && a=$d; "
                                "grep -q '\"n\": 40' $d/statepoint.json && b=$d; done; cp $b/%s $a/%s", out, files[k],
                                files[k]), 0);
        assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
        if (!strstr(err, "not of this run") || !strstr(err, files[k]))
            fail_msg("the foreign %s was not named: %s", files[k], err);
    }
    ts_rmtree(base);
}

/* ---- declarations of data.h5 ---------------------------------------------------- */

static hid_t open_rw(const char *dir)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    return f;
}

static void set_double_attr(hid_t loc, const char *obj, const char *name, double v)
{
    if (H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) > 0) assert_true(H5Adelete_by_name(loc, obj, name, H5P_DEFAULT) >= 0);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(loc, obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Awrite(a, H5T_NATIVE_DOUBLE, &v) >= 0);
    H5Aclose(a);
    H5Sclose(space);
}

/* dataset path replaced by one of type/length given (contents: value), with the old
 * one's histogram attributes (lo, hi, nbins, ...) copied */
static void replace_dataset_with(hid_t f, const char *path, hid_t type, size_t len, double value, hid_t dcpl)
{
    static const char *attrs[] = {"lo", "hi", "nbins", "underflow", "overflow", "n", "sum1", "sum2", "sum4"};
    double keep[9];
    int have[9];
    for (int k = 0; k < 9; ++k) {
        have[k] = H5Aexists_by_name(f, path, attrs[k], H5P_DEFAULT) > 0;
        if (have[k]) {
            hid_t a = H5Aopen_by_name(f, path, attrs[k], H5P_DEFAULT, H5P_DEFAULT);
            H5Aread(a, H5T_NATIVE_DOUBLE, &keep[k]);
            H5Aclose(a);
        }
    }
    assert_true(H5Ldelete(f, path, H5P_DEFAULT) >= 0);
    hsize_t dims[1] = {len};
    hid_t space = H5Screate_simple(1, dims, NULL);
    hid_t ds = H5Dcreate2(f, path, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    assert_true(ds >= 0);
    double *x = malloc(len * sizeof *x);
    for (size_t i = 0; i < len; ++i) x[i] = value;
    assert_true(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x) >= 0);
    free(x);
    H5Dclose(ds);
    H5Sclose(space);
    for (int k = 0; k < 9; ++k)
        if (have[k]) set_double_attr(f, path, attrs[k], keep[k]);
}

static void replace_dataset(hid_t f, const char *path, hid_t type, size_t len, double value)
{
    replace_dataset_with(f, path, type, len, value, H5P_DEFAULT);
}

/* 0 if analyze refuses dir (exit 2, naming name, no analysis.json); else 1, said on stderr */
static int analyze_accepts(const char *dir, const char *name)
{
    char args[1200], err[4096], path[1300];
    snprintf(args, sizeof args, "analyze '%s' --quiet", dir);
    int rc = ts_run_cli(args, err, sizeof err);
    snprintf(path, sizeof path, "%s/analysis.json", dir);
    if (rc == 2 && strstr(err, name) && !ts_exists(path)) return 0;
    fprintf(stderr, "analyze: exit %d (expected 2 naming '%s'): %s\n", rc, name, err);
    return 1;
}

static void declarations_are_checked_against_the_data(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("declared");
    char good[1024], dir[1024];
    snprintf(good, sizeof good, "%s/good", base);
    snprintf(dir, sizeof dir, "%s/bad", base);
    small_run(good, NULL);
    enum { BINS, NAN_COUNTS, MISSING, NAN_N, NAN_PHI, COUNT, FILTER, CASES };
    const char *named[CASES] = {"velocity/histogram", "velocity/rings/2", "velocity/histogram", "'n'", "'phi'",
                                "neighbours/n6r", "velocity/rings/1"};
    int accepted = 0;
    for (int c = 0; c < CASES; ++c) {
        ts_rmtree(dir);
        assert_int_equal(ts_sh("cp -r '%s' '%s' && rm -f '%s'/analysis.json '%s'/*.tsv", good, dir, dir, dir), 0);
        hid_t f = open_rw(dir);
        switch (c) {
        case BINS: /* 10 bins declared as 8000 */
            replace_dataset(f, "velocity/histogram", H5T_NATIVE_UINT64, 10, 5.0);
            break;
        case NAN_COUNTS: replace_dataset(f, "velocity/rings/2", H5T_NATIVE_DOUBLE, 8000, NAN); break;
        case MISSING: assert_true(H5Ldelete(f, "velocity/histogram", H5P_DEFAULT) >= 0); break;
        case NAN_N: set_double_attr(f, ".", "n", NAN); break;
        case NAN_PHI: set_double_attr(f, ".", "phi", NAN); break;
        case COUNT: { /* one value more declared than the bins, underflow and overflow hold */
            double n;
            assert_int_equal(grains_h5_get_attr_double(f, "neighbours/n6r", "n", &n), 0);
            set_double_attr(f, "neighbours/n6r", "n", n + 1);
            break;
        }
        case FILTER: { /* the same counts under a filter other than shuffle and deflate (its ratio unknown) */
            hid_t old = H5Dopen2(f, "velocity/rings/1", H5P_DEFAULT);
            assert_true(old >= 0);
            hid_t space = H5Dget_space(old);
            hssize_t len = H5Sget_simple_extent_npoints(space);
            uint64_t *counts = malloc((size_t)len * sizeof *counts);
            assert_true(H5Dread(old, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, counts) >= 0);
            H5Dclose(old);
            H5Sclose(space);
            hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
            hsize_t chunk[1] = {(hsize_t)len};
            assert_true(H5Pset_chunk(dcpl, 1, chunk) >= 0 && H5Pset_fletcher32(dcpl) >= 0);
            replace_dataset_with(f, "velocity/rings/1", H5T_NATIVE_UINT64, (size_t)len, 0.0, dcpl);
            hid_t ds = H5Dopen2(f, "velocity/rings/1", H5P_DEFAULT);
            assert_true(H5Dwrite(ds, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, counts) >= 0);
            H5Dclose(ds);
            H5Pclose(dcpl);
            free(counts);
            break;
        }
        }
        H5Fclose(f);
        accepted += analyze_accepts(dir, named[c]);
    }
    assert_int_equal(accepted, 0);
    ts_rmtree(base);
}

/* snapshots declared as 250 000 frames that the file does not hold (chunks never
 * written): refused at once, nothing allocated for them */
static void movie_refuses_a_huge_declared_dataset(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("huge");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/run", base);
    small_run(dir, NULL);
    hid_t f = open_rw(dir);
    const hsize_t frames = 250000, width = 4 * 40;
    assert_true(H5Ldelete(f, "snapshots/time", H5P_DEFAULT) >= 0);
    assert_true(H5Ldelete(f, "snapshots/state", H5P_DEFAULT) >= 0);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hsize_t chunk[2] = {64, width}, dims[2] = {frames, width};
    assert_true(H5Pset_chunk(dcpl, 2, chunk) >= 0);
    hid_t space = H5Screate_simple(2, dims, NULL);
    hid_t ds = H5Dcreate2(f, "snapshots/state", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    assert_true(ds >= 0);
    H5Dclose(ds);
    H5Sclose(space);
    hsize_t tdims[1] = {frames}, tchunk[1] = {1024};
    assert_true(H5Pset_chunk(dcpl, 1, tchunk) >= 0);
    space = H5Screate_simple(1, tdims, NULL);
    ds = H5Dcreate2(f, "snapshots/time", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    assert_true(ds >= 0);
    H5Dclose(ds);
    H5Sclose(space);
    H5Pclose(dcpl);
    H5Fclose(f);
    char errfile[1100];
    snprintf(errfile, sizeof errfile, "%s/stderr", base);
    /* the build the issue was filed on read 320 MB of fill values and drew 250 000 frames */
    time_t t0 = time(NULL);
    /* no ulimit -v: the sanitizer build reserves terabytes of address space */
    int rc = ts_sh("exec timeout 60 '%s' movie '%s' --quiet 2>'%s'", ts_cli(), dir, errfile);
    char *err = ts_read_file(errfile, NULL);
    if (rc != 2 || !err || !strstr(err, "snapshots/")) fail_msg("movie: exit %d (expected 2 naming snapshots/): %s", rc, err);
    free(err);
    assert_true(time(NULL) - t0 < 20);
    char path[1200];
    snprintf(path, sizeof path, "%s/movie.mp4", dir);
    assert_false(ts_exists(path));
    ts_rmtree(base);
}

/* An attribute read as one number that holds 4096 (H5Aread wrote them all into one
 * double on the stack of the build the issue was filed on) */
static void array_attributes_are_not_read_as_numbers(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("arrayattr");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/run", base);
    small_run(dir, NULL);
    hid_t f = open_rw(dir);
    assert_true(H5Adelete(f, "size") >= 0);
    hsize_t dims[1] = {4096};
    hid_t space = H5Screate_simple(1, dims, NULL);
    hid_t a = H5Acreate2(f, "size", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    double *v = malloc(4096 * sizeof *v);
    for (int k = 0; k < 4096; ++k) v[k] = 2.0;
    assert_true(H5Awrite(a, H5T_NATIVE_DOUBLE, v) >= 0);
    free(v);
    H5Aclose(a);
    H5Sclose(space);
    H5Fclose(f);
    char args[1200], err[2048];
    snprintf(args, sizeof args, "movie '%s' --png-only --out '%s/x.png' --quiet", dir, base);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2 || !strstr(err, "size")) fail_msg("movie: exit %d (expected 2 naming size): %s", rc, err);
    ts_rmtree(base);
}

/* ---- resource limits and leftovers ------------------------------------------------ */

static void file_size_limit_is_reported_and_cleaned_up(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("fsize");
    char dir[1024], errfile[1100];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(errfile, sizeof errfile, "%s/stderr", base);
    /* 64 blocks of 512 bytes: data.h5 (about 1 MB) cannot be written */
    int rc = ts_sh("ulimit -f 64; exec '%s' run --set n=200 --set measure=5 --out '%s' --quiet 2>'%s'", ts_cli(), dir,
                    errfile);
    char *err = ts_read_file(errfile, NULL);
    if (rc != 1 || !err || !strstr(err, "File too large")) fail_msg("exit %d (expected 1, File too large): %s", rc, err);
    free(err);
    assert_false(ts_exists(dir)); /* nothing half-made */
    /* an analysis beyond the limit: no analysis.json, no temporary */
    small_run(dir, NULL);
    rc = ts_sh("ulimit -f 8; exec '%s' analyze '%s' --quiet 2>'%s'", ts_cli(), dir, errfile);
    err = ts_read_file(errfile, NULL);
    if (rc != 1 || !err || !strstr(err, "File too large")) fail_msg("analyze: exit %d (expected 1): %s", rc, err);
    free(err);
    char path[1200];
    snprintf(path, sizeof path, "%s/analysis.json", dir);
    assert_false(ts_exists(path));
    assert_int_equal(ts_sh("ls -A '%s' | grep -q '\\.tmp\\.'", dir), 1);
    ts_rmtree(base);
}

static void stale_temporaries_of_dead_writers_are_removed(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("stale");
    char dir[1024], path[1300];
    snprintf(dir, sizeof dir, "%s/run", base);
    small_run(dir, NULL);
    pid_t dead = fork();
    if (dead == 0) _exit(0);
    assert_int_equal(wait_status(dead), 0);
    const char *names[] = {".movie.mp4.tmp", ".last_frame.png.tmp", ".analysis.json.tmp", ".fit.tsv.tmp"};
    for (int k = 0; k < 4; ++k) {
        snprintf(path, sizeof path, "%s/%s.%ld", dir, names[k], (long)dead);
        ts_write_text(path, "left by a killed writer\n");
    }
    /* a living process's temporary is not a leftover */
    snprintf(path, sizeof path, "%s/.analysis.json.tmp.%ld", dir, (long)getpid());
    ts_write_text(path, "being written\n");
    char args[1200], err[2048];
    snprintf(args, sizeof args, "analyze '%s' --quiet", dir);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    snprintf(args, sizeof args, "movie '%s' --quiet", dir);
    assert_int_equal(ts_run_cli(args, err, sizeof err), 0);
    for (int k = 0; k < 4; ++k) {
        snprintf(path, sizeof path, "%s/%s.%ld", dir, names[k], (long)dead);
        if (ts_exists(path)) fail_msg("%s was left", path);
    }
    snprintf(path, sizeof path, "%s/.analysis.json.tmp.%ld", dir, (long)getpid());
    assert_true(ts_exists(path));
    ts_rmtree(base);
}

/* ---- numbers and paths at the edges ----------------------------------------------- */

static void expect_refused(const char *args, const char *name, const char *not_said)
{
    char err[4096];
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2) fail_msg("grains %s: exit %d (expected 2): %s", args, rc, err);
    if (!strstr(err, name)) fail_msg("grains %s: the message does not name '%s': %s", args, name, err);
    if (not_said && strstr(err, not_said)) fail_msg("grains %s: says '%s': %s", args, not_said, err);
    const char *nl = strchr(err, '\n');
    if (!nl || nl[1] != '\0') fail_msg("grains %s: expected one line, got: %s", args, err);
}

static void numbers_at_the_edges_of_a_double(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("edges");
    char args[1400], out[1100];
    snprintf(out, sizeof out, "%s/never", base);
    /* an integer that underflows is refused as 1e-320 is, never read as 0 */
    const char *integers[] = {"n=1e-400", "n=1e-320", "seed=1e-400", "max_snapshots=-1e-400"};
    for (size_t k = 0; k < sizeof integers / sizeof *integers; ++k) {
        snprintf(args, sizeof args, "run --set %s --out '%s'", integers[k], out);
        expect_refused(args, "not an integer", NULL);
    }
    /* a subnormal is finite: refused for what it is */
    const char *reals[] = {"eta=1e-310", "eta=4.9e-324", "phi=1e-310", "eta=1e-400"};
    for (size_t k = 0; k < sizeof reals / sizeof *reals; ++k) {
        snprintf(args, sizeof args, "run --set %s --out '%s'", reals[k], out);
        expect_refused(args, "smallest normal double", "not a finite number");
    }
    snprintf(args, sizeof args, "run --set eta=1e400 --out '%s'", out);
    expect_refused(args, "not a finite number", NULL);
    assert_false(ts_exists(out));
    ts_rmtree(base);
}

static void long_paths_name_their_cause(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("longpath");
    char out[5000];
    size_t used = (size_t)snprintf(out, sizeof out, "%s", base);
    while (used < 4000) used += (size_t)snprintf(out + used, sizeof out - used, "/%.200s",
                                                 "dddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddd"
                                                 "dddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddd"
                                                 "dddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddd");
    out[4088] = '\0';
    char args[5200];
    snprintf(args, sizeof args, "run --set measure=2 --out '%s' --quiet", out);
    expect_refused(args, "path too long", NULL);
    snprintf(args, sizeof args, "model --set measure=20 --out '%s'", out);
    expect_refused(args, "path too long", NULL);
    assert_int_equal(ts_sh("ls -A '%s' | wc -l | grep -qx 0", base), 0); /* nothing created */
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(planted_links_are_never_followed),
        cmocka_unit_test(second_writer_is_refused_naming_the_holder),
        cmocka_unit_test(two_started_together_one_runs),
        cmocka_unit_test(analysis_waits_for_no_one),
        cmocka_unit_test(sweep_reruns_a_run_whose_summary_is_another_runs),
        cmocka_unit_test(sweep_reruns_a_run_whose_analysis_or_data_is_another_runs),
        cmocka_unit_test(declarations_are_checked_against_the_data),
        cmocka_unit_test(movie_refuses_a_huge_declared_dataset),
        cmocka_unit_test(array_attributes_are_not_read_as_numbers),
        cmocka_unit_test(file_size_limit_is_reported_and_cleaned_up),
        cmocka_unit_test(stale_temporaries_of_dead_writers_are_removed),
        cmocka_unit_test(numbers_at_the_edges_of_a_double),
        cmocka_unit_test(long_paths_name_their_cause),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
