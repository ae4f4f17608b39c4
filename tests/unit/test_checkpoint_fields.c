/* Checkpoints store fields, not struct bytes (checkpoint.h, checkpoint_layout 3): every
 * part of the restart state must come back exactly.
 *   - the engine: a state after many events is saved and loaded; every byte of grains_sim
 *     outside the members that are documented as not stored (pointers, plug-ins, the
 *     machine's scan kind, ...) must be equal, and so must every particle, cell and key.
 *     A new member of grains_sim that the checkpoint forgets shows up here as a
 *     difference (it is non-zero in a state this busy, zero after the load);
 *   - every drive of the table and the wall rules: their state after a run, likewise;
 *   - the parameters: every field of grains_run_params;
 *   - whole runs, for every drive of the table (and a timed drive with a heated wall):
 *     stopped in the measurement and resumed, the outputs are those of an uninterrupted
 *     run, byte for byte (run/baseline and the drives' own fields, e.g. poisson's clock);
 *   - the field reader: a missing, extra or mistyped field is refused naming it. */
#include "test_support.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "grains/checkpoint.h"
#include "grains/drivers.h"
#include "grains/output.h"
#include "grains/run.h"
#include "grains/sim.h"
#include "grains/wall_rules.h"

/* A file in memory (core driver, nothing on disk). */
static hid_t memory_file(void)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_core(fapl, 1 << 16, 0);
    hid_t f = H5Fcreate("ckfields-in-memory.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    assert_true(f >= 0);
    return f;
}

typedef struct member {
    const char *name;
    size_t offset, size;
} member;
#define MEMBER(T, m) {#m, offsetof(T, m), sizeof(((T *)0)->m)}

/* The members of grains_sim a checkpoint does not store (checkpoint.c says why): the
 * arrays (compared separately), the calendar's buckets, the plug-ins, the dirty list,
 * the neighbour lists. Everything else must round-trip. */
static const member sim_not_stored[] = {
    MEMBER(grains_sim, cells),      MEMBER(grains_sim, p),         MEMBER(grains_sim, loc),
    MEMBER(grains_sim, image),
    MEMBER(grains_sim, calendar),   MEMBER(grains_sim, driver),    MEMBER(grains_sim, wall_rule),
    MEMBER(grains_sim, observers),  MEMBER(grains_sim, n_observers), MEMBER(grains_sim, dirty),
    MEMBER(grains_sim, is_dirty),   MEMBER(grains_sim, n_dirty),   MEMBER(grains_sim, progress),
    MEMBER(grains_sim, progress_ctx), MEMBER(grains_sim, nbr),
    /* central-disc's occupants of its disc: an index rebuilt when needed */
    MEMBER(grains_sim, disc_cells),
    /* a bound on the speeds, found again by a pass over them when next needed */
    MEMBER(grains_sim, speed2_bound), MEMBER(grains_sim, speed_bound_known),
    MEMBER(grains_sim, kick_reach_scans), /* statistics */
    MEMBER(grains_sim, n_dirty_bound_raised), /* within a driver event only */
    MEMBER(grains_sim, w), /* the spins of rough disks: an array, compared separately */
};

static int not_stored(size_t byte)
{
    for (size_t k = 0; k < sizeof sim_not_stored / sizeof *sim_not_stored; ++k)
        if (byte >= sim_not_stored[k].offset && byte < sim_not_stored[k].offset + sim_not_stored[k].size) return 1;
    return 0;
}

/* circle box, TC model, a heated wall and two-point kicks: every counter moves; rough:
 * the same with spins, beta, inertia and viscoelastic restitution (the material group) */
