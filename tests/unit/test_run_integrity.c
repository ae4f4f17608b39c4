/* State that could be silently wrong: checkpoints are tied to the run that owns
 * the directory and checksummed, and a directory holding a run is not reused
 * without --force.
 *
 * - Single-bit flips at many offsets of a checkpoint (uniform over the file, plus
 *   the data of the engine, drive, baseline and observers): each is either refused
 *   (exit 2, one line) or, where the bit is outside the state (HDF5 padding or
 *   free space), resumes to the bit-identical result. Before the checksum, 11 of
 *   50 flips resumed with exit 0 and a different result (issue 15).
 * - A damaged newest checkpoint: the older one is used (said on stderr); both
 *   damaged: exit 2.
 * - The scenario: run A's newer checkpoint left beside run B's is not
 *   resumed; B is.
 * - A reused --out: refused with exit 2 and nothing touched; with --force the old
 *   run's files are gone before the new run writes, also when it is killed -9
 *   midway; the same for grains model. */
#include "test_support.h"

#include <hdf5.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#define CONFIG_A "--set n=60 --set drive=uniform --set measure=150"
#define CONFIG_B "--set n=60 --set drive=uniform --set measure=150 --set eta=0.7 --set seed=5"
#define STOP "--stop-after-events 15000"

static void write_bytes(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

static void copy_file(const char *from, const char *to)
{
    size_t len;
    char *data = ts_read_file(from, &len);
    if (!data) fail_msg("cannot read %s", from);
    write_bytes(to, data, len);
    free(data);
}

static int same_file(const char *a, const char *b)
{
    size_t la, lb;
    char *da = ts_read_file(a, &la), *db = ts_read_file(b, &lb);
    int same = da && db && la == lb && !memcmp(da, db, la);
    free(da);
    free(db);
    return same;
}

/* dir b holds the result of dir a: summary (timing aside), data.h5, snapshots */
static int same_result(const char *a, const char *b)
{
    char pa[1200], pb[1200];
    snprintf(pb, sizeof pb, "%s/summary.json", b);
    if (!ts_exists(pb)) return 0;
    char *sa = ts_summary_without_timing(a), *sb = ts_summary_without_timing(b);
    int same = !strcmp(sa, sb);
    free(sa);
    free(sb);
    const char *names[] = {"data.h5", "snapshots.xyz"};
    for (int k = 0; k < 2 && same; ++k) {
        snprintf(pa, sizeof pa, "%s/%s", a, names[k]);
        snprintf(pb, sizeof pb, "%s/%s", b, names[k]);
        same = same_file(pa, pb);
    }
    return same;
}

static int one_line(const char *err)
{
    const char *nl = strchr(err, '\n');
    return *err && (nl == NULL || nl[1] == '\0');
}

static void run_cli_expect(const char *cmd, int expect, char *err, size_t errlen)
{
    int rc = ts_run_cli(cmd, err, errlen);
    if (rc != expect) fail_msg("'%s': exit %d, expected %d: %s", cmd, rc, expect, err);
}

/* The byte offset in the file of a contiguous dataset's data, and its size. */
static void dataset_extent(const char *file, const char *name, size_t *offset, size_t *size)
{
    hid_t f = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
    assert_true(ds >= 0);
    haddr_t off = H5Dget_offset(ds);
    assert_true(off != HADDR_UNDEF);
    *offset = (size_t)off;
    *size = (size_t)H5Dget_storage_size(ds);
    H5Dclose(ds);
    H5Fclose(f);
}

/* A fresh directory holding the identity file of src and the bytes given as its
 * checkpoint-K.h5; resume it. Returns the exit status, stderr in err. */
static int resume_with(const char *base, int trial, const char *src_dir, const char *bytes, size_t len, int k,
                       char *dir, size_t dirlen, char *err, size_t errlen)
{
    char path[1400], from[1400], cmd[1600];
    snprintf(dir, dirlen, "%s/flip%d", base, trial);
    ts_rmtree(dir);
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    assert_int_equal(system(cmd), 0);
    snprintf(from, sizeof from, "%s/run_identity.json", src_dir);
    snprintf(path, sizeof path, "%s/run_identity.json", dir);
    copy_file(from, path);
    snprintf(path, sizeof path, "%s/checkpoint-%d.h5", dir, k);
    write_bytes(path, bytes, len);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", dir);
    return ts_run_cli(cmd, err, errlen);
}

static void flipped_bits_are_refused_or_harmless(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("flips");
    char ref[600], stop[600], cmd[2048], err[4096], ck[800];
    snprintf(ref, sizeof ref, "%s/ref", base);
    snprintf(stop, sizeof stop, "%s/stop", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A, ref);
    run_cli_expect(cmd, 0, err, sizeof err);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A " " STOP, stop);
    run_cli_expect(cmd, 3, err, sizeof err);
    snprintf(ck, sizeof ck, "%s/checkpoint-1.h5", stop);
    size_t len;
    char *pristine = ts_read_file(ck, &len);
    assert_non_null(pristine);
    char *bytes = malloc(len);
    /* offsets: uniform over the file, and inside the data of the state's parts */
    size_t offsets[48];
    int noff = 0, ntargeted = 0;
    const char *parts[] = {"engine/sim/time", "engine/particles/vx", "engine/calendar/key", "drive/state/rng.counter",
                           "run/baseline/c0", "run/params/phi", "observers/velocity/histogram/counts",
                           "observers/neighbours/n6r/counts"};
    for (size_t k = 0; k < sizeof parts / sizeof *parts; ++k) {
        size_t off, size;
        dataset_extent(ck, parts[k], &off, &size);
        offsets[noff++] = off + size / 3;
    }
    ntargeted = noff;
    uint64_t x = 88172645463325252ull; /* xorshift64 (Marsaglia 2003): a fixed sample */
    while (noff < 48) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        /* a third in the first 4 KiB (superblock, object headers: HDF5's own
         * metadata), the rest anywhere */
        offsets[noff] = (size_t)(x % (noff < ntargeted + 14 ? 4096 : len));
        ++noff;
    }
    int refused = 0, identical = 0;
    for (int t = 0; t < noff; ++t) {
        memcpy(bytes, pristine, len);
        int bit = t % 8;
        bytes[offsets[t]] ^= (char)(1u << bit);
        char dir[700];
        int rc = resume_with(base, t, stop, bytes, len, 1, dir, sizeof dir, err, sizeof err);
        if (rc == 2) {
            if (!one_line(err) || !strstr(err, "no usable checkpoint"))
                fail_msg("flip at %zu bit %d: exit 2 but message '%s'", offsets[t], bit, err);
            ++refused;
        } else if (rc == 0 && t >= ntargeted && same_result(ref, dir)) {
            ++identical;
        } else {
            fail_msg("flip at %zu bit %d (%s): exit %d, %s: %s", offsets[t], bit,
                     t < ntargeted ? parts[t] : "uniform", rc,
                     rc == 0 ? "a different result" : "neither refused nor resumed", err);
        }
        ts_rmtree(dir);
    }
    print_message("checkpoint of %zu bytes, %d single-bit flips: %d refused, %d resumed bit-identically\n", len,
                  noff, refused, identical);
    assert_int_equal(refused + identical, noff);
    /* the intact checkpoint resumes to the uninterrupted result */
    char dir[700];
    assert_int_equal(resume_with(base, 999, stop, pristine, len, 1, dir, sizeof dir, err, sizeof err), 0);
    assert_true(same_result(ref, dir));
    free(bytes);
    free(pristine);
    ts_rmtree(base);
}

