/* Heating steps through neighbour lists (src/engine/neighbour.c, sim->neighbour_lists = 1)
 * against the references:
 *   (uniform's steps take the fused form, grains_nbr_step_fused: the velocities set in
 *   the pass of the step's speeds, drifts and crossing tests, sim->heating_fused = 1, the
 *   default; its reference is the unfused form, the driver's apply with
 *   grains_sim_set_velocity and then grains_nbr_step, sim->heating_fused = 0)
 *   - the unfused list path beside the fused one: the same bits event for event, also
 *     with cells too small for a skin (the fused step then only sets the velocities);
 *   - the cell path (sim->neighbour_lists = 0: every prediction rebuilt from the 3x3 cells
 *     at every step; central-disc in its full-rebuild form), run beside it
 *     from the same seed: after the first step every prediction is the same bits, then the
 *     same collisions in the same order over thousands of steps with the same times and
 *     states to the bit: both paths take the same cell crossings (so every clock is
 *     advanced at the same moments) and compute every contact time by the same
 *     expressions from the same state;
 *   - the O(N^2) brute-force finder before every collision between steps, in the
 *     uniform_phi and central_disc configurations and in a hot gas where steps take both
 *     paths (a disk too fast for the skin) and the lists are turned off mid-step (fused
 *     and unfused); there also the bound on the two largest speeds kept for the
 *     collisions (never below the true two, checked at every collision);
 *   - a run whose lists are thrown away at random (as a resumed checkpoint has none):
 *     the same trajectory to the bit (the lists are an index, never state);
 *   - steady-state statistics (mean kinetic energy, collisions per step) of the two
 *     paths within block-average errors, the check that would still hold were the
 *     arithmetic to part in the last bits somewhere. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../../src/engine/neighbour.h"
#include "grains/drivers.h"
#include "grains/run.h"
#include "grains/sim.h"

/* The workload's configurations (bench/bench_workload.c): uniform_phi and central_disc. */
/* the step's form (sim->heating_fused) and the cell occupancy (0: the run default) */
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
    sim->neighbour_lists = lists;
    sim->heating_fused = fused_form;
    assert_int_equal(grains_drive_init(d, kind, p.h, p.dt, p.heat_radius, (uint64_t)seed, sim->n), 0);
    grains_sim_set_driver(sim, full_rebuild ? grains_drive_driver_full_rebuild(d) : grains_drive_driver(d));
}

static void init_uniform(grains_sim *sim, grains_drive_state *d, int lists, uint64_t seed)
{
    init_drive(sim, d, GRAINS_DRIVE_UNIFORM, 0.0044, 0.02, 0.4, lists, 0, seed);
}

static double max_state_difference(const grains_sim *a, const grains_sim *b)
{
    double m = 0.0;
    for (int32_t i = 0; i < a->n; ++i) {
        grains_vec2 dr = grains_sim_position(a, i), ds = grains_sim_position(b, i);
        m = fmax(m, fmax(fabs(dr.x - ds.x), fabs(dr.y - ds.y)));
        m = fmax(m, fmax(fabs(a->p[i].vx - b->p[i].vx), fabs(a->p[i].vy - b->p[i].vy)));
    }
    return m;
}

/* After the first heating step (both runs take the cell path before it, so they reach
 * it in the same state): the same state and the same predictions, bit for bit. */
static void first_step_same_bits(grains_sim *fast, grains_sim *ref)
{
    grains_sim_advance(fast, UINT64_MAX, fast->next_driver_time);
    grains_sim_advance(ref, UINT64_MAX, ref->next_driver_time);
    assert_int_equal(fast->driver_events, 1);
    assert_int_equal(ref->driver_events, 1);
    assert_int_equal(fast->collisions, ref->collisions);
    assert_true(fast->nbr_active);
    assert_false(ref->nbr_active);
    int hits = 0;
    for (int32_t i = 0; i < fast->n; ++i) {
        const grains_particle *a = &fast->p[i], *b = &ref->p[i];
        assert_true(a->x == b->x && a->y == b->y && a->vx == b->vx && a->vy == b->vy && a->t == b->t);
        assert_true(a->pair_time == b->pair_time);
        if (a->pair_time < INFINITY) {
            assert_int_equal(a->partner, b->partner);
            ++hits;
        }
        assert_true(fast->loc[i].local_time == ref->loc[i].local_time);
        assert_int_equal(fast->loc[i].local_kind, ref->loc[i].local_kind);
        assert_true(fast->calendar.key[i] == ref->calendar.key[i]);
    }
    assert_true(fast->energy_in == ref->energy_in && fast->kinetic_energy == ref->kinetic_energy);
    printf("first step: every prediction the same bits (%d disks with a pair event before the next step)\n", hits);
}

