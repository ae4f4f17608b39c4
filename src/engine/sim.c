/* The simulation's state: set-up, the cell list, exact sums and checks. The events
 * are in events.c, the predictions in predict.c, the drivers' API in velocity.c. */
#include "grains/sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"
#include "disc_cells.h"
#include "neighbour.h"


/* The frame's displacement is common to both disks: the stored positions give the same
 * minimum image (the same bits as before the frame existed, and no wraps: the N_6r
 * observer calls this O(N^2) times per sample). */
grains_vec2 grains_sim_separation(const grains_sim *sim, int32_t i, int32_t j)
{
    return minimum_image(sim, vec2_sub(position_at(&sim->p[i], sim->time), position_at(&sim->p[j], sim->time)));
}

double grains_sim_area(const grains_sim *sim)
{
    return sim->box == GRAINS_BOX_PERIODIC ? sim->size * sim->size : GRAINS_PI * sim->size * sim->size;
}

/* ---- cell list ----------------------------------------------------------- */

void grains_sim_cell_insert(grains_sim *sim, int32_t i, int32_t c)
{
    grains_cell *cell = &sim->cells[c];
    sim->loc[i].cell = c;
    if (cell->count < GRAINS_CELL_SLOTS) {
        cell->slot[cell->count] = i;
    } else {
        sim->p[i].cell_next = cell->overflow;
        cell->overflow = i;
    }
    cell->count++;
}

/* The slots stay packed: a disk leaving a slot is replaced by the last slot's disk,
 * or by one from the overflow list if there is one. */
void grains_sim_cell_remove(grains_sim *sim, int32_t i)
{
    grains_cell *cell = &sim->cells[sim->loc[i].cell];
    int32_t in_slots = cell->count < GRAINS_CELL_SLOTS ? cell->count : GRAINS_CELL_SLOTS;
    for (int32_t k = 0; k < in_slots; ++k) {
        if (cell->slot[k] != i) continue;
        if (cell->overflow >= 0) {
            int32_t o = cell->overflow;
            cell->overflow = sim->p[o].cell_next;
            cell->slot[k] = o;
        } else {
            cell->slot[k] = cell->slot[in_slots - 1];
            cell->slot[in_slots - 1] = -1;
        }
        cell->count--;
        return;
    }
    int32_t *link = &cell->overflow;
    while (*link != i) link = &sim->p[*link].cell_next;
    *link = sim->p[i].cell_next;
    cell->count--;
}

void grains_sim_clear_cells(grains_sim *sim)
{
    size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    for (size_t c = 0; c < ncells; ++c) {
        grains_cell *cell = &sim->cells[c];
        for (int k = 0; k < GRAINS_CELL_SLOTS; ++k) cell->slot[k] = -1;
        cell->count = 0;
        cell->overflow = -1;
    }
}

/* Cell index of a position (used when placing disks; afterwards cells change only at
 * crossing events, so round-off can never put a disk in two cells). */
int32_t grains_sim_cell_of(const grains_sim *sim, double x, double y)
{
    int32_t m = sim->cells_per_side;
    int32_t cx = (int32_t)floor((x - sim->cell_origin) / sim->cell_width);
    int32_t cy = (int32_t)floor((y - sim->cell_origin) / sim->cell_width);
    if (cx < 0) cx = 0; else if (cx >= m) cx = m - 1;
    if (cy < 0) cy = 0; else if (cy >= m) cy = m - 1;
    return cx + cy * m;
}

/* ---- set-up -------------------------------------------------------------- */

void grains_sim_set_driver(grains_sim *sim, grains_driver driver)
{
    sim->driver = driver;
    if (driver.ops) {
        sim->next_driver_time = driver.ops->next_time(driver.self, sim);
        if (driver.ops->samples_at_events) sim->next_sample_time = INFINITY;
        if (driver.ops->changes_all) {
            sim->horizon = sim->next_driver_time;
            grains_sim_repredict_all(sim);
        }
    }
}

void grains_sim_set_wall_rule(grains_sim *sim, grains_wall_rule rule) { sim->wall_rule = rule; }

int grains_sim_add_observer(grains_sim *sim, grains_observer obs)
{
    if (sim->n_observers >= GRAINS_MAX_OBSERVERS) return -1;
    sim->observers[sim->n_observers++] = obs;
    return 0;
}

double grains_sim_kinetic_energy_exact(const grains_sim *sim)
{
    double e = 0.0;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 v = grains_sim_velocity(sim, i);
        e += 0.5 * (grains_sim_mass(sim, i) * (v.x * v.x + v.y * v.y)); /* (m = 1: exact) */
    }
    return e;
}

