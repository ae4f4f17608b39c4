/* The reference engine of the tests: the O(N^2) brute-force event finder the engine
 * (cells, calendar, lazy clocks, cached predictions, neighbour lists, the co-moving
 * frame) is tested against. It looks at every pair and every wall with the same
 * primitive kinematics (kinematics.h) and no caching; test_support.c steps the engine
 * beside it (ts_step_against_reference). */
#include <math.h>
#include <stdlib.h>

#include "test_support.h"
#include "grains/collision.h"
#include "grains/kinematics.h"

double ts_reference_next_event(const grains_sim *sim, int32_t *ei, int32_t *ej)
{
    double best = INFINITY;
    *ei = *ej = -1;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 vi = grains_sim_velocity(sim, i);
        for (int32_t j = i + 1; j < sim->n; ++j) {
            grains_vec2 dr = grains_sim_separation(sim, i, j);
            grains_vec2 dv = vec2_sub(vi, grains_sim_velocity(sim, j));
            double t = pair_contact_time(dr, dv, grains_sim_contact_distance(sim, i, j)); /* r_i + r_j */
            if (t < best) { best = t; *ei = i; *ej = j; }
        }
        if (sim->box == GRAINS_BOX_CIRCLE) {
            double t = circle_wall_contact_time(grains_sim_position(sim, i), vi, sim->size - grains_sim_disk_radius(sim, i));
            if (t < best) { best = t; *ei = i; *ej = -1; }
        }
    }
    return sim->time + best;
}

uint64_t ts_count_overlaps(const grains_sim *sim)
{
    uint64_t count = 0;
    for (int32_t i = 0; i < sim->n; ++i)
        for (int32_t j = i + 1; j < sim->n; ++j) {
            double c = grains_sim_contact_distance(sim, i, j); /* r_i + r_j */
            if (vec2_norm2(grains_sim_separation(sim, i, j)) < c * c * (1.0 - 1e-9)) ++count;
        }
    return count;
}

/* ---- the reference engine ----------------------------------------------------------
 * Its own plain arrays of lab positions and velocities, all at one clock; the next event
 * by looking at every pair, every wall and the drive's next step; then everyone moved to
 * it in a straight line and the rule applied. No cells, calendar, lazy clocks, cached
 * predictions, lists or frame. The arithmetic is the engine's where the algorithm allows:
 * pair_contact_time and circle_wall_contact_time (kinematics.h), collision_rule with the
 * TC model (collision_rule_rough, collision.h, for rough disks and mixtures, as the
 * engine takes them), reflect_velocity at the wall, and the uniform drive's step as
 * grains_drive_heat_step takes it: the kicks from the stream "drive" of the run's seed,
 * w = v + sqrt(h dt) f, v = w - mean(w), at k dt. Where it cannot be (positions moved at
 * every event, not at each disk's own), trajectories agree to round-off, which the chaos
 * of hard disks amplifies: the tests state how far the two stay the same. */
int ts_ref_init(ts_ref *r, const grains_sim *sim, int uniform, double h, double dt, uint64_t seed)
{
    *r = (ts_ref){.n = sim->n, .box = sim->box, .size = sim->size, .eta = sim->eta, .tc = sim->tc,
                  .t = sim->time, .uniform = uniform, .amp = sqrt(h * dt), .dt = dt, .mixture = sim->mixture,
                  .beta = sim->beta, .inertia = sim->inertia};
    const size_t n = (size_t)sim->n;
    r->x = malloc(n * sizeof *r->x);
    r->y = malloc(n * sizeof *r->y);
    r->vx = malloc(n * sizeof *r->vx);
    r->vy = malloc(n * sizeof *r->vy);
    r->radius = malloc(n * sizeof *r->radius);
    r->last_collision = malloc(n * sizeof *r->last_collision);
    r->kick = malloc(2 * n * sizeof *r->kick);
    r->mass = malloc(n * sizeof *r->mass);
    r->w = sim->w ? malloc(n * sizeof *r->w) : NULL;
    if (!r->x || !r->y || !r->vx || !r->vy || !r->radius || !r->last_collision || !r->kick || !r->mass ||
        (sim->w && !r->w))
        return -1;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 x = grains_sim_position(sim, i), v = grains_sim_velocity(sim, i);
        r->x[i] = x.x, r->y[i] = x.y, r->vx[i] = v.x, r->vy[i] = v.y;
        r->radius[i] = grains_sim_disk_radius(sim, i);
        r->mass[i] = grains_sim_mass(sim, i);
        if (r->w) r->w[i] = sim->w[i];
        r->last_collision[i] = -INFINITY;
    }
    grains_rng_init(&r->rng, seed, "drive");
    return 0;
}

void ts_ref_free(ts_ref *r)
{
    free(r->x), free(r->y), free(r->vx), free(r->vy), free(r->radius), free(r->last_collision), free(r->kick);
    free(r->mass), free(r->w);
}

static grains_vec2 ref_separation(const ts_ref *r, int32_t i, int32_t j)
{
    double dx = r->x[i] - r->x[j], dy = r->y[i] - r->y[j];
    if (r->box == GRAINS_BOX_PERIODIC) { /* the minimum image */
        const double L = r->size;
        if (dx > 0.5 * L) dx -= L; else if (dx < -0.5 * L) dx += L;
        if (dy > 0.5 * L) dy -= L; else if (dy < -0.5 * L) dy += L;
    }
    return vec2(dx, dy);
}