/* Both runs event by event: the same collisions, in the same order, between the same steps. */
static void same_collisions(grains_sim *fast, grains_sim *ref, uint64_t steps, const char *what)
{
    double worst_time = 0.0;
    int collisions = 0;
    uint64_t listed_steps = 0, last_step = fast->driver_events;
    while (fast->driver_events < steps) {
        int32_t ai, aj, bi, bj;
        assert_int_equal(grains_sim_step_physical(fast, &ai, &aj), GRAINS_RUNNING);
        assert_int_equal(grains_sim_step_physical(ref, &bi, &bj), GRAINS_RUNNING);
        if (ai > aj) { int32_t t = ai; ai = aj; aj = t; }
        if (bi > bj) { int32_t t = bi; bi = bj; bj = t; }
        if (ai != bi || aj != bj || fast->driver_events != ref->driver_events)
            fail_msg("%s: collision %d differs: (%d,%d) after %llu steps vs (%d,%d) after %llu", what, collisions, ai,
                     aj, (unsigned long long)fast->driver_events, bi, bj, (unsigned long long)ref->driver_events);
        worst_time = fmax(worst_time, fabs(fast->time - ref->time));
        if (fast->driver_events != last_step) { listed_steps += fast->nbr_active; last_step = fast->driver_events; }
        ++collisions;
    }
    double worst_state = max_state_difference(fast, ref);
    printf("%s, lists vs cells: %d collisions, %llu heating steps, worst time difference %.3g, final state "
           "difference %.3g, %llu list builds; cell crossings %llu vs %llu\n", what, collisions,
           (unsigned long long)fast->driver_events, worst_time, worst_state,
           (unsigned long long)(fast->nbr ? fast->nbr->builds : 0), (unsigned long long)fast->cell_crossings,
           (unsigned long long)ref->cell_crossings);
    assert_true(collisions > 300);
    assert_true(fast->nbr != NULL && fast->nbr->builds > 10 && fast->nbr->builds < steps);
    assert_int_equal(fast->heatings, ref->heatings);
    /* the same arithmetic: the same bits */
    assert_true(worst_time == 0.0);
    assert_true(worst_state == 0.0);
    assert_true(fast->energy_in == ref->energy_in && fast->energy_lost == ref->energy_lost);
    assert_int_equal(grains_sim_count_overlaps(fast), 0);
}

static void uniform_same_as_cells(void **state)
{
    (void)state;
    grains_sim fast, ref;
    grains_drive_state df, dr;
    init_uniform(&fast, &df, 1, 11);
    init_uniform(&ref, &dr, 0, 11);
    first_step_same_bits(&fast, &ref);
    same_collisions(&fast, &ref, 1000, "uniform");
    grains_drive_free(&df);
    grains_drive_free(&dr);
    grains_sim_free(&fast);
    grains_sim_free(&ref);
}

/* The fused step against the unfused list path (its reference): the same bits. */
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
    fused_against_unfused(0.0, 1000, 17, "uniform, fused vs unfused lists");
    /* cells one diameter wide: no skin fits, every step rebuilt from the cells */
    fused_against_unfused(0.01, 300, 19, "uniform, cells too small for a skin, fused vs unfused");
}

/* After a heating step and the collision of ai and aj that followed it: every other
 * disk's state, prediction, local record and calendar key the same bits in both
 * simulations (and, with partners = 1, the partner of every finite pair prediction). */
static void expect_disks_same_but(const grains_sim *fast, const grains_sim *ref, int32_t ai, int32_t aj, int partners)
{
    for (int32_t i = 0; i < fast->n; ++i) {
        if (i == ai || i == aj) continue;
        const grains_particle *a = &fast->p[i], *b = &ref->p[i];
        assert_true(a->x == b->x && a->y == b->y && a->vx == b->vx && a->vy == b->vy && a->t == b->t);
        assert_true(a->count == b->count && a->pair_time == b->pair_time);
        if (partners && a->pair_time < INFINITY) assert_int_equal(a->partner, b->partner);
        assert_true(fast->loc[i].local_time == ref->loc[i].local_time);
        assert_true(fast->calendar.key[i] == ref->calendar.key[i]);
    }
}