double grains_sim_rotational_energy_exact(const grains_sim *sim)
{
    if (!sim->w) return 0.0;
    double e = 0.0, I = sim->inertia * sim->radius * sim->radius;
    for (int32_t i = 0; i < sim->n; ++i) e += 0.5 * I * sim->w[i] * sim->w[i];
    return e;
}

/* Initial spins of rough disks: uniform, zero mean, I <w^2> = init_rotational_temperature,
 * from their own stream (the positions and velocities keep their bits). */
static void init_spins(grains_sim *sim, const grains_sim_config *cfg)
{
    grains_rng rng;
    grains_rng_init(&rng, cfg->seed, "init-spins");
    double mean = 0.0, w2 = 0.0;
    for (int32_t i = 0; i < sim->n; ++i) {
        sim->w[i] = grains_rng_centered(&rng);
        mean += sim->w[i] / sim->n;
    }
    for (int32_t i = 0; i < sim->n; ++i) {
        sim->w[i] -= mean;
        w2 += sim->w[i] * sim->w[i];
    }
    double I = sim->inertia * sim->radius * sim->radius;
    double scale = w2 > 0.0 ? sqrt(cfg->init_rotational_temperature * sim->n / (I * w2)) : 0.0;
    for (int32_t i = 0; i < sim->n; ++i) sim->w[i] *= scale;
    sim->rotational_energy = grains_sim_rotational_energy_exact(sim);
}

grains_vec2 grains_sim_momentum(const grains_sim *sim)
{
    grains_vec2 m = vec2(0.0, 0.0);
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 v = grains_sim_velocity(sim, i);
        double mi = grains_sim_mass(sim, i);
        m.x += mi * v.x;
        m.y += mi * v.y;
    }
    return m;
}

uint64_t grains_sim_count_overlaps_fast(const grains_sim *sim)
{
    /* every overlapping pair is in neighbouring cells (cells are >= the largest diameter wide) */
    uint64_t count = 0;
    for (int32_t i = 0; i < sim->n; ++i) {
        int32_t cx, cy;
        cell_xy(sim, sim->loc[i].cell, &cx, &cy);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                double sx, sy; /* (the separation below takes the minimum image itself) */
                int32_t cur, c = wrap_cell(sim, cx + dx, cy + dy, &sx, &sy);
                if (c < 0) continue;
                for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur)) {
                    double s = grains_sim_contact_distance(sim, i, j);
                    if (j > i && vec2_norm2(grains_sim_separation(sim, i, j)) < s * s * (1.0 - 1e-9)) ++count;
                }
            }
    }
    return count;
}

/* Cells: square, at least one diameter wide (so every possible contact partner is in
 * the 3x3 block), sized for a mean occupancy of cell_occupancy disks. Fewer, larger
 * cells mean fewer crossing events but more pairs per prediction; about one disk per
 * cell balances the two in dilute gases (bench/bench_engine.c measures it). */
static int setup_cells(grains_sim *sim, double occupancy, char *err, size_t errlen)
{
    double extent = sim->box == GRAINS_BOX_PERIODIC ? sim->size : 2.0 * sim->size;
    double area = grains_sim_area(sim);
    double w_target = sqrt(occupancy * area / sim->n);
    double w_min = sim->diameter * (1.0 + 1e-9);
    if (w_target < w_min) w_target = w_min;
    int32_t m = (int32_t)floor(extent / w_target);
    if (m > 4096) m = 4096; /* bounds memory for huge dilute boxes: 16M cells */
    if (sim->box == GRAINS_BOX_PERIODIC && m < 4) {
        /* with fewer than 4 cells a side, the minimum image of a neighbour is ambiguous */
        snprintf(err, errlen, "box too small: side L = %g is less than 4 diameters (%g); "
                 "increase n or lower phi", sim->size, 4.0 * sim->diameter);
        return -1;
    }
    if (m < 1) m = 1;
    sim->cells_per_side = m;
    sim->cell_width = extent / m;
    sim->cell_origin = sim->box == GRAINS_BOX_PERIODIC ? 0.0 : -sim->size;
    size_t ncells = (size_t)m * (size_t)m;
    sim->cells = malloc(ncells * sizeof *sim->cells);
    if (!sim->cells) {
        snprintf(err, errlen, "out of memory for %zu cells", ncells);
        return -1;
    }
    grains_sim_clear_cells(sim);
    return 0;
}