static void sim_round_trip(int rough)
{
    grains_sim_config cfg = {.n = 80, .phi = 0.2, .eta = 0.7, .box = GRAINS_BOX_CIRCLE, .size = 1.0, .tc = 1e-3,
                             .init_temperature = 1.0, .sample_dt = 0.05, .seed = 11, .cell_occupancy = 1.0,
                             .rough = rough, .beta = 0.3, .inertia = 0.4, .init_rotational_temperature = 0.7, .viscoelastic = rough,
                             .viscoelastic_delta = 0.2};
    char err[GRAINS_ERR_LEN];
    grains_sim sim;
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    grains_drive_state drive;
    assert_int_equal(grains_drive_init(&drive, GRAINS_DRIVE_TWO_POINT, 1.0, 0.01, 0.0, 11, sim.n), 0);
    grains_sim_set_driver(&sim, grains_drive_driver(&drive));
    grains_wall_state wall;
    grains_wall_init(&wall, GRAINS_WALL_HEATED, GRAINS_WALL_KICK_VECTOR_ABS, 1.0, 11, "wall");
    grains_sim_set_wall_rule(&sim, grains_wall_rule_of(&wall));
    assert_int_not_equal(grains_sim_advance(&sim, 4000, INFINITY), GRAINS_COLLAPSE);
    assert_true(sim.wall_contacts > 0 && sim.tc_elastic > 0 && sim.driver_events > 0 && sim.samples > 0);

    hid_t f = memory_file();
    assert_int_equal(grains_sim_save(f, "engine", &sim), 0);
    grains_sim loaded;
    if (grains_sim_load(f, "engine", &loaded, err, sizeof err) != 0) fail_msg("load: %s", err);
    H5Fclose(f);

    const unsigned char *a = (const unsigned char *)&sim, *b = (const unsigned char *)&loaded;
    for (size_t k = 0; k < sizeof sim; ++k)
        if (!not_stored(k) && a[k] != b[k]) fail_msg("grains_sim byte %zu (a member not stored?) differs", k);
    size_t ncells = (size_t)sim.cells_per_side * (size_t)sim.cells_per_side;
    assert_memory_equal(sim.p, loaded.p, (size_t)sim.n * sizeof *sim.p);
    assert_memory_equal(sim.loc, loaded.loc, (size_t)sim.n * sizeof *sim.loc);
    assert_memory_equal(sim.image, loaded.image, 2 * (size_t)sim.n * sizeof *sim.image);
    assert_memory_equal(sim.cells, loaded.cells, ncells * sizeof *sim.cells);
    assert_memory_equal(sim.calendar.key, loaded.calendar.key, (size_t)sim.n * sizeof(double));
    assert_true((sim.w == NULL) == !rough && (loaded.w == NULL) == !rough);
    if (rough) assert_memory_equal(sim.w, loaded.w, (size_t)sim.n * sizeof *sim.w);
    grains_sim_free(&loaded);
    grains_sim_free(&sim);
    grains_drive_free(&drive);
}

static void sim_state_round_trips(void **state)
{
    (void)state;
    sim_round_trip(0);
}

static void rough_sim_state_round_trips(void **state)
{
    (void)state;
    sim_round_trip(1);
}

/* The switches issue 25 retired that older builds stored (neighbour_lists,
 * heating_fused, comoving_frame): still written, as 1, so those builds (which require
 * exactly their fields) read new checkpoints; read and ignored, so their checkpoints
 * resume here whatever the values. Without one of them a checkpoint is refused, naming it. */
static void retired_fields_kept(void **state)
{
    (void)state;
    grains_sim_config cfg = {.n = 60, .phi = 0.1, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                             .init_temperature = 1.0, .seed = 5};
    char err[GRAINS_ERR_LEN];
    grains_sim sim, loaded;
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    grains_sim_advance(&sim, 500, INFINITY);
    hid_t f = memory_file();
    assert_int_equal(grains_sim_save(f, "engine", &sim), 0);
    static const char *const retired[] = {"engine/sim/neighbour_lists", "engine/sim/heating_fused",
                                          "engine/sim/comoving_frame"};
    for (int k = 0; k < 3; ++k) {
        hid_t ds = H5Dopen2(f, retired[k], H5P_DEFAULT);
        assert_true(ds >= 0);
        int v = -1;
        assert_true(H5Dread(ds, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) >= 0);
        assert_int_equal(v, 1);
        v = 0; /* an older build's run with the switch off */
        assert_true(H5Dwrite(ds, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) >= 0);
        H5Dclose(ds);
    }
    if (grains_sim_load(f, "engine", &loaded, err, sizeof err) != 0) fail_msg("%s", err);
    assert_memory_equal(&sim.time, &loaded.time, sizeof sim.time);
    assert_memory_equal(sim.p, loaded.p, (size_t)sim.n * sizeof *sim.p);
    grains_sim_free(&loaded);
    assert_true(H5Ldelete(f, retired[2], H5P_DEFAULT) >= 0);
    assert_int_not_equal(grains_sim_load(f, "engine", &loaded, err, sizeof err), 0);
    assert_non_null(strstr(err, "comoving_frame"));
    H5Fclose(f);
    grains_sim_free(&sim);
}

