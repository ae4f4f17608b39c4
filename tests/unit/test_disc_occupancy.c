/* central-disc's disc occupants kept at cell crossings (sim->disc_occupancy = 1, the
 * default; grains_sim_disc_occupants, src/engine/disc_cells.c) against the reference,
 * the cells meeting the disc scanned at every step (disc_occupancy = 0):
 *   - run side by side from the same seed: at every heating step the same disks are
 *     kicked in the same order (the drive's kicked list), and the two runs stay the same
 *     to the bit (every disk's state, clock, counter, prediction and calendar key, the
 *     frame, the energy sums and counters), since the arithmetic is the same;
 *   - the occupants' invariant, by an O(N) test of every disk: for a disc centre moved
 *     about among the cells (small moves within the slack, larger ones that remake the
 *     classes, jumps across the box's edge) while the gas runs (crossings), every disk
 *     within the radius is among the "maybe" ones, and every "surely" one is within it;
 *   - the disks kicked again at the next step predicted only up to it (sim->kick_horizon
 *     = 1, the default) against predictions to any time (0): the same events in the
 *     same order and the same bits, only predictions beyond the next step left out;
 *   - the disks kicked again scanning only the cells of their 3x3 block they can reach
 *     before the next step (sim->kick_reach = 1, the default) against the whole block
 *     (0): the same bits at every step, the speed bound above every speed, and designed
 *     head-on collisions across each side and corner of a cell at 97.5% of the reach,
 *     which a bound 5% short misses;
 *   - the frame moved and the classes were remade during the runs. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/drivers.h"
#include "grains/sim.h"

/* what the second run of a pair turns off: the occupants (the cell scan finds the
 * disks), or the horizon of the disks kicked again (predictions to any time) */
enum { REFERENCE_CELL_SCAN, REFERENCE_NO_KICK_HORIZON };

/* the cell a disk's stored position at its clock lies in (the engine's floor rule) */
static int32_t cell_of_position(const grains_sim *sim, int32_t i)
{
    int32_t cx = (int32_t)floor((sim->p[i].x - sim->cell_origin) / sim->cell_width);
    int32_t cy = (int32_t)floor((sim->p[i].y - sim->cell_origin) / sim->cell_width);
    return cx + cy * sim->cells_per_side;
}

static void init_central_h(grains_sim *sim, grains_drive_state *d, int occupancy, uint64_t seed, double radius,
                           double dt, double h)
{
    grains_sim_config cfg = {.n = 350, .phi = 0.05, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0, .tc = 1e-5,
                             .init_temperature = 0.05, .sample_dt = 0.0, .seed = seed, .cell_occupancy = 0.3};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &cfg, err, sizeof err), 0);
    sim->neighbour_lists = 0;
    sim->disc_occupancy = occupancy;
    assert_int_equal(grains_drive_init(d, GRAINS_DRIVE_CENTRAL_DISC, h, dt, radius, seed, sim->n), 0);
    grains_sim_set_driver(sim, grains_drive_driver(d));
}

static void init_central_dt(grains_sim *sim, grains_drive_state *d, int occupancy, uint64_t seed, double radius,
                            double dt)
{
    init_central_h(sim, d, occupancy, seed, radius, dt, 1.0);
}

static void init_central(grains_sim *sim, grains_drive_state *d, int occupancy, uint64_t seed, double radius)
{
    init_central_dt(sim, d, occupancy, seed, radius, 1e-3);
}

/* The same state to the bit. With keys = 0 (the horizon of the disks kicked again) the
 * predictions beyond the next step are not made: a disk's pair prediction and local
 * event may be absent (+inf) in a where b has one later than the next step, which it
 * never reaches (it is kicked first); everything else is equal. Returns how many
 * predictions were cut. */