static void damaged_newest_checkpoint_falls_back(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("fallback");
    char ref[600], d[600], cmd[2048], err[4096], c0[800], c1[800];
    snprintf(ref, sizeof ref, "%s/ref", base);
    snprintf(d, sizeof d, "%s/d", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A, ref);
    run_cli_expect(cmd, 0, err, sizeof err);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A " " STOP, d);
    run_cli_expect(cmd, 3, err, sizeof err);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s' --stop-after-events 30000", d);
    run_cli_expect(cmd, 3, err, sizeof err);
    snprintf(c0, sizeof c0, "%s/checkpoint-0.h5", d); /* sequence 2, the newest */
    snprintf(c1, sizeof c1, "%s/checkpoint-1.h5", d);
    assert_true(ts_exists(c0) && ts_exists(c1));
    size_t off, size, off1, size1, len0, len1;
    dataset_extent(c1, "engine/particles/vx", &off1, &size1);
    dataset_extent(c0, "engine/particles/vx", &off, &size);
    char *b0 = ts_read_file(c0, &len0), *b1 = ts_read_file(c1, &len1);
    b0[off + 5] ^= 0x10;
    write_bytes(c0, b0, len0);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", d);
    run_cli_expect(cmd, 0, err, sizeof err);
    if (!strstr(err, "checkpoint-0.h5 refused: it is damaged") || !strstr(err, "checkpoint-1.h5"))
        fail_msg("the fallback was not said: '%s'", err);
    assert_true(same_result(ref, d));
    /* both damaged: exit 2, one line, nothing written */
    b1[off1 + 7] ^= 0x01;
    char dir[700];
    char id[800];
    snprintf(dir, sizeof dir, "%s/both", base);
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
    assert_int_equal(system(cmd), 0);
    snprintf(id, sizeof id, "%s/run_identity.json", dir);
    snprintf(cmd, sizeof cmd, "%s/run_identity.json", d);
    copy_file(cmd, id);
    snprintf(c0, sizeof c0, "%s/checkpoint-0.h5", dir);
    snprintf(c1, sizeof c1, "%s/checkpoint-1.h5", dir);
    write_bytes(c0, b0, len0);
    write_bytes(c1, b1, len1);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", dir);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_true(one_line(err));
    assert_non_null(strstr(err, "no usable checkpoint"));
    snprintf(id, sizeof id, "%s/summary.json", dir);
    assert_false(ts_exists(id));
    free(b0);
    free(b1);
    ts_rmtree(base);
}

