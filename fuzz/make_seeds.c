/* Writes small data.h5 seed files for fuzz_analyze (a real run's data.h5 is about
 * 400 kB, mostly 2000-bin histograms; these have the same layout with few bins).
 * Usage: make_seeds DIR (writes DIR/small.h5, DIR/n6r_only.h5, DIR/profiles_only.h5: all of them,
 * velocity and n6r, velocity and profiles; and two recipes of fuzz_analyze.c: recipe-velocity,
 * recipe-all). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <hdf5.h>

#include "grains/histogram.h"
#include "grains/datafile.h"
#include "grains/output.h"
#include "grains/run.h"

/* A histogram of a Gaussian of unit variance: each bin centre added exp(-x^2/2) * scale times. */
static void gaussian(grains_histogram *h, double lo, double hi, int64_t nbins, double scale)
{
    if (grains_histogram_init(h, lo, hi, nbins) != 0) exit(1);
    for (int64_t k = 0; k < nbins; ++k) {
        double x = lo + (hi - lo) * ((double)k + 0.5) / (double)nbins;
        long times = lround(scale * exp(-0.5 * x * x));
        for (long t = 0; t < times; ++t) grains_histogram_add(h, x);
    }
}

static void write_file(const char *dir, const char *name, int velocity, int profiles, int n6r)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    hid_t f = grains_h5_create(path);
    if (f < 0) exit(1);
    int rc = 0;
    grains_run_params p;
    grains_run_params_defaults(&p);
    p.n = 20;
    /* resolved as a run writes them ("auto" is NaN until resolved; grains analyze
     * refuses a non-finite root attribute) */
    char perr[512];
    if (grains_run_params_resolve(&p, perr, sizeof perr) != 0) {
        fprintf(stderr, "make_seeds: %s\n", perr);
        exit(1);
    }
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    rc |= grains_h5_write_params(root, "run", grains_run_param_table, &p, (uint64_t)p.seed);
    H5Gclose(root);
    grains_histogram h;
    if (velocity) {
        gaussian(&h, -6.0, 6.0, 48, 400.0);
        rc |= grains_h5_write_histogram(f, GRAINS_DF_VELOCITY_HISTOGRAM, &h);
        grains_histogram_free(&h);
        for (int k = 0; k < 5; ++k) {
            char ring[64];
            snprintf(ring, sizeof ring, GRAINS_DF_VELOCITY_RING_FMT, k);
            gaussian(&h, -6.0, 6.0, 24, 40.0 * (k + 1));
            rc |= grains_h5_write_histogram(f, ring, &h);
            grains_histogram_free(&h);
        }
    }
    if (profiles) {
        double edges[6], density[5], v2[5], obs[5];
        for (int k = 0; k <= 5; ++k) edges[k] = 0.2 * k;
        for (int k = 0; k < 5; ++k) { density[k] = 10.0 + k; v2[k] = 1.0 - 0.1 * k; obs[k] = 100.0 * (k + 1); }
        rc |= grains_h5_write_doubles(f, GRAINS_DF_PROFILES_R_EDGES, edges, 6);
        rc |= grains_h5_write_doubles(f, GRAINS_DF_PROFILES_DENSITY, density, 5);
        rc |= grains_h5_write_doubles(f, GRAINS_DF_PROFILES_V2, v2, 5);
        rc |= grains_h5_write_doubles(f, GRAINS_DF_PROFILES_COUNTS, obs, 5);
        rc |= grains_h5_write_doubles(f, GRAINS_DF_PROFILES_OBSERVATIONS, obs, 5);
    }
    if (n6r) {
        if (grains_histogram_init(&h, -0.5, 20.5, 21) != 0) exit(1);
        for (int k = 0; k < 21; ++k)
            for (int t = 0; t < 3 + (k % 5) * 4; ++t) grains_histogram_add(&h, k);
        rc |= grains_h5_write_histogram(f, GRAINS_DF_NEIGHBOURS_N6R, &h);
        grains_histogram_free(&h);
    }
    char err[512];
    if (grains_h5_commit(f, rc == 0, path, err, sizeof err) != 0) exit(1);
}

/* A recipe for fuzz_analyze (its format: fuzz_analyze.c): the parts in present (bit 0
 * the velocity histogram, 1-5 the rings, 6 the profiles, 7 n6r), each histogram a
 * Gaussian of nbins 2-byte counts, every attribute as a run writes it (flag byte 0). */
static void write_recipe(const char *dir, const char *name, unsigned present, int nbins)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f) exit(1);
    fputc((int)present, f);
    for (int part = 0; part < 8; ++part) {
        if (!(present & (1u << part))) continue;
        if (part == 6) { /* four arrays of 5 doubles */
            for (int a = 0; a < 4; ++a) {
                fputc(a == 0 ? 6 : 5, f);
                for (int k = 0; k < (a == 0 ? 6 : 5); ++k) {
                    double v = a == 0 ? 0.2 * k : 10.0 + k;
                    fwrite(&v, sizeof v, 1, f);
                }
            }
            continue;
        }
        fputc(nbins, f);
        for (int k = 0; k < nbins; ++k) {
            double x = -6.0 + 12.0 * (k + 0.5) / nbins;
            uint16_t c = (uint16_t)lround(400.0 * exp(-0.5 * x * x));
            fputc(0, f);
            fwrite(&c, sizeof c, 1, f);
        }
        for (int a = 0; a < 9; ++a) fputc(0, f);
    }
    fputc(0, f); /* size */
    fputc(0, f); /* n */
    if (fclose(f) != 0) exit(1);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_seeds DIR\n");
        return 2;
    }
    write_file(argv[1], "small.h5", 1, 1, 1);
    /* the velocity histogram is required of a grains run's data.h5 (analyze_dir.c
     * refuses a file without it): "only" is besides it */
    write_file(argv[1], "n6r_only.h5", 1, 0, 1);
    write_file(argv[1], "profiles_only.h5", 1, 1, 0);
    write_recipe(argv[1], "recipe-velocity", 1u, 40);
    write_recipe(argv[1], "recipe-all", 255u, 24);
    return 0;
}