static int assert_same_bits(const grains_sim *a, const grains_sim *b, int keys)
{
    int cut = 0;
    if (keys) {
        assert_memory_equal(a->p, b->p, (size_t)a->n * sizeof *a->p);
        assert_memory_equal(a->loc, b->loc, (size_t)a->n * sizeof *a->loc);
        assert_memory_equal(a->calendar.key, b->calendar.key, (size_t)a->n * sizeof(double));
    } else
        for (int32_t i = 0; i < a->n; ++i) {
            grains_particle pa = a->p[i], pb = b->p[i];
            grains_particle_local la = a->loc[i], lb = b->loc[i];
            double next = a->next_driver_time;
            if (pa.pair_time != pb.pair_time) {
                if (!(pa.pair_time == INFINITY && pb.pair_time > next)) fail_msg("disk %d: pair prediction differs", i);
                pa.pair_time = pb.pair_time;
                pa.partner = pb.partner;
                pa.partner_count = pb.partner_count;
                ++cut;
            }
            if (la.local_time != lb.local_time) {
                if (!(la.local_time == INFINITY && lb.local_time > next)) fail_msg("disk %d: local event differs", i);
                la.local_time = lb.local_time;
                la.local_kind = lb.local_kind;
                ++cut;
            }
            if (pa.partner < 0 && pb.partner < 0) pa.partner_count = pb.partner_count; /* (no partner: unused) */
            assert_memory_equal(&pa, &pb, sizeof pa);
            assert_memory_equal(&la, &lb, sizeof la);
        }
    assert_int_equal(a->stale_events, b->stale_events);
    assert_memory_equal(&a->frame_u, &b->frame_u, sizeof a->frame_u);
    assert_memory_equal(&a->frame_x, &b->frame_x, sizeof a->frame_x);
    assert_memory_equal(&a->time, &b->time, sizeof a->time);
    assert_memory_equal(&a->kinetic_energy, &b->kinetic_energy, sizeof(double));
    assert_memory_equal(&a->energy_in, &b->energy_in, sizeof(double));
    assert_memory_equal(&a->energy_lost, &b->energy_lost, sizeof(double));
    assert_int_equal(a->events, b->events);
    assert_int_equal(a->collisions, b->collisions);
    assert_int_equal(a->cell_crossings, b->cell_crossings);
    assert_int_equal(a->heatings, b->heatings);
    return cut;
}

static void run_side_by_side(double radius, uint64_t seed, int steps, double min_kicked_per_step, int reference)
{
    grains_sim a, b;
    grains_drive_state da, db;
    int keys = reference == REFERENCE_CELL_SCAN;
    init_central(&a, &da, 1, seed, radius);
    init_central(&b, &db, !keys, seed, radius);
    if (!keys) b.kick_horizon = 0;
    uint64_t kicked = 0, cut = 0;
    for (int s = 0; s < steps; ++s) {
        uint64_t h0 = a.heatings;
        double t_step = a.next_driver_time;
        grains_sim_advance(&a, UINT64_MAX, t_step);
        grains_sim_advance(&b, UINT64_MAX, t_step);
        assert_int_equal(a.driver_events, (uint64_t)s + 1);
        assert_int_equal(b.driver_events, (uint64_t)s + 1);
        uint64_t nk = a.heatings - h0;
        assert_int_equal(b.heatings - h0, nk);
        assert_memory_equal(da.kicked, db.kicked, nk * sizeof *da.kicked);
        for (uint64_t q = 1; q < nk; ++q) assert_true(da.kicked[q - 1] < da.kicked[q]);
        kicked += nk;
        if (s % 100 == 99) cut += (uint64_t)assert_same_bits(&a, &b, keys);
    }
    cut += (uint64_t)assert_same_bits(&a, &b, keys);
    printf("%s, radius %g: %d steps, %.1f disks kicked per step, %llu collisions, %llu crossings, %llu events, "
           "classes made %llu times, |frame velocity| %.3g: the same bits", keys ? "disc occupants vs cell scan" :
           "kick horizon vs predictions to any time", radius, steps, (double)kicked / steps,
           (unsigned long long)a.collisions, (unsigned long long)a.cell_crossings, (unsigned long long)a.events,
           (unsigned long long)grains_sim_disc_occupants_builds(&a), hypot(a.frame_u.x, a.frame_u.y));
    if (!keys) printf(" (%llu predictions cut in %d checks)", (unsigned long long)cut, steps / 100 + 1);
    printf("\n");
    if (!keys && min_kicked_per_step >= 1.0) assert_true(cut > (uint64_t)steps / 100); /* the horizon was used */
    assert_true((double)kicked > steps * min_kicked_per_step);
    assert_true(a.collisions > 100 && a.frame_moved);
    assert_true(grains_sim_disc_occupants_builds(&a) >= 1);
    if (keys) assert_int_equal(grains_sim_disc_occupants_builds(&b), 0); /* the reference never made them */
    grains_drive_free(&da);
    grains_drive_free(&db);
    grains_sim_free(&a);
    grains_sim_free(&b);
}