/* Issue 15: run A into DIR with checkpoints, stop; run B into DIR, stop early;
 * resume continued A because A's older checkpoint had the higher sequence number. */
static void foreign_checkpoint_is_not_resumed(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("foreign");
    char refb[600], d[600], cmd[2048], err[4096], c0[800], c1[800], saved[800];
    snprintf(refb, sizeof refb, "%s/refb", base);
    snprintf(d, sizeof d, "%s/d", base);
    snprintf(saved, sizeof saved, "%s/a-checkpoint-0.h5", base);
    snprintf(c0, sizeof c0, "%s/checkpoint-0.h5", d);
    snprintf(c1, sizeof c1, "%s/checkpoint-1.h5", d);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_B, refb);
    run_cli_expect(cmd, 0, err, sizeof err);
    /* A: two checkpoints, sequence 1 and 2 */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A " " STOP, d);
    run_cli_expect(cmd, 3, err, sizeof err);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s' --stop-after-events 30000", d);
    run_cli_expect(cmd, 3, err, sizeof err);
    copy_file(c0, saved);
    /* B into the same directory: refused, nothing touched */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_B " " STOP, d);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_true(one_line(err));
    assert_non_null(strstr(err, "--force"));
    assert_non_null(strstr(err, "grains resume"));
    assert_true(same_file(c0, saved));
    /* forced: A's checkpoints are gone before B writes its own (sequence 1) */
    snprintf(cmd, sizeof cmd, "run --quiet --force --out '%s' " CONFIG_B " " STOP, d);
    run_cli_expect(cmd, 3, err, sizeof err);
    assert_false(ts_exists(c0));
    assert_true(ts_exists(c1));
    /* A's newer checkpoint put back beside B's (a stale copy): B is resumed */
    copy_file(saved, c0);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", d);
    run_cli_expect(cmd, 0, err, sizeof err);
    if (!strstr(err, "checkpoint-0.h5 refused: it belongs to another run")) fail_msg("not said: '%s'", err);
    assert_true(same_result(refb, d));
    /* only A's checkpoint left in B's directory: nothing to resume */
    snprintf(cmd, sizeof cmd, "run --quiet --force --out '%s' " CONFIG_B " " STOP, d);
    run_cli_expect(cmd, 3, err, sizeof err);
    unlink(c1);
    copy_file(saved, c0);
    snprintf(cmd, sizeof cmd, "resume --quiet '%s'", d);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_true(one_line(err));
    assert_non_null(strstr(err, "belongs to another run"));
    ts_rmtree(base);
}