/* Every drive of the table: its state after a run comes back field for field. */
static void drive_and_wall_states_round_trip(void **state)
{
    (void)state;
    char err[GRAINS_ERR_LEN];
    for (int k = 0; k < GRAINS_DRIVE_COUNT; ++k) {
        const grains_drive_desc *desc = grains_drive_table[k];
        int circle = !(desc->boxes & GRAINS_BOXES_PERIODIC);
        grains_sim_config cfg = {.n = 60, .phi = 0.1, .eta = 0.8, .box = circle ? GRAINS_BOX_CIRCLE : GRAINS_BOX_PERIODIC,
                                 .size = circle ? 1.0 : 2.0, .init_temperature = 1.0, .sample_dt = 0.05, .seed = 3,
                                 .cell_occupancy = 1.0};
        grains_sim sim;
        assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
        grains_drive_state d, back;
        memset(&d, 0, sizeof d);
        memset(&back, 0, sizeof back);
        assert_int_equal(grains_drive_init(&d, (grains_drive_kind)k, 0.8, 0.004, 0.4, 3, sim.n), 0);
        grains_drive_set_wall_kick(&d, GRAINS_WALL_KICK_NORMAL_BEFORE);
        grains_sim_set_driver(&sim, grains_drive_driver(&d));
        assert_int_not_equal(grains_sim_advance(&sim, 3000, INFINITY), GRAINS_COLLAPSE);
        hid_t f = memory_file();
        assert_int_equal(grains_drive_save(&d, f, "drive/state"), 0);
        if (grains_drive_load(&back, (grains_drive_kind)k, sim.n, f, "drive/state", err, sizeof err) != 0)
            fail_msg("drive %s: %s", grains_drive_names[k], err);
        /* the wrong kind is refused, naming the field */
        grains_drive_state other;
        memset(&other, 0, sizeof other);
        assert_int_equal(grains_drive_load(&other, (grains_drive_kind)((k + 1) % GRAINS_DRIVE_COUNT), sim.n, f,
                                           "drive/state", err, sizeof err), -1);
        assert_non_null(strstr(err, "drive/state/"));
        grains_drive_free(&other);
        H5Fclose(f);
        assert_true((d.kick == NULL) == (back.kick == NULL));
        double *kick = back.kick;
        uint64_t *marked = back.marked;
        int32_t *kicked = back.kicked;
        back.kick = d.kick; /* scratch, not state */
        back.marked = d.marked;
        back.kicked = d.kicked;
        if (memcmp(&d, &back, sizeof d) != 0) fail_msg("drive %s: a field did not come back", grains_drive_names[k]);
        if (k == GRAINS_DRIVE_POISSON) assert_true(d.next_event > 0.0 && d.next_event < INFINITY);
        back.kick = kick;
        back.marked = marked;
        back.kicked = kicked;
        grains_drive_free(&back);
        grains_drive_free(&d);
        grains_sim_free(&sim);
    }
    for (int kind = GRAINS_WALL_ELASTIC; kind < GRAINS_WALL_COUNT; ++kind) {
        grains_wall_state w, back;
        memset(&w, 0, sizeof w);
        memset(&back, 0, sizeof back);
        grains_wall_init(&w, (grains_wall_kind)kind, GRAINS_WALL_KICK_VECTOR_REHEAT, 0.6, 9, "wall");
        for (int j = 0; j < 5; ++j) (void)grains_rng_gaussian(&w.rng); /* a used stream: spare set */
        (void)grains_rng_u64(&w.rng);
        hid_t f = memory_file();
        assert_int_equal(grains_wall_save(&w, f, "drive/wall"), 0);
        if (grains_wall_load(&back, (grains_wall_kind)kind, f, "drive/wall", err, sizeof err) != 0)
            fail_msg("wall %s: %s", grains_wall_names[kind], err);
        assert_memory_equal(&w, &back, sizeof w);
        assert_int_equal(grains_wall_load(&back, GRAINS_WALL_AUTO, f, "drive/wall", err, sizeof err), -1);
        assert_non_null(strstr(err, "drive/wall/kind"));
        H5Fclose(f);
    }
}

