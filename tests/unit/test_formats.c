/* The files other tools open, read back with those tools (Debian's python3-gsd,
 * python3-h5py, python3-ase; scripts/install-deps.sh installs them) and compared
 * with data.h5 and summary.json: trajectory.gsd with gsd.hoomd, data.h5's H5MD 1.1
 * items with h5py, snapshots.xyz with ase.io, trajectory.gsd and snapshots.xyz with
 * MDAnalysis, a sweep's signac layout with json.
 * The checks are tests/formats/check_*.py; a test is skipped, with a message, only
 * when its Python module is not installed. */
#include "test_support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PYTHON "/usr/bin/python3"

typedef struct runs {
    const char *base;
    char periodic[700], circle[700], sweep[700];
    char close[700]; /* frames closer than the time between collisions */
    char mixture[700]; /* two species (n2, mass2, size2) */
} runs;

static int setup(void **state)
{
    static runs r;
    r.base = ts_tmpdir("formats");
    if (!r.base) return -1;
    snprintf(r.periodic, sizeof r.periodic, "%s/periodic", r.base);
    snprintf(r.circle, sizeof r.circle, "%s/circle", r.base); /* rough disks: spins in every format */
    snprintf(r.sweep, sizeof r.sweep, "%s/sweep", r.base);
    snprintf(r.close, sizeof r.close, "%s/close", r.base);
    char cmd[2048], err[4096];
    /* heated runs (heatings > 0), a frame every 0.5 time units */
    snprintf(cmd, sizeof cmd, "run --quiet --set n=50 --set drive=uniform --set measure=20 --set equilibrate=0 "
             "--set snapshot_every=0.5 --out '%s'", r.periodic);
    if (ts_run_cli(cmd, err, sizeof err) != 0) return -1;
    snprintf(cmd, sizeof cmd, "run --quiet --set n=40 --set box=circle --set drive=wall --set measure=20 "
             "--set equilibrate=0 --set snapshot_every=0.5 --set beta=0.3 --out '%s'", r.circle);
    if (ts_run_cli(cmd, err, sizeof err) != 0) return -1;
    /* a frame at every heating step: about half a collision in the whole system apart */
    snprintf(cmd, sizeof cmd, "run --quiet --set n=50 --set drive=uniform --set measure=2 --set equilibrate=0 "
             "--set sample_clock=steps --set snapshot_every=1e-9 --set max_snapshots=60 --out '%s'", r.close);
    if (ts_run_cli(cmd, err, sizeof err) != 0) return -1;
    snprintf(r.mixture, sizeof r.mixture, "%s/mixture", r.base);
    snprintf(cmd, sizeof cmd, "run --quiet --set n=60 --set n2=20 --set mass2=3 --set size2=1.7 --set phi=0.1 "
             "--set drive=uniform --set measure=20 --set equilibrate=0 --set snapshot_every=0.5 --out '%s'", r.mixture);
    if (ts_run_cli(cmd, err, sizeof err) != 0) return -1;
    char spec[800];
    snprintf(spec, sizeof spec, "%s/spec", r.base);
    FILE *f = fopen(spec, "w");
    if (!f) return -1;
    fputs("analyze = no\nn = 50\nmeasure = 2\nequilibrate = 0\neta = 0.8, 0.9\nreplicas = 2\n", f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "sweep '%s' --quiet --jobs 2 --out '%s'", spec, r.sweep);
    if (ts_run_cli(cmd, err, sizeof err) != 0) return -1;
    *state = &r;
    return 0;
}

static int teardown(void **state)
{
    runs *r = *state;
    if (r) ts_rmtree(r->base);
    return 0;
}

/* Skip the test unless /usr/bin/python3 can import every module. */
static void need_modules(const char *modules)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, PYTHON " -c 'import %s' >/dev/null 2>&1", modules);
    if (system(cmd) != 0) {
        print_message("skipped: %s cannot import %s (scripts/install-deps.sh installs them)\n", PYTHON, modules);
        skip();
    }
}

/* Run tests/formats/SCRIPT on dir (then the options); its one line of output tells what
 * disagreed. */
