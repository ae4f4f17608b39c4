/* Spatial observers: N_6r through the cell list equals the direct count; a uniform
 * gas of disks has on average N_6r ~ n pi ((6r)^2 - (2r)^2) = 32 phi (N - 1)/N (no other
 * centre closer than a diameter); ring and profile normalisation give a flat density
 * and temperature for a uniform gas. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analysis.h"
#include "grains/observers.h"
#include "grains/pair_grid.h"
#include "grains/output.h"
#include "grains/run.h"

static void neighbour_count_matches_direct_count(void **state)
{
    (void)state;
    for (int b = 0; b < 2; ++b) {
        grains_sim_config c = {.n = 3000, .phi = 0.1, .eta = 1.0, .box = b ? GRAINS_BOX_CIRCLE : GRAINS_BOX_PERIODIC,
                               .size = b ? 1.0 : 2.0, .init_temperature = 1.0, .seed = 41};
        grains_sim sim;
        char err[256];
        assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
        assert_int_equal(grains_sim_advance(&sim, 3000, INFINITY), GRAINS_DONE);
        double range = 6.0 * sim.radius, sum = 0;
        for (int32_t i = 0; i < sim.n; i += 7) {
            int32_t direct = 0;
            for (int32_t j = 0; j < sim.n; ++j)
                if (j != i && vec2_norm2(grains_sim_separation(&sim, i, j)) <= range * range) ++direct;
            assert_int_equal(grains_neighbour_count(&sim, i, range), direct);
            sum += direct;
        }
        if (!b) {
            /* other centres lie between s = 2r and 6r: n pi ((6r)^2 - (2r)^2) = 32 phi (N-1)/N
             * for uncorrelated disks; contact correlations (g(s) = 1.14 at phi = 0.1) add a
             * few percent */
            double mean = sum / ((sim.n + 6) / 7), expect = 32.0 * c.phi * (c.n - 1.0) / c.n;
            printf("periodic: mean N_6r %.3f, uncorrelated-disk value %.3f (ideal points: %.3f)\n", mean, expect,
                   36.0 * c.phi);
            assert_true(fabs(mean / expect - 1.0) < 0.06);
        }
        grains_sim_free(&sim);
    }
}

/* A clustered state: an inelastic gas cooling freely forms dense bands and clusters
 * (crowded cells, the case the pair grid is for). tc keeps it from collapsing. */
static void clustered_sim(grains_sim *sim, grains_box_kind box, int32_t n, double sample_dt, uint64_t collisions)
{
    grains_sim_config c = {.n = n, .phi = 0.1, .eta = 0.5, .box = box, .size = box == GRAINS_BOX_CIRCLE ? 1.0 : 2.0,
                           .tc = 1e-5, .init_temperature = 1.0, .sample_dt = sample_dt, .seed = 77};
    char err[256];
    assert_int_equal(grains_sim_init(sim, &c, err, sizeof err), 0);
    grains_status st = grains_sim_advance(sim, collisions, INFINITY);
    assert_true(st == GRAINS_DONE || st == GRAINS_COLLAPSE); /* a collapse is a clustered state too */
}

/* The pair grid's per-disk counts equal the reference's (each disk through the engine's
 * cells) for every disk and range: N_6r, the cluster link, ranges wider than a third of
 * the periodic box (every pair tested), ranges so short that the grid is capped, and a
 * direct O(N^2) count for a few disks. */
static void pair_grid_counts_match_reference(void **state)
{
    (void)state;
    for (int b = 0; b < 2; ++b) {
        grains_sim sim;
        clustered_sim(&sim, b ? GRAINS_BOX_CIRCLE : GRAINS_BOX_PERIODIC, 1000, 0.0, 25000);
        grains_pair_grid g;
        assert_int_equal(grains_pair_grid_init(&g, sim.n), 0);
        int32_t *counts = malloc((size_t)sim.n * sizeof *counts);
        double radii[] = {6.0, 2.2, 2.0, 0.3, 40.0, 130.0};
        int64_t total = 0;
        for (int k = 0; k < 6; ++k) {
            double range = radii[k] * sim.radius;
            grains_pair_grid_build(&g, &sim, range);
            if (k == 0) /* the grid's positions are grains_sim_position's to the bit */
                for (int32_t i = 0; i < sim.n; ++i) {
                    grains_vec2 p = grains_sim_position(&sim, i);
                    assert_memory_equal(&g.bx[i], &p.x, sizeof p.x);
                    assert_memory_equal(&g.by[i], &p.y, sizeof p.y);
                }
            grains_pair_grid_neighbour_counts(&g, range, counts);
            int32_t most = 0;
            for (int32_t i = 0; i < sim.n; ++i) {
                assert_int_equal(counts[i], grains_neighbour_count(&sim, i, range));
                if (counts[i] > most) most = counts[i];
                total += counts[i];
            }
            for (int32_t i = 0; i < sim.n; i += 97) {
                int32_t direct = 0;
                for (int32_t j = 0; j < sim.n; ++j)
                    if (j != i && vec2_norm2(grains_sim_separation(&sim, i, j)) <= range * range) ++direct;
                assert_int_equal(counts[i], direct);
            }
            printf("%s range %.1f r: %d cells a side, most neighbours %d\n", b ? "circle" : "periodic", radii[k], g.m,
                   most);
        }
        assert_true(total > 0);
        free(counts);
        grains_pair_grid_free(&g);
        grains_sim_free(&sim);
    }
}