/* The fused step's AVX2 passes (four disks, four pairs at a time; sim->scan_avx2 = 1,
 * chosen at init where the machine has AVX2) against its scalar passes (scan_avx2 = 0):
 * event for event, and after every heating step every disk's state, predictions and
 * calendar key the same bits. Odd N and a prime N, so the scalar tails run too. */
static void fused_vector_against_scalar(int64_t n, uint64_t steps, uint64_t seed)
{
    grains_sim fast, ref;
    grains_drive_state df, dr;
    n_override = n;
    init_uniform(&fast, &df, 1, seed);
    init_uniform(&ref, &dr, 1, seed);
    n_override = 0;
    if (!fast.scan_avx2) {
        printf("no AVX2 on this machine: the scalar passes only (nothing to compare)\n");
    } else {
        ref.scan_avx2 = 0;
        int collisions = 0, compared_steps = 0;
        uint64_t last_step = 0;
        while (fast.driver_events < steps) {
            int32_t ai, aj, bi, bj;
            assert_int_equal(grains_sim_step_physical(&fast, &ai, &aj), GRAINS_RUNNING);
            assert_int_equal(grains_sim_step_physical(&ref, &bi, &bj), GRAINS_RUNNING);
            if (ai != bi || aj != bj || fast.driver_events != ref.driver_events || fast.time != ref.time)
                fail_msg("N = %lld: collision %d differs", (long long)n, collisions);
            ++collisions;
            if (fast.driver_events == last_step) continue;
            last_step = fast.driver_events;
            /* a step happened before this collision: the state it left, as far as it
             * survives the collision (every disk but the two) */
            expect_disks_same_but(&fast, &ref, ai, aj, 0);
            ++compared_steps;
        }
        assert_true(fast.energy_in == ref.energy_in && fast.kinetic_energy == ref.kinetic_energy);
        assert_int_equal(fast.cell_crossings, ref.cell_crossings);
        assert_true(fast.nbr && ref.nbr && fast.nbr->fused_steps + 5 > steps && fast.nbr->fused_steps == ref.nbr->fused_steps);
        printf("N = %lld: AVX2 passes vs scalar passes: %d collisions, %llu steps (%d compared disk by disk), the same bits\n",
               (long long)n, collisions, (unsigned long long)fast.driver_events, compared_steps);
        assert_true(collisions > 300 && compared_steps > 100);
    }
    grains_drive_free(&df);
    grains_drive_free(&dr);
    grains_sim_free(&fast);
    grains_sim_free(&ref);
}

static void uniform_fused_vector_same_as_scalar(void **state)
{
    (void)state;
    fused_vector_against_scalar(350, 600, 23);
    fused_vector_against_scalar(347, 400, 29);
    fused_vector_against_scalar(401, 400, 31);
}

/* Re-listing only the disks that drifted half the skin (sim->nbr_relist = 1, the
 * default) against full builds of every list (nbr_relist = 0, the reference): the same
 * collisions, and after every heating step every disk's state, predictions and calendar
 * key the same bits (the lists are an index: the same contact times from the same
 * state). With the AVX2 passes and bin queries (where the machine has them) and with
 * the scalar ones; N = 347 runs the scalar tails; a hot gas (dt = 0.008) takes both
 * paths and turns the lists off mid-step. */
