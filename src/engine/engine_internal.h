/* What the engine's own files share and nobody else calls (private: not under
 * include/). sim.c owns the cell list; init.c places the disks into it. */
#ifndef GRAINS_ENGINE_INTERNAL_H
#define GRAINS_ENGINE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "grains/sim.h"
#include "grains/vec2.h"

/* ---- shared helpers ---- */

static inline grains_vec2 position_at(const grains_particle *p, double t)
{
    double dt = t - p->t;
    return vec2(p->x + p->vx * dt, p->y + p->vy * dt);
}

static inline grains_vec2 minimum_image(const grains_sim *sim, grains_vec2 d)
{
    if (sim->box == GRAINS_BOX_PERIODIC) {
        double L = sim->size, h = 0.5 * sim->size;
        if (d.x > h) d.x -= L; else if (d.x < -h) d.x += L;
        if (d.y > h) d.y -= L; else if (d.y < -h) d.y += L;
    }
    return d;
}

/* Bring disk i's clock to the current time. */
static inline void advance_particle(grains_sim *sim, grains_particle *p)
{
    double dt = sim->time - p->t;
    p->x += p->vx * dt;
    p->y += p->vy * dt;
    p->t = sim->time;
}

static inline double particle_key(const grains_sim *sim, int32_t i)
{
    double pair = sim->p[i].pair_time, local = sim->loc[i].local_time;
    return pair < local ? pair : local;
}

static inline void schedule(grains_sim *sim, int32_t i)
{
    grains_calendar_update(&sim->calendar, i, particle_key(sim, i));
}

/* Cell coordinates of cell c (one integer division for both). */
static inline void cell_xy(const grains_sim *sim, int32_t c, int32_t *cx, int32_t *cy)
{
    int32_t m = sim->cells_per_side;
    *cy = c / m;
    *cx = c - *cy * m;
}

/* Cell (x, y) wrapped into the box with the image shift, or -1 outside the circle box's grid. */
static inline int32_t wrap_cell(const grains_sim *sim, int32_t x, int32_t y, double *sx, double *sy)
{
    const int32_t m = sim->cells_per_side;
    const double L = sim->size;
    *sx = *sy = 0.0;
    if (sim->box == GRAINS_BOX_PERIODIC) {
        if (x < 0) { x += m; *sx = L; } else if (x >= m) { x -= m; *sx = -L; }
        if (y < 0) { y += m; *sy = L; } else if (y >= m) { y -= m; *sy = -L; }
    } else if (x < 0 || x >= m || y < 0 || y >= m) return -1;
    return x + y * m;
}

/* The speed bound (sim->speed2_bound): raised at a velocity change of one disk. */
static inline void raise_speed_bound(grains_sim *sim, double vx, double vy)
{
    double s = vx * vx + vy * vy;
    sim->speed2_bound = s > sim->speed2_bound ? s : sim->speed2_bound;
}

/* ---- the cell list (sim.c) ---- */

/* Cell index of a position (used when placing disks; afterwards cells change only at
 * crossing events, so round-off can never put a disk in two cells). */
int32_t grains_sim_cell_of(const grains_sim *sim, double x, double y);
/* Put disk i into cell c (a free slot, else the cell's overflow list); take it out of
 * its cell (the slots stay packed). */
void grains_sim_cell_insert(grains_sim *sim, int32_t i, int32_t c);
void grains_sim_cell_remove(grains_sim *sim, int32_t i);
/* Empty every cell. */
void grains_sim_clear_cells(grains_sim *sim);

/* d wrapped to its minimum image in a periodic length L: into [-L/2, L/2] for |d| < L
 * (the neighbour lists' pair separations, the heated disc's cells about its centre). */
static inline double grains_minimum_image(double d, double L)
{
    if (d > 0.5 * L) d -= L;
    else if (d < -0.5 * L) d += L;
    return d;
}

/* ---- predictions (predict.c, predict_reach.c) ---- */

/* Disk i's local event (cell crossing, wall contact) up to the horizon, disk in cell (cx, cy). */
void grains_engine_predict_local(grains_sim *sim, int32_t i, int32_t cx, int32_t cy);
/* Disk i's pair events against its 3x3 cells (or its neighbour list) except `exclude`,
 * and its local event; its calendar key updated. */
void grains_engine_predict_full(grains_sim *sim, int32_t i, int32_t exclude);
/* Disk i's pair prediction (in cell (cx, cy)) against every disk in the cells
 * [cx+dx0, cx+dx1] x [cy+dy0, cy+dy1] except i and `exclude`, kept if earlier. */
void grains_engine_scan_cells(grains_sim *sim, int32_t i, int32_t exclude, int32_t cx, int32_t cy, int dx0, int dx1,
                              int dy0, int dy1);
/* The driver event's dirty disks predicted (a driver that keeps the others' predictions). */
void grains_engine_predict_kicked_disks(grains_sim *sim);
/* After a Galilean shift (grains_sim_shift_velocity): the dirty disks' full predictions,
 * every disk's local event (velocity.c). */
void grains_engine_repredict_after_shift(grains_sim *sim);

/* ---- initial placement (init.c) ---- */

/* Place sim->n disks without overlap: random sequential insertion, or a triangular
 * lattice when that cannot find room. Returns 0, or -1 with a message naming phi. */
int grains_place_disks(grains_sim *sim, char *err, size_t errlen);

#endif