static void run_params_round_trip(void **state)
{
    (void)state;
    grains_run_params p, back;
    memset(&p, 0, sizeof p);
    memset(&back, 0, sizeof back);
    /* every field a distinct value (bytes, not meaning: the reader does no range check) */
    int k = 0;
    for (const grains_param_spec *s = grains_run_param_table; s->name; ++s, ++k) {
        char *field = (char *)&p + s->offset;
        if (s->type == GRAINS_PARAM_INT) {
            int64_t v = 1000 + k;
            memcpy(field, &v, sizeof v);
        } else if (s->type == GRAINS_PARAM_DOUBLE) {
            double v = 0.5 + k;
            memcpy(field, &v, sizeof v);
        } else {
            int v = 2 + k;
            memcpy(field, &v, sizeof v);
        }
    }
    hid_t f = memory_file();
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_ckpt_save_params(f, "run/params", grains_run_param_table, &p), 0);
    if (grains_ckpt_load_params(f, "run/params", grains_run_param_table, &back, err, sizeof err) != 0)
        fail_msg("%s", err);
    assert_memory_equal(&p, &back, sizeof p);
    H5Fclose(f);
}

typedef struct sample_struct {
    double a;
    uint64_t b[3];
    int32_t c;
    uint32_t d;
} sample_struct;

static const grains_ckpt_field sample_fields[] = {
    GRAINS_CKPT_FIELD(sample_struct, a), GRAINS_CKPT_ARRAY(sample_struct, b), GRAINS_CKPT_FIELD(sample_struct, c),
    GRAINS_CKPT_FIELD(sample_struct, d)};

static void bad_fields_are_refused_by_name(void **state)
{
    (void)state;
    sample_struct x[4], y[4];
    memset(x, 0, sizeof x);
    for (int i = 0; i < 4; ++i) x[i] = (sample_struct){0.25 * i, {1u + i, 2u + i, 3u + i}, -i, 7u * i};
    char err[GRAINS_ERR_LEN];
    hid_t f = memory_file();
    assert_int_equal(grains_ckpt_save_fields(f, "g", sample_fields, 4, x, sizeof *x, 4), 0);
    memset(y, 0, sizeof y);
    assert_int_equal(grains_ckpt_load_fields(f, "g", sample_fields, 4, y, sizeof *y, 4, err, sizeof err), 0);
    assert_memory_equal(x, y, sizeof x);
    /* another count */
    assert_int_equal(grains_ckpt_load_fields(f, "g", sample_fields, 4, y, sizeof *y, 3, err, sizeof err), -1);
    assert_non_null(strstr(err, "'g/a' has 4 values, expected 3"));
    /* a field the struct no longer has: unexpected */
    assert_int_equal(grains_ckpt_load_fields(f, "g", sample_fields, 3, y, sizeof *y, 4, err, sizeof err), -1);
    assert_non_null(strstr(err, "unexpected field 'g/d'"));
    /* a field missing */
    assert_true(H5Ldelete(f, "g/c", H5P_DEFAULT) >= 0);
    assert_int_equal(grains_ckpt_load_fields(f, "g", sample_fields, 4, y, sizeof *y, 4, err, sizeof err), -1);
    assert_non_null(strstr(err, "field 'g/c' is missing"));
    /* a field of another type */
    int64_t wrong[4] = {0, 1, 2, 3};
    hsize_t dims[1] = {4};
    assert_int_equal(grains_h5_write_array(f, "g/c", H5T_NATIVE_INT64, wrong, 1, dims), 0);
    assert_int_equal(grains_ckpt_load_fields(f, "g", sample_fields, 4, y, sizeof *y, 4, err, sizeof err), -1);
    assert_non_null(strstr(err, "'g/c' is stored as int64, expected int32"));
    /* no group */
    assert_int_equal(grains_ckpt_load_fields(f, "nothing", sample_fields, 4, y, sizeof *y, 4, err, sizeof err), -1);
    assert_non_null(strstr(err, "nothing"));
    H5Fclose(f);
}

/* Whole runs, every drive of the table (and two-point with a heated wall): stopped in
 * the measurement and resumed twice, the outputs equal an uninterrupted run's. */