/* The particle array, 64-byte aligned and zeroed (one grains_particle per cache line). */
grains_particle *grains_particles_alloc(int32_t n)
{
    size_t bytes = (size_t)n * sizeof(grains_particle);
    bytes = (bytes + 63) / 64 * 64;
    grains_particle *p = aligned_alloc(64, bytes);
    if (p) memset(p, 0, bytes);
    return p;
}


int grains_sim_init(grains_sim *sim, const grains_sim_config *cfg, char *err, size_t errlen)
{
    memset(sim, 0, sizeof *sim);
    if (cfg->n < 2) {
        snprintf(err, errlen, "parameter 'n': need at least 2 disks, got %d", cfg->n);
        return -1;
    }
    sim->n = cfg->n;
    sim->eta = cfg->eta;
    sim->tc = cfg->tc;
    sim->box = cfg->box;
    sim->size = cfg->size;
    if (cfg->n2 < 0 || cfg->n2 >= cfg->n) {
        snprintf(err, errlen, "parameter 'n2': %d is not below n = %d", cfg->n2, cfg->n);
        return -1;
    }
    /* phi = N pi r^2 / A */
    if (cfg->box == GRAINS_BOX_PERIODIC) sim->radius = sqrt(cfg->phi * cfg->size * cfg->size / (GRAINS_PI * cfg->n));
    else sim->radius = cfg->size * sqrt(cfg->phi / cfg->n);
    sim->n1 = cfg->n - cfg->n2;
    sim->radius1 = sim->radius2 = sim->radius;
    sim->mass2 = 1.0;
    if (cfg->n2 > 0) {
        /* phi = pi (n1 r1^2 + n2 (size2 r1)^2) / A: r1 is the one-species radius over
         * sqrt((n1 + n2 size2^2) / n); the cells and lists take the larger radius */
        sim->mixture = 1;
        sim->mass2 = cfg->mass2;
        sim->radius1 = sim->radius / sqrt(((double)sim->n1 + (double)cfg->n2 * cfg->size2 * cfg->size2) / cfg->n);
        sim->radius2 = sim->radius1 * cfg->size2;
        sim->radius = sim->radius1 > sim->radius2 ? sim->radius1 : sim->radius2;
    }
    sim->diameter = 2.0 * sim->radius;
    sim->wall_radius = cfg->size - sim->radius;
    if (!(sim->wall_radius > 0.0)) {
        snprintf(err, errlen, "parameter '%s': disks larger than the box", sim->mixture ? "size2" : "phi");
        return -1;
    }
    sim->beta = cfg->rough ? cfg->beta : -1.0;
    sim->inertia = cfg->rough ? cfg->inertia : 0.5;
    if (cfg->rough && !(cfg->beta > -1.0 && cfg->beta <= 1.0 && cfg->inertia > 0.0 && cfg->inertia <= 1.0 &&
                        cfg->init_rotational_temperature >= 0.0 && isfinite(cfg->init_rotational_temperature))) {
        snprintf(err, errlen, "parameter 'beta': rough disks need -1 < beta <= 1, 0 < inertia <= 1 and a finite "
                 "init_rotational_temperature >= 0");
        return -1;
    }
    sim->viscoelastic = cfg->viscoelastic != 0;
    sim->visco_delta = cfg->viscoelastic ? cfg->viscoelastic_delta : 0.0;
    sim->visco_scale = cfg->viscoelastic ? 1.0 / sqrt(cfg->init_temperature) : 0.0;
    if (cfg->rough && cfg->n2 > 0) {
        snprintf(err, errlen, "parameter 'n2': mixtures of rough disks (beta > -1) are not supported");
        return -1;
    }
    sim->horizon = INFINITY;
    sim->sample_dt = cfg->sample_dt;
    sim->next_sample_time = cfg->sample_dt > 0.0 ? cfg->sample_dt : INFINITY;
    sim->next_driver_time = INFINITY;
    /* 100 events per disk: in a gas the disks cross many mean free paths in that many
     * events, so 1e-6 diameters means collapse; checked often so a collapse is caught
     * within a fraction of a second */
    sim->guard_window = (uint64_t)cfg->n * 100u > 10000u ? (uint64_t)cfg->n * 100u : 10000u;
    grains_rng_init(&sim->rng_init, cfg->seed, "init");

    sim->p = grains_particles_alloc(sim->n);
    sim->loc = calloc((size_t)sim->n, sizeof *sim->loc);
    sim->image = calloc(2 * (size_t)sim->n, sizeof *sim->image);
    sim->dirty = malloc((size_t)sim->n * sizeof *sim->dirty);
    sim->is_dirty = calloc((size_t)sim->n, 1);
    if (cfg->rough) sim->w = calloc((size_t)sim->n, sizeof *sim->w);
    if (!sim->p || !sim->loc || !sim->image || !sim->dirty || !sim->is_dirty ||
        grains_calendar_init(&sim->calendar, sim->n) != 0 || (cfg->rough && !sim->w)) {
        snprintf(err, errlen, "out of memory for %d disks", sim->n);
        grains_sim_free(sim);
        return -1;
    }
    if (setup_cells(sim, cfg->cell_occupancy > 0.0 ? cfg->cell_occupancy : 1.0, err, errlen) != 0 ||
        grains_place_disks(sim, err, errlen) != 0) {
        grains_sim_free(sim);
        return -1;
    }
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_particle *p = &sim->p[i];
        p->t = 0.0;
        sim->loc[i].last_collision = -INFINITY;
        p->partner = -1;
    }
    /* velocities: uniform components, centre-of-mass velocity removed, scaled to <v^2>/2 = T0
     * (mixtures: species 2's scaled by 1/sqrt(mass2), the mass-weighted mean removed and
     * the sum of m v^2/2 made N T0: both species start at T0 on average; m = 1 gives the
     * one-species expressions' bits) */
    grains_vec2 mean = vec2(0.0, 0.0);
    const double total = grains_sim_total_mass(sim), s2 = 1.0 / sqrt(sim->mass2);
    for (int32_t i = 0; i < sim->n; ++i) {
        const double s = i < sim->n1 ? 1.0 : s2, mi = grains_sim_mass(sim, i); /* (1.0 x: exact) */
        sim->p[i].vx = s * grains_rng_centered(&sim->rng_init);
        sim->p[i].vy = s * grains_rng_centered(&sim->rng_init);
        mean.x += mi * sim->p[i].vx / total;
        mean.y += mi * sim->p[i].vy / total;
    }
    for (int32_t i = 0; i < sim->n; ++i) {
        sim->p[i].vx -= mean.x;
        sim->p[i].vy -= mean.y;
    }
    if (cfg->zero_angular_momentum && cfg->box == GRAINS_BOX_CIRCLE) {
        /* remove the rigid rotation omega = L / I, L = sum x v_y - y v_x, I = sum |x|^2,
         * about the centre: v -= omega (-y, x) leaves L = 0 (mass-weighted in mixtures) */
        double L = 0.0, inertia = 0.0;
        for (int32_t i = 0; i < sim->n; ++i) {
            const grains_particle *p = &sim->p[i];
            double mi = grains_sim_mass(sim, i); /* (1: exact) */
            L += mi * (p->x * p->vy - p->y * p->vx);
            inertia += mi * (p->x * p->x + p->y * p->y);
        }
        double omega = inertia > 0.0 ? L / inertia : 0.0;
        for (int32_t i = 0; i < sim->n; ++i) {
            sim->p[i].vx += omega * sim->p[i].y;
            sim->p[i].vy -= omega * sim->p[i].x;
        }
    }
    double v2 = 0.0;
    for (int32_t i = 0; i < sim->n; ++i)
        v2 += grains_sim_mass(sim, i) * (sim->p[i].vx * sim->p[i].vx + sim->p[i].vy * sim->p[i].vy);
    double scale = sqrt(2.0 * cfg->init_temperature * sim->n / v2);
    for (int32_t i = 0; i < sim->n; ++i) {
        sim->p[i].vx *= scale;
        sim->p[i].vy *= scale;
    }
    sim->kinetic_energy = grains_sim_kinetic_energy_exact(sim);
    if (sim->w) init_spins(sim, cfg);
    grains_sim_repredict_all(sim);
    return 0;
}

void grains_sim_free(grains_sim *sim)
{
    free(sim->p);
    free(sim->loc);
    free(sim->image);
    free(sim->dirty);
    free(sim->is_dirty);
    free(sim->cells);
    free(sim->w);
    grains_calendar_free(&sim->calendar);
    grains_nbr_free(sim);
    grains_disc_cells_free(sim);
    sim->p = NULL;
    sim->loc = NULL;
    sim->image = NULL;
    sim->dirty = NULL;
    sim->is_dirty = NULL;
    sim->cells = NULL;
    sim->w = NULL;
}

