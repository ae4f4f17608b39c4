/* Heating steps through neighbour lists (src/engine/neighbour.c) against the references:
 *   (uniform's steps go through the lists, grains_nbr_step_fused: the velocities set in
 *   the pass of the step's speeds, drifts and crossing tests; a changes_all driver
 *   without new_velocities has its apply call grains_sim_set_velocity and every
 *   prediction rebuilt from the cells)
 *   - uniform with new_velocities removed (the cell path) beside uniform: the same bits
 *     event for event, also with cells too small for a skin (the fused step then only
 *     sets the velocities);
 *   - the O(N^2) brute-force finder before every collision between steps, in the
 *     uniform_phi and central_disc configurations and in a hot gas where steps take
 *     both paths (a disk too fast for the skin) and the lists are turned off mid-step;
 *     there also the bound on the two largest speeds kept for the collisions (never
 *     below the true two, checked at every collision);
 *   - the re-listing's invariant (every pair closer than d + skin of their build
 *     positions listed);
 *   - a run whose lists are thrown away at random (as a resumed checkpoint has none):
 *     the same trajectory to the bit (the lists are an index, never state). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../../src/engine/neighbour.h"
#include "grains/drivers.h"
#include "grains/run.h"
#include "grains/sim.h"

/* The workload's configurations (bench/bench_workload.c): uniform_phi and central_disc. */
/* the step's form (1: the drive's ops; 0: uniform without new_velocities, the cell
 * path) and the cell occupancy (0: the run default) */
static int fused_form = 1;
static double occupancy_override = 0.0;
static int64_t n_override = 0; /* 0: N = 350 */

static void init_drive(grains_sim *sim, grains_drive_state *d, grains_drive_kind kind, double dt, double phi,
                       double eta, int lists, int full_rebuild, uint64_t seed)
{
    grains_run_params p;
    grains_run_params_defaults(&p);
    p.box = GRAINS_BOX_PERIODIC;
    p.n = n_override > 0 ? n_override : 350;
    p.phi = phi;
    p.eta = eta;
    p.tc = 1e-5;
    p.drive = kind;
    if (dt > 0.0) p.dt = dt;
    if (occupancy_override > 0.0) p.cell_occupancy = occupancy_override;
    char err[512];
    assert_int_equal(grains_run_params_resolve(&p, err, sizeof err), 0);
    grains_sim_config cfg = {.n = (int32_t)p.n, .phi = p.phi, .eta = p.eta, .box = GRAINS_BOX_PERIODIC, .size = p.size,
                             .tc = p.tc, .init_temperature = p.init_temperature, .sample_dt = 0.0, .seed = seed,
                             .cell_occupancy = p.cell_occupancy};
    assert_int_equal(grains_sim_init(sim, &cfg, err, sizeof err), 0);
    assert_int_equal(lists, 1); /* (the lists are the only path of the periodic box's heating steps) */
    assert_int_equal(grains_drive_init(d, kind, p.h, p.dt, p.heat_radius, (uint64_t)seed, sim->n), 0);
    grains_driver drv = full_rebuild ? grains_drive_driver_full_rebuild(d) : grains_drive_driver(d);
    static grains_driver_ops unfused; /* the drive's ops without new_velocities */
    if (!fused_form && drv.ops->new_velocities) {
        unfused = *drv.ops;
        unfused.new_velocities = NULL;
        drv.ops = &unfused;
    }
    grains_sim_set_driver(sim, drv);
}

static void init_uniform(grains_sim *sim, grains_drive_state *d, int lists, uint64_t seed)
{
    init_drive(sim, d, GRAINS_DRIVE_UNIFORM, 0.0044, 0.02, 0.4, lists, 0, seed);
}

