/* The events (collision, wall contact, cell crossing, driver event, sample) and the
 * advance loop. See include/grains/sim.h and docs/engine.md for the design. */
#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"
#include "grains/collision.h"
#include "grains/kinematics.h"
#include "disc_cells.h"
#include "neighbour.h"

/* ---- events -------------------------------------------------------------- */

static void count_velocity_change(grains_sim *sim, grains_particle *p, double mass, double old_v2)
{
    p->count++;
    sim->kinetic_energy += 0.5 * (mass * (p->vx * p->vx + p->vy * p->vy - old_v2)); /* (m = 1: exact) */
}

/* A mixture's collision: the smooth rule with both masses (collision.h; equal unit
 * masses give collision_rule's bits). */
static double collide_masses(const grains_sim *sim, int32_t i, int32_t j, grains_vec2 *va, grains_vec2 *vb,
                             grains_vec2 n, double eta, double *impulse)
{
    grains_collider ci = {.v = va, .w = NULL, .mass = grains_sim_mass(sim, i), .radius = grains_sim_disk_radius(sim, i)};
    grains_collider cj = {.v = vb, .w = NULL, .mass = grains_sim_mass(sim, j), .radius = grains_sim_disk_radius(sim, j)};
    return collision_rule_rough(&ci, &cj, n, eta, -1.0, impulse);
}

/* Whether a pair of contact distance d found at distance^2 dist2 < d^2 (1 - 1e-9) at its
 * collision overlaps by more than round-off explains. Contact times are absolute, so a prediction is exact only
 * to the clock's resolution ulp(t): at t ~ 1e4 that is 1.8e-12, and a closing speed of 5
 * moves a disk 9e-12 in it, 1.4e-9 of a diameter of 0.0063 (n = 100 at phi = 1e-3 in the
 * unit circle). Allowed: 1e-9 d / 2 (the relative tolerance) plus 8 ulps of the clock at
 * the closing speed and 8 ulps of the positions (|x| <= the box size). */
static int overlap_beyond_round_off(const grains_sim *sim, double d, double dist2, grains_vec2 dv)
{
    const double ulp_t = nextafter(sim->time, INFINITY) - sim->time;
    const double slack = 0.5e-9 * d + 8.0 * (ulp_t * sqrt(vec2_norm2(dv)) + sim->size * DBL_EPSILON);
    return slack < d && dist2 < (d - slack) * (d - slack);
}

static void process_collision(grains_sim *sim, int32_t i, int32_t j)
{
    grains_particle *a = &sim->p[i], *b = &sim->p[j];
    advance_particle(sim, a);
    advance_particle(sim, b);
    grains_vec2 dr = minimum_image(sim, vec2(a->x - b->x, a->y - b->y));
    double dist2 = vec2_norm2(dr);
    const double contact = grains_sim_contact_distance(sim, i, j); /* r_i + r_j */
    if (dist2 < contact * contact * (1.0 - 1e-9) &&
        overlap_beyond_round_off(sim, contact, dist2, vec2(a->vx - b->vx, a->vy - b->vy))) {
        sim->overlaps++;
        assert(!"overlap at a collision");
    }
    double dist = sqrt(dist2);
    grains_vec2 n = vec2_scale(dr, 1.0 / dist);
    double eta = sim->eta;
    grains_particle_local *la = &sim->loc[i], *lb = &sim->loc[j];
    if (sim->tc > 0.0 && (sim->time - la->last_collision < sim->tc || sim->time - lb->last_collision < sim->tc)) {
        eta = 1.0;
        sim->tc_elastic++;
    }
    grains_vec2 va = vec2(a->vx, a->vy), vb = vec2(b->vx, b->vy);
    double impulse, lost;
    if (sim->viscoelastic && eta != 1.0) {
        /* e(g) of the normal impact speed in units of sqrt(T0) (the TC model's elastic
         * collisions stay elastic) */
        double gn = fabs((va.x - vb.x) * n.x + (va.y - vb.y) * n.y);
        eta = viscoelastic_restitution(sim->visco_delta, gn * sim->visco_scale);
    }
    if (!sim->w) {
        lost = sim->mixture ? collide_masses(sim, i, j, &va, &vb, n, eta, &impulse)
                            : collision_rule(&va, &vb, n, eta, &impulse);
        sim->kinetic_energy -= lost;
    } else {
        /* rough disks (one species: sim_init refuses rough mixtures): unit masses, equal
         * radii and inertias; the translational energy sum changes by its own part of the
         * loss, the rotational by the rest */
        double old_v2 = va.x * va.x + va.y * va.y + vb.x * vb.x + vb.y * vb.y;
        double old_w2 = sim->w[i] * sim->w[i] + sim->w[j] * sim->w[j];
        grains_collider ca = {&va, &sim->w[i], 1.0, sim->radius, sim->inertia};
        grains_collider cb = {&vb, &sim->w[j], 1.0, sim->radius, sim->inertia};
        lost = collision_rule_rough(&ca, &cb, n, eta, sim->beta, &impulse);
        sim->kinetic_energy += 0.5 * (va.x * va.x + va.y * va.y + vb.x * vb.x + vb.y * vb.y - old_v2);
        sim->rotational_energy += 0.5 * sim->inertia * sim->radius * sim->radius *
                                  (sim->w[i] * sim->w[i] + sim->w[j] * sim->w[j] - old_w2);
    }
    a->vx = va.x; a->vy = va.y;
    b->vx = vb.x; b->vy = vb.y;
    raise_speed_bound(sim, va.x, va.y);
    raise_speed_bound(sim, vb.x, vb.y);
    a->count++;
    b->count++;
    la->last_collision = lb->last_collision = sim->time;
    sim->energy_lost += lost;
    sim->virial += dist * impulse;
    sim->collisions++;
    for (int k = 0; k < sim->n_observers; ++k)
        if (sim->observers[k].ops->on_collision)
            sim->observers[k].ops->on_collision(sim->observers[k].self, sim, i, j, lost);
    if (sim->nbr_active) grains_nbr_collided(sim, i, j);
    grains_engine_predict_full(sim, i, j);
    grains_engine_predict_full(sim, j, i);
}