static void python_check_with(const char *script, const char *dir, const char *options)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, PYTHON " '%s/tests/formats/%s' '%s' %s 2>&1", GRAINS_SOURCE_DIR, script, dir, options);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    char out[8192];
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = '\0';
    int status = pclose(p);
    print_message("%s", out);
    if (status != 0) fail_msg("%s %s failed: %s", script, dir, out);
}

static void python_check(const char *script, const char *dir) { python_check_with(script, dir, ""); }

static void gsd_frames_match_data_h5(void **state)
{
    runs *r = *state;
    need_modules("gsd.hoomd, h5py, numpy");
    python_check("check_gsd.py", r->periodic);
    python_check("check_gsd.py", r->circle);
    /* frames with no collision between them: configuration/step still strictly increases */
    python_check_with("check_gsd.py", r->close, "--close-frames");
    python_check("check_gsd.py", r->mixture);
}

static void h5md_items_present(void **state)
{
    runs *r = *state;
    need_modules("h5py, numpy");
    python_check("check_h5md.py", r->periodic);
    python_check("check_h5md.py", r->circle);
    python_check("check_h5md.py", r->close);
    python_check("check_h5md.py", r->mixture);
}

/* MDAnalysis (Debian's python3-mdanalysis) reads trajectory.gsd and snapshots.xyz */
static void gsd_and_xyz_read_by_mdanalysis(void **state)
{
    runs *r = *state;
    need_modules("MDAnalysis, h5py, numpy");
    python_check("check_mdanalysis.py", r->periodic);
    python_check("check_mdanalysis.py", r->circle);
}

static void xyz_read_by_ase(void **state)
{
    runs *r = *state;
    need_modules("ase.io, h5py, numpy");
    python_check("check_xyz_ase.py", r->periodic);
    python_check("check_xyz_ase.py", r->circle);
    python_check("check_xyz_ase.py", r->mixture);
}

static void sweep_in_signac_layout(void **state)
{
    runs *r = *state;
    python_check("check_signac.py", r->sweep); /* json and hashlib only */
}

/* The checkers can fail: a trajectory of another run, a data.h5 without H5MD. */
static void checkers_catch_mismatches(void **state)
{
    runs *r = *state;
    need_modules("gsd.hoomd, h5py, numpy, ase.io");
    char cmd[8192];
    char mixed[800];
    snprintf(mixed, sizeof mixed, "%s/mixed", r->base);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && cp -r '%s' '%s' && cp '%s/trajectory.gsd' '%s/snapshots.xyz' '%s/'",
             mixed, r->circle, mixed, r->periodic, r->periodic, mixed);
    assert_int_equal(system(cmd), 0);
    const char *scripts[] = {"check_gsd.py", "check_xyz_ase.py", "check_mdanalysis.py"};
    int nscripts = system(PYTHON " -c 'import MDAnalysis' >/dev/null 2>&1") == 0 ? 3 : 2;
    for (int k = 0; k < nscripts; ++k) {
        snprintf(cmd, sizeof cmd, PYTHON " '%s/tests/formats/%s' '%s' >/dev/null 2>&1", GRAINS_SOURCE_DIR,
                 scripts[k], mixed);
        if (system(cmd) == 0) fail_msg("%s accepted another run's file", scripts[k]);
    }
    snprintf(cmd, sizeof cmd, PYTHON " -c 'import h5py; f = h5py.File(\"%s/data.h5\", \"a\"); del f[\"h5md/creator\"]' && "
             PYTHON " '%s/tests/formats/check_h5md.py' '%s' >/dev/null 2>&1", mixed, GRAINS_SOURCE_DIR, mixed);
    if (system(cmd) == 0) fail_msg("check_h5md.py accepted a data.h5 without h5md/creator");
    ts_rmtree(mixed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(gsd_frames_match_data_h5),
        cmocka_unit_test(h5md_items_present),
        cmocka_unit_test(xyz_read_by_ase),
        cmocka_unit_test(gsd_and_xyz_read_by_mdanalysis),
        cmocka_unit_test(sweep_in_signac_layout),
        cmocka_unit_test(checkers_catch_mismatches),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