/* The step through the lists against the cell path (every prediction rebuilt): the same bits. */
static void fused_against_unfused(double occupancy, uint64_t steps, uint64_t seed, const char *what)
{
    grains_sim fast, ref;
    grains_drive_state df, dr;
    occupancy_override = occupancy;
    init_uniform(&fast, &df, 1, seed);
    fused_form = 0;
    init_uniform(&ref, &dr, 1, seed);
    fused_form = 1;
    occupancy_override = 0.0;
    int collisions = 0;
    while (fast.driver_events < steps) {
        int32_t ai, aj, bi, bj;
        assert_int_equal(grains_sim_step_physical(&fast, &ai, &aj), GRAINS_RUNNING);
        assert_int_equal(grains_sim_step_physical(&ref, &bi, &bj), GRAINS_RUNNING);
        if (ai != bi || aj != bj || fast.driver_events != ref.driver_events || fast.time != ref.time)
            fail_msg("%s: collision %d differs", what, collisions);
        ++collisions;
    }
    for (int32_t i = 0; i < fast.n; ++i) {
        const grains_particle *a = &fast.p[i], *b = &ref.p[i];
        assert_true(a->x == b->x && a->y == b->y && a->vx == b->vx && a->vy == b->vy && a->t == b->t);
        assert_true(a->count == b->count);
    }
    assert_true(fast.energy_in == ref.energy_in && fast.energy_lost == ref.energy_lost);
    assert_true(fast.kinetic_energy == ref.kinetic_energy);
    assert_int_equal(fast.heatings, ref.heatings);
    assert_int_equal(fast.cell_crossings, ref.cell_crossings);
    uint64_t fused = fast.nbr ? fast.nbr->fused_steps : 0, unfused = ref.nbr ? ref.nbr->fused_steps : 0;
    printf("%s: %d collisions, %llu steps, %llu of them through the fused lists (reference: %llu): the same bits\n",
           what, collisions, (unsigned long long)fast.driver_events, (unsigned long long)fused,
           (unsigned long long)unfused);
    assert_true(collisions > 300);
    assert_int_equal(unfused, 0);
    if (occupancy == 0.0) assert_true(fused + 5 > steps); /* all but the first steps */
    else assert_int_equal(fused, 0);                     /* no room for a skin: velocities only */
    grains_drive_free(&df);
    grains_drive_free(&dr);
    grains_sim_free(&fast);
    grains_sim_free(&ref);
}

static void uniform_fused_same_as_unfused(void **state)
{
    (void)state;
    fused_against_unfused(0.0, 1000, 17, "uniform, lists vs cell path");
    /* cells one diameter wide: no skin fits, every step rebuilt from the cells */
    fused_against_unfused(0.01, 300, 19, "uniform, cells too small for a skin, lists vs cell path");
}

/* The re-listing index checked against its definition after every heating step through
 * the lists (neighbour.c, "Re-listing"): the pairs held are exactly those whose build
 * positions are closer than d + skin (minimum image; each pair once), every disk sits in
 * the bin of its build position with its position beside it, and every disk's distance
 * from its build position, now and at the horizon, is at most drift1 (the two largest
 * at most drift1 and drift2), drift1 + drift2 < skin: so every pair not held stays
 * farther apart than d until the horizon. */
