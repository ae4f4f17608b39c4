/* The state at a sample computed once for every observer (sample_view.h) and the
 * histogram filled from an array (grains_histogram_add_array) give the same bits as the
 * reference paths: each observer computing the centre-of-mass velocity, positions and
 * velocities for itself, one grains_histogram_add per value. */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analysis.h"
#include "grains/drivers.h"
#include "grains/histogram.h"
#include "grains/observers.h"
#include "grains/rng.h"
#include "grains/sample_view.h"
#include "grains/wall_rules.h"

static void assert_same_histogram(const grains_histogram *a, const grains_histogram *b)
{
    assert_int_equal(a->nbins, b->nbins);
    assert_memory_equal(a->counts, b->counts, (size_t)a->nbins * sizeof *a->counts);
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->underflow, b->underflow);
    assert_int_equal(a->overflow, b->overflow);
    assert_memory_equal(&a->sum1, &b->sum1, sizeof(double));
    assert_memory_equal(&a->sum2, &b->sum2, sizeof(double));
    assert_memory_equal(&a->sum4, &b->sum4, sizeof(double));
}

/* values in range, below and above it, on bin edges and the range's ends, entered into
 * a histogram that already holds some */
static void add_array_matches_single_adds(void **state)
{
    (void)state;
    enum { COUNT = 5000 };
    double *x = malloc(COUNT * sizeof *x);
    grains_rng rng;
    grains_rng_init(&rng, 11, "test");
    for (int k = 0; k < COUNT; ++k) {
        double u = grains_rng_uniform(&rng);
        x[k] = k % 17 == 0 ? -3.0 + 0.25 * (k % 25) /* edges and ends */ : 8.0 * (u - 0.5) * (1.0 + (k % 3));
    }
    grains_histogram a, b;
    assert_int_equal(grains_histogram_init(&a, -3.0, 3.0, 600), 0);
    assert_int_equal(grains_histogram_init(&b, -3.0, 3.0, 600), 0);
    for (int k = 0; k < 100; ++k) grains_histogram_add(&a, x[k]);
    grains_histogram_add_array(&b, x, 100);
    for (int k = 100; k < COUNT; ++k) grains_histogram_add(&a, x[k]);
    grains_histogram_add_array(&b, x + 100, COUNT - 100);
    grains_histogram_add_array(&b, x, 0);
    assert_true(a.underflow > 0 && a.overflow > 0);
    assert_same_histogram(&a, &b);
    /* and it can tell: one value fewer differs */
    grains_histogram c;
    assert_int_equal(grains_histogram_init(&c, -3.0, 3.0, 600), 0);
    grains_histogram_add_array(&c, x, COUNT - 1);
    assert_true(c.n != a.n && memcmp(&c.sum2, &a.sum2, sizeof(double)) != 0);
    grains_histogram_free(&a);
    grains_histogram_free(&b);
    grains_histogram_free(&c);
    free(x);
}

static void assert_view_matches(const grains_sample_view *v, const grains_sim *sim)
{
    grains_vec2 cm = grains_sim_cm_velocity(sim);
    assert_memory_equal(&v->cm, &cm, sizeof cm);
    for (int32_t i = 0; i < sim->n; ++i) {
        const grains_particle *p = &sim->p[i];
        double dt = sim->time - p->t, x = p->x + p->vx * dt, y = p->y + p->vy * dt;
        assert_memory_equal(&v->x[i], &x, sizeof x);
        assert_memory_equal(&v->y[i], &y, sizeof y);
        grains_vec2 lab = grains_sim_position(sim, i), vel = grains_sim_velocity(sim, i);
        assert_memory_equal(&v->lab_x[i], &lab.x, sizeof lab.x);
        assert_memory_equal(&v->lab_y[i], &lab.y, sizeof lab.y);
        double vx = vel.x - cm.x, vy = vel.y - cm.y;
        assert_memory_equal(&v->v[2 * i], &vx, sizeof vx);
        assert_memory_equal(&v->v[2 * i + 1], &vy, sizeof vy);
    }
}

/* Pairs of each sampling observer, one through a shared view and one computing for
 * itself, attached to the same run: the same histograms and profiles to the bit. */
typedef struct observer_pairs {
    grains_sample_view view;
    grains_velocity_obs vel[2];
    grains_spatial_obs sp[2];
    grains_neighbour_obs n6[2];
    grains_cluster_obs cl[2];
} observer_pairs;

