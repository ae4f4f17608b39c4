/* Hostile surroundings, second pass (issue 28): cases of the classes that its
 * first list did not name. Links planted for the folders grains makes inside its
 * outputs (a sweep's control folder, reproduce's report and figure folders), two
 * reproduce at once, numbers of data.h5 that are not finite where analyze divides by
 * them, a memory limit taken for damage, the CPU time limit and folders of runs too long
 * for their runs. Every case goes through the command line, so
 * GRAINS_TEST_CLI=/path/to/older/grains runs it against another build (each case
 * failed with 17590c4). */
#include "test_support.h"

#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <hdf5.h>

/* 1 if folder holds nothing */
static int is_empty(const char *dir) { return ts_sh("test -z \"$(ls -A '%s')\"", dir) == 0; }

static void small_run(const char *dir)
{
    char args[2048], err[2048];
    snprintf(args, sizeof args, "run --set n=40 --set measure=20 --set equilibrate=2 --set snapshot_every=2 "
             "--out '%s' --quiet", dir);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 0) fail_msg("grains %s: exit %d: %s", args, rc, err);
}

/* ---- links planted for the folders grains makes ------------------------------ */

static const char *const SWEEP_SPEC = "replicas = 1\nseed = 3\nn = 20\nmeasure = 2\nequilibrate = 1\neta = 0.5, 0.9\n";

/* .sweep/lock and .sweep/tmp replaced by links: refused as links (exit 2), not as "another
 * sweep is running", and nothing is written where they point */
static void sweep_control_links_are_refused(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("sweeplinks");
    char spec[1100], out[1100], victim[1100], elsewhere[1100], args[4096], err[4096];
    snprintf(spec, sizeof spec, "%s/s.spec", base);
    snprintf(out, sizeof out, "%s/sweep", base);
    snprintf(victim, sizeof victim, "%s/victim", base);
    snprintf(elsewhere, sizeof elsewhere, "%s/elsewhere", base);
    ts_write_text(spec, SWEEP_SPEC);
    ts_write_text(victim, "precious\n");
    assert_int_equal(mkdir(elsewhere, 0777), 0);
    snprintf(args, sizeof args, "sweep '%s' --out '%s' --quiet", spec, out);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 0) fail_msg("sweep: exit %d: %s", rc, err);

    assert_int_equal(ts_sh("cd '%s' && rm .sweep/lock && ln -s '%s' .sweep/lock", out, victim), 0);
    rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2 || !strstr(err, "symbolic link") || strstr(err, "another grains sweep"))
        fail_msg(".sweep/lock a link: exit %d (expected 2, naming the link): %s", rc, err);
    char *text = ts_read_file(victim, NULL);
    assert_non_null(text);
    assert_string_equal(text, "precious\n");
    free(text);

    assert_int_equal(ts_sh("cd '%s' && rm .sweep/lock && rm -rf .sweep/tmp workspace/* && ln -s '%s' .sweep/tmp", out,
                            elsewhere), 0);
    rc = ts_run_cli(args, err, sizeof err);
    if (rc != 2 || !strstr(err, "symbolic link")) fail_msg(".sweep/tmp a link: exit %d (expected 2): %s", rc, err);
    if (!is_empty(elsewhere)) fail_msg("a run was built in the folder .sweep/tmp pointed to");
    ts_rmtree(base);
}

/* A preset of one tiny figure (two runs of 20 disks). */
static void tiny_presets(const char *dir)
{
    char path[1200];
    assert_int_equal(ts_sh("mkdir -p '%s/tiny' && cp '%s/presets/paper_values.tsv' '%s/'", dir, GRAINS_SOURCE_DIR, dir),
                     0);
    snprintf(path, sizeof path, "%s/figures.list", dir);
    ts_write_text(path, "tiny\n");
    snprintf(path, sizeof path, "%s/tiny/figure.conf", dir);
    ts_write_text(path, "label = fig:tiny\ntitle = tiny\ncaption = tiny\nchoices = none\nlayout = 1,1\n"
                     "panel = n6r groups=main label=eta xrange=[0:40]\n");
    snprintf(path, sizeof path, "%s/tiny/main.spec", dir);
    ts_write_text(path, "command = run\noutputs = h5\nn = 20\nequilibrate = 1\nmeasure = 2\nreplicas = 1\neta = 0.7, 0.9\n");
}