static void process_wall(grains_sim *sim, int32_t i)
{
    grains_particle *p = &sim->p[i];
    advance_particle(sim, p);
    double r = sqrt(p->x * p->x + p->y * p->y);
    grains_vec2 n = vec2(p->x / r, p->y / r);
    grains_vec2 v = vec2(p->vx, p->vy);
    double old_v2 = vec2_norm2(v);
    if (sim->wall_rule.ops) sim->wall_rule.ops->contact(sim->wall_rule.self, sim, i, n, &v);
    else v = reflect_velocity(v, n);
    p->vx = v.x;
    p->vy = v.y;
    raise_speed_bound(sim, v.x, v.y);
    const double mass = grains_sim_mass(sim, i);
    count_velocity_change(sim, p, mass, old_v2);
    double gained = 0.5 * (mass * (vec2_norm2(v) - old_v2));
    sim->energy_in += gained;
    sim->wall_contacts++;
    for (int k = 0; k < sim->n_observers; ++k)
        if (sim->observers[k].ops->on_wall)
            sim->observers[k].ops->on_wall(sim->observers[k].self, sim, i, gained);
    grains_engine_predict_full(sim, i, -1);
}

static void process_cell_crossing(grains_sim *sim, int32_t i)
{
    grains_particle *p = &sim->p[i];
    advance_particle(sim, p);
    int32_t m = sim->cells_per_side;
    int32_t cx, cy;
    cell_xy(sim, sim->loc[i].cell, &cx, &cy);
    int dx0 = -1, dx1 = 1, dy0 = -1, dy1 = 1;
    switch (sim->loc[i].local_kind) {
    case GRAINS_LOCAL_XPLUS:
        if (++cx == m) { cx = 0; p->x -= sim->size; sim->image[2 * i]++; }
        dx0 = dx1 = 1;
        break;
    case GRAINS_LOCAL_XMINUS:
        if (--cx < 0) { cx = m - 1; p->x += sim->size; sim->image[2 * i]--; }
        dx0 = dx1 = -1;
        break;
    case GRAINS_LOCAL_YPLUS:
        if (++cy == m) { cy = 0; p->y -= sim->size; sim->image[2 * i + 1]++; }
        dy0 = dy1 = 1;
        break;
    default: /* GRAINS_LOCAL_YMINUS */
        if (--cy < 0) { cy = m - 1; p->y += sim->size; sim->image[2 * i + 1]--; }
        dy0 = dy1 = -1;
        break;
    }
    grains_sim_cell_remove(sim, i);
    grains_sim_cell_insert(sim, i, cx + cy * m);
    if (sim->disc_cells) grains_disc_cells_moved(sim->disc_cells, i, cx + cy * m);
    sim->cell_crossings++;
    if (sim->nbr_active) {
        /* every pair that can meet before the horizon is listed and was tested */
        grains_engine_predict_local(sim, i, cx, cy);
        schedule(sim, i);
        return;
    }
    /* The trajectory is unchanged, so a still-valid pair prediction stays; only the
     * disks in the row of cells that just came into reach need checking. */
    int valid = p->partner < 0 || sim->p[p->partner].count == p->partner_count;
    if (!valid) {
        grains_engine_predict_full(sim, i, -1);
        return;
    }
    if (p->partner < 0) p->pair_time = INFINITY;
    grains_engine_scan_cells(sim, i, -1, cx, cy, dx0, dx1, dy0, dy1);
    grains_engine_predict_local(sim, i, cx, cy);
    schedule(sim, i);
}