static void relist_against_full_builds(double dt, double phi, double eta, int64_t n, uint64_t steps, uint64_t seed,
                                       int scalar, const char *what)
{
    grains_sim fast, ref;
    grains_drive_state df, dr;
    n_override = n;
    init_drive(&fast, &df, GRAINS_DRIVE_UNIFORM, dt, phi, eta, 1, 0, seed);
    init_drive(&ref, &dr, GRAINS_DRIVE_UNIFORM, dt, phi, eta, 1, 0, seed);
    n_override = 0;
    assert_int_equal(fast.nbr_relist, 1);
    ref.nbr_relist = 0;
    if (scalar) fast.scan_avx2 = ref.scan_avx2 = 0;
    int collisions = 0, compared_steps = 0;
    uint64_t last_step = 0;
    while (fast.driver_events < steps) {
        int32_t ai, aj, bi, bj;
        assert_int_equal(grains_sim_step_physical(&fast, &ai, &aj), GRAINS_RUNNING);
        assert_int_equal(grains_sim_step_physical(&ref, &bi, &bj), GRAINS_RUNNING);
        if (ai != bi || aj != bj || fast.driver_events != ref.driver_events || fast.time != ref.time)
            fail_msg("%s: collision %d differs: (%d,%d) vs (%d,%d) after %llu steps", what, collisions, ai, aj, bi, bj,
                     (unsigned long long)fast.driver_events);
        ++collisions;
        if (fast.driver_events == last_step) continue;
        last_step = fast.driver_events;
        expect_disks_same_but(&fast, &ref, ai, aj, 1);
        ++compared_steps;
    }
    for (int32_t i = 0; i < fast.n; ++i) {
        const grains_particle *a = &fast.p[i], *b = &ref.p[i];
        assert_true(a->x == b->x && a->y == b->y && a->vx == b->vx && a->vy == b->vy && a->t == b->t);
    }
    assert_true(fast.energy_in == ref.energy_in && fast.energy_lost == ref.energy_lost);
    assert_true(fast.kinetic_energy == ref.kinetic_energy);
    assert_int_equal(fast.cell_crossings, ref.cell_crossings);
    assert_int_equal(grains_sim_count_overlaps(&fast), 0);
    assert_true(fast.nbr != NULL && ref.nbr != NULL);
    printf("%s: %d collisions, %llu steps (%d compared disk by disk), the same bits; re-listing: %llu full builds, "
           "%llu disks re-listed; reference: %llu full builds, %llu re-listed\n",
           what, collisions, (unsigned long long)fast.driver_events, compared_steps,
           (unsigned long long)fast.nbr->builds, (unsigned long long)fast.nbr->relisted,
           (unsigned long long)ref.nbr->builds, (unsigned long long)ref.nbr->relisted);
    assert_true(collisions > 300 && compared_steps > 100);
    assert_int_equal(ref.nbr->relisted, 0);
    assert_true(fast.nbr->relisted > 20 * (uint64_t)fast.n); /* the lists were kept by re-listing ... */
    assert_true(fast.nbr->builds * 3 < ref.nbr->builds);      /* ... instead of full builds */
    grains_drive_free(&df);
    grains_drive_free(&dr);
    grains_sim_free(&fast);
    grains_sim_free(&ref);
}

