/* The floor of a uniform heating step: what issue 12 says a step should cost little
 * more than, "drawing the kicks and moving the disks". Per step, for N disks: the 2N
 * centred random numbers of the drive's stream (grains_rng_centered_fill, the same call
 * the drive makes), w = v + sqrt(h dt) f and the mean of w, v = w - mean, and a free
 * flight x += v dt wrapped into the periodic box. No collision, no prediction, no
 * calendar. Beside it, in the same process and alternating with it (so both see the same
 * machine), the engine's real uniform step at the same parameters (as bench_heating:
 * the paper's N = 350, phi = 0.02, eta = 0.4, the default dt; and N = 350 at
 * uniform_phi's dt = 0.0044, bench_workload's uniform case). The ratio real / floor
 * says how far the step is from the cost of its kicks.
 * usage: bench_kick_floor [OUTPUT.tsv] [--quick] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "grains/drivers.h"
#include "grains/rng.h"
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

typedef struct floor_disk {
    double x, y, vx, vy;
} floor_disk;

/* steps floor steps on n disks; returns the seconds taken */
static double floor_steps(floor_disk *disk, double *f, int32_t n, double amp, double dt, double size,
                          grains_rng *rng, int steps)
{
    double t0 = now_seconds();
    for (int s = 0; s < steps; ++s) {
        grains_rng_centered_fill(rng, f, 2 * (size_t)n);
        double mx = 0.0, my = 0.0;
        for (int32_t i = 0; i < n; ++i) {
            f[2 * i] = disk[i].vx + amp * f[2 * i];
            f[2 * i + 1] = disk[i].vy + amp * f[2 * i + 1];
            mx += f[2 * i];
            my += f[2 * i + 1];
        }
        mx /= n;
        my /= n;
        for (int32_t i = 0; i < n; ++i) {
            disk[i].vx = f[2 * i] - mx;
            disk[i].vy = f[2 * i + 1] - my;
            double x = disk[i].x + disk[i].vx * dt, y = disk[i].y + disk[i].vy * dt;
            disk[i].x = x - size * floor(x / size);
            disk[i].y = y - size * floor(y / size);
        }
    }
    return now_seconds() - t0;
}

int main(int argc, char **argv)
{
    const char *out = NULL;
    int quick = 0;
    bench_args b = {"bench_kick_floor", "bench_kick_floor [OUTPUT.tsv] [--quick]\n"
                    "  (default OUTPUT bench_kick_floor.tsv)", -1};
    for (int k = 1; k < argc && b.status < 0; ++k) {
        if (!strcmp(argv[k], "--quick")) quick = 1;
        else bench_other(&b, argv[k], &out);
    }
    if (b.status >= 0) return b.status;
    if (!out) out = "bench_kick_floor.tsv";
    FILE *file = fopen(out, "w");
    if (!file) { perror(out); return 1; }
    /* the default dt at N = 350 and 10^4 (bench_heating's), and uniform_phi's dt = 0.0044
     * at N = 350 (bench_workload's uniform case, ~1.45 collisions per step) */
    const int64_t ns[] = {350, 10000, 350};
    const double dts[] = {0.0, 0.0, 0.0044};
    printf("%-8s %-12s %-18s %-18s %-10s %s\n", "N", "dt", "floor steps/s", "real steps/s", "real/floor",
           "floor ns/disk");
    fprintf(file, "# N\tdt\tfloor_steps_per_second\treal_steps_per_second\treal_over_floor\tfloor_ns_per_disk\n");
    for (int c = 0; c < 3; ++c) {
        grains_run_params p;
        grains_sim sim;
        grains_drive_state d;
        if (bench_uniform_init(&sim, &d, &p, ns[c], dts[c], 0.0) != 0) return 1;

        const int32_t n = sim.n;
        floor_disk *disk = malloc((size_t)n * sizeof *disk);
        double *f = malloc(2 * (size_t)n * sizeof *f);
        if (!disk || !f) { fprintf(stderr, "out of memory\n"); return 1; }
        for (int32_t i = 0; i < n; ++i) {
            grains_vec2 x = grains_sim_position(&sim, i);
            disk[i] = (floor_disk){x.x, x.y, sim.p[i].vx, sim.p[i].vy};
        }
        grains_rng rng;
        grains_rng_init(&rng, 1, "floor");
        const double amp = sqrt(p.h * p.dt);
        const int steps = n > 1000 ? (quick ? 20 : 200) : (quick ? 2000 : 20000); /* per round */
        double floor_s = 0.0, real_s = 0.0;
        uint64_t real_steps = 0;
        for (int round = 0; round < 5; ++round) { /* alternate, so both see the same machine */
            floor_s += floor_steps(disk, f, n, amp, p.dt, sim.size, &rng, steps);
            uint64_t s0 = sim.driver_events;
            double t0 = now_seconds();
            grains_sim_advance(&sim, UINT64_MAX, sim.time + steps * p.dt);
            real_s += now_seconds() - t0;
            real_steps += sim.driver_events - s0;
        }
        double fsps = 5.0 * steps / floor_s, rsps = (double)real_steps / real_s;
        printf("%-8d %-12.4g %-18.4g %-18.4g %-10.3g %.3g\n", n, p.dt, fsps, rsps, fsps / rsps,
               1e9 / (fsps * n));
        fprintf(file, "%d\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\n", n, p.dt, fsps, rsps, fsps / rsps, 1e9 / (fsps * n));
        double check = 0.0; /* keep the floor's work observable */
        for (int32_t i = 0; i < n; ++i) check += disk[i].x + disk[i].vy;
        if (!isfinite(check)) fprintf(stderr, "floor state not finite\n");
        free(disk);
        free(f);
        grains_drive_free(&d);
        grains_sim_free(&sim);
    }
    fclose(file);
    printf("written to %s\n", out);
    return 0;
}
