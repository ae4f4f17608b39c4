/* Image counts (grains_sim_image): the lab position grains_sim_position + L image is
 * the unwrapped trajectory, continuous in time. Checked at short intervals (every
 * disk moves far less than L / 4 between two looks, so a wrap missed or counted twice is
 * a jump of about L): under uniform heating (the frame at rest: the drive's step sets
 * every velocity in the engine's frame) and under central-disc (the co-moving frame
 * moves: grains_sim_remove_cm_velocity, whose own wraps of the frame's displacement are
 * counted too). Over the run the unwrapped displacement equals the integral of the lab
 * velocity, sum of v dt over the looks, to first order in the look interval: checked
 * against the sum over many short intervals at the end. Checkpoints carry the counts: a
 * run saved, loaded and continued gives the same counts, bit for bit. */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/drivers.h"
#include "grains/sim.h"

static grains_vec2 unwrapped(const grains_sim *sim, int32_t i)
{
    int32_t img[2];
    grains_sim_image(sim, i, img);
    grains_vec2 x = grains_sim_position(sim, i);
    return vec2(x.x + sim->size * img[0], x.y + sim->size * img[1]);
}

/* Runs to t_end looking every dt_look; returns the number of wraps seen (lab images
 * that changed). Fails on any jump. */
static uint64_t check_continuous(grains_sim *sim, double t_end, double dt_look)
{
    const int32_t n = sim->n;
    grains_vec2 *u = malloc((size_t)n * sizeof *u);
    int32_t(*img)[2] = malloc((size_t)n * sizeof *img);
    assert_non_null(u);
    assert_non_null(img);
    for (int32_t i = 0; i < n; ++i) u[i] = unwrapped(sim, i), grains_sim_image(sim, i, img[i]);
    uint64_t changes = 0;
    while (sim->time < t_end) {
        grains_sim_advance(sim, UINT64_MAX, sim->time + dt_look);
        for (int32_t i = 0; i < n; ++i) {
            grains_vec2 w = unwrapped(sim, i);
            double d = hypot(w.x - u[i].x, w.y - u[i].y);
            if (!(d < 0.25 * sim->size))
                fail_msg("t = %g: disk %d jumped by %g (L = %g)", sim->time, i, d, sim->size);
            int32_t k[2];
            grains_sim_image(sim, i, k);
            changes += (uint64_t)(abs(k[0] - img[i][0]) + abs(k[1] - img[i][1]));
            img[i][0] = k[0], img[i][1] = k[1];
            u[i] = w;
        }
    }
    free(u);
    free(img);
    return changes;
}

static void init(grains_sim *sim, grains_drive_state *d, grains_drive_kind kind, double h, double dt, uint64_t seed)
{
    grains_sim_config cfg = {.n = 200, .phi = 0.05, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0, .tc = 1e-5,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = seed};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &cfg, err, sizeof err), 0);
    assert_int_equal(grains_drive_init(d, kind, h, dt, 0.5, seed, sim->n), 0);
    grains_sim_set_driver(sim, grains_drive_driver(d));
}

static void uniform_unwrapped_is_continuous(void **state)
{
    (void)state;
    grains_sim sim;
    grains_drive_state d;
    init(&sim, &d, GRAINS_DRIVE_UNIFORM, 1.0, 1e-3, 3);
    uint64_t wraps = check_continuous(&sim, 3.0, 2e-3);
    /* speeds ~1 in a box of side 2 over a time 3: every disk wraps a few times */
    assert_true(wraps > (uint64_t)sim.n);
    grains_sim_free(&sim);
    grains_drive_free(&d);
}

static void central_disc_unwrapped_is_continuous(void **state)
{
    (void)state;
    grains_sim sim;
    grains_drive_state d;
    init(&sim, &d, GRAINS_DRIVE_CENTRAL_DISC, 1.0, 1e-3, 5);
    uint64_t wraps = check_continuous(&sim, 3.0, 2e-3);
    assert_true(sim.frame_moved);
    assert_true(wraps > (uint64_t)sim.n);
    grains_sim_free(&sim);
    grains_drive_free(&d);
}

