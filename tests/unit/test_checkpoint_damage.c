/* Damaged checkpoints are refused with a message, never crash or hang (the inputs
 * fuzz/fuzz_checkpoint.c found: a cell list with a cycle made the engine loop for ever;
 * raw parameter and observer bytes were trusted as indices and sizes). Each test
 * writes an intact checkpoint, damages one thing and loads it back. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "grains/checkpoint.h"
#include "grains/observers.h"
#include "grains/output.h"
#include "grains/run.h"
#include "grains/sim.h"

static void make_sim(grains_sim *sim)
{
    grains_sim_config cfg = {.n = 60, .phi = 0.1, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                             .init_temperature = 1.0, .sample_dt = 0.1, .seed = 7, .cell_occupancy = 2.0};
    char err[GRAINS_ERR_LEN];
    if (grains_sim_init(sim, &cfg, err, sizeof err) != 0) fail_msg("%s", err);
    grains_sim_repredict_all(sim);
}

/* Save sim to path; 0 if grains_sim_load accepts it back (err holds the refusal). */
static int save_and_load(const grains_sim *sim, const char *path, char *err, size_t errlen)
{
    hid_t f = grains_h5_create(path);
    assert_true(f >= 0);
    assert_int_equal(grains_sim_save(f, "engine", sim), 0);
    assert_int_equal(grains_h5_commit(f, 1, path, err, errlen), 0);
    f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    grains_sim loaded;
    int rc = grains_sim_load(f, "engine", &loaded, err, errlen);
    H5Fclose(f);
    if (rc == 0) grains_sim_free(&loaded);
    return rc;
}

/* A cell holding at least two disks. */
static int32_t crowded_cell(const grains_sim *sim)
{
    int32_t ncells = sim->cells_per_side * sim->cells_per_side;
    for (int32_t c = 0; c < ncells; ++c)
        if (sim->cells[c].count >= 2) return c;
    fail_msg("no cell with two disks");
    return -1;
}

static void damaged_engine_states_are_refused(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("ckdamage");
    char path[1200], err[GRAINS_ERR_LEN];
    snprintf(path, sizeof path, "%s/checkpoint.h5", dir);
    grains_sim sim;
    make_sim(&sim);
    assert_int_equal(save_and_load(&sim, path, err, sizeof err), 0);

    enum { CYCLE, COUNT, CELL_INDEX, LINK, NAN_POSITION, PARTNER_SELF, OVERLAP, OUTSIDE_CELL, NDAMAGE };
    for (int d = 0; d < NDAMAGE; ++d) {
        grains_sim bad = sim;
        grains_particle *p = malloc((size_t)sim.n * sizeof *p);
        grains_particle_local *loc = malloc((size_t)sim.n * sizeof *loc);
        size_t ncells = (size_t)sim.cells_per_side * (size_t)sim.cells_per_side;
        grains_cell *cells = malloc(ncells * sizeof *cells);
        assert_non_null(p);
        assert_non_null(loc);
        assert_non_null(cells);
        memcpy(p, sim.p, (size_t)sim.n * sizeof *p);
        memcpy(loc, sim.loc, (size_t)sim.n * sizeof *loc);
        memcpy(cells, sim.cells, ncells * sizeof *cells);
        bad.p = p;
        bad.loc = loc;
        bad.cells = cells;
        int32_t c = crowded_cell(&sim), i = cells[c].slot[0];
        switch (d) {
        case CYCLE: cells[c].slot[1] = cells[c].slot[0]; break; /* the same disk twice: the walk cycles */
        case COUNT: cells[c].count += 1; break;
        case CELL_INDEX: loc[i].cell = (int32_t)ncells; break;
        case LINK: p[i].cell_next = sim.n; break;
        case NAN_POSITION: p[i].x = NAN; break;
        case PARTNER_SELF: p[i].partner = i; break;
        case OVERLAP: p[cells[c].slot[1]].x = p[i].x; p[cells[c].slot[1]].y = p[i].y; p[cells[c].slot[1]].t = p[i].t; break;
        case OUTSIDE_CELL: p[i].x = fmod(p[i].x + 0.5 * sim.size, sim.size); break;
        }
        err[0] = '\0';
        if (save_and_load(&bad, path, err, sizeof err) == 0) fail_msg("damage %d was accepted", d);
        assert_non_null(strstr(err, "checkpoint"));
        free(p);
        free(loc);
        free(cells);
    }
    grains_sim_free(&sim);
    ts_rmtree(dir);
}

/* A damage that keeps the checksum (a file edited by hand): restamp the CRC-32
 * (run.c's "state_crc32"), so that the checks behind the checksum are exercised. */
static void restamp_crc(hid_t f)
{
    uint32_t crc;
    assert_int_equal(grains_h5_state_crc32(f, "state_crc32", &crc), 0);
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    assert_true(H5Adelete(root, "state_crc32") >= 0);
    assert_int_equal(grains_h5_set_attr_double(root, "state_crc32", (double)crc), 0);
    H5Gclose(root);
}