static void relist_index_invariant(void **state)
{
    (void)state;
    grains_sim sim;
    grains_drive_state d;
    init_uniform(&sim, &d, 1, 53);
    static unsigned char held[350 * 350];
    uint64_t checked = 0;
    while (sim.driver_events < 400) {
        grains_sim_advance(&sim, UINT64_MAX, sim.next_driver_time);
        const grains_neighbours *nb = sim.nbr;
        if (!sim.nbr_active || !nb || !nb->valid || !nb->bins_valid) continue;
        const int32_t n = sim.n;
        const double L = sim.size, reach = sim.diameter + nb->skin;
        memset(held, 0, sizeof held);
        for (size_t q = 0; q < nb->np; ++q) {
            int32_t i = nb->pi[q], j = nb->pj[q];
            assert_true(i != j && !held[i * n + j]);
            held[i * n + j] = held[j * n + i] = 1;
        }
        for (int32_t i = 0; i < n; ++i)
            for (int32_t j = i + 1; j < n; ++j) {
                double dx = nb->bx[i] - nb->bx[j], dy = nb->by[i] - nb->by[j];
                dx -= L * nearbyint(dx / L);
                dy -= L * nearbyint(dy / L);
                double r2 = dx * dx + dy * dy;
                /* (exactly at the reach only the roundings of the two tests could differ) */
                if (fabs(r2 - reach * reach) > 1e-12 * reach * reach) assert_int_equal(held[i * n + j], r2 < reach * reach);
            }
        double e1 = 0.0, e2 = 0.0;
        for (int32_t i = 0; i < n; ++i) {
            const int32_t b = nb->bin_of[i];
            const size_t k = (size_t)b * 4 + (size_t)nb->slot_of[i];
            assert_int_equal(nb->bin_id[k], i);
            assert_true(nb->bin_x[k] == nb->bx[i] && nb->bin_y[k] == nb->by[i]);
            assert_true(nb->slot_of[i] < nb->bin_count[b]);
            const grains_particle *p = &sim.p[i];
            double e = 0.0; /* the larger at the two ends of its path to the horizon */
            for (int end = 0; end < 2; ++end) {
                double at = end ? sim.horizon : sim.time, t = at - p->t;
                double ex = p->x + p->vx * t - nb->bx[i], ey = p->y + p->vy * t - nb->by[i];
                ex -= L * nearbyint(ex / L);
                ey -= L * nearbyint(ey / L);
                e = fmax(e, sqrt(ex * ex + ey * ey));
            }
            if (e > e1) { e2 = e1; e1 = e; } else if (e > e2) e2 = e;
        }
        assert_true(e1 <= nb->drift1 * (1.0 + 1e-12) + 1e-15 && e2 <= nb->drift2 * (1.0 + 1e-12) + 1e-15);
        assert_true(nb->drift1 + nb->drift2 < nb->skin);
        ++checked;
    }
    printf("re-listing index checked against its definition at %llu steps (%llu disks re-listed, %llu full builds)\n",
           (unsigned long long)checked, (unsigned long long)sim.nbr->relisted, (unsigned long long)sim.nbr->builds);
    assert_true(checked > 300 && sim.nbr->relisted > 1000);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

/* Before every collision between steps, the brute-force finder names the same one. */
static void brute_force(grains_drive_kind kind, double dt, double phi, double eta, uint64_t steps, uint64_t seed,
                        int expect_both_paths)
{
    grains_sim sim;
    grains_drive_state d;
    init_drive(&sim, &d, kind, dt, phi, eta, 1, 0, seed);
    const int lists = kind == GRAINS_DRIVE_UNIFORM; /* (central-disc keeps the unkicked disks' predictions) */
    int checked = 0;
    uint64_t listed = 0, cells = 0, switched = 0, bounded = 0;
    grains_rng pick;
    grains_rng_init(&pick, seed, "test-switch");
    double skin = 0.0;
    while (sim.driver_events < steps) {
        int32_t fi, fj;
        int before = sim.nbr_active;
        if (!ts_step_against_reference(&sim, checked, &fi, &fj)) {
            if (skin > 0.0) sim.nbr->skin = skin;
            grains_sim_advance(&sim, UINT64_MAX, sim.next_driver_time);
            if (sim.nbr_active) ++listed; else ++cells;
            /* now and then a skin too small for the rest of the step: the next collision
             * turns the lists off mid-step, as a disk made too fast by it would */
            if (expect_both_paths && sim.nbr_active && grains_rng_uniform(&pick) < 0.2) {
                skin = sim.nbr->skin;
                sim.nbr->skin = 0.0;
            }
            continue;
        }
        switched += before && !sim.nbr_active;
        ++checked;
        if (sim.nbr_active && sim.nbr->speeds_known) {
            /* the bound on the two largest speeds the collisions use (no scan) */
            double s1 = 0.0, s2 = 0.0;
            for (int32_t k = 0; k < sim.n; ++k) {
                double v2 = sim.p[k].vx * sim.p[k].vx + sim.p[k].vy * sim.p[k].vy;
                if (v2 > s1) { s2 = s1; s1 = v2; } else if (v2 > s2) s2 = v2;
            }
            assert_true(sim.nbr->speed2_1 >= s1 && sim.nbr->speed2_2 >= s2);
            ++bounded;
        }
    }
    printf("%s dt = %g: %d collisions checked against the brute-force finder; steps through the lists %llu, "
           "through the cells %llu; lists turned off mid-step %llu times; %llu builds\n",
           kind == GRAINS_DRIVE_UNIFORM ? "uniform" : "central-disc", d.dt, checked, (unsigned long long)listed,
           (unsigned long long)cells, (unsigned long long)switched,
           (unsigned long long)(sim.nbr ? sim.nbr->builds : 0));
    printf("  steps through the fused step %llu; the speed bound checked at %llu collisions\n",
           (unsigned long long)(sim.nbr ? sim.nbr->fused_steps : 0), (unsigned long long)bounded);
    assert_true(checked > 500);
    if (lists) assert_true(bounded > 100 && listed > 0);
    if (expect_both_paths) assert_true(cells > 10 && switched > 10);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static void uniform_brute_force(void **state) { (void)state; brute_force(GRAINS_DRIVE_UNIFORM, 0.0044, 0.02, 0.4, 1500, 3, 0); }
static void central_brute_force(void **state) { (void)state; brute_force(GRAINS_DRIVE_CENTRAL_DISC, 0.0, 0.05, 0.8, 3000, 5, 0); }
/* steps long enough that the fastest disks sometimes outrun the skin */
static void hot_brute_force(void **state) { (void)state; brute_force(GRAINS_DRIVE_UNIFORM, 0.008, 0.05, 0.9, 500, 9, 1); }

/* Lists thrown away at random moments, between steps and within them (a resumed
 * checkpoint has none): the same trajectory, bit for bit. */
static void lists_are_only_an_index(void **state)
{
    (void)state;
    grains_sim a, b;
    grains_drive_state da, db;
    init_uniform(&a, &da, 1, 21);
    init_uniform(&b, &db, 1, 21);
    grains_rng pick;
    grains_rng_init(&pick, 21, "test-drop");
    int collisions = 0, drops = 0;
    while (a.driver_events < 800) {
        int32_t ai, aj, bi, bj;
        assert_int_equal(grains_sim_step_physical(&a, &ai, &aj), GRAINS_RUNNING);
        assert_int_equal(grains_sim_step_physical(&b, &bi, &bj), GRAINS_RUNNING);
        assert_int_equal(ai, bi);
        assert_int_equal(aj, bj);
        assert_true(a.time == b.time);
        if (grains_rng_uniform(&pick) < 0.3) { grains_nbr_free(&b); ++drops; }
        ++collisions;
    }
    for (int32_t i = 0; i < a.n; ++i)
        assert_true(a.p[i].x == b.p[i].x && a.p[i].y == b.p[i].y && a.p[i].vx == b.p[i].vx && a.p[i].vy == b.p[i].vy);
    assert_true(a.energy_in == b.energy_in && a.energy_lost == b.energy_lost);
    printf("lists dropped %d times in %d collisions: the same trajectory to the bit\n", drops, collisions);
    assert_true(drops > 50);
    grains_drive_free(&da);
    grains_drive_free(&db);
    grains_sim_free(&a);
    grains_sim_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(uniform_fused_same_as_unfused),
        cmocka_unit_test(relist_index_invariant),
        cmocka_unit_test(uniform_brute_force),
        cmocka_unit_test(central_brute_force),
        cmocka_unit_test(hot_brute_force),
        cmocka_unit_test(lists_are_only_an_index),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
