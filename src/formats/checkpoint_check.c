/* Consistency checks of an engine state read back from a checkpoint: a damaged or
 * hand-made file must be refused with a message, never crash or hang the engine
 * (found by fuzz/fuzz_checkpoint.c: a cell list with a cycle looped for ever, an
 * out-of-range index wrote outside the arrays). Every bound here is one the engine
 * itself keeps (sim.c, init.c); the loose tolerances only absorb round-off. */
#include "grains/checkpoint.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define MAX_DISKS 100000000 /* the largest n of grains_run_param_table */
#define MAX_CELLS_PER_SIDE 4096 /* setup_cells' bound */

static int fail(char *err, size_t errlen, const char *what)
{
    snprintf(err, errlen, "checkpoint: damaged engine state (%s)", what);
    return -1;
}

int grains_sim_check_scalars(const grains_sim *sim, char *err, size_t errlen)
{
    if (sim->n < 2 || sim->n > MAX_DISKS) return fail(err, errlen, "number of disks");
    if (sim->box != GRAINS_BOX_PERIODIC && sim->box != GRAINS_BOX_CIRCLE) return fail(err, errlen, "box kind");
    if (!(sim->radius > 0.0) || !isfinite(sim->radius) || sim->diameter != 2.0 * sim->radius)
        return fail(err, errlen, "disk radius");
    if (sim->n1 < 1 || sim->n1 > sim->n || sim->mixture != (sim->n1 < sim->n) || !(sim->radius1 > 0.0) ||
        !(sim->radius2 > 0.0) || sim->radius != (sim->radius1 > sim->radius2 ? sim->radius1 : sim->radius2) ||
        !(sim->mass2 > 0.0) || !isfinite(sim->mass2) ||
        (!sim->mixture && (sim->radius1 != sim->radius || sim->radius2 != sim->radius || sim->mass2 != 1.0)))
        return fail(err, errlen, "species");
    if (!(sim->eta >= 0.0 && sim->eta <= 1.0) || !(sim->tc >= 0.0) || !isfinite(sim->tc))
        return fail(err, errlen, "eta or tc");
    if (!(sim->size > 0.0) || !isfinite(sim->size) || sim->wall_radius != sim->size - sim->radius ||
        !(sim->wall_radius > 0.0))
        return fail(err, errlen, "box size");
    int32_t m = sim->cells_per_side;
    double extent = sim->box == GRAINS_BOX_PERIODIC ? sim->size : 2.0 * sim->size;
    if (m < (sim->box == GRAINS_BOX_PERIODIC ? 4 : 1) || m > MAX_CELLS_PER_SIDE || sim->cell_width != extent / m ||
        !(sim->cell_width >= sim->diameter) ||
        sim->cell_origin != (sim->box == GRAINS_BOX_PERIODIC ? 0.0 : -sim->size))
        return fail(err, errlen, "cell grid");
    if (!(sim->time >= 0.0) || !isfinite(sim->time) || isnan(sim->horizon) || !(sim->sample_dt >= 0.0) ||
        isnan(sim->next_sample_time) || isnan(sim->next_driver_time))
        return fail(err, errlen, "clock");
    if (sim->guard_window < 1) return fail(err, errlen, "collapse guard");
    if ((sim->nbr_active != 0 && sim->nbr_active != 1) ||
        (sim->nbr_active && (sim->box != GRAINS_BOX_PERIODIC || !(sim->horizon < INFINITY))))
        return fail(err, errlen, "neighbour lists");
    if ((sim->frame_moved != 0 && sim->frame_moved != 1) ||
        !isfinite(sim->frame_u.x) || !isfinite(sim->frame_u.y) || !(sim->frame_t >= 0.0 && sim->frame_t <= sim->time) ||
        !(sim->frame_x.x >= 0.0 && sim->frame_x.x < sim->size) || !(sim->frame_x.y >= 0.0 && sim->frame_x.y < sim->size) ||
        (sim->frame_moved && sim->box != GRAINS_BOX_PERIODIC))
        return fail(err, errlen, "co-moving frame");
    return 0;
}

