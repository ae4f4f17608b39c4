/* Engine benchmark: collisions per second and bytes per disk for an elastic
 * periodic gas at phi = 0.05 and 0.3, N = 10^3 ... 10^6 (one core).
 * usage: bench_engine [OUTPUT.tsv] [--quick] [--occupancy=X] [--case=PHI,N]
 *   (default output bench_engine.tsv; --case runs that one case only, for interleaved
 *   comparisons of two builds: bench/compare.sh)
 * Goal (issue 2): >= 3e6 collisions/s at N = 10^4, phi = 0.05; a drop of at most 30%
 * from N = 10^3 to 10^6; at most 200 bytes per disk. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "grains/sim.h"

#include "bench_args.h"

/* CPU time of this process, not wall time: on a shared machine, time slices given to
 * other processes would otherwise count against the engine (one core, one thread). */
static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double bytes_per_disk(const grains_sim *sim)
{
    double cells = (double)sim->cells_per_side * sim->cells_per_side * sizeof *sim->cells;
    double per = sizeof(grains_particle) + sizeof(grains_particle_local) + sizeof(int32_t) + 1 /* dirty list */;
    double calendar = (double)grains_calendar_bytes(&sim->calendar);
    return per + (cells + calendar) / sim->n;
}

int main(int argc, char **argv)
{
    const char *out = NULL;
    int quick = 0;
    double occupancy = 0.0, only_phi = 0.0;
    long only_n = 0;
    bench_args b = {"bench_engine", "bench_engine [OUTPUT.tsv] [--quick] [--occupancy=X] [--case=PHI,N]\n"
                    "  (default OUTPUT bench_engine.tsv; --case runs that case only: bench/compare.sh)", -1};
    for (int k = 1; k < argc && b.status < 0; ++k) {
        char tail;
        if (!strcmp(argv[k], "--quick")) quick = 1;
        else if (!strncmp(argv[k], "--case=", 7)) {
            if (sscanf(argv[k] + 7, "%lf,%ld%c", &only_phi, &only_n, &tail) != 2 || !(only_phi > 0.0 && only_phi < 1.0) ||
                only_n < 2 || only_n > 100000000) {
                fprintf(stderr, "bench_engine: --case=PHI,N expected, got '%s'\n", argv[k] + 7);
                return 2;
            }
        }
        else if (!bench_number(&b, argv[k], "--occupancy=", 0.0, 1e3, &occupancy)) bench_other(&b, argv[k], &out);
    }
    if (b.status >= 0) return b.status;
    if (!out) out = "bench_engine.tsv";
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 1; }
    double phis[] = {0.05, 0.3};
    int32_t ns[] = {1000, 10000, 100000, 1000000};
    int nn = quick ? 2 : 4, nphi = 2;
    if (only_n > 0) {
        phis[0] = only_phi;
        ns[0] = (int32_t)only_n;
        nn = nphi = 1;
    }
    printf("%-6s %-9s %-14s %-14s %-10s %-8s\n", "phi", "N", "collisions/s", "events/s", "bytes/disk", "seconds");
    fprintf(f, "# phi\tN\tcollisions_per_second\tevents_per_second\tbytes_per_disk\tseconds\n");
    for (int a = 0; a < nphi; ++a)
        for (int b = 0; b < nn; ++b) {
            grains_sim_config cfg = {.n = ns[b], .phi = phis[a], .eta = 1.0, .box = GRAINS_BOX_PERIODIC,
                                     .size = 2.0, .init_temperature = 1.0, .sample_dt = 0.0, .seed = 1,
                                     .cell_occupancy = occupancy};
            grains_sim sim;
            char err[512];
            if (grains_sim_init(&sim, &cfg, err, sizeof err) != 0) { fprintf(stderr, "%s\n", err); return 1; }
            /* melt the start (uniform velocities, random or lattice positions) */
            grains_sim_advance(&sim, (uint64_t)sim.n * 2, INFINITY);
            uint64_t target = (uint64_t)fmax(quick ? 5e5 : 3e6, 3.0 * sim.n);
            uint64_t c0 = sim.collisions, e0 = sim.events;
            double t0 = now_seconds();
            grains_sim_advance(&sim, c0 + target, INFINITY);
            double wall = now_seconds() - t0;
            double cps = (double)(sim.collisions - c0) / wall, eps = (double)(sim.events - e0) / wall;
            printf("%-6g %-9d %-14.4g %-14.4g %-10.1f %-8.2f\n", phis[a], ns[b], cps, eps, bytes_per_disk(&sim), wall);
            fprintf(f, "%g\t%d\t%.6g\t%.6g\t%.1f\t%.3f\n", phis[a], ns[b], cps, eps, bytes_per_disk(&sim), wall);
            fflush(stdout);
            grains_sim_free(&sim);
        }
    fclose(f);
    printf("written to %s\n", out);
    return 0;
}
