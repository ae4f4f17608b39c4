/* Writes that fail (a full disk): every command exits 1 with one line naming the file
 * and the cause, never crashes, and leaves nothing that looks complete: no final
 * name of a half-written file, no temporary file, no summary.json beside a partial
 * set of results. The failure comes from a real full tmpfs when the test may mount
 * one (root), and everywhere from the injected fault GRAINS_TEST_FAIL_WRITE=PATTERN
 * (include/grains/output.h), which fails the write of the matching file after half
 * of its bytes, as a disk filling up midway does. */
#include "test_support.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <unistd.h>

#define SMALL_RUN "--quiet --set n=50 --set measure=2 --set equilibrate=0"

/* 1 if dir holds a file whose name contains part. */
static int has_file_with(const char *dir, const char *part)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    struct dirent *e;
    int found = 0;
    while ((e = readdir(d)))
        if (strstr(e->d_name, part)) found = 1;
    closedir(d);
    return found;
}

/* 1 if dir holds a temporary file left behind. */
static int has_temporary(const char *dir) { return has_file_with(dir, ".tmp"); }

static int exists_in(const char *dir, const char *name)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return ts_exists(path);
}

/* Exactly one line of stderr, naming the file and the cause. */
static void assert_one_line_naming(const char *err, const char *file, const char *cause)
{
    if (!strstr(err, file) || !strstr(err, cause)) fail_msg("expected '%s' and '%s' in: %s", file, cause, err);
    const char *nl = strchr(err, '\n');
    if (!nl || nl[1] != '\0') fail_msg("expected one line, got: %s", err);
}

static void run_fails_on_every_output_file(void **state)
{
    (void)state;
    const char *files[] = {"data.h5", "snapshots.xyz", "snapshot.xyz", "trajectory.gsd", "summary.json"};
    for (size_t k = 0; k < sizeof files / sizeof *files; ++k) {
        const char *base = ts_tmpdir("fail-run");
        char cmd[2048], err[4096], out[1100];
        snprintf(out, sizeof out, "%s/out", base);
        snprintf(cmd, sizeof cmd, "run %s --out '%s'", SMALL_RUN, out);
        setenv("GRAINS_TEST_FAIL_WRITE", files[k], 1);
        int rc = ts_run_cli(cmd, err, sizeof err);
        unsetenv("GRAINS_TEST_FAIL_WRITE");
        assert_int_equal(rc, 1);
        assert_one_line_naming(err, files[k], "No space left on device");
        /* the directory this run created is gone again, or holds nothing of the results */
        for (size_t j = 0; j < sizeof files / sizeof *files; ++j)
            if (exists_in(out, files[j])) fail_msg("%s left after the failure writing %s", files[j], files[k]);
        assert_false(has_temporary(out));
        ts_rmtree(base);
    }
}

static void checkpoint_failure_leaves_no_checkpoint(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("fail-ckpt");
    char cmd[2048], err[4096], out[1100];
    snprintf(out, sizeof out, "%s/out", base);
    snprintf(cmd, sizeof cmd, "run --quiet --set n=50 --set measure=200 --set equilibrate=0 --set sample_clock=time "
             "--stop-after-events 1000 --out '%s'", out); /* (the time clock in a cooling gas: samples enough for a progress tick) */
    setenv("GRAINS_TEST_FAIL_WRITE", "checkpoint-*", 1);
    int rc = ts_run_cli(cmd, err, sizeof err);
    unsetenv("GRAINS_TEST_FAIL_WRITE");
    assert_int_equal(rc, 1);
    assert_one_line_naming(err, "checkpoint-1.h5", "No space left on device");
    assert_false(exists_in(out, "checkpoint-0.h5"));
    assert_false(exists_in(out, "checkpoint-1.h5"));
    assert_false(exists_in(out, "summary.json"));
    assert_false(has_temporary(out));
    /* and resume then finds nothing to continue (exit 2, not a crash) */
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", out);
    rc = ts_run_cli(cmd, err, sizeof err);
    assert_true(rc == 2);
    ts_rmtree(base);
}