enum field_type { FIELD_BYTES, FIELD_DOUBLES, FIELD_U64S, FIELD_I64S, FIELD_I32S };

/* Rewrite dataset name of the HDF5 file at path with new contents (data NULL: delete it). */
static void rewrite_field(const char *path, const char *name, enum field_type type, const void *data, size_t n)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    if (H5Lexists(f, name, H5P_DEFAULT) > 0) assert_true(H5Ldelete(f, name, H5P_DEFAULT) >= 0);
    if (data) {
        hsize_t dims[1] = {(hsize_t)n};
        int rc = type == FIELD_BYTES     ? grains_h5_write_blob(f, name, data, n)
                 : type == FIELD_DOUBLES ? grains_h5_write_doubles(f, name, data, n)
                 : type == FIELD_I64S    ? grains_h5_write_array(f, name, H5T_NATIVE_INT64, data, 1, dims)
                 : type == FIELD_I32S    ? grains_h5_write_array(f, name, H5T_NATIVE_INT32, data, 1, dims)
                                         : grains_h5_write_u64s(f, name, data, n);
        assert_int_equal(rc, 0);
    }
    restamp_crc(f);
    H5Fclose(f);
}

static void rewrite_blob(const char *path, const char *name, const void *data, size_t bytes)
{
    rewrite_field(path, name, FIELD_BYTES, data, bytes);
}
static void rewrite_doubles(const char *path, const char *name, const double *x, size_t n)
{
    rewrite_field(path, name, FIELD_DOUBLES, x, n);
}
static void rewrite_u64s(const char *path, const char *name, const uint64_t *x, size_t n)
{
    rewrite_field(path, name, FIELD_U64S, x, n);
}

/* Remove the root attribute naming the checkpoint's layout, as an older grains wrote it,
 * or (layout > 0) stamp that layout instead. */
static void set_layout(const char *path, double layout)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    assert_true(H5Adelete(root, "checkpoint_layout") >= 0);
    if (layout > 0) assert_int_equal(grains_h5_set_attr_double(root, "checkpoint_layout", layout), 0);
    H5Gclose(root);
    restamp_crc(f);
    H5Fclose(f);
}

static void restore(const char *ck, const char *intact, size_t len)
{
    FILE *f = fopen(ck, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(intact, 1, len, f), len);
    fclose(f);
}

/* A run stopped at its first progress tick: DIR/checkpoint-1.h5 (equilibrate = 0: in
 * the measurement, with every observer saved). */
static const char *stopped_run(grains_run_params *p, char *ck, size_t cklen)
{
    grains_run_params_defaults(p);
    p->n = 20;
    p->equilibrate = 0;
    p->measure = 1e6;
    p->snapshot_every = 0.001;
    p->max_snapshots = 3;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_run_params_resolve(p, err, sizeof err), 0);
    const char *dir = ts_tmpdir("ckresume");
    char out[1100];
    snprintf(out, sizeof out, "%s/run", dir);
    grains_run_options opt = {.quiet = 1, .stop_after_events = 1};
    assert_int_equal(grains_run_execute(p, out, &opt, err, sizeof err), 3);
    snprintf(ck, cklen, "%s/checkpoint-1.h5", out);
    assert_true(ts_exists(ck));
    return dir;
}

static int resume(const char *ck, char *err, size_t errlen)
{
    char dir[1200];
    snprintf(dir, sizeof dir, "%s", ck);
    *strrchr(dir, '/') = '\0';
    grains_run_options opt = {.quiet = 1, .stop_after_events = 1};
    return grains_run_resume(dir, &opt, err, errlen);
}

static const double spin_of_one[1] = {1.0};