/* Everyone moved to time t (periodic: wrapped into [0, L)). */
static void ref_advance(ts_ref *r, double t)
{
    const double s = t - r->t, L = r->size;
    for (int32_t i = 0; i < r->n; ++i) {
        r->x[i] += r->vx[i] * s;
        r->y[i] += r->vy[i] * s;
        if (r->box == GRAINS_BOX_PERIODIC) {
            r->x[i] -= L * floor(r->x[i] / L);
            r->y[i] -= L * floor(r->y[i] / L);
        }
    }
    r->t = t;
}

ts_ref_event ts_ref_step(ts_ref *r, double until)
{
    for (;;) {
        double best = INFINITY;
        int32_t bi = -1, bj = -1;
        for (int32_t i = 0; i < r->n; ++i) {
            for (int32_t j = i + 1; j < r->n; ++j) {
                double t = pair_contact_time(ref_separation(r, i, j), vec2(r->vx[i] - r->vx[j], r->vy[i] - r->vy[j]),
                                             r->radius[i] + r->radius[j]);
                if (t < best) best = t, bi = i, bj = j;
            }
            if (r->box == GRAINS_BOX_CIRCLE) {
                double t = circle_wall_contact_time(vec2(r->x[i], r->y[i]), vec2(r->vx[i], r->vy[i]), r->size - r->radius[i]);
                if (t < best) best = t, bi = i, bj = -1;
            }
        }
        const double t_event = r->t + best, t_step = r->uniform ? (double)(r->steps + 1) * r->dt : INFINITY;
        if (t_event > until && t_step > until) { /* nothing before `until` */
            if (until < INFINITY) ref_advance(r, until);
            return (ts_ref_event){until, -1, -1};
        }
        if (t_step <= t_event) { /* the uniform drive's step (grains_drive_heat_step) */
            ref_advance(r, t_step);
            grains_rng_centered_fill(&r->rng, r->kick, 2 * (size_t)r->n);
            double mx = 0.0, my = 0.0;
            for (int32_t i = 0; i < r->n; ++i) {
                r->kick[2 * i] = r->vx[i] + r->amp * r->kick[2 * i];
                r->kick[2 * i + 1] = r->vy[i] + r->amp * r->kick[2 * i + 1];
                mx += r->kick[2 * i];
                my += r->kick[2 * i + 1];
            }
            mx /= r->n, my /= r->n;
            for (int32_t i = 0; i < r->n; ++i) {
                const double old = r->vx[i] * r->vx[i] + r->vy[i] * r->vy[i];
                r->vx[i] = r->kick[2 * i] - mx, r->vy[i] = r->kick[2 * i + 1] - my;
                r->energy_in += 0.5 * (r->vx[i] * r->vx[i] + r->vy[i] * r->vy[i] - old);
            }
            r->steps++;
            continue;
        }
        ref_advance(r, t_event);
        if (bj < 0) { /* the wall: specular */
            const double d = sqrt(r->x[bi] * r->x[bi] + r->y[bi] * r->y[bi]);
            grains_vec2 v = reflect_velocity(vec2(r->vx[bi], r->vy[bi]), vec2(r->x[bi] / d, r->y[bi] / d));
            r->vx[bi] = v.x, r->vy[bi] = v.y;
            r->wall_contacts++;
        } else { /* the collision rule (eq. (1)); the TC model: elastic within tc of the last */
            grains_vec2 dr = ref_separation(r, bi, bj);
            const double d = sqrt(vec2_norm2(dr));
            const int tc = r->tc > 0.0 && (r->t - r->last_collision[bi] < r->tc || r->t - r->last_collision[bj] < r->tc);
            grains_vec2 va = vec2(r->vx[bi], r->vy[bi]), vb = vec2(r->vx[bj], r->vy[bj]);
            const grains_vec2 nrm = vec2_scale(dr, 1.0 / d);
            const double e = tc ? 1.0 : r->eta;
            if (!r->w && !r->mixture) r->energy_lost += collision_rule(&va, &vb, nrm, e, NULL);
            else { /* rough disks: spins, beta; a mixture: the masses, beta = -1 */
                grains_collider ca = {&va, r->w ? &r->w[bi] : NULL, r->mass[bi], r->radius[bi], r->w ? r->inertia : 0.0};
                grains_collider cb = {&vb, r->w ? &r->w[bj] : NULL, r->mass[bj], r->radius[bj], r->w ? r->inertia : 0.0};
                r->energy_lost += collision_rule_rough(&ca, &cb, nrm, e, r->w ? r->beta : -1.0, NULL);
            }
            r->vx[bi] = va.x, r->vy[bi] = va.y, r->vx[bj] = vb.x, r->vy[bj] = vb.y;
            r->last_collision[bi] = r->last_collision[bj] = r->t;
            r->collisions++;
        }
        return (ts_ref_event){r->t, bi, bj};
    }
}

double ts_ref_kinetic_energy(const ts_ref *r)
{
    double e = 0.0;
    for (int32_t i = 0; i < r->n; ++i) e += 0.5 * (r->mass[i] * (r->vx[i] * r->vx[i] + r->vy[i] * r->vy[i]));
    return e;
}
