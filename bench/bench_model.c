/* Benchmark of the mean-field model's inner loop (not a test).
 *
 *   build/bench_model [COLLISIONS]   (collisions per particle, default 1e5, less for slow cases)
 *
 * For N = 500 and several (kernel, eta, H, C) it runs the bare stepping loop
 * (grains_model_advance, no sampling) and a full replica run with sampling
 * (grains_model_run), and prints collisions per second on one core. The goal
 * of issue 5 is >= 5e7 collisions/s for the maxwell kernel at N = 500. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "grains/model.h"

#include "bench_args.h"

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct bench_case {
    const char *label;
    int kernel;
    double eta;
    int64_t heatings, collisions;
} bench_case;

int main(int argc, char **argv)
{
    double per_particle = 1e5;
    bench_args b = {"bench_model", "bench_model [COLLISIONS]   (collisions per particle per case, default 1e5)", -1};
    const char *count = NULL;
    for (int k = 1; k < argc && b.status < 0; ++k) bench_other(&b, argv[k], &count);
    if (b.status < 0 && count) {
        char *end;
        per_particle = strtod(count, &end);
        if (end == count || *end || !(per_particle >= 1.0 && per_particle <= 1e12)) {
            fprintf(stderr, "bench_model: COLLISIONS wants a number in [1, 1e12], got '%s'\n", count);
            bench_usage(&b, stderr);
            b.status = 2;
        }
    }
    if (b.status >= 0) return b.status;
    const bench_case cases[] = {
        {"maxwell eta=1 H=0 C=1 (collisions only)", GRAINS_MODEL_KERNEL_MAXWELL, 1.0, 0, 1},
        {"maxwell eta=0.4 H=1 C=20 (q=0.025)", GRAINS_MODEL_KERNEL_MAXWELL, 0.4, 1, 20},
        {"maxwell eta=0.4 H=1 C=1 (q=0.5)", GRAINS_MODEL_KERNEL_MAXWELL, 0.4, 1, 1},
        {"maxwell eta=0.4 H=100 C=1 (q=50)", GRAINS_MODEL_KERNEL_MAXWELL, 0.4, 100, 1},
        {"hard-disk eta=0.4 H=1 C=20 (q=0.025)", GRAINS_MODEL_KERNEL_HARD_DISK, 0.4, 1, 20},
        {"hard-disk eta=0.4 H=1 C=1 (q=0.5)", GRAINS_MODEL_KERNEL_HARD_DISK, 0.4, 1, 1},
    };
    printf("N = 500, up to %.3g collisions per particle per case, one core\n", per_particle);
    printf("%-42s %14s %14s %14s\n", "case", "loop coll/s", "loop events/s", "run coll/s");
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        const bench_case *c = &cases[k];
        grains_model_params p;
        char err[GRAINS_ERR_LEN];
        if (grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        p.n = 500;
        p.eta = c->eta;
        p.kernel = c->kernel;
        p.heatings = c->heatings;
        p.collisions = c->collisions;
        p.equilibrate = 100;
        /* heatings dominate the cost at large q and the hard-disk kernel
         * rejects most candidates: shorter runs there */
        double length = per_particle / (1.0 + (double)c->heatings / (double)c->collisions);
        if (c->kernel == GRAINS_MODEL_KERNEL_HARD_DISK) length /= 10.0;
        p.measure = length;
        p.sample_every = 5;
        if (grains_model_resolve(&p, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        grains_model m;
        if (grains_model_init(&m, &p, 42) != 0) return 1;
        grains_model_advance(&m, grains_model_steps_for(&p, p.equilibrate));
        uint64_t steps = grains_model_steps_for(&p, length);
        uint64_t c0 = m.collisions, h0 = m.heatings;
        double t0 = now_seconds();
        grains_model_advance(&m, steps);
        double t = now_seconds() - t0;
        double coll = (double)(m.collisions - c0), heat = (double)(m.heatings - h0);
        grains_model_free(&m);

        grains_model_result res = {0};
        if (grains_model_run(&p, 42, NAN, &res, NULL, NULL) != 0) return 1;
        double run_rate = (double)res.collisions / res.seconds;
        grains_histogram_free(&res.hist);
        printf("%-42s %14.4g %14.4g %14.4g\n", c->label, coll / t, (coll + heat) / t, run_rate);
    }
    return 0;
}