static void same_kicks_and_bits_as_cell_scan(void **state)
{
    (void)state;
    run_side_by_side(0.5, 11, 2000, 30.0, REFERENCE_CELL_SCAN);
    /* a disc as large as the check allows (half the box side): it wraps across the edges */
    run_side_by_side(1.0, 5, 500, 200.0, REFERENCE_CELL_SCAN);
    /* a disc smaller than a cell */
    run_side_by_side(0.04, 3, 500, 0.1, REFERENCE_CELL_SCAN);
}

/* the disks kicked again predicted only to the next step: the same events, in the same
 * order, the same bits (only predictions never reached are left out) */
static void same_events_with_kick_horizon(void **state)
{
    (void)state;
    run_side_by_side(0.5, 13, 2000, 30.0, REFERENCE_NO_KICK_HORIZON);
    run_side_by_side(1.0, 7, 500, 200.0, REFERENCE_NO_KICK_HORIZON);
    run_side_by_side(0.04, 3, 500, 0.1, REFERENCE_NO_KICK_HORIZON);
}

/* The disks kicked again scanning only the cells they can reach before the next step
 * (sim->kick_reach = 1, the default) against the whole 3x3 block (0), side by side: at
 * every step the same state to the bit (every prediction and key included: a cell left
 * out may hold no partner met before the step), and the speed bound above every speed
 * whenever it is known. Returns the scans through the cells in reach per step. */
/* Every disk at lab speed v (disks 2k and 2k + 1 opposite: the momentum 0), random
 * directions, then every prediction made again (the bound forgotten): every speed near
 * the largest, pairs approaching head-on close at nearly 2 V. (Half the bound's term
 * still passes here: a miss needs a disk within a thin band of its cell's side and a
 * partner across it; designed_collision_within_reach below makes one.) */
static void equal_speeds(grains_sim *sim, double v, grains_rng *rng)
{
    for (int32_t i = 0; i < sim->n; ++i) { /* every clock to sim->time first */
        grains_particle *p = &sim->p[i];
        p->x += p->vx * (sim->time - p->t);
        p->y += p->vy * (sim->time - p->t);
        p->t = sim->time;
    }
    for (int32_t i = 0; i + 1 < sim->n; i += 2) {
        double phi = 2.0 * GRAINS_PI * grains_rng_uniform(rng), wx = v * cos(phi), wy = v * sin(phi);
        sim->p[i].vx = wx - sim->frame_u.x;
        sim->p[i].vy = wy - sim->frame_u.y;
        sim->p[i + 1].vx = -wx - sim->frame_u.x;
        sim->p[i + 1].vy = -wy - sim->frame_u.y;
    }
    sim->kinetic_energy = grains_sim_kinetic_energy_exact(sim);
    grains_sim_repredict_all(sim);
}

