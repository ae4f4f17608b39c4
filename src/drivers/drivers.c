#include "grains/drivers.h"

#include <math.h>
#include <stdlib.h>

#include "grains/kinematics.h"

int grains_drive_init(grains_drive_state *d, grains_drive_kind kind, double h, double dt,
                      double heat_radius, uint64_t seed, int32_t n)
{
    d->kind = kind;
    d->wall_kick = GRAINS_WALL_KICK_NORMAL;
    d->h = h;
    d->dt = dt;
    d->heat_radius = heat_radius;
    d->steps = 0;
    grains_rng_init(&d->rng, seed, "drive");
    d->kick = NULL;
    if (kind == GRAINS_DRIVE_UNIFORM || kind == GRAINS_DRIVE_CENTRAL_DISC) {
        d->kick = malloc(2 * (size_t)n * sizeof *d->kick);
        if (!d->kick) return -1;
    }
    return 0;
}

void grains_drive_set_wall_kick(grains_drive_state *d, grains_wall_kick kick)
{
    d->wall_kick = kick;
}

void grains_drive_free(grains_drive_state *d)
{
    free(d->kick);
    d->kick = NULL;
}

static double periodic_next_time(void *self, const grains_sim *sim)
{
    (void)sim;
    grains_drive_state *d = self;
    return (double)(d->steps + 1) * d->dt; /* k dt, not a running sum: no drift */
}

static double no_timed_events(void *self, const grains_sim *sim)
{
    (void)self; (void)sim;
    return INFINITY;
}

static int in_heated_disc(const grains_drive_state *d, const grains_sim *sim, int32_t i)
{
    if (d->kind != GRAINS_DRIVE_CENTRAL_DISC) return 1;
    grains_vec2 x = grains_sim_position(sim, i);
    double dx = x.x - 0.5 * sim->size, dy = x.y - 0.5 * sim->size;
    return dx * dx + dy * dy < d->heat_radius * d->heat_radius;
}

/* uniform and central-disc: kick (all or the disks in the disc), then remove the
 * centre-of-mass velocity of the whole system. Each disk's velocity is set once. With
 * changes_all = 0 (central-disc) a disk not kicked only gets the common shift -mean,
 * through grains_sim_shift_velocity: its pair predictions stay (a Galilean shift), so
 * the step costs full predictions of the kicked disks only. The velocities are the
 * same bits either way: an unkicked disk's (vx + 0.0) - mean is vx - mean. */
static void heat_step(void *self, grains_sim *sim)
{
    grains_drive_state *d = self;
    double amp = sqrt(d->h * d->dt);
    grains_vec2 mean = vec2(0.0, 0.0);
    int all = d->kind == GRAINS_DRIVE_UNIFORM;
    if (all) grains_rng_centered_fill(&d->rng, d->kick, 2 * (size_t)sim->n); /* the same draws, at once */
    for (int32_t i = 0; i < sim->n; ++i) {
        double kx = 0.0, ky = 0.0;
        if (all) {
            kx = amp * d->kick[2 * i];
            ky = amp * d->kick[2 * i + 1];
            sim->heatings++;
        } else if (in_heated_disc(d, sim, i)) {
            kx = amp * grains_rng_centered(&d->rng);
            ky = amp * grains_rng_centered(&d->rng);
            sim->heatings++;
        }
        d->kick[2 * i] = sim->p[i].vx + kx;
        d->kick[2 * i + 1] = sim->p[i].vy + ky;
        mean.x += d->kick[2 * i];
        mean.y += d->kick[2 * i + 1];
    }
    mean.x /= sim->n;
    mean.y /= sim->n;
    int shift = !sim->driver.ops->changes_all;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 v = vec2(d->kick[2 * i] - mean.x, d->kick[2 * i + 1] - mean.y);
        if (shift && !in_heated_disc(d, sim, i)) grains_sim_shift_velocity(sim, i, v);
        else grains_sim_set_velocity(sim, i, v);
    }
    d->steps++;
}

static void two_point_step(void *self, grains_sim *sim)
{
    grains_drive_state *d = self;
    double amp = sqrt(d->h * d->dt);
    int32_t i = (int32_t)grains_rng_below(&d->rng, (uint64_t)sim->n);
    int32_t j = (int32_t)grains_rng_below(&d->rng, (uint64_t)sim->n - 1);
    if (j >= i) ++j; /* distinct, uniform over the other n - 1 */
    double kx = amp * grains_rng_centered(&d->rng), ky = amp * grains_rng_centered(&d->rng);
    grains_sim_set_velocity(sim, i, vec2(sim->p[i].vx + kx, sim->p[i].vy + ky));
    grains_sim_set_velocity(sim, j, vec2(sim->p[j].vx - kx, sim->p[j].vy - ky));
    sim->heatings += 2;
    d->steps++;
}

static double dot(grains_vec2 a, grains_vec2 b) { return a.x * b.x + a.y * b.y; }