static void attach_pairs(observer_pairs *o, grains_sim *sim)
{
    assert_int_equal(grains_sample_view_init(&o->view, sim->n), 0);
    for (int r = 0; r < 2; ++r) {
        assert_int_equal(grains_velocity_obs_init(&o->vel[r], 1.0, 40.0, 0.01), 0);
        assert_int_equal(grains_spatial_obs_init(&o->sp[r], sim, 1.0, 40.0, 0.01, 100), 0);
        assert_int_equal(grains_neighbour_obs_init(&o->n6[r], sim, 1), 0);
        assert_int_equal(grains_cluster_obs_init(&o->cl[r], sim, GRAINS_CLUSTER_LINK_RADII, 3), 0);
        grains_sample_view *view = r ? NULL : &o->view;
        o->vel[r].view = view;
        o->sp[r].view = view;
        o->n6[r].view = view;
        o->cl[r].view = view;
    }
    /* the view's users in an order where each is the first in some sample kind */
    grains_sim_add_observer(sim, grains_cluster_observer(&o->cl[0]));
    for (int r = 0; r < 2; ++r) {
        grains_sim_add_observer(sim, grains_velocity_observer(&o->vel[r]));
        grains_sim_add_observer(sim, grains_spatial_observer(&o->sp[r]));
        grains_sim_add_observer(sim, grains_neighbour_observer(&o->n6[r]));
    }
    grains_sim_add_observer(sim, grains_cluster_observer(&o->cl[1]));
}

static void check_pairs(observer_pairs *o, const grains_sim *sim)
{
    assert_true(o->sp[0].samples > 50);
    assert_same_histogram(&o->vel[0].hist, &o->vel[1].hist);
    for (int k = 0; k < GRAINS_RINGS; ++k) assert_same_histogram(&o->sp[0].ring_hist[k], &o->sp[1].ring_hist[k]);
    size_t nb = (size_t)o->sp[0].profile_bins;
    assert_memory_equal(o->sp[0].profile_count, o->sp[1].profile_count, nb * sizeof(double));
    assert_memory_equal(o->sp[0].profile_v2, o->sp[1].profile_v2, nb * sizeof(double));
    assert_same_histogram(&o->n6[0].hist, &o->n6[1].hist);
    assert_same_histogram(&o->cl[0].hist, &o->cl[1].hist);
    assert_view_matches(grains_sample_view_of(&o->view, sim), sim);
    printf("%llu samples: T %.4g, mean N_6r %.3f, ring 0 holds %llu values\n", (unsigned long long)sim->samples,
           grains_histogram_mean_square(&o->vel[0].hist), grains_histogram_mean(&o->n6[0].hist),
           (unsigned long long)o->sp[0].ring_hist[0].n);
    grains_sample_view_free(&o->view);
    for (int r = 0; r < 2; ++r) {
        grains_velocity_obs_free(&o->vel[r]);
        grains_spatial_obs_free(&o->sp[r]);
        grains_neighbour_obs_free(&o->n6[r]);
        grains_cluster_obs_free(&o->cl[r]);
    }
}

/* circle box, heated wall, a clustered centre (eta = 0.6) sampled every 0.02 */
static void view_matches_in_circle_box(void **state)
{
    (void)state;
    grains_sim_config cfg = {.n = 350, .phi = 0.05, .eta = 0.6, .box = GRAINS_BOX_CIRCLE, .size = 1.0, .tc = 1e-5,
                             .init_temperature = 1.0, .sample_dt = 0.02, .seed = 21};
    grains_sim sim;
    char err[256];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    grains_wall_state wall;
    grains_wall_init(&wall, GRAINS_WALL_HEATED, GRAINS_WALL_KICK_NORMAL, 1.0, 21, "drive");
    grains_sim_set_wall_rule(&sim, grains_wall_rule_of(&wall));
    assert_int_equal(grains_sim_advance(&sim, 20000, INFINITY), GRAINS_DONE);
    observer_pairs o;
    attach_pairs(&o, &sim);
    assert_int_equal(grains_sim_advance(&sim, 40000, INFINITY), GRAINS_DONE);
    assert_false(sim.frame_moved);
    check_pairs(&o, &sim);
    grains_sim_free(&sim);
}

/* periodic box, central-disc: a sample at every heating step, and the co-moving frame
 * moves (lab positions are the frame's displacement added and wrapped) */
static void view_matches_with_moving_frame(void **state)
{
    (void)state;
    grains_sim_config cfg = {.n = 350, .phi = 0.05, .eta = 0.8, .box = GRAINS_BOX_PERIODIC, .size = 2.0, .tc = 1e-5,
                             .init_temperature = 0.05, .seed = 22, .cell_occupancy = 0.3};
    grains_sim sim;
    char err[256];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    grains_drive_state d;
    assert_int_equal(grains_drive_init(&d, GRAINS_DRIVE_CENTRAL_DISC, 1.0, 1e-3, 0.5, 22, sim.n), 0);
    grains_sim_set_driver(&sim, grains_drive_driver(&d));
    assert_int_equal(grains_sim_advance(&sim, 3000, INFINITY), GRAINS_DONE);
    observer_pairs o;
    attach_pairs(&o, &sim);
    assert_int_equal(grains_sim_advance(&sim, 6000, INFINITY), GRAINS_DONE);
    assert_true(sim.frame_moved);
    check_pairs(&o, &sim);
    grains_drive_free(&d);
    grains_sim_free(&sim);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(add_array_matches_single_adds),
        cmocka_unit_test(view_matches_in_circle_box),
        cmocka_unit_test(view_matches_with_moving_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