static double run_reach_side_by_side(double radius, uint64_t seed, int steps, double dt, double diameters_per_step)
{
    grains_sim a, b;
    grains_drive_state da, db;
    init_central_dt(&a, &da, 1, seed, radius, dt);
    init_central_dt(&b, &db, 1, seed, radius, dt);
    b.kick_reach = 0;
    grains_rng ra, rb;
    grains_rng_init(&ra, seed, "equal speeds");
    grains_rng_init(&rb, seed, "equal speeds");
    uint64_t kicked = 0, bound_checks = 0;
    double fastest = 0.0;
    for (int s = 0; s < steps; ++s) {
        if (diameters_per_step > 0.0 && s % 5 == 0) { /* (again every 5 steps, before the speeds spread) */
            equal_speeds(&a, diameters_per_step * a.diameter / dt, &ra);
            equal_speeds(&b, diameters_per_step * b.diameter / dt, &rb);
        }
        uint64_t h0 = a.heatings;
        double t_step = a.next_driver_time;
        grains_sim_advance(&a, UINT64_MAX, t_step);
        grains_sim_advance(&b, UINT64_MAX, t_step);
        kicked += a.heatings - h0;
        assert_same_bits(&a, &b, 1);
        if (a.speed_bound_known) {
            double v2 = 0.0;
            for (int32_t i = 0; i < a.n; ++i) {
                double s2 = a.p[i].vx * a.p[i].vx + a.p[i].vy * a.p[i].vy;
                v2 = s2 > v2 ? s2 : v2;
            }
            if (!(a.speed2_bound >= v2)) fail_msg("step %d: speed bound %g below the largest |v|^2 %g", s, a.speed2_bound, v2);
            fastest = v2 > fastest ? v2 : fastest;
            ++bound_checks;
        }
    }
    double per_step = (double)a.kick_reach_scans / steps;
    printf("cells in reach vs whole block, radius %g, dt %g: %d steps, %.1f kicked and %.1f scans in reach per step, "
           "%llu collisions, %llu crossings, largest speed %.3g (%.3g diameters per step), bound checked %llu times: "
           "the same bits\n", radius, dt, steps, (double)kicked / steps, per_step, (unsigned long long)a.collisions,
           (unsigned long long)a.cell_crossings, sqrt(fastest), sqrt(fastest) * dt / a.diameter,
           (unsigned long long)bound_checks);
    assert_int_equal(b.kick_reach_scans, 0);
    assert_true(bound_checks > (uint64_t)steps / 2 && a.collisions > 100);
    grains_drive_free(&da);
    grains_drive_free(&db);
    grains_sim_free(&a);
    grains_sim_free(&b);
    return per_step;
}

static void same_bits_with_cells_in_reach(void **state)
{
    (void)state;
    /* (the fastest disks move 0.04 d per step: the reach d + 2 V dt is near half a cell,
     * 1.08 d, beyond which the whole block is scanned) */
    assert_true(run_reach_side_by_side(0.5, 17, 2000, 1e-3, 0.0) > 20.0);
    /* the disc wraps across the edges: cells on the grid's edge take the whole block */
    assert_true(run_reach_side_by_side(1.0, 19, 500, 1e-3, 0.0) > 100.0);
    /* a disc smaller than a cell */
    assert_true(run_reach_side_by_side(0.04, 29, 1000, 1e-3, 0.0) > 0.05);
    /* steps 5x longer (the fastest move 0.2 d per step): the reach beyond half a cell, both
     * sides of a column and several corners in reach */
    assert_true(run_reach_side_by_side(0.5, 41, 1000, 5e-3, 0.0) > 20.0);
    /* every disk as fast as the fastest (again every 5 steps): the reach's speed term matters */
    assert_true(run_reach_side_by_side(1.0, 31, 1000, 1e-3, 0.035) > 100.0);
}

/* The kicks in one pass (sim->kick_pass = 1, the default: grains_sim_kick_velocities,
 * the speed bound raised there) against grains_sim_set_velocity per disk and the driver
 * event's raise (0), side by side from the same seed: at every step the same state to
 * the bit, the speed bound and its flag included. */