static void sample(grains_sim *sim)
{
    sim->samples++;
    for (int k = 0; k < sim->n_observers; ++k)
        if (sim->observers[k].ops->on_sample) sim->observers[k].ops->on_sample(sim->observers[k].self, sim);
}

/* A driver event. A changes_all driver with new_velocities (uniform) in the periodic box
 * returns the velocities w_i - mean instead of setting them: the engine sets them in the
 * passes of the neighbour lists' step (grains_nbr_step_fused), the same state, bit for bit,
 * as apply's grains_sim_set_velocity calls in index order (every clock brought to the
 * step, v = w - mean, count++, the energy sums in index order), then the same predictions.
 * (A mixture takes apply: the fused pass sets unit-mass velocities and energies, and the
 * lists' pair tests take one contact distance.) */
static void process_driver_event(grains_sim *sim)
{
    const grains_driver_ops *ops = sim->driver.ops;
    sim->time = sim->next_driver_time;
    const int fused = ops->changes_all && ops->new_velocities && !sim->mixture && grains_nbr_wanted(sim);
    if (ops->changes_all && !fused)
        for (int32_t i = 0; i < sim->n; ++i) advance_particle(sim, &sim->p[i]);
    sim->n_dirty = 0;
    sim->n_dirty_bound_raised = 0;
    sim->galilean_shift = 0;
    grains_vec2 mean = vec2(0.0, 0.0);
    const double *w = NULL;
    if (fused) w = ops->new_velocities(sim->driver.self, sim, &mean);
    else ops->apply(sim->driver.self, sim);
    sim->driver_events++;
    sim->next_driver_time = ops->next_time(sim->driver.self, sim);
    if (ops->changes_all) {
        /* every prediction made anew, up to the next event: through the lists, else (in
         * the circle box, a mixture, a driver without new_velocities) from the cells,
         * the same bits */
        sim->horizon = sim->next_driver_time;
        for (int32_t k = 0; k < sim->n_dirty; ++k) sim->is_dirty[sim->dirty[k]] = 0;
        sim->speed_bound_known = 0; /* (every velocity set at once) */
        if (!fused || !grains_nbr_step_fused(sim, w, mean)) grains_sim_repredict_all(sim);
    } else {
        if (sim->horizon < INFINITY) {
            /* predictions cut at a horizon (a state from a changes_all driver, e.g. a
             * checkpoint of an older build) are not enough for a driver that keeps the
             * others' predictions: rebuild them once */
            sim->horizon = INFINITY;
            for (int32_t k = 0; k < sim->n_dirty; ++k) sim->is_dirty[sim->dirty[k]] = 0;
            grains_sim_repredict_all(sim);
        } else if (sim->galilean_shift)
            grains_engine_repredict_after_shift(sim);
        else
            grains_engine_predict_kicked_disks(sim);
        sim->galilean_shift = 0;
    }
    sim->n_dirty = 0;
    if (ops->samples_at_events) sample(sim);
}

/* Collapse guard: over a window of events, the typical disk must move a measurable
 * fraction of a diameter. Inelastic collapse (infinitely many collisions in finite
 * time) makes the event rate diverge while the time stands still. */
static int collapse_detected(grains_sim *sim)
{
    if (++sim->guard_events < sim->guard_window) return 0;
    /* the exact sum (O(N) once per 100 N events): the running total can lose all its
     * digits to round-off in a gas that has cooled by many orders of magnitude */
    double typical_speed = sqrt(2.0 * grains_sim_kinetic_energy_exact(sim) / sim->n);
    double moved = typical_speed * (sim->time - sim->guard_time);
    sim->guard_events = 0;
    sim->guard_time = sim->time;
    return moved < 1e-6 * sim->diameter;
}