static void resume_refuses_damaged_run_state(void **state)
{
    (void)state;
    char ck[1200], err[GRAINS_ERR_LEN];
    grains_run_params p;
    const char *dir = stopped_run(&p, ck, sizeof ck);
    size_t len;
    char *intact = ts_read_file(ck, &len);
    assert_non_null(intact);

    /* a choice index out of its list (it named grains_drive_names[99]) */
    int32_t drive = 99;
    rewrite_field(ck, "run/params/drive", FIELD_I32S, &drive, 1);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    /* the parameters' n differs from the engine's */
    restore(ck, intact, len);
    int64_t n = 21;
    rewrite_field(ck, "run/params/n", FIELD_I64S, &n, 1);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    FILE *f;

    /* more snapshot frames than their buffer holds, with data to match (was a heap
     * overflow), and a time series longer than its capacity */
    f = fopen(ck, "wb");
    assert_int_equal(fwrite(intact, 1, len, f), len);
    fclose(f);
    uint64_t frames = (uint64_t)p.max_snapshots + 5;
    rewrite_u64s(ck, "observers/snapshots/frames", &frames, 1);
    double *zeros = calloc(frames * 4 * (size_t)p.n, sizeof *zeros);
    assert_non_null(zeros);
    rewrite_doubles(ck, "observers/snapshots/time", zeros, frames);
    rewrite_doubles(ck, "observers/snapshots/state", zeros, frames * 4 * (size_t)p.n);
    free(zeros);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    assert_non_null(strstr(err, "observations"));

    f = fopen(ck, "wb");
    assert_int_equal(fwrite(intact, 1, len, f), len);
    fclose(f);
    uint64_t ts_len = (1u << 16) + 1; /* the capacity the run gives it, plus one */
    rewrite_u64s(ck, "observers/timeseries/len", &ts_len, 1);
    double *series = calloc(ts_len, sizeof *series);
    uint64_t *counts = calloc(ts_len, sizeof *counts);
    assert_true(series && counts);
    rewrite_doubles(ck, "observers/timeseries/time", series, ts_len);
    rewrite_doubles(ck, "observers/timeseries/energy", series, ts_len);
    rewrite_u64s(ck, "observers/timeseries/collisions", counts, ts_len);
    rewrite_u64s(ck, "observers/timeseries/heatings", counts, ts_len);
    free(series);
    free(counts);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    assert_non_null(strstr(err, "observations"));

    /* an observer's field missing (a save without its load, or the reverse) */
    f = fopen(ck, "wb");
    assert_int_equal(fwrite(intact, 1, len, f), len);
    fclose(f);
    rewrite_blob(ck, "observers/free_flight/last", NULL, 0);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    assert_non_null(strstr(err, "observations"));
    assert_non_null(strstr(err, "field 'observers/free_flight/last' is missing"));
    /* and one it does not know */
    restore(ck, intact, len);
    rewrite_doubles(ck, "observers/spatial/ring9/sum1", spin_of_one, 1);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    if (!strstr(err, "unexpected field 'observers/spatial/ring9'")) fail_msg("extra observer field: '%s'", err);

    /* a field removed from (or never written by) each part of the state: refused, exit 2,
     * one line naming the field */
    static const char *const removed[] = {"run/params/tc", "run/baseline/sigma", "engine/sim/virial",
                                          "engine/particles/partner_count", "engine/cells/overflow",
                                          "engine/calendar/key", "drive/state/rng.counter", "drive/wall/h"};
    for (size_t k = 0; k < sizeof removed / sizeof *removed; ++k) {
        restore(ck, intact, len);
        rewrite_blob(ck, removed[k], NULL, 0);
        err[0] = '\0';
        assert_int_equal(resume(ck, err, sizeof err), 2);
        char want[200];
        snprintf(want, sizeof want, "field '%s' is missing", removed[k]);
        if (!strstr(err, want) || strchr(err, '\n')) fail_msg("%s removed: '%s'", removed[k], err);
    }
    /* a field this grains does not know (a newer grains's, or a struct member since removed) */
    restore(ck, intact, len);
    double spin[20] = {0};
    rewrite_doubles(ck, "engine/particles/spin", spin, 20);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    if (!strstr(err, "unexpected field 'engine/particles/spin'")) fail_msg("extra field: '%s'", err);
    /* a field of another type */
    restore(ck, intact, len);
    rewrite_field(ck, "engine/sim/time", FIELD_I64S, &n, 1);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    if (!strstr(err, "'engine/sim/time' is stored as int64, expected double")) fail_msg("mistyped: '%s'", err);

    /* checkpoints of the layouts before: none (raw observers) and 2 (raw engine, drive,
     * parameters): refused with one message saying so */
    restore(ck, intact, len);
    set_layout(ck, 0);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    assert_non_null(strstr(err, "older grains"));
    restore(ck, intact, len);
    set_layout(ck, 2);
    assert_int_equal(resume(ck, err, sizeof err), 2);
    if (!strstr(err, "checkpoint_layout 2 of an older grains") || strchr(err, '\n')) fail_msg("layout 2: '%s'", err);

    /* the intact checkpoint still resumes */
    restore(ck, intact, len);
    assert_int_equal(resume(ck, err, sizeof err), 3);
    free(intact);
    ts_rmtree(dir);
}

static void only_checksummed_hdf5_counts_as_ours(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("ckformat");
    char ours[1200], old[1200], text[1200];
    snprintf(ours, sizeof ours, "%s/ours.h5", dir);
    snprintf(old, sizeof old, "%s/old.h5", dir);
    snprintf(text, sizeof text, "%s/text.h5", dir);
    hid_t f = grains_h5_create(ours);
    assert_true(f >= 0);
    char err[512];
    assert_int_equal(grains_h5_commit(f, 1, ours, err, sizeof err), 0);
    f = H5Fcreate(old, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT); /* HDF5's default: the unchecked format */
    assert_true(f >= 0);
    H5Fclose(f);
    FILE *t = fopen(text, "w");
    fputs("\x89HDF\r\n", t);
    fclose(t);
    assert_int_equal(grains_h5_has_checksums(ours), 1);
    assert_int_equal(grains_h5_has_checksums(old), 0);
    assert_int_equal(grains_h5_has_checksums(text), 0);
    ts_rmtree(dir);
}

int main(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(damaged_engine_states_are_refused),
        cmocka_unit_test(resume_refuses_damaged_run_state),
        cmocka_unit_test(only_checksummed_hdf5_counts_as_ours),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