static void run_kick_pass_side_by_side(double radius, uint64_t seed, int steps, double dt, int kick_reach)
{
    grains_sim a, b;
    grains_drive_state da, db;
    init_central_dt(&a, &da, 1, seed, radius, dt);
    init_central_dt(&b, &db, 1, seed, radius, dt);
    a.kick_reach = b.kick_reach = kick_reach;
    b.kick_pass = 0;
    uint64_t known = 0;
    for (int s = 0; s < steps; ++s) {
        double t_step = a.next_driver_time;
        grains_sim_advance(&a, UINT64_MAX, t_step);
        grains_sim_advance(&b, UINT64_MAX, t_step);
        assert_same_bits(&a, &b, 1);
        assert_int_equal(a.speed_bound_known, b.speed_bound_known);
        if (b.speed_bound_known) {
            assert_memory_equal(&a.speed2_bound, &b.speed2_bound, sizeof(double));
            ++known;
        }
    }
    printf("kicks in one pass vs set_velocity per disk, radius %g, dt %g, kick_reach %d: %d steps, %llu heatings, "
           "%llu collisions, bound compared %llu times: the same bits\n", radius, dt, kick_reach, steps,
           (unsigned long long)a.heatings, (unsigned long long)a.collisions, (unsigned long long)known);
    assert_true(a.collisions > 100 && a.heatings > (uint64_t)steps);
    assert_true(kick_reach == 0 || known > (uint64_t)steps / 2);
    grains_drive_free(&da);
    grains_drive_free(&db);
    grains_sim_free(&a);
    grains_sim_free(&b);
}