/* The displacement over the run against the sum of v dt over short free flights:
 * with no driver (an elastic gas, eta = 1, no kicks) between looks every disk has at
 * most a few collisions; their error is O(collisions v dt), small against L. */
static void displacement_is_integral_of_velocity(void **state)
{
    (void)state;
    grains_sim_config cfg = {.n = 100, .phi = 0.02, .eta = 1.0, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = 11};
    grains_sim sim;
    char err[256];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    const int32_t n = sim.n;
    grains_vec2 *start = malloc((size_t)n * sizeof *start), *integral = calloc((size_t)n, sizeof *integral);
    for (int32_t i = 0; i < n; ++i) start[i] = unwrapped(&sim, i);
    const double dt = 2e-4;
    while (sim.time < 4.0) {
        for (int32_t i = 0; i < n; ++i) {
            grains_vec2 v = grains_sim_velocity(&sim, i);
            integral[i].x += v.x * dt, integral[i].y += v.y * dt;
        }
        grains_sim_advance(&sim, UINT64_MAX, sim.time + dt);
    }
    double worst = 0.0, travelled = 0.0;
    for (int32_t i = 0; i < n; ++i) {
        grains_vec2 w = unwrapped(&sim, i);
        double ex = w.x - start[i].x - integral[i].x, ey = w.y - start[i].y - integral[i].y;
        worst = fmax(worst, hypot(ex, ey));
        travelled = fmax(travelled, hypot(w.x - start[i].x, w.y - start[i].y));
    }
    assert_true(travelled > 1.5 * sim.size); /* some disk went round the box */
    if (!(worst < 0.05)) fail_msg("unwrapped displacement off the integral of v by %g", worst);
    free(start);
    free(integral);
    grains_sim_free(&sim);
}

/* saved at t = 1, loaded, both continued to t = 2: the same images (and positions) */
static void checkpoint_keeps_images(void **state)
{
    (void)state;
    grains_sim a, b;
    grains_drive_state da, db;
    init(&a, &da, GRAINS_DRIVE_CENTRAL_DISC, 1.0, 1e-3, 9);
    grains_sim_advance(&a, UINT64_MAX, 1.0);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_core(fapl, 1 << 16, 0);
    hid_t f = H5Fcreate("images-in-memory.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    assert_int_equal(grains_sim_save(f, "engine", &a), 0);
    assert_int_equal(grains_drive_save(&da, f, "drive"), 0);
    char err[256];
    assert_int_equal(grains_sim_load(f, "engine", &b, err, sizeof err), 0);
    assert_int_equal(grains_drive_load(&db, GRAINS_DRIVE_CENTRAL_DISC, b.n, f, "drive", err, sizeof err), 0);
    H5Fclose(f);
    H5Pclose(fapl);
    grains_sim_set_driver(&b, grains_drive_driver(&db));
    grains_sim_advance(&a, UINT64_MAX, 2.0);
    grains_sim_advance(&b, UINT64_MAX, 2.0);
    int nonzero = 0;
    for (int32_t i = 0; i < a.n; ++i) {
        int32_t ka[2], kb[2];
        grains_sim_image(&a, i, ka);
        grains_sim_image(&b, i, kb);
        assert_int_equal(ka[0], kb[0]);
        assert_int_equal(ka[1], kb[1]);
        nonzero += ka[0] != 0 || ka[1] != 0;
        grains_vec2 xa = grains_sim_position(&a, i), xb = grains_sim_position(&b, i);
        assert_true(xa.x == xb.x && xa.y == xb.y);
    }
    assert_true(nonzero > 0);
    grains_sim_free(&a);
    grains_sim_free(&b);
    grains_drive_free(&da);
    grains_drive_free(&db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(uniform_unwrapped_is_continuous),
        cmocka_unit_test(central_disc_unwrapped_is_continuous),
        cmocka_unit_test(displacement_is_integral_of_velocity),
        cmocka_unit_test(checkpoint_keeps_images),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