static pid_t spawn_cli(const char *args)
{
    pid_t pid = fork();
    if (pid == 0) {
        char cmd[4200];
        snprintf(cmd, sizeof cmd, "exec '%s' %s 2>/dev/null", GRAINS_CLI, args);
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    return pid;
}

static void reused_output_directory(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("reuse");
    char refb[600], d[600], cmd[2048], err[4096], p[900], summary_a[900];
    snprintf(refb, sizeof refb, "%s/refb", base);
    snprintf(d, sizeof d, "%s/d", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_B, refb);
    run_cli_expect(cmd, 0, err, sizeof err);
    /* A finished and analysed in d */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A, d);
    run_cli_expect(cmd, 0, err, sizeof err);
    snprintf(cmd, sizeof cmd, "analyze '%s' --quiet", d);
    run_cli_expect(cmd, 0, err, sizeof err);
    snprintf(p, sizeof p, "%s/summary.json", d);
    snprintf(summary_a, sizeof summary_a, "%s/summary-a.json", base);
    copy_file(p, summary_a);
    /* B into d: refused (exit 2, one line, --force suggested), d untouched */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_B, d);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_true(one_line(err));
    assert_non_null(strstr(err, "holds another run"));
    assert_non_null(strstr(err, "--force"));
    assert_true(same_file(p, summary_a));
    /* bad input is still bad input first */
    snprintf(cmd, sizeof cmd, "run --quiet --force --out '%s' --set n=1", d);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_true(same_file(p, summary_a));
    /* forced and killed -9 midway: nothing of A is left beside B's state */
    snprintf(cmd, sizeof cmd, "run --quiet --force --out '%s' " CONFIG_B " --set measure=100000 --checkpoint-every 0.05",
             d);
    pid_t pid = spawn_cli(cmd);
    char ck0[900], ck1[900];
    snprintf(ck0, sizeof ck0, "%s/checkpoint-0.h5", d);
    snprintf(ck1, sizeof ck1, "%s/checkpoint-1.h5", d);
    int have = 0;
    for (int k = 0; k < 3000 && !have; ++k) {
        have = ts_exists(ck0) || ts_exists(ck1);
        usleep(10000);
    }
    kill(pid, SIGKILL);
    int status;
    waitpid(pid, &status, 0);
    assert_true(have);
    const char *gone[] = {"summary.json", "analysis.json", "data.h5", "snapshot.xyz", "pdf.tsv", "profiles.tsv"};
    for (size_t k = 0; k < sizeof gone / sizeof *gone; ++k) {
        snprintf(p, sizeof p, "%s/%s", d, gone[k]);
        if (ts_exists(p)) fail_msg("%s of the old run is still there", gone[k]);
    }
    /* a plain run now: the directory holds an interrupted run */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_B, d);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_non_null(strstr(err, "grains resume"));
    /* forced again, to completion: the same bytes as B in a fresh directory */
    snprintf(cmd, sizeof cmd, "run --quiet --force --out '%s' " CONFIG_B, d);
    run_cli_expect(cmd, 0, err, sizeof err);
    assert_true(same_result(refb, d));
    assert_false(ts_exists(ck0) || ts_exists(ck1));
    /* grains model: the same rule */
    char m[600];
    snprintf(m, sizeof m, "%s/m", base);
    snprintf(cmd, sizeof cmd, "model --quiet --out '%s' --set n=50 --set measure=20", m);
    run_cli_expect(cmd, 0, err, sizeof err);
    run_cli_expect(cmd, 2, err, sizeof err);
    assert_true(one_line(err));
    assert_non_null(strstr(err, "--force"));
    snprintf(cmd, sizeof cmd, "model --quiet --force --out '%s' --set n=50 --set measure=20", m);
    run_cli_expect(cmd, 0, err, sizeof err);
    /* a run into the model's directory is refused too */
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' " CONFIG_A, m);
    run_cli_expect(cmd, 2, err, sizeof err);
    ts_rmtree(base);
}