/* The readings of the paper's wall kick (drivers.h gives each rule). */
int grains_drive_wall_kick(grains_drive_state *d, grains_vec2 n, grains_vec2 *v)
{
    double s = sqrt(d->h);
    grains_vec2 out = reflect_velocity(*v, n);
    int kicks = 1;
    switch (d->wall_kick) {
    case GRAINS_WALL_KICK_NORMAL: {
        double push = s * grains_rng_uniform(&d->rng);
        out = vec2(out.x - push * n.x, out.y - push * n.y);
        break;
    }
    case GRAINS_WALL_KICK_VECTOR_ABS: {
        grains_vec2 f = vec2(grains_rng_centered(&d->rng), grains_rng_centered(&d->rng));
        double fn = dot(f, n);
        if (fn > 0.0) f = vec2(f.x - 2.0 * fn * n.x, f.y - 2.0 * fn * n.y);
        out = vec2(out.x + s * f.x, out.y + s * f.y);
        break;
    }
    case GRAINS_WALL_KICK_VECTOR_REHEAT: {
        for (;;) {
            grains_vec2 f = vec2(grains_rng_centered(&d->rng), grains_rng_centered(&d->rng));
            out = vec2(out.x + s * f.x, out.y + s * f.y);
            double on = dot(out, n);
            if (on < 0.0) break;
            if (kicks == 64) { /* probability <= 2^-64: take the normal part inward */
                out = vec2(out.x - 2.0 * on * n.x, out.y - 2.0 * on * n.y);
                break;
            }
            out = reflect_velocity(out, n); /* it meets the wall again at once */
            kicks++;
        }
        break;
    }
    case GRAINS_WALL_KICK_NORMAL_BEFORE: {
        double vn = dot(*v, n);
        double kicked = vn + s * grains_rng_centered(&d->rng);
        double shift = -fabs(kicked) - vn; /* normal part vn -> -|vn + s f_n| */
        out = vec2(v->x + shift * n.x, v->y + shift * n.y);
        break;
    }
    case GRAINS_WALL_KICK_VECTOR_BEFORE: {
        grains_vec2 w = vec2(v->x + s * grains_rng_centered(&d->rng), v->y + s * grains_rng_centered(&d->rng));
        double wn = dot(w, n);
        double shift = -fabs(wn) - wn; /* normal part wn -> -|wn|, tangential part kept */
        out = vec2(w.x + shift * n.x, w.y + shift * n.y);
        break;
    }
    }
    *v = out;
    return kicks;
}

static void wall_push(void *self, grains_sim *sim, int32_t i, grains_vec2 n, grains_vec2 *v)
{
    (void)i;
    sim->heatings += (uint64_t)grains_drive_wall_kick(self, n, v);
}

static void wall_thermal(void *self, grains_sim *sim, int32_t i, grains_vec2 n, grains_vec2 *v)
{
    (void)i;
    grains_drive_state *d = self;
    double sd = sqrt(d->h);
    double vt = sd * grains_rng_gaussian(&d->rng);
    /* flux-weighted normal speed: inverse CDF of 1 - exp(-v^2 / 2h) */
    double vn = sd * sqrt(-2.0 * log(1.0 - grains_rng_uniform(&d->rng)));
    grains_vec2 t = vec2(-n.y, n.x);
    *v = vec2(-vn * n.x + vt * t.x, -vn * n.y + vt * t.y);
    sim->heatings++;
}

static grains_driver drive_driver(grains_drive_state *d, int full_rebuild)
{
    static const grains_driver_ops uniform_ops = {
        .name = "uniform", .next_time = periodic_next_time, .apply = heat_step,
        .changes_all = 1, .samples_at_events = 1};
    static const grains_driver_ops central_ops = {
        .name = "central-disc", .next_time = periodic_next_time, .apply = heat_step,
        .changes_all = 0, .samples_at_events = 1};
    static const grains_driver_ops central_full_ops = {
        .name = "central-disc", .next_time = periodic_next_time, .apply = heat_step,
        .changes_all = 1, .samples_at_events = 1};
    static const grains_driver_ops two_point_ops = {
        .name = "two-point", .next_time = periodic_next_time, .apply = two_point_step};
    static const grains_driver_ops wall_ops = {
        .name = "wall", .next_time = no_timed_events, .wall = wall_push};
    static const grains_driver_ops wall_gaussian_ops = {
        .name = "wall-gaussian", .next_time = no_timed_events, .wall = wall_thermal};
    grains_driver drv = {NULL, NULL};
    switch (d->kind) {
    case GRAINS_DRIVE_UNIFORM: drv.ops = &uniform_ops; break;
    case GRAINS_DRIVE_CENTRAL_DISC: drv.ops = full_rebuild ? &central_full_ops : &central_ops; break;
    case GRAINS_DRIVE_TWO_POINT: drv.ops = &two_point_ops; break;
    case GRAINS_DRIVE_WALL: drv.ops = &wall_ops; break;
    case GRAINS_DRIVE_WALL_GAUSSIAN: drv.ops = &wall_gaussian_ops; break;
    case GRAINS_DRIVE_NONE: return drv;
    }
    drv.self = d;
    return drv;
}

grains_driver grains_drive_driver(grains_drive_state *d) { return drive_driver(d, 0); }
grains_driver grains_drive_driver_full_rebuild(grains_drive_state *d) { return drive_driver(d, 1); }