static void same_bits_with_kicks_in_one_pass(void **state)
{
    (void)state;
    run_kick_pass_side_by_side(0.5, 23, 2000, 1e-3, 1);
    run_kick_pass_side_by_side(1.0, 37, 500, 5e-3, 1); /* the disc across the edges */
    run_kick_pass_side_by_side(0.5, 43, 500, 1e-3, 0); /* the bound not used */
    /* a disk given its velocity by grains_sim_set_velocity before the pass: its speed not
     * raised, so the driver event's own pass must start at it (n_dirty_bound_raised 0);
     * after the pass, the pass's disks are raised */
    grains_sim sim;
    grains_drive_state d;
    init_central(&sim, &d, 1, 5, 0.5);
    const int32_t idx[2] = {3, 4};
    const double kick[4] = {0.5, -0.25, 0.125, 1.0};
    sim.n_dirty = sim.n_dirty_bound_raised = 0;
    grains_sim_set_velocity(&sim, 0, vec2(10.0, 0.0));
    grains_sim_kick_velocities(&sim, idx, 2, kick, 0.1);
    assert_int_equal(sim.n_dirty, 3);
    assert_int_equal(sim.n_dirty_bound_raised, 0);
    for (int32_t k = 0; k < sim.n_dirty; ++k) sim.is_dirty[sim.dirty[k]] = 0;
    sim.n_dirty = 0;
    grains_sim_kick_velocities(&sim, idx, 2, kick, 0.1);
    grains_sim_set_velocity(&sim, 0, vec2(10.0, 0.0));
    assert_int_equal(sim.n_dirty, 3);
    assert_int_equal(sim.n_dirty_bound_raised, 2);
    for (int32_t k = 0; k < sim.n_dirty; ++k) sim.is_dirty[sim.dirty[k]] = 0;
    sim.n_dirty = sim.n_dirty_bound_raised = 0;
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

/* The bound's margin, by designed collisions: two disks i, j at speed v (every other at
 * rest, the kicks negligible: the bound V = v), head-on along u, from i towards the
 * neighbour cell (dx, dy) of i's cell (a side or a corner), at the step t1 i at g = d +
 * 1.9 v dt from that cell's rectangle and j just inside it, 1.95 v dt apart from
 * contact: they meet at 0.975 dt after t1. The reach d + 2 V dt holds j's cell; d + 1.9
 * V dt would not (95% of the bound's term, or half of it), nor a corner test 5% short,
 * and i's prediction would miss j. */
static void place_head_on_pair(grains_sim *sim, double v, double dt, int dx, int dy, int32_t *pi, int32_t *pj)
{
    const int32_t m = sim->cells_per_side;
    const double w = sim->cell_width, d = sim->diameter, g = d + 1.9 * v * dt, rho = d + 1.95 * v * dt;
    const double norm = sqrt((double)(dx * dx + dy * dy)), ux = dx / norm, uy = dy / norm;
    for (int32_t i = 0; i < sim->n; ++i) {
        int32_t ci = sim->loc[i].cell, cx = ci % m, cy = ci / m;
        if (cx < 2 || cx > m - 3 || cy < 2 || cy > m - 3) continue;
        for (int32_t j = 0; j < sim->n; ++j) {
            if (sim->loc[j].cell != ci + dx + dy * m) continue;
            /* at t1: i at distance g from the neighbour's rectangle along u (the cell's
             * middle across a side), j rho beyond; at 0 each v dt back along its path */
            double lo_x = sim->cell_origin + cx * w, lo_y = sim->cell_origin + cy * w;
            double xi = dx < 0 ? lo_x + g * -ux : dx > 0 ? lo_x + w - g * ux : lo_x + 0.5 * w;
            double yi = dy < 0 ? lo_y + g * -uy : dy > 0 ? lo_y + w - g * uy : lo_y + 0.5 * w;
            double xj = xi + rho * ux, yj = yi + rho * uy;
            double path[4][2] = {{xi - v * dt * ux, yi - v * dt * uy}, {xi, yi}, {xj + v * dt * ux, yj + v * dt * uy}, {xj, yj}};
            int clear = 1;
            for (int32_t k = 0; k < sim->n && clear; ++k) {
                if (k == i || k == j) continue;
                for (int q = 0; q < 4; ++q) {
                    double ex = sim->p[k].x - path[q][0], ey = sim->p[k].y - path[q][1];
                    if (ex * ex + ey * ey < 4.0 * d * d) clear = 0;
                }
            }
            if (!clear) continue;
            for (int32_t k = 0; k < sim->n; ++k) { /* every clock at 0, every other disk at rest */
                grains_particle *p = &sim->p[k];
                p->x += p->vx * (sim->time - p->t);
                p->y += p->vy * (sim->time - p->t);
                p->t = sim->time;
                p->vx = p->vy = 0.0;
            }
            sim->p[i].x = path[0][0];
            sim->p[i].y = path[0][1];
            sim->p[i].vx = v * ux;
            sim->p[i].vy = v * uy;
            sim->p[j].x = path[2][0];
            sim->p[j].y = path[2][1];
            sim->p[j].vx = -v * ux;
            sim->p[j].vy = -v * uy;
            assert_int_equal(cell_of_position(sim, i), ci); /* (still in their cells) */
            assert_int_equal(cell_of_position(sim, j), ci + dx + dy * m);
            sim->kinetic_energy = grains_sim_kinetic_energy_exact(sim);
            grains_sim_repredict_all(sim);
            *pi = i;
            *pj = j;
            return;
        }
    }
    fail_msg("no pair of disks in neighbouring cells (%d, %d) with room around them", dx, dy);
}

static void designed_collisions_within_reach(void **state)
{
    (void)state;
    static const int dirs[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    for (int q = 0; q < 8; ++q) {
        grains_sim a, b;
        grains_drive_state da, db;
        const double dt = 1e-3;
        init_central_h(&a, &da, 1, 37 + (uint64_t)q, 1.0, dt, 1e-14);
        init_central_h(&b, &db, 1, 37 + (uint64_t)q, 1.0, dt, 1e-14);
        b.kick_reach = 0;
        assert_true(a.time == 0.0 && a.next_driver_time == dt);
        const double v = 0.025 * a.diameter / dt; /* 2 v dt: 0.05 d */
        int32_t i, j, bi, bj;
        place_head_on_pair(&a, v, dt, dirs[q][0], dirs[q][1], &i, &j);
        place_head_on_pair(&b, v, dt, dirs[q][0], dirs[q][1], &bi, &bj);
        assert_int_equal(i, bi);
        for (int s = 0; s < 3; ++s) {
            double t_step = a.next_driver_time;
            grains_sim_advance(&a, UINT64_MAX, t_step);
            grains_sim_advance(&b, UINT64_MAX, t_step);
            assert_same_bits(&a, &b, 1);
            if (s == 0) assert_true(a.p[i].partner == j && a.p[i].pair_time < 2.0 * dt); /* i found j */
        }
        printf("designed collision towards (%d, %d): disks %d and %d met (%llu collisions), %llu scans in reach: "
               "the same bits\n", dirs[q][0], dirs[q][1], i, j, (unsigned long long)a.collisions,
               (unsigned long long)a.kick_reach_scans);
        assert_true(a.collisions >= 1 && a.kick_reach_scans > 100);
        grains_drive_free(&da);
        grains_drive_free(&db);
        grains_sim_free(&a);
        grains_sim_free(&b);
    }
}

/* the driver's test, the disk's offset from c in the engine frame by the minimum image */
static int within(const grains_sim *sim, int32_t i, grains_vec2 c, double r)
{
    const double L = sim->size, h = 0.5 * L;
    const grains_particle *p = &sim->p[i];
    double s = sim->time - p->t;
    double dx = p->x + p->vx * s - c.x, dy = p->y + p->vy * s - c.y;
    if (dx > h) dx -= L; else if (dx < -h) dx += L;
    if (dy > h) dy -= L; else if (dy < -h) dy += L;
    return dx * dx + dy * dy < r * r;
}

static double wrap(double x, double L) { return x - L * floor(x / L); }

static void occupants_hold_every_disk_in_the_disc(void **state)
{
    (void)state;
    grains_sim sim;
    grains_drive_state d;
    init_central(&sim, &d, 0, 23, 0.5); /* (the drive scans the cells: only this test moves the centre) */
    grains_rng rng;
    grains_rng_init(&rng, 99, "test");
    const double L = sim.size, w = sim.cell_width;
    grains_vec2 c = vec2(0.5 * L, 0.5 * L);
    const double radii[] = {0.5, 0.5, 0.5, 0.3, 0.9};
    uint64_t checks = 0, inside = 0, maybe_only = 0, builds0 = grains_sim_disc_occupants_builds(&sim);
    for (int round = 0; round < 3000; ++round) {
        int32_t i, j;
        assert_int_equal(grains_sim_step_physical(&sim, &i, &j), GRAINS_RUNNING);
        /* moves of the centre: mostly within the slack (w / 4), some beyond, some jumps */
        double u = grains_rng_uniform(&rng), step = u < 0.8 ? 0.05 * w : u < 0.97 ? 0.6 * w : 0.3 * L;
        c.x = wrap(c.x + step * grains_rng_centered(&rng), L);
        c.y = wrap(c.y + step * grains_rng_centered(&rng), L);
        double r = radii[(round / 500) % 5];
        const uint64_t *maybe, *surely;
        assert_int_equal(grains_sim_disc_occupants(&sim, c, r, &maybe, &surely), 0);
        for (int32_t k = 0; k < sim.n; ++k) {
            int m = (int)(maybe[k / 64] >> (k % 64) & 1), s = (int)(surely[k / 64] >> (k % 64) & 1);
            int in = within(&sim, k, c, r);
            if (in && !m) fail_msg("round %d: disk %d within %g of (%g, %g) but not an occupant", round, k, r, c.x, c.y);
            if (s && !in) fail_msg("round %d: disk %d surely in the disc but outside", round, k);
            if (s && !m) fail_msg("round %d: disk %d surely but not maybe", round, k);
            inside += in;
            maybe_only += m && !s;
        }
        ++checks;
    }
    uint64_t builds = grains_sim_disc_occupants_builds(&sim) - builds0;
    printf("disc occupants: %llu checks of %d disks, %.1f inside per check, %.1f to test exactly; classes made %llu "
           "times, %llu crossings\n", (unsigned long long)checks, sim.n, (double)inside / checks,
           (double)maybe_only / checks, (unsigned long long)builds, (unsigned long long)sim.cell_crossings);
    assert_true(builds > 100 && builds < checks);
    assert_true(inside > checks * 10);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_kicks_and_bits_as_cell_scan),
        cmocka_unit_test(same_events_with_kick_horizon),
        cmocka_unit_test(same_bits_with_cells_in_reach),
        cmocka_unit_test(same_bits_with_kicks_in_one_pass),
        cmocka_unit_test(designed_collisions_within_reach),
        cmocka_unit_test(occupants_hold_every_disk_in_the_disc),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
