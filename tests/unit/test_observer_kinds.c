/* Every observer kind of the run's table (grains_run_observer_kinds) checkpoints all of
 * its state: an observer A observes, is saved; B is created as on resume and loaded from
 * A's checkpoint group; both then observe the same further events and must write the
 * same bytes into data.h5, while C (created at the same point, not loaded) must not (so
 * the test can fail: the first leg was observed). A kind whose save or load misses a field
 * that later events or its results depend on fails here. Each kind's results also land in
 * groups of their own: the data.h5 names of two kinds never collide. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "grains/checkpoint.h"
#include "grains/observer_kind.h"
#include "grains/observers.h"
#include "grains/output.h"
#include "grains/run.h"

static grains_run_params test_params(void)
{
    grains_run_params p;
    grains_run_params_defaults(&p);
    p.n = 150;
    p.phi = 0.1;
    p.eta = 0.9;
    p.sample_dt = 0.01;
    p.snapshot_every = 0.05;
    p.max_snapshots = 50;
    /* a mixture, so that the species observer observes (one species: it writes nothing) */
    p.n2 = 50;
    p.mass2 = 2.0;
    p.size2 = 1.3;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_run_params_resolve(&p, err, sizeof err), 0);
    return p;
}

/* The rotation kind observes rough disks (one species: the engine has no rough
 * mixtures), every other kind the mixture of test_params (the species kind needs two). */
static void sim_of(const grains_run_params *p, int rough, grains_sim *sim)
{
    grains_sim_config c = {.n = (int32_t)p->n, .phi = p->phi, .eta = p->eta, .box = GRAINS_BOX_PERIODIC,
                           .size = p->size, .init_temperature = 1.0, .sample_dt = p->sample_dt, .seed = 9,
                           .rough = rough, .beta = 0.0, .inertia = 0.5, .init_rotational_temperature = 1.0,
                           .n2 = rough ? 0 : (int32_t)p->n2, .mass2 = p->mass2, .size2 = p->size2};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &c, err, sizeof err), 0);
}

/* data.h5 of one observer, as bytes */
static char *written(const grains_observer_kind *kind, const void *self, const grains_sim *sim, const char *dir,
                     const char *name, size_t *len)
{
    char path[1200], err[512];
    snprintf(path, sizeof path, "%s/%s.h5", dir, name);
    hid_t f = grains_h5_create(path);
    assert_true(f >= 0);
    int ok = kind->write(self, sim, f) == 0;
    if (!ok) fail_msg("%s: write failed", kind->name);
    assert_int_equal(grains_h5_commit(f, ok, path, err, sizeof err), 0);
    return ts_read_file(path, len);
}

static void every_kind_resumes_exactly(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("obskinds");
    grains_run_params p = test_params();
    int kinds = 0;
    for (const grains_observer_kind *const *k = grains_run_observer_kinds; *k; ++k, ++kinds) {
        const grains_observer_kind *kind = *k;
        assert_non_null(kind->name);
        assert_true(kind->ops && kind->create && kind->destroy && kind->save && kind->load && kind->write);
        grains_sim sim;
        sim_of(&p, !strcmp(kind->name, "rotation"), &sim);
        assert_int_equal(grains_sim_advance(&sim, 300, INFINITY), GRAINS_DONE);
        double sigma = sqrt(sim.kinetic_energy / sim.n);
        grains_observer_setup setup = {.params = &p, .sim = &sim, .sigma = sigma, .mean_free_time = 0.05};
        void *a = kind->create(&setup);
        assert_non_null(a);
        grains_sim_add_observer(&sim, (grains_observer){kind->ops, a});
        assert_int_equal(grains_sim_advance(&sim, 3000, INFINITY), GRAINS_DONE);

        /* checkpoint A; B as on resume: created from the state now, then loaded */
        char ck[1200], group[256], err[512];
        snprintf(ck, sizeof ck, "%s/ck.h5", dir);
        snprintf(group, sizeof group, "observers/%s", kind->name);
        hid_t f = grains_h5_create(ck);
        assert_int_equal(kind->save(a, f, group), 0);
        assert_int_equal(grains_h5_commit(f, 1, ck, err, sizeof err), 0);
        void *b = kind->create(&setup), *c = kind->create(&setup);
        assert_true(b && c);
        f = H5Fopen(ck, H5F_ACC_RDONLY, H5P_DEFAULT);
        assert_true(f >= 0);
        if (kind->load(b, f, group) != 0) fail_msg("%s: load of its own save failed", kind->name);
        H5Fclose(f);
        grains_sim_add_observer(&sim, (grains_observer){kind->ops, b});
        grains_sim_add_observer(&sim, (grains_observer){kind->ops, c});
        assert_int_equal(grains_sim_advance(&sim, 5000, INFINITY), GRAINS_DONE);
        if (kind->finish) {
            kind->finish(a, &sim);
            kind->finish(b, &sim);
            kind->finish(c, &sim);
        }
        size_t la, lb, lc;
        char *da = written(kind, a, &sim, dir, "a", &la), *db = written(kind, b, &sim, dir, "b", &lb);
        char *dc = written(kind, c, &sim, dir, "c", &lc);
        if (la != lb || memcmp(da, db, la) != 0)
            fail_msg("%s: the resumed observer writes other results than the uninterrupted one", kind->name);
        if (la == lc && memcmp(da, dc, la) == 0)
            fail_msg("%s: a fresh observer writes the same results: the test cannot see its state", kind->name);
        printf("%-16s data.h5 of %zu bytes: resumed = uninterrupted, fresh differs\n", kind->name, la);
        free(da);
        free(db);
        free(dc);
        kind->destroy(a);
        kind->destroy(b);
        kind->destroy(c);
        grains_sim_free(&sim);
    }
    assert_true(kinds >= 8);
    ts_rmtree(dir);
}

/* No two kinds share a checkpoint group name. */
static void kind_names_are_unique(void **state)
{
    (void)state;
    for (const grains_observer_kind *const *a = grains_run_observer_kinds; *a; ++a)
        for (const grains_observer_kind *const *b = a + 1; *b; ++b)
            if (!strcmp((*a)->name, (*b)->name)) fail_msg("two observer kinds named '%s'", (*a)->name);
}

int main(void)
{
    grains_h5_quiet(); /* a kind alone writes paths whose parents do not exist yet */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_kind_resumes_exactly),
        cmocka_unit_test(kind_names_are_unique),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