static void uniform_relist_same_as_full_builds(void **state)
{
    (void)state;
    relist_against_full_builds(0.0044, 0.02, 0.4, 350, 2000, 37, 0, "uniform_phi, re-listing vs full builds");
    relist_against_full_builds(0.0044, 0.02, 0.4, 347, 1000, 41, 0, "N = 347, re-listing vs full builds");
    relist_against_full_builds(0.0044, 0.02, 0.4, 350, 1000, 43, 1, "scalar passes, re-listing vs full builds");
    relist_against_full_builds(0.0044, 0.1, 0.8, 350, 1000, 47, 0, "phi = 0.1, re-listing vs full builds");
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

static void central_disc_same_as_full_rebuild(void **state)
{
    (void)state;
    grains_sim fast, ref;
    grains_drive_state df, dr;
    /* the full-rebuild form (changes_all): the default central-disc driver keeps the
     * shifted disks' predictions instead (test_heating_incremental.c) */
    init_drive(&fast, &df, GRAINS_DRIVE_CENTRAL_DISC, 0.0, 0.05, 0.8, 1, 1, 13);
    init_drive(&ref, &dr, GRAINS_DRIVE_CENTRAL_DISC, 0.0, 0.05, 0.8, 0, 1, 13);
    assert_true(fast.driver.ops->changes_all);
    first_step_same_bits(&fast, &ref);
    same_collisions(&fast, &ref, 2500, "central-disc");
    grains_drive_free(&df);
    grains_drive_free(&dr);
    grains_sim_free(&fast);
    grains_sim_free(&ref);
}

/* Before every collision between steps, the brute-force finder names the same one. */
static void brute_force(grains_drive_kind kind, double dt, double phi, double eta, uint64_t steps, uint64_t seed,
                        int expect_both_paths)
{
    grains_sim sim;
    grains_drive_state d;
    init_drive(&sim, &d, kind, dt, phi, eta, 1, kind == GRAINS_DRIVE_CENTRAL_DISC, seed);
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
    assert_true(bounded > 100);
    assert_true(listed > 0);
    if (expect_both_paths) assert_true(cells > 10 && switched > 10);
    assert_int_equal(grains_sim_count_overlaps(&sim), 0);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static void uniform_brute_force(void **state) { (void)state; brute_force(GRAINS_DRIVE_UNIFORM, 0.0044, 0.02, 0.4, 1500, 3, 0); }
static void central_brute_force(void **state) { (void)state; brute_force(GRAINS_DRIVE_CENTRAL_DISC, 0.0, 0.05, 0.8, 3000, 5, 0); }
/* steps long enough that the fastest disks sometimes outrun the skin */
static void hot_brute_force(void **state) { (void)state; brute_force(GRAINS_DRIVE_UNIFORM, 0.008, 0.05, 0.9, 500, 9, 1); }
static void hot_brute_force_unfused(void **state)
{
    (void)state;
    fused_form = 0;
    brute_force(GRAINS_DRIVE_UNIFORM, 0.008, 0.05, 0.9, 500, 10, 1);
    fused_form = 1;
}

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

/* Mean kinetic energy per disk and collisions per step in blocks of steps: mean and
 * standard error over blocks (each block much longer than the energy's relaxation
 * time, a few hundred steps here, so blocks are nearly independent). */
static void block_statistics(int lists, double *e_mean, double *e_se, double *c_mean, double *c_se)
{
    grains_sim sim;
    grains_drive_state d;
    init_uniform(&sim, &d, lists, 31);
    grains_sim_advance(&sim, UINT64_MAX, 2000.5 * d.dt); /* to the steady state */
    enum { BLOCKS = 16, STEPS = 2000 };
    double e[BLOCKS], c[BLOCKS];
    for (int k = 0; k < BLOCKS; ++k) {
        double sum = 0.0;
        uint64_t c0 = sim.collisions;
        for (int s = 0; s < STEPS; ++s) {
            grains_sim_advance(&sim, UINT64_MAX, ((double)sim.driver_events + 1.5) * d.dt);
            sum += sim.kinetic_energy / sim.n;
        }
        e[k] = sum / STEPS;
        c[k] = (double)(sim.collisions - c0) / STEPS;
    }
    double se = 0.0, sc = 0.0, ve = 0.0, vc = 0.0;
    for (int k = 0; k < BLOCKS; ++k) { se += e[k]; sc += c[k]; }
    se /= BLOCKS; sc /= BLOCKS;
    for (int k = 0; k < BLOCKS; ++k) { ve += (e[k] - se) * (e[k] - se); vc += (c[k] - sc) * (c[k] - sc); }
    *e_mean = se; *c_mean = sc;
    *e_se = sqrt(ve / (BLOCKS - 1) / BLOCKS);
    *c_se = sqrt(vc / (BLOCKS - 1) / BLOCKS);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static void same_statistics(void **state)
{
    (void)state;
    double e1, se1, c1, sc1, e0, se0, c0, sc0;
    block_statistics(1, &e1, &se1, &c1, &sc1);
    block_statistics(0, &e0, &se0, &c0, &sc0);
    printf("steady state over 32000 steps: <v^2/2> %.17g +- %.2g (lists) vs %.17g +- %.2g (cells); collisions per "
           "step %.17g +- %.2g vs %.17g +- %.2g\n", e1, se1, e0, se0, c1, sc1, c0, sc0);
    /* The arithmetic is the same (measured: the same bits over the whole run); were it
     * to differ in the last bits somewhere (an exact tie, or a crossing's rescan finding
     * a contact time one rounding earlier), the trajectories would part after a few
     * hundred steps and remain samples of one law: */
    assert_true(fabs(e1 - e0) < 4.0 * sqrt(se1 * se1 + se0 * se0));
    assert_true(fabs(c1 - c0) < 4.0 * sqrt(sc1 * sc1 + sc0 * sc0));
    assert_true(c1 > 1.0 && c1 < 2.0); /* the configuration the issue measures (~1.45 per step) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(uniform_same_as_cells),
        cmocka_unit_test(uniform_fused_same_as_unfused),
        cmocka_unit_test(uniform_fused_vector_same_as_scalar),
        cmocka_unit_test(uniform_relist_same_as_full_builds),
        cmocka_unit_test(relist_index_invariant),
        cmocka_unit_test(central_disc_same_as_full_rebuild),
        cmocka_unit_test(uniform_brute_force),
        cmocka_unit_test(central_brute_force),
        cmocka_unit_test(hot_brute_force),
        cmocka_unit_test(hot_brute_force_unfused),
        cmocka_unit_test(lists_are_only_an_index),
        cmocka_unit_test(same_statistics),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
