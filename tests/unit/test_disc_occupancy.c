/* central-disc's step in proportion to the disks it kicks, against the references:
 *   - the O(N^2) brute-force event finder before every collision between heating steps,
 *     over many steps, for discs from small to as high as the box and steps from short
 *     to long: the disks found through the occupants kept at cell crossings
 *     (grains_sim_disc_occupants), kicked in one pass (grains_sim_kick_velocities),
 *     predicted only up to the next step and only through the cells they can reach
 *     before it miss no collision and make none early; and at every step exactly the
 *     disks whose lab position is in the disc (an O(N) test here) are kicked;
 *   - the occupants' invariant, by an O(N) test of every disk: for a disc centre moved
 *     about among the cells (small moves within the slack, larger ones that remake the
 *     classes, jumps across the box's edge) while the gas runs (crossings), every disk
 *     within the radius is among the "maybe" ones, and every "surely" one is within it;
 *   - designed head-on collisions across each side and corner of a cell at 97.5% of the
 *     reach of the cells in reach, against the brute-force finder (a bound 5% short
 *     misses them). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../src/engine/disc_cells.h" /* the disc's statistics */
#include "grains/drivers.h"
#include "grains/sim.h"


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
    (void)occupancy;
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

/* The engine against the brute-force finder over `steps` heating steps, and the kicked
 * set at every step against an O(N) test of every disk's lab position. */
static void against_brute_force(double radius, double dt, uint64_t seed, uint64_t steps)
{
    grains_sim sim;
    grains_drive_state d;
    init_central_dt(&sim, &d, 1, seed, radius, dt);
    uint32_t *count = malloc((size_t)sim.n * sizeof *count);
    assert_non_null(count);
    int checked = 0;
    uint64_t kicked = 0;
    while (sim.driver_events < steps) {
        int32_t fi, fj;
        if (ts_step_against_reference(&sim, checked, &fi, &fj)) {
            ++checked;
            continue;
        }
        /* a heating step comes first: who it kicks */
        grains_sim_advance(&sim, UINT64_MAX, nextafter(sim.next_driver_time, 0.0));
        sim.time = sim.next_driver_time; /* (nothing else happens before it: the finder said so) */
        uint64_t expect = 0;
        for (int32_t i = 0; i < sim.n; ++i) {
            grains_vec2 x = grains_sim_position(&sim, i);
            double dx = x.x - 0.5 * sim.size, dy = x.y - 0.5 * sim.size;
            count[i] = sim.p[i].count;
            expect += dx * dx + dy * dy < radius * radius;
        }
        uint64_t h0 = sim.heatings, c0 = sim.collisions;
        grains_sim_advance(&sim, UINT64_MAX, sim.time);
        assert_int_equal(sim.collisions, c0);
        assert_int_equal(sim.heatings - h0, expect);
        uint64_t changed = 0;
        for (int32_t i = 0; i < sim.n; ++i) changed += sim.p[i].count != count[i];
        assert_int_equal(changed, expect);
        kicked += expect;
    }
    printf("radius %g, dt %g: %d events checked against the brute-force finder over %llu steps, %llu kicks, "
           "%llu scans in reach\n", radius, dt, checked, (unsigned long long)sim.driver_events,
           (unsigned long long)kicked, (unsigned long long)sim.kick_reach_scans);
    assert_true(checked > 100 && kicked > steps);
    assert_true(sim.frame_moved);
    assert_int_equal(ts_count_overlaps(&sim), 0);
    free(count);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

static void same_events_as_brute_force(void **state)
{
    (void)state;
    against_brute_force(0.5, 1e-3, 3, 2000);  /* the preset's disc and step */
    against_brute_force(0.1, 1e-3, 4, 2000);  /* a small disc */
    against_brute_force(1.0, 1e-3, 5, 1000);  /* as high as the box: two images of a row */
    against_brute_force(0.5, 0.05, 6, 200);   /* long steps: few disks kicked again */
}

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
        grains_sim a;
        grains_drive_state da;
        const double dt = 1e-3;
        init_central_h(&a, &da, 1, 37 + (uint64_t)q, 1.0, dt, 1e-14);
        assert_true(a.time == 0.0 && a.next_driver_time == dt);
        const double v = 0.025 * a.diameter / dt; /* 2 v dt: 0.05 d */
        int32_t i = -1, j = -1;
        place_head_on_pair(&a, v, dt, dirs[q][0], dirs[q][1], &i, &j);
        int checked = 0;
        for (int s = 0; s < 3; ++s) {
            double t_step = a.next_driver_time;
            int32_t fi, fj;
            while (ts_step_against_reference(&a, checked, &fi, &fj)) ++checked;
            grains_sim_advance(&a, UINT64_MAX, t_step);
            if (s == 0) assert_true(a.p[i].partner == j && a.p[i].pair_time < 2.0 * dt); /* i found j */
        }
        printf("designed collision towards (%d, %d): disks %d and %d met (%llu collisions), %llu scans in reach: "
               "as the brute-force finder\n", dirs[q][0], dirs[q][1], i, j, (unsigned long long)a.collisions,
               (unsigned long long)a.kick_reach_scans);
        assert_true(a.collisions >= 1 && a.kick_reach_scans > 100);
        grains_drive_free(&da);
        grains_sim_free(&a);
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
    init_central(&sim, &d, 0, 23, 0.5);
    /* no heating (the drive would ask for its own disc): only this test moves the centre */
    sim.driver = (grains_driver){NULL, NULL};
    sim.next_driver_time = INFINITY;
    grains_rng rng;
    grains_rng_init(&rng, 99, "test");
    const double L = sim.size, w = sim.cell_width;
    grains_vec2 c = vec2(0.5 * L, 0.5 * L);
    const double radii[] = {0.5, 0.5, 0.5, 0.3, 0.9};
    uint64_t checks = 0, inside = 0, maybe_only = 0, builds0 = (sim.disc_cells ? sim.disc_cells->builds : 0);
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
    uint64_t builds = (sim.disc_cells ? sim.disc_cells->builds : 0) - builds0;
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
        cmocka_unit_test(same_events_as_brute_force),
        cmocka_unit_test(designed_collisions_within_reach),
        cmocka_unit_test(occupants_hold_every_disk_in_the_disc),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