static void model_and_analyze_fail_cleanly(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("fail-model");
    char cmd[2048], err[4096], out[1100];
    const char *model_files[] = {"data.h5", "summary.json"};
    for (size_t k = 0; k < 2; ++k) {
        snprintf(out, sizeof out, "%s/model%zu", base, k);
        snprintf(cmd, sizeof cmd, "model --quiet --set n=20 --set equilibrate=1 --set measure=20 --out '%s'", out);
        setenv("GRAINS_TEST_FAIL_WRITE", model_files[k], 1);
        int rc = ts_run_cli(cmd, err, sizeof err);
        unsetenv("GRAINS_TEST_FAIL_WRITE");
        assert_int_equal(rc, 1);
        assert_one_line_naming(err, model_files[k], "No space left on device");
        assert_false(exists_in(out, "summary.json"));
        assert_false(has_temporary(out));
    }
    /* analyze: a good run, then every output of analyze failing in turn */
    snprintf(out, sizeof out, "%s/run", base);
    snprintf(cmd, sizeof cmd, "run %s --out '%s'", SMALL_RUN, out);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    const char *analyze_files[] = {"analysis.json", "*.tsv"};
    for (size_t k = 0; k < 2; ++k) {
        snprintf(cmd, sizeof cmd, "analyze --quiet '%s'", out);
        setenv("GRAINS_TEST_FAIL_WRITE", analyze_files[k], 1);
        int rc = ts_run_cli(cmd, err, sizeof err);
        unsetenv("GRAINS_TEST_FAIL_WRITE");
        assert_int_equal(rc, 1);
        assert_one_line_naming(err, k ? ".tsv" : "analysis.json", "No space left on device");
        assert_false(exists_in(out, "analysis.json"));
        assert_false(has_file_with(out, ".tsv")); /* the tables written before are removed */
        assert_false(has_temporary(out));
    }
    ts_rmtree(base);
}

static void sweep_fails_cleanly(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("fail-sweep");
    char spec[1100], out[1100], cmd[4096], err[8192];
    snprintf(spec, sizeof spec, "%s/spec", base);
    FILE *f = fopen(spec, "w");
    assert_non_null(f);
    fputs("analyze = no\nn = 50\nmeasure = 2\nequilibrate = 0\neta = 0.8, 0.9\n", f);
    fclose(f);
    /* a run's own summary.json: that run fails, is reported, and is not counted finished */
    snprintf(out, sizeof out, "%s/a", base);
    snprintf(cmd, sizeof cmd, "sweep '%s' --quiet --jobs 1 --out '%s'", spec, out);
    setenv("GRAINS_TEST_FAIL_WRITE", "summary.json", 1);
    int rc = ts_run_cli(cmd, err, sizeof err);
    unsetenv("GRAINS_TEST_FAIL_WRITE");
    assert_int_equal(rc, 1);
    if (!strstr(err, "summary.json") || !strstr(err, "No space left on device")) fail_msg("%s", err);
    char ws[1200];
    snprintf(ws, sizeof ws, "%s/workspace", out);
    DIR *d = opendir(ws);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d))) if (e->d_name[0] != '.') fail_msg("a failed run is in the workspace: %s", e->d_name);
    closedir(d);
    /* the signac job document: that run fails too, and nothing of it is in the workspace */
    snprintf(out, sizeof out, "%s/c", base);
    snprintf(cmd, sizeof cmd, "sweep '%s' --quiet --jobs 1 --out '%s'", spec, out);
    setenv("GRAINS_TEST_FAIL_WRITE", "signac_job_document.json", 1);
    rc = ts_run_cli(cmd, err, sizeof err);
    unsetenv("GRAINS_TEST_FAIL_WRITE");
    assert_int_equal(rc, 1);
    if (!strstr(err, "signac_job_document.json") || !strstr(err, "No space left on device")) fail_msg("%s", err);
    snprintf(ws, sizeof ws, "%s/workspace", out);
    d = opendir(ws);
    assert_non_null(d);
    while ((e = readdir(d))) if (e->d_name[0] != '.') fail_msg("a failed run is in the workspace: %s", e->d_name);
    closedir(d);
    /* the sweep's tables */
    snprintf(out, sizeof out, "%s/b", base);
    snprintf(cmd, sizeof cmd, "sweep '%s' --quiet --jobs 1 --out '%s'", spec, out);
    setenv("GRAINS_TEST_FAIL_WRITE", "results.tsv", 1);
    rc = ts_run_cli(cmd, err, sizeof err);
    unsetenv("GRAINS_TEST_FAIL_WRITE");
    assert_int_equal(rc, 1);
    assert_one_line_naming(err, "results.tsv", "No space left on device");
    assert_false(exists_in(out, "results.tsv"));
    assert_false(has_temporary(out));
    ts_rmtree(base);
}

/* The real thing: a 48 KiB tmpfs (issue 15's reproducer had 200 KiB), where data.h5 (~75 KiB compressed)
 * cannot fit. Needs root and mount(2); skipped with a message otherwise. */
