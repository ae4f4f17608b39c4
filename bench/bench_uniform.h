/* The uniform heating benchmark's simulation (bench_heating, bench_kick_floor): the
 * paper's uniform driving at phi = 0.02, eta = 0.4 and the run defaults for everything
 * else (h; dt unless dt > 0; cell_occupancy unless occupancy > 0), seed 1, settled for 200 steps. */
#ifndef GRAINS_BENCH_UNIFORM_H
#define GRAINS_BENCH_UNIFORM_H

#include <stdio.h>

#include "grains/drivers.h"
#include "grains/run.h"
#include "grains/sim.h"

/* Returns 0, or prints why not and returns -1. *p gets the resolved parameters. */
static inline int bench_uniform_init(grains_sim *sim, grains_drive_state *d, grains_run_params *p, int64_t n,
                                     double dt, double occupancy)
{
    grains_run_params_defaults(p);
    p->n = n;
    p->phi = 0.02;
    p->eta = 0.4;
    p->drive = GRAINS_DRIVE_UNIFORM;
    if (dt > 0) p->dt = dt;
    char err[256];
    if (grains_run_params_resolve(p, err, sizeof err) != 0) { fprintf(stderr, "%s\n", err); return -1; }
    grains_sim_config cfg = {.n = (int32_t)p->n, .phi = p->phi, .eta = p->eta, .box = GRAINS_BOX_PERIODIC,
                             .size = p->size, .init_temperature = 0.05, .sample_dt = 0.0, .seed = 1,
                             .cell_occupancy = occupancy > 0 ? occupancy : p->cell_occupancy};
    if (grains_sim_init(sim, &cfg, err, sizeof err) != 0) { fprintf(stderr, "%s\n", err); return -1; }
    grains_drive_init(d, GRAINS_DRIVE_UNIFORM, p->h, p->dt, p->heat_radius, 1, sim->n);
    grains_sim_set_driver(sim, grains_drive_driver(d));
    grains_sim_advance(sim, UINT64_MAX, 200 * p->dt); /* settle */
    return 0;
}

#endif