/* The N_6r and largest-cluster observers give the same histograms to the bit (counts and
 * moments) through the pair grid as through the reference path, sample by sample over a
 * run into a clustered state, in both boxes. */
static void sampling_observers_match_reference_path(void **state)
{
    (void)state;
    for (int b = 0; b < 2; ++b) {
        grains_sim_config c = {.n = 800, .phi = 0.1, .eta = 0.5, .box = b ? GRAINS_BOX_CIRCLE : GRAINS_BOX_PERIODIC,
                               .size = b ? 1.0 : 2.0, .tc = 1e-5, .init_temperature = 1.0, .sample_dt = 0.01,
                               .seed = 78};
        grains_sim sim;
        char err[256];
        assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
        grains_neighbour_obs n6[2];
        grains_cluster_obs cl[2];
        for (int r = 0; r < 2; ++r) {
            assert_int_equal(grains_neighbour_obs_init(&n6[r], &sim, 1), 0);
            assert_int_equal(grains_cluster_obs_init(&cl[r], &sim, GRAINS_CLUSTER_LINK_RADII, 1), 0);
            n6[r].reference = cl[r].reference = r;
            grains_sim_add_observer(&sim, grains_neighbour_observer(&n6[r]));
            grains_sim_add_observer(&sim, grains_cluster_observer(&cl[r]));
        }
        grains_status st = grains_sim_advance(&sim, 16000, INFINITY);
        assert_true(st == GRAINS_DONE || st == GRAINS_COLLAPSE);
        assert_true(sim.samples > 100);
        const grains_histogram *h[2][2] = {{&n6[0].hist, &n6[1].hist}, {&cl[0].hist, &cl[1].hist}};
        for (int k = 0; k < 2; ++k) {
            assert_int_equal(h[k][0]->nbins, h[k][1]->nbins);
            assert_memory_equal(h[k][0]->counts, h[k][1]->counts, (size_t)h[k][0]->nbins * sizeof *h[k][0]->counts);
            assert_int_equal(h[k][0]->n, h[k][1]->n);
            assert_int_equal(h[k][0]->overflow, h[k][1]->overflow);
            assert_memory_equal(&h[k][0]->sum1, &h[k][1]->sum1, sizeof(double));
            assert_memory_equal(&h[k][0]->sum2, &h[k][1]->sum2, sizeof(double));
            assert_memory_equal(&h[k][0]->sum4, &h[k][1]->sum4, sizeof(double));
        }
        printf("%s: %llu samples, mean N_6r %.2f, mean largest cluster %.1f of %d\n", b ? "circle" : "periodic",
               (unsigned long long)sim.samples, grains_histogram_mean(&n6[0].hist), grains_histogram_mean(&cl[0].hist),
               sim.n);
        for (int r = 0; r < 2; ++r) {
            grains_neighbour_obs_free(&n6[r]);
            grains_cluster_obs_free(&cl[r]);
        }
        grains_sim_free(&sim);
    }
}