/* report/ and figures/<figure>/ of a reproduce folder replaced by links to other
 * folders: nothing is written into those */
static void reproduce_folder_links_are_refused(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("rplinks");
    char presets[1100], out[1100], elsewhere[1100], args[4096], err[4096];
    snprintf(presets, sizeof presets, "%s/presets", base);
    snprintf(out, sizeof out, "%s/out", base);
    snprintf(elsewhere, sizeof elsewhere, "%s/elsewhere", base);
    tiny_presets(presets);
    snprintf(args, sizeof args, "reproduce --presets '%s' --out '%s' --quiet", presets, out);
    int rc = ts_run_cli(args, err, sizeof err);
    if (rc != 0) fail_msg("reproduce: exit %d: %s", rc, err);
    const char *folders[] = {"report", "figures/tiny"};
    for (int k = 0; k < 2; ++k) {
        ts_rmtree(elsewhere);
        assert_int_equal(mkdir(elsewhere, 0777), 0);
        assert_int_equal(ts_sh("cd '%s' && rm -rf '%s' && ln -s '%s' '%s'", out, folders[k], elsewhere, folders[k]), 0);
        rc = ts_run_cli(args, err, sizeof err);
        if (!is_empty(elsewhere))
            fail_msg("%s a link: reproduce (exit %d) wrote into the folder it points to: %s", folders[k], rc, err);
        assert_int_equal(ts_sh("rm '%s/%s'", out, folders[k]), 0);
    }
    ts_rmtree(base);
}

/* A second reproduce into a folder while the first runs: refused at once (exit 2,
 * naming the first one's pid), nothing of it written. It used to go on, fail each of its
 * runs on the sweep's lock, and write a report of figures NOT made over the first one's
 * (exit 0). */
