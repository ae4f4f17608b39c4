#include <math.h>
#include <stdlib.h>

#include "grains/observers.h"

int grains_snapshot_obs_init(grains_snapshot_obs *o, const grains_sim *sim, double every, size_t max_frames)
{
    o->every = every;
    o->next = every > 0.0 ? sim->time : INFINITY;
    o->frames = 0;
    o->max_frames = max_frames;
    o->n = sim->n;
    o->skipped = 0;
    o->time = malloc((max_frames + 1) * sizeof *o->time);
    o->state = malloc((max_frames + 1) * 4 * (size_t)sim->n * sizeof *o->state);
    o->counters = malloc((max_frames + 1) * 2 * sizeof *o->counters);
    if (!o->time || !o->state || !o->counters) {
        grains_snapshot_obs_free(o);
        return -1;
    }
    return 0;
}

void grains_snapshot_obs_free(grains_snapshot_obs *o)
{
    free(o->time);
    free(o->state);
    free(o->counters);
    o->time = o->state = NULL;
    o->counters = NULL;
}

void grains_snapshot_take(grains_snapshot_obs *o, const grains_sim *sim)
{
    double *frame = o->state + o->frames * 4 * (size_t)o->n;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 x = grains_sim_position(sim, i);
        frame[i] = x.x;
        frame[sim->n + i] = x.y;
        frame[2 * sim->n + i] = sim->p[i].vx;
        frame[3 * sim->n + i] = sim->p[i].vy;
    }
    o->counters[2 * o->frames] = sim->collisions;
    o->counters[2 * o->frames + 1] = sim->heatings;
    o->time[o->frames++] = sim->time;
}

static void snapshot_on_sample(void *self, const grains_sim *sim)
{
    grains_snapshot_obs *o = self;
    if (sim->time < o->next) return;
    /* the next multiple of every after now, in one step (a loop of next += every
     * never ended when every was far below the time between samples, or below the
     * spacing of doubles at this time) */
    double k = floor((sim->time - o->next) / o->every) + 1.0;
    o->next += k * o->every;
    if (o->next <= sim->time) o->next = nextafter(sim->time, INFINITY);
    if (o->frames >= o->max_frames) {
        o->skipped++;
        return;
    }
    grains_snapshot_take(o, sim);
}

grains_observer grains_snapshot_observer(grains_snapshot_obs *o)
{
    static const grains_observer_ops ops = {.on_sample = snapshot_on_sample};
    grains_observer obs = {&ops, o};
    return obs;
}