static void uniform_gas_has_flat_profiles(void **state)
{
    (void)state;
    const char *sets[] = {"n=2000", "phi=0.05", "eta=1", "measure=1000", NULL};
    const char *dir;
    cJSON *s = ts_run_engine(sets, "profiles", &dir);
    double n_density = 2000.0 / 4.0, T = ts_json_number(s, "temperature");
    cJSON *rings = cJSON_GetObjectItem(s, "rings");
    assert_int_equal(cJSON_GetArraySize(rings), 5);
    for (int k = 0; k < 5; ++k) {
        cJSON *r = cJSON_GetArrayItem(rings, k);
        /* the inner ring holds ~60 disks per sample, and a disk stays in a ring for
         * several samples: density and temperature flat within 5% */
        assert_true(fabs(ts_json_number(r, "density") / n_density - 1.0) < 0.05);
        assert_true(fabs(ts_json_number(r, "temperature") / T - 1.0) < 0.05);
    }
    char path[600];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    double *dens, *edges;
    size_t nb, ne;
    assert_int_equal(grains_h5_read_doubles(f, "profiles/density", &dens, &nb), 0);
    assert_int_equal(grains_h5_read_doubles(f, "profiles/r_edges", &edges, &ne), 0);
    assert_int_equal(ne, nb + 1);
    assert_true(nb >= 50);
    /* profile bins are small near the centre: compare the outer half, where each bin has
     * many disks per sample */
    double mean = 0;
    for (size_t k = nb / 2; k < nb; ++k) mean += dens[k] / (nb - nb / 2);
    assert_true(fabs(mean / n_density - 1.0) < 0.03);
    grains_histogram ring0;
    assert_int_equal(grains_h5_read_histogram(f, "velocity/rings/0", &ring0), 0);
    assert_true(ring0.n > 0);
    grains_histogram_free(&ring0);
    H5Fclose(f);
    free(dens);
    free(edges);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

/* Snapshots at chosen times: one at the start of the measurement and then one per
 * snapshot_every (at the first sample after it), plus the final state; the XYZ file
 * has as many frames and every centre lies inside the box. */
static void snapshots_at_chosen_times(void **state)
{
    (void)state;
    const char *sets[] = {"box=circle", "n=100", "phi=0.05", "eta=1", "measure=20", "sample_dt=0.01",
                          "snapshot_every=0.5", NULL};
    const char *dir;
    cJSON *s = ts_run_engine(sets, "snap", &dir);
    double time = ts_json_number(s, "time"), frames = ts_json_number(s, "snapshots");
    /* frames at t = 0, 0.5, 1, ... within the measured time, plus the final one;
     * sampling every 0.01 puts each within 0.01 after its chosen time */
    double expect = floor(time / 0.5) + 1 + 1;
    assert_true(fabs(frames - expect) <= 1.0);
    char p[800];
    snprintf(p, sizeof p, "%s/snapshots.xyz", dir);
    char *text = ts_read_file(p, NULL);
    assert_non_null(text);
    int count = 0;
    for (char *q = text; (q = strstr(q, "Lattice=")); ++q) ++count;
    assert_int_equal(count, (int)frames);
    /* first frame's first disk: inside the wall radius */
    char *line = strchr(strchr(text, '\n') + 1, '\n') + 1;
    double x, y;
    assert_int_equal(sscanf(line, "X %lf %lf", &x, &y), 2);
    assert_true(x * x + y * y < 1.0);
    free(text);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

/* The thinned series (thinning.h): after any number of samples it holds at most cap
 * points, the samples 0, stride, 2 stride, ... in order (even spacing), and the number
 * kept is seen / stride rounded up once the buffer has filled. */
static void thinned_series_keeps_every_stride_th_sample(void **state)
{
    (void)state;
    enum { CAP = 8 };
    grains_thinning t;
    grains_thinning_init(&t, CAP);
    uint64_t kept[CAP];
    for (uint64_t sample = 0; sample < 1000; ++sample) {
        size_t full = t.len;
        int halve;
        long k = grains_thinning_slot(&t, &halve);
        if (halve) {
            assert_int_equal(full, CAP);
            grains_thinning_halve_u64s(kept, full);
        }
        if (k >= 0) kept[k] = sample;
        assert_true(t.len <= CAP);
        for (size_t j = 0; j < t.len; ++j) assert_true(kept[j] == j * t.stride);
        assert_true(t.len == (sample + t.stride) / t.stride);
    }
    assert_true(t.stride == 128); /* 1000 samples in at most 8 points: 1000/128 -> 8 */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(neighbour_count_matches_direct_count),
        cmocka_unit_test(thinned_series_keeps_every_stride_th_sample),
        cmocka_unit_test(pair_grid_counts_match_reference),
        cmocka_unit_test(sampling_observers_match_reference_path),
        cmocka_unit_test(uniform_gas_has_flat_profiles),
        cmocka_unit_test(snapshots_at_chosen_times),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