static void real_full_disk(void **state)
{
    (void)state;
    if (geteuid() != 0) {
        print_message("skipped: not root, cannot mount a small tmpfs (the injected faults above still ran)\n");
        skip();
    }
    const char *base = ts_tmpdir("full");
    char mnt[1100], out[1200], cmd[2048], err[4096];
    snprintf(mnt, sizeof mnt, "%s/full", base);
    snprintf(cmd, sizeof cmd, "mkdir '%s'", mnt);
    assert_int_equal(system(cmd), 0);
    if (mount("tmpfs", mnt, "tmpfs", 0, "size=48k") != 0) {
        ts_rmtree(base);
        print_message("skipped: mount of a tmpfs refused (a container without CAP_SYS_ADMIN?)\n");
        skip();
    }
    snprintf(out, sizeof out, "%s/r", mnt);
    snprintf(cmd, sizeof cmd, "run %s --out '%s'", SMALL_RUN, out);
    int rc = ts_run_cli(cmd, err, sizeof err);
    /* and with checkpoints on the full disk: a bigger state, stopped early */
    char out2[1200], err2[4096];
    snprintf(out2, sizeof out2, "%s/c", mnt);
    snprintf(cmd, sizeof cmd, "run --quiet --set n=3000 --set measure=5 --set equilibrate=0 --set sample_clock=time "
             "--stop-after-events 2000 --out '%s'", out2);
    int rc2 = ts_run_cli(cmd, err2, sizeof err2);
    int left = ts_exists(out) || ts_exists(out2);
    umount(mnt);
    ts_rmtree(base);
    assert_int_equal(rc, 1);
    assert_one_line_naming(err, "data.h5", "No space left on device");
    assert_int_equal(rc2, 1);
    assert_one_line_naming(err2, "checkpoint-1.h5", "No space left on device");
    assert_false(left);
}

/* An unusable output path is bad input: exit 2, one line, nothing written. */
static void unusable_output_paths_refused(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("bad-out");
    char file[1100], spec[1100], ro[1100], cmd[8192], err[4096];
    snprintf(file, sizeof file, "%s/a-file", base);
    snprintf(spec, sizeof spec, "%s/spec", base);
    snprintf(ro, sizeof ro, "%s/read-only", base);
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fclose(f);
    f = fopen(spec, "w");
    assert_non_null(f);
    fputs("analyze = no\nn = 50\nmeasure = 2\nequilibrate = 0\n", f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "mkdir '%.1000s' && chmod 0555 '%.1000s'", ro, ro);
    assert_int_equal(system(cmd), 0);
    /* root ignores permissions: a read-only mount instead, if allowed */
    int have_ro = geteuid() != 0 || mount("tmpfs", ro, "tmpfs", MS_RDONLY, "size=64k") == 0;
    if (!have_ro) print_message("note: cannot mount a read-only tmpfs as root: unwritable case skipped\n");
    char under_file[1200], in_ro[1200];
    snprintf(under_file, sizeof under_file, "%s/x", file);
    snprintf(in_ro, sizeof in_ro, "%s/x", ro);
    const char *paths[] = {"", under_file, in_ro};
    char commands[6][1200];
    snprintf(commands[0], sizeof commands[0], "run --quiet --set n=50 --out");
    snprintf(commands[1], sizeof commands[1], "model --quiet --set n=20 --out");
    snprintf(commands[2], sizeof commands[2], "sweep '%s' --quiet --out", spec);
    snprintf(commands[3], sizeof commands[3], "reproduce --quick --quiet --out");
    snprintf(commands[4], sizeof commands[4], "analyze --quiet");
    snprintf(commands[5], sizeof commands[5], "resume --quiet");
    for (size_t p = 0; p < 3; ++p) {
        if (p == 2 && !have_ro) continue;
        for (size_t c = 0; c < 6; ++c) {
            /* analyze and resume take an existing DIR: the read-only directory itself */
            const char *path = p == 2 && c >= 4 ? ro : paths[p];
            snprintf(cmd, sizeof cmd, "%.1200s '%.1200s'", commands[c], path);
            int rc = ts_run_cli(cmd, err, sizeof err);
            if (rc != 2) fail_msg("grains %s: exit %d (expected 2): %s", cmd, rc, err);
            const char *nl = strchr(err, '\n');
            if (!nl || nl[1] != '\0') fail_msg("grains %s: expected one line, got: %s", cmd, err);
        }
    }
    if (geteuid() == 0 && have_ro) umount(ro);
    /* nothing was written: the file is still empty, the read-only folder still empty */
    size_t len = 1;
    char *text = ts_read_file(file, &len);
    assert_non_null(text);
    assert_int_equal(len, 0);
    free(text);
    assert_false(ts_exists(in_ro));
    assert_false(ts_exists("workspace") || ts_exists(".sweep"));
    snprintf(cmd, sizeof cmd, "chmod 0755 '%s'", ro);
    assert_int_equal(system(cmd), 0);
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(run_fails_on_every_output_file),
        cmocka_unit_test(checkpoint_failure_leaves_no_checkpoint),
        cmocka_unit_test(model_and_analyze_fail_cleanly),
        cmocka_unit_test(sweep_fails_cleanly),
        cmocka_unit_test(real_full_disk),
        cmocka_unit_test(unusable_output_paths_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
