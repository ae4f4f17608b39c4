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

static void init_central(grains_sim *sim, grains_drive_state *d, int occupancy, uint64_t seed, double radius)
{
    grains_sim_config cfg = {.n = 350, .phi = 0.05, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0, .tc = 1e-5,
                             .init_temperature = 0.05, .sample_dt = 0.0, .seed = seed, .cell_occupancy = 0.3};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &cfg, err, sizeof err), 0);
    sim->neighbour_lists = 0;
    sim->disc_occupancy = occupancy;
    assert_int_equal(grains_drive_init(d, GRAINS_DRIVE_CENTRAL_DISC, 1.0, 1e-3, radius, seed, sim->n), 0);
    grains_sim_set_driver(sim, grains_drive_driver(d));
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
        cmocka_unit_test(occupants_hold_every_disk_in_the_disc),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