/* Position of disk p at its own clock lies in cell c (up to round-off). */
static int in_cell(const grains_sim *sim, const grains_particle *p, int32_t c)
{
    int32_t m = sim->cells_per_side;
    double w = sim->cell_width, slack = 1e-6 * w;
    double lo_x = sim->cell_origin + (c % m) * w, lo_y = sim->cell_origin + (c / m) * w;
    return p->x >= lo_x - slack && p->x <= lo_x + w + slack && p->y >= lo_y - slack && p->y <= lo_y + w + slack;
}

int grains_sim_check_state(const grains_sim *sim, char *err, size_t errlen)
{
    if (grains_sim_check_scalars(sim, err, errlen) != 0) return -1;
    int32_t n = sim->n;
    size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    for (int32_t i = 0; i < n; ++i) {
        const grains_particle *p = &sim->p[i];
        const grains_particle_local *l = &sim->loc[i];
        if (!isfinite(p->x) || !isfinite(p->y) || !isfinite(p->vx) || !isfinite(p->vy) || !isfinite(p->t) ||
            !(p->t <= sim->time) || isnan(p->pair_time))
            return fail(err, errlen, "disk position, velocity or clock");
        if (p->partner < -1 || p->partner >= n || p->partner == i || p->cell_next < -1 || p->cell_next >= n)
            return fail(err, errlen, "disk links");
        if (l->cell < 0 || (size_t)l->cell >= ncells || isnan(l->local_time) || isnan(l->last_collision) ||
            l->local_kind < GRAINS_LOCAL_NONE || l->local_kind > GRAINS_LOCAL_WALL ||
            (l->local_kind == GRAINS_LOCAL_WALL && sim->box != GRAINS_BOX_CIRCLE))
            return fail(err, errlen, "disk cell or next local event");
        if (!in_cell(sim, p, l->cell)) return fail(err, errlen, "disk outside its cell");
        double key = sim->calendar.key[i];
        if (!(key >= 0.0)) return fail(err, errlen, "event calendar");
    }
    /* every disk in exactly one cell, the one it names, and each list as long as its count */
    uint8_t *seen = calloc((size_t)(uint32_t)n, 1);
    if (!seen) return fail(err, errlen, "out of memory");
    int rc = 0;
    int64_t total = 0;
    for (size_t c = 0; c < ncells && !rc; ++c) {
        const grains_cell *cell = &sim->cells[c];
        if (cell->count < 0 || cell->count > n) { rc = -1; break; }
        int32_t in_slots = cell->count < GRAINS_CELL_SLOTS ? cell->count : GRAINS_CELL_SLOTS;
        for (int32_t s = in_slots; s < GRAINS_CELL_SLOTS; ++s)
            if (cell->slot[s] != -1) rc = -1;
        if ((cell->count <= GRAINS_CELL_SLOTS) != (cell->overflow == -1)) rc = -1;
        int32_t j = -1;
        for (int32_t k = 0; k < cell->count && !rc; ++k) {
            j = k < GRAINS_CELL_SLOTS ? cell->slot[k] : (k == GRAINS_CELL_SLOTS ? cell->overflow : sim->p[j].cell_next);
            if (j < 0 || j >= n || seen[j] || (size_t)sim->loc[j].cell != c) rc = -1;
            else seen[j] = 1;
        }
        if (!rc && cell->count > GRAINS_CELL_SLOTS && sim->p[j].cell_next != -1) rc = -1;
        total += cell->count;
    }
    free(seen);
    if (rc || total != n) return fail(err, errlen, "cell list");
    if (grains_sim_count_overlaps_fast(sim) != 0) return fail(err, errlen, "overlapping disks");
    return 0;
}