static void second_reproduce_is_refused(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("rptwo");
    char presets[1100], out[1100], path[1200], cmd[4096], args[4096], err[4096];
    snprintf(presets, sizeof presets, "%s/presets", base);
    snprintf(out, sizeof out, "%s/out", base);
    tiny_presets(presets);
    /* the first one's runs take minutes: it is stopped once the second has been tried */
    snprintf(path, sizeof path, "%s/tiny/main.spec", presets);
    ts_write_text(path, "command = run\noutputs = h5\nn = 200\nequilibrate = 1\nmeasure = 1e5\nreplicas = 1\n"
                     "eta = 0.7, 0.9\n");
    snprintf(cmd, sizeof cmd, "exec '%s' reproduce --presets '%s' --out '%s' --quiet 2>/dev/null", ts_cli(), presets, out);
    pid_t first = fork();
    assert_true(first >= 0);
    if (first == 0) {
        setpgid(0, 0); /* its own group: stopped with its sweep's workers */
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    setpgid(first, first);
    snprintf(path, sizeof path, "%s/workspace", out);
    for (int k = 0; k < 600 && !ts_exists(path); ++k) usleep(50000); /* it has started its runs */
    snprintf(args, sizeof args, "reproduce --presets '%s' --out '%s' --quiet", presets, out);
    int rc = ts_run_cli(args, err, sizeof err);
    char pid[32];
    snprintf(pid, sizeof pid, "%d", (int)first);
    snprintf(path, sizeof path, "%s/report", out);
    int report = ts_exists(path);
    kill(-first, SIGKILL);
    int st;
    waitpid(first, &st, 0);
    if (rc != 2 || !strstr(err, pid) || report)
        fail_msg("second reproduce: exit %d (expected 2 naming pid %s), report %s: %s", rc, pid,
                 report ? "written" : "not written", err);
    ts_rmtree(base);
}

/* ---- numbers of data.h5 that analyze divides by ------------------------------ */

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

/* free_flight's duration and time scale, collision_loss's energy scale, the largest
 * cluster's link radius: NaN, infinite or out of range is refused (exit 2 naming the
 * attribute, no analysis.json), no longer written into the tables as nan or inf */
static void attributes_analyze_divides_by_must_be_finite(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("attrs");
    char good[1024], dir[1024], path[1200], args[1200], err[4096];
    snprintf(good, sizeof good, "%s/good", base);
    snprintf(dir, sizeof dir, "%s/bad", base);
    small_run(good);
    static const struct {
        const char *obj, *name;
        double v;
    } cases[] = {
        {"free_flight/histogram", "duration", NAN},         {"free_flight/histogram", "duration", -1.0},
        {"free_flight/histogram", "time_scale", 0.0},       {"free_flight/histogram", "disks", INFINITY},
        {"free_flight/histogram", "disk_collisions", NAN},  {"collision_loss/histogram", "energy_scale", INFINITY},
        {"neighbours/largest_cluster", "link_radii", NAN},  {"neighbours/largest_cluster", "link_radii", 0.0},
    };
    int accepted = 0;
    for (size_t c = 0; c < sizeof cases / sizeof *cases; ++c) {
        ts_rmtree(dir);
        assert_int_equal(ts_sh("cp -r '%s' '%s' && rm -f '%s'/analysis.json '%s'/*.tsv", good, dir, dir, dir), 0);
        snprintf(path, sizeof path, "%s/data.h5", dir);
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
        hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
        assert_true(f >= 0);
        set_double_attr(f, cases[c].obj, cases[c].name, cases[c].v);
        H5Fclose(f);
        snprintf(args, sizeof args, "analyze '%s' --quiet", dir);
        int rc = ts_run_cli(args, err, sizeof err);
        snprintf(path, sizeof path, "%s/analysis.json", dir);
        if (rc != 2 || !strstr(err, cases[c].name) || ts_exists(path)) {
            fprintf(stderr, "%s %s = %g: exit %d (expected 2 naming it): %s\n", cases[c].obj, cases[c].name, cases[c].v,
                    rc, err);
            ++accepted;
        }
    }
    assert_int_equal(accepted, 0);
    ts_rmtree(base);
}

/* ---- resource limits ---------------------------------------------------------- */

/* Under `ulimit -v` an analysis that cannot get memory says so with exit 1; it used to
 * call the file damaged ("velocity/rings/3 is unreadable", exit 2). Limits from below
 * what the loader needs (127) to enough (0): never 2, and no analysis.json unless 0. */
static void memory_limit_is_not_called_damage(void **state)
{
    (void)state;
#ifdef __SANITIZE_ADDRESS__
    skip(); /* the sanitizer build reserves terabytes of address space: no ulimit -v */
#endif
    const char *base = ts_tmpdir("vlimit");
    char dir[1024], errfile[1100], path[1200];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(errfile, sizeof errfile, "%s/stderr", base);
    snprintf(path, sizeof path, "%s/analysis.json", dir);
    small_run(dir);
    int wrong = 0, ones = 0;
    for (int kb = 30000; kb <= 90000; kb += 2000) {
        unlink(path);
        int rc = ts_sh("ulimit -v %d; exec '%s' analyze '%s' --quiet 2>'%s'", kb, ts_cli(), dir, errfile);
        char *err = ts_read_file(errfile, NULL);
        if (rc == 1) ++ones;
        if (rc == 2 || (rc == 1 && (!err || !strstr(err, "memory"))) || (rc != 0 && ts_exists(path))) {
            fprintf(stderr, "ulimit -v %d: exit %d: %s", kb, rc, err ? err : "");
            ++wrong;
        }
        free(err);
    }
    assert_int_equal(wrong, 0);
    if (!ones) fprintf(stderr, "(no limit between the loader's and enough: nothing tested on this machine)\n");
    ts_rmtree(base);
}

/* The soft CPU limit (`ulimit -St`) sends SIGXCPU, whose default action killed a run
 * mid-way with no message (exit 152) and left a folder with neither results nor a
 * checkpoint. It is now caught like SIGTERM: a checkpoint, exit 3, a line saying why. */
static void cpu_time_limit_writes_a_checkpoint(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("tlimit");
    char dir[1024], errfile[1100], path[1200];
    snprintf(dir, sizeof dir, "%s/run", base);
    snprintf(errfile, sizeof errfile, "%s/stderr", base);
    /* some 30 s of CPU at full speed: the limit of 1 s comes long before the end */
    int rc = ts_sh("ulimit -St 1; exec '%s' run --set n=1000 --set measure=20000 --out '%s' --quiet 2>'%s'", ts_cli(),
                    dir, errfile);
    char *err = ts_read_file(errfile, NULL);
    if (rc != 3 || !err || !strstr(err, "CPU time limit")) fail_msg("exit %d (expected 3, CPU time limit): %s", rc, err);
    free(err);
    snprintf(path, sizeof path, "%s/checkpoint-0.h5", dir);
    char other[1200];
    snprintf(other, sizeof other, "%s/checkpoint-1.h5", dir);
    assert_true(ts_exists(path) || ts_exists(other));
    ts_rmtree(base);
}

/* ---- long paths ---------------------------------------------------------------- */

/* A sweep or reproduce --out short enough for a run folder (3839 bytes) but not for
 * the run folders inside it, DIR/.sweep/tmp/<id>.<pid>: refused up front (exit 2, path
 * too long, nothing created). It was taken, and every run then failed (sweep: exit 1;
 * reproduce: exit 0 with no figure), each with a line of its 3900-byte path. */
static void folders_of_runs_leave_room_for_their_runs(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("longruns");
    char out[4096], spec[1100], presets[1100], args[8192], err[8192];
    snprintf(spec, sizeof spec, "%s/s.spec", base);
    snprintf(presets, sizeof presets, "%s/presets", base);
    ts_write_text(spec, SWEEP_SPEC);
    tiny_presets(presets);
    size_t n = (size_t)snprintf(out, sizeof out, "%s/", base);
    while (n + 201 < 3830) { /* components of 200 bytes up to some 3830 bytes in all */
        memset(out + n, 'd', 200);
        out[n + 200] = '/';
        n += 201;
    }
    memset(out + n, 'e', 3830 - n);
    out[3830] = '\0';
    const char *commands[] = {"sweep '%s' --quiet --out '%s'", "reproduce --presets '%s' --quiet --out '%s'"};
    for (int k = 0; k < 2; ++k) {
        snprintf(args, sizeof args, commands[k], k ? presets : spec, out);
        int rc = ts_run_cli(args, err, sizeof err);
        if (rc != 2 || !strstr(err, "path too long") || strlen(err) > 600)
            fail_msg("%s of %zu bytes: exit %d (expected 2, path too long, one short line): %.300s", k ? "reproduce" : "sweep",
                     strlen(out), rc, err);
    }
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sweep_control_links_are_refused),
        cmocka_unit_test(reproduce_folder_links_are_refused),
        cmocka_unit_test(second_reproduce_is_refused),
        cmocka_unit_test(attributes_analyze_divides_by_must_be_finite),
        cmocka_unit_test(memory_limit_is_not_called_damage),
        cmocka_unit_test(cpu_time_limit_writes_a_checkpoint),
        cmocka_unit_test(folders_of_runs_leave_room_for_their_runs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
