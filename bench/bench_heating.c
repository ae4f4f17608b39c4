/* Heating-step cost: uniform heating (every disk kicked every dt, then the
 * centre-of-mass velocity removed, then every prediction rebuilt) at the paper's
 * N = 350 and at N = 10^4, 10^5; phi = 0.02, eta = 0.4, dt chosen like the default
 * (about half a collision in the whole system per step).
 * usage: bench_heating [OUTPUT.tsv] [--quick] [--occupancy=X] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "grains/drivers.h"
#include "grains/run.h"
#include "grains/sim.h"

#include "bench_args.h"
#include "bench_uniform.h"

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *out = NULL;
    int quick = 0;
    double occupancy = 0.0; /* 0: the run default (cell_occupancy = auto) */
    bench_args b = {"bench_heating", "bench_heating [OUTPUT.tsv] [--quick] [--occupancy=X]\n"
                    "  (default OUTPUT bench_heating.tsv)", -1};
    for (int k = 1; k < argc && b.status < 0; ++k) {
        if (!strcmp(argv[k], "--quick")) quick = 1;
        else if (!bench_number(&b, argv[k], "--occupancy=", 0.0, 1e3, &occupancy)) bench_other(&b, argv[k], &out);
    }
    if (b.status >= 0) return b.status;
    if (!out) out = "bench_heating.tsv";
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 1; }
    const int64_t ns[] = {350, 10000, 100000};
    printf("%-8s %-12s %-16s %-14s %-16s %-6s\n", "N", "dt", "heating steps/s", "collisions/s", "disk-kicks/s", "q");
    fprintf(f, "# N\tdt\theating_steps_per_second\tcollisions_per_second\tdisk_kicks_per_second\tq\n");
    for (int b = 0; b < (quick ? 2 : 3); ++b) {
        grains_run_params p;
        grains_sim sim;
        grains_drive_state d;
        if (bench_uniform_init(&sim, &d, &p, ns[b], 0.0, occupancy) != 0) return 1;
        double steps = quick ? 200 : 2000;
        if (sim.n >= 100000) steps /= 10;
        uint64_t s0 = sim.driver_events, c0 = sim.collisions, h0 = sim.heatings;
        double t0 = now_seconds();
        grains_sim_advance(&sim, UINT64_MAX, sim.time + steps * p.dt);
        double wall = now_seconds() - t0;
        double sps = (double)(sim.driver_events - s0) / wall, cps = (double)(sim.collisions - c0) / wall;
        double q = (double)(sim.heatings - h0) / (2.0 * (double)(sim.collisions - c0));
        printf("%-8lld %-12.4g %-16.4g %-14.4g %-16.4g %-6.3g\n", (long long)p.n, p.dt, sps, cps, sps * sim.n, q);
        fprintf(f, "%lld\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\n", (long long)p.n, p.dt, sps, cps, sps * sim.n, q);
        grains_drive_free(&d);
        grains_sim_free(&sim);
    }
    fclose(f);
    printf("written to %s\n", out);
    return 0;
}