/* One event of any kind. Returns 1 for a collision, 2 for a wall contact, 3 for a
 * heating step or a sample (no disk moved: the collapse guard does not count them),
 * 0 for another disk event, -1 when nothing will ever happen. */
static int process_next_event(grains_sim *sim, int32_t *ei, int32_t *ej)
{
    int32_t i = grains_calendar_next(&sim->calendar);
    double t_particle = sim->calendar.key[i];
    /* The next event's disk is almost always one of the two runners-up of the current
     * bucket's heap: start fetching their state now, so that in a large system (state
     * far beyond the caches) the fetch overlaps this event instead of following it. */
    const grains_calendar *cal = &sim->calendar;
    for (int32_t k = 1; k <= 2 && k < cal->heap_n; ++k) {
        int32_t j = cal->heap[k];
        __builtin_prefetch(&sim->p[j], 1);
        __builtin_prefetch(&sim->loc[j], 1);
    }
    double t_driver = sim->next_driver_time;
    double t_sample = sim->next_sample_time;
    if (t_driver <= t_particle && t_driver <= t_sample && t_driver < INFINITY) {
        process_driver_event(sim);
        return 3;
    }
    if (t_sample <= t_particle && t_sample < INFINITY) {
        sim->time = t_sample;
        sample(sim);
        sim->next_sample_time += sim->sample_dt;
        /* sample_dt below the spacing of doubles at this time: the next sample at the
         * next representable time, never the same one again */
        if (sim->next_sample_time <= sim->time) sim->next_sample_time = nextafter(sim->time, INFINITY);
        return 3;
    }
    if (t_particle == INFINITY) return -1; /* nothing will ever happen */
    /* every particle event's first calendar update is of disk i: what the new order
     * needs besides i's new key is found now, off the path the next event waits on */
    grains_calendar_prepare_top_change(&sim->calendar);
    sim->time = t_particle;
    sim->events++;
    grains_particle *p = &sim->p[i];
    if (sim->loc[i].local_time <= p->pair_time) {
        if (sim->loc[i].local_kind == GRAINS_LOCAL_WALL) {
            process_wall(sim, i);
            *ei = i; *ej = -1;
            return 2;
        }
        process_cell_crossing(sim, i);
        return 0;
    }
    int32_t j = p->partner;
    if (sim->p[j].count != p->partner_count) {
        sim->stale_events++;
        grains_engine_predict_full(sim, i, -1);
        return 0;
    }
    process_collision(sim, i, j);
    *ei = i; *ej = j;
    return 1;
}

/* Progress ticks come every 2^16 units of work: a particle event is one unit, a heating
 * step that changes every velocity or a sample (both O(N)) is N units. */
static inline int progress_due(grains_sim *sim)
{
    uint64_t work = sim->events + sim->samples * (uint64_t)sim->n +
                    sim->driver_events * (sim->driver.ops && sim->driver.ops->changes_all ? (uint64_t)sim->n : 1u);
    if (work < sim->next_progress_work) return 0;
    sim->next_progress_work = work + 65536u;
    return 1;
}

grains_status grains_sim_advance(grains_sim *sim, uint64_t collision_target, double time_limit)
{
    int32_t i, j;
    while (sim->collisions < collision_target) {
        /* (times are never NaN: plain compares, not the fmin library call) */
        double t_next = grains_calendar_next_time(&sim->calendar);
        if (sim->next_driver_time < t_next) t_next = sim->next_driver_time;
        if (sim->next_sample_time < t_next) t_next = sim->next_sample_time;
        if (t_next > time_limit) {
            sim->time = time_limit;
            return GRAINS_DONE;
        }
        int r = process_next_event(sim, &i, &j);
        if (r < 0) return GRAINS_DONE;
        if (r != 3 && collapse_detected(sim)) return GRAINS_COLLAPSE;
        if (sim->progress && progress_due(sim) && sim->progress(sim->progress_ctx, sim))
            return GRAINS_STOPPED;
    }
    return GRAINS_DONE;
}

grains_status grains_sim_step_physical(grains_sim *sim, int32_t *i, int32_t *j)
{
    for (;;) {
        int r = process_next_event(sim, i, j);
        if (r < 0) { *i = *j = -1; return GRAINS_DONE; }
        if (r == 3) continue;
        if (collapse_detected(sim)) return GRAINS_COLLAPSE;
        if (r > 0) return GRAINS_RUNNING;
    }
}