/* kill -9 at pseudo-random moments (before the first checkpoint, between
 * checkpoints, during a checkpoint's write, in a resumed leg), then resume: the
 * result is that of the uninterrupted run, and no leg leaves a summary.json. */
static void killed_at_random_points_resumes_to_the_same_result(void **state)
{
    (void)state;
    const char *base = ts_tmpdir("kill9");
    const char *config = "--set n=150 --set drive=uniform --set measure=150";
    char ref[600], d[600], cmd[2048], err[4096], p[900];
    snprintf(ref, sizeof ref, "%s/ref", base);
    snprintf(d, sizeof d, "%s/d", base);
    snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", ref, config);
    run_cli_expect(cmd, 0, err, sizeof err);
    snprintf(p, sizeof p, "%s/summary.json", d);
    uint64_t x = 0x9E3779B97F4A7C15ull;
    int legs = 0, resumed = 0, restarted = 0;
    for (int leg = 0; leg < 6; ++leg) {
        char ck0[900], ck1[900];
        snprintf(ck0, sizeof ck0, "%s/checkpoint-0.h5", d);
        snprintf(ck1, sizeof ck1, "%s/checkpoint-1.h5", d);
        int have = ts_exists(ck0) || ts_exists(ck1);
        if (have) {
            snprintf(cmd, sizeof cmd, "resume --quiet '%s' --checkpoint-every 0.02", d);
            ++resumed;
        } else {
            /* nothing to resume (killed before its first checkpoint): start again;
             * an identity file alone does not make the directory another run's */
            snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s --checkpoint-every 0.02", d, config);
            ++restarted;
        }
        char id[900];
        snprintf(id, sizeof id, "%s/run_identity.json", d);
        if (!have) unlink(id);
        pid_t pid = spawn_cli(cmd);
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        /* once the run has built its state (or at once, one leg in three) */
        for (int k = 0; k < 1000 && x % 3 && !ts_exists(id); ++k) usleep(10000);
        usleep((useconds_t)(x % 300000)); /* then 0 to 300 ms */
        kill(pid, SIGKILL);
        int status;
        waitpid(pid, &status, 0);
        ++legs;
        if (WIFEXITED(status)) {
            if (WEXITSTATUS(status) != 0) fail_msg("leg %d exited %d before the kill", leg, WEXITSTATUS(status));
            break; /* finished before the kill */
        }
        assert_true(WIFSIGNALED(status));
        if (ts_exists(p)) fail_msg("leg %d: summary.json written by a killed run", leg);
    }
    if (!ts_exists(p)) {
        snprintf(cmd, sizeof cmd, "resume --quiet '%s'", d);
        int rc = ts_run_cli(cmd, err, sizeof err);
        if (rc == 2 && strstr(err, "no checkpoint")) {
            snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", d, config);
            rc = ts_run_cli(cmd, err, sizeof err);
        }
        if (rc != 0) fail_msg("completing after the kills: exit %d: %s", rc, err);
    }
    print_message("%d legs killed at random moments (%d started afresh, %d resumed)\n", legs, restarted, resumed);
    assert_true(same_result(ref, d));
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(flipped_bits_are_refused_or_harmless),
        cmocka_unit_test(damaged_newest_checkpoint_falls_back),
        cmocka_unit_test(foreign_checkpoint_is_not_resumed),
        cmocka_unit_test(reused_output_directory),
        cmocka_unit_test(killed_at_random_points_resumes_to_the_same_result),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
