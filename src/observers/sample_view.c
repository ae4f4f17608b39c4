/* The state at a sample, computed once for every observer (sample_view.h). */
#include "grains/sample_view.h"
#include "grains/observers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int grains_sample_view_init(grains_sample_view *v, int32_t n)
{
    memset(v, 0, sizeof *v);
    if (n < 0) return -1;
    v->n = n;
    size_t k = (size_t)(n > 0 ? n : 1);
    v->x = malloc(k * sizeof *v->x);
    v->y = malloc(k * sizeof *v->y);
    v->own_lab_x = malloc(k * sizeof *v->own_lab_x);
    v->own_lab_y = malloc(k * sizeof *v->own_lab_y);
    v->v = malloc(2 * k * sizeof *v->v);
    if (!v->x || !v->y || !v->own_lab_x || !v->own_lab_y || !v->v) {
        grains_sample_view_free(v);
        return -1;
    }
    return 0;
}

void grains_sample_view_free(grains_sample_view *v)
{
    free(v->x); free(v->y); free(v->own_lab_x); free(v->own_lab_y); free(v->v);
    memset(v, 0, sizeof *v);
}

/* x wrapped into [0, L): sim.c's wrap_into_box (x is within a few L of the box) */
static inline double wrap_into_box(double x, double L)
{
    if (x >= L) x -= L;
    else if (x < 0.0) x += L;
    if (!(x >= 0.0 && x < L)) {
        x -= L * floor(x / L);
        if (x >= L) x = 0.0;
    }
    return x;
}

const grains_sample_view *grains_sample_view_of(grains_sample_view *v, const grains_sim *sim)
{
    if (v->filled && v->sim == sim && v->samples == sim->samples && v->events == sim->events && v->time == sim->time)
        return v;
    int32_t n = v->n;
    const grains_particle *p = sim->p;
    double t = sim->time, ux = sim->frame_u.x, uy = sim->frame_u.y;
    double *x = v->x, *y = v->y, *vel = v->v;
    /* one pass: positions at t (position_at), lab velocities (grains_sim_velocity) and
     * their sum in index order (grains_sim_momentum) */
    double mx = 0.0, my = 0.0;
    for (int32_t i = 0; i < n; ++i) {
        double dt = t - p[i].t;
        x[i] = p[i].x + p[i].vx * dt;
        y[i] = p[i].y + p[i].vy * dt;
        double vx = p[i].vx + ux, vy = p[i].vy + uy;
        vel[2 * i] = vx;
        vel[2 * i + 1] = vy;
        mx += vx;
        my += vy;
    }
    v->cm = vec2(mx / sim->n, my / sim->n); /* grains_sim_cm_velocity */
    if (sim->mixture) v->cm = grains_sim_cm_velocity(sim); /* (mass-weighted) */
    double v2 = 0.0;
    for (int32_t k = 0; k < 2 * n; k += 2) {
        vel[k] -= v->cm.x;
        vel[k + 1] -= v->cm.y;
        v2 += vel[k] * vel[k] + vel[k + 1] * vel[k + 1];
    }
    v->temperature = n > 0 ? v2 / (2.0 * n) : 0.0;
    if (sim->frame_moved) {
        /* grains_sim_position: the frame's displacement D = frame_x + frame_u (t - frame_t)
         * added and wrapped into [0, L), the same expressions as sim.c's frame_displacement
         * and wrap_into_box (the test compares with grains_sim_position to the bit) */
        double s = t - sim->frame_t, L = sim->size;
        double dx = sim->frame_x.x + sim->frame_u.x * s, dy = sim->frame_x.y + sim->frame_u.y * s;
        for (int32_t i = 0; i < n; ++i) {
            v->own_lab_x[i] = wrap_into_box(x[i] + dx, L);
            v->own_lab_y[i] = wrap_into_box(y[i] + dy, L);
        }
        v->lab_x = v->own_lab_x;
        v->lab_y = v->own_lab_y;
    } else {
        v->lab_x = x;
        v->lab_y = y;
    }
    v->filled = 1;
    v->sim = sim;
    v->samples = sim->samples;
    v->events = sim->events;
    v->time = t;
    return v;
}