static void every_drive_resumes_to_the_same_bytes(void **state)
{
    (void)state;
    /* about 1e5 events each (0.2 - 1 s): the first stop lands early in the measurement */
    char configs[GRAINS_DRIVE_COUNT + 3][512];
    int nconfigs = 0;
    for (int k = 0; k < GRAINS_DRIVE_COUNT; ++k) {
        const grains_drive_desc *desc = grains_drive_table[k];
        int circle = !(desc->boxes & GRAINS_BOXES_PERIODIC) || k == GRAINS_DRIVE_POISSON;
        snprintf(configs[nconfigs++], sizeof configs[0],
                 "--set n=60 --set drive=%s --set box=%s --set eta=%s --set equilibrate=0 --set measure=600 "
                 "--set h=0.5 --set snapshot_every=0.5 --set max_snapshots=4%s",
                 grains_drive_names[k], circle ? "circle" : "periodic", k == GRAINS_DRIVE_NONE ? "0.99" : "0.9",
                 desc->uses_dt ? " --set dt=0.04" : "");
    }
    snprintf(configs[nconfigs++], sizeof configs[0],
             "--set n=60 --set drive=two-point --set box=circle --set wall=heated --set wall_kick=vector-before "
             "--set eta=0.9 --set equilibrate=0 --set measure=600 --set dt=0.04 --set h=0.5 --set tc=1e-4");
    /* the re-heating radial kick of the wall presets, as the drive (stream "drive") and as
     * the wall rule beside a timed drive (stream "wall") */
    snprintf(configs[nconfigs++], sizeof configs[0],
             "--set n=60 --set drive=wall --set box=circle --set wall_kick=normal-reheat --set eta=0.9 "
             "--set equilibrate=0 --set measure=600 --set h=0.5 --set init_angular_momentum=zero");
    snprintf(configs[nconfigs++], sizeof configs[0],
             "--set n=60 --set drive=two-point --set box=circle --set wall=heated --set wall_kick=normal-reheat "
             "--set eta=0.9 --set equilibrate=0 --set measure=600 --set dt=0.04 --set h=0.5 --set tc=1e-4");
    for (int k = 0; k < nconfigs; ++k) {
        const char *base = ts_tmpdir("ckfields");
        char a[600], b[600], cmd[6400], err[1024];
        snprintf(a, sizeof a, "%s/a", base);
        snprintf(b, sizeof b, "%s/b", base);
        snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s", a, configs[k]);
        if (ts_run_cli(cmd, err, sizeof err) != 0) fail_msg("%s: %s", configs[k], err);
        snprintf(cmd, sizeof cmd, "run --quiet --out '%s' %s --stop-after-events 1", b, configs[k]);
        int rc = ts_run_cli(cmd, err, sizeof err);
        if (rc != 3) fail_msg("%s: expected exit 3, got %d: %s", configs[k], rc, err);
        /* a second stop one tick later, from the resumed state */
        snprintf(cmd, sizeof cmd, "resume --quiet '%s' --stop-after-events 1", b);
        rc = ts_run_cli(cmd, err, sizeof err);
        if (rc != 3 && rc != 0) fail_msg("%s: second leg exit %d: %s", configs[k], rc, err);
        if (rc == 3) {
            snprintf(cmd, sizeof cmd, "resume --quiet '%s'", b);
            if ((rc = ts_run_cli(cmd, err, sizeof err)) != 0) fail_msg("%s: resume exit %d: %s", configs[k], rc, err);
        }
        char *sa = ts_summary_without_timing(a), *sb = ts_summary_without_timing(b);
        if (strcmp(sa, sb) != 0) fail_msg("%s: summary.json differs after resume", configs[k]);
        free(sa);
        free(sb);
        char pa[1200], pb[1200];
        snprintf(pa, sizeof pa, "%s/data.h5", a);
        snprintf(pb, sizeof pb, "%s/data.h5", b);
        size_t la, lb;
        char *da = ts_read_file(pa, &la), *db = ts_read_file(pb, &lb);
        assert_true(da && db);
        if (la != lb || memcmp(da, db, la) != 0) fail_msg("%s: data.h5 differs after resume", configs[k]);
        free(da);
        free(db);
        ts_rmtree(base);
    }
}

int main(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sim_state_round_trips),
        cmocka_unit_test(rough_sim_state_round_trips),
        cmocka_unit_test(retired_fields_kept),
        cmocka_unit_test(drive_and_wall_states_round_trip),
        cmocka_unit_test(run_params_round_trip),
        cmocka_unit_test(bad_fields_are_refused_by_name),
        cmocka_unit_test(every_drive_resumes_to_the_same_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
