#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

int grains_timeseries_obs_init(grains_timeseries_obs *o, size_t cap)
{
    o->len = 0;
    o->cap = cap < 2 ? 2 : cap;
    o->stride = 1;
    o->seen = 0;
    o->time = malloc(o->cap * sizeof *o->time);
    o->energy = malloc(o->cap * sizeof *o->energy);
    o->collisions = malloc(o->cap * sizeof *o->collisions);
    o->heatings = malloc(o->cap * sizeof *o->heatings);
    if (!o->time || !o->energy || !o->collisions || !o->heatings) {
        grains_timeseries_obs_free(o);
        return -1;
    }
    return 0;
}

void grains_timeseries_obs_free(grains_timeseries_obs *o)
{
    free(o->time); free(o->energy); free(o->collisions); free(o->heatings);
    o->time = o->energy = NULL;
    o->collisions = o->heatings = NULL;
}

static void timeseries_on_sample(void *self, const grains_sim *sim)
{
    grains_timeseries_obs *o = self;
    if (o->seen++ % o->stride) return;
    if (o->len == o->cap) {
        /* keep every other point and double the stride: bounded memory, even spacing */
        for (size_t k = 0; k < o->len / 2; ++k) {
            o->time[k] = o->time[2 * k];
            o->energy[k] = o->energy[2 * k];
            o->collisions[k] = o->collisions[2 * k];
            o->heatings[k] = o->heatings[2 * k];
        }
        o->len /= 2;
        o->stride *= 2;
        if ((o->seen - 1) % o->stride) return;
    }
    o->time[o->len] = sim->time;
    o->energy[o->len] = sim->kinetic_energy;
    o->collisions[o->len] = sim->collisions;
    o->heatings[o->len] = sim->heatings;
    o->len++;
}

static const grains_observer_ops timeseries_ops = {.on_sample = timeseries_on_sample};

grains_observer grains_timeseries_observer(grains_timeseries_obs *o)
{
    grains_observer obs = {&timeseries_ops, o};
    return obs;
}

/* ---- the kind: a buffer of 2^16 points ---- */

static void *timeseries_create(const grains_observer_setup *s)
{
    (void)s;
    grains_timeseries_obs *o = calloc(1, sizeof *o);
    if (o && grains_timeseries_obs_init(o, 1u << 16) != 0) {
        free(o);
        o = NULL;
    }
    return o;
}

static void timeseries_destroy(void *self)
{
    if (!self) return;
    grains_timeseries_obs_free(self);
    free(self);
}

/* the points kept (len of them, capacity from create), the stride and the samples seen */
static int timeseries_save(const void *self, hid_t file, const char *group)
{
    const grains_timeseries_obs *o = self;
    int rc = 0;
    rc |= grains_ckpt_put_u64(file, group, "len", (uint64_t)o->len);
    rc |= grains_ckpt_put_u64(file, group, "stride", o->stride);
    rc |= grains_ckpt_put_u64(file, group, "seen", o->seen);
    rc |= grains_ckpt_put_doubles(file, group, "time", o->time, o->len);
    rc |= grains_ckpt_put_doubles(file, group, "energy", o->energy, o->len);
    rc |= grains_ckpt_put_u64s(file, group, "collisions", o->collisions, o->len);
    rc |= grains_ckpt_put_u64s(file, group, "heatings", o->heatings, o->len);
    return rc ? -1 : 0;
}

static int timeseries_load(void *self, hid_t file, const char *group)
{
    grains_timeseries_obs *o = self;
    uint64_t len, stride, seen;
    if (grains_ckpt_get_u64(file, group, "len", &len) || grains_ckpt_get_u64(file, group, "stride", &stride) ||
        grains_ckpt_get_u64(file, group, "seen", &seen) || len > o->cap || stride < 1)
        return -1;
    o->len = (size_t)len;
    o->stride = stride;
    o->seen = seen;
    int rc = 0;
    rc |= grains_ckpt_get_doubles(file, group, "time", o->time, o->len);
    rc |= grains_ckpt_get_doubles(file, group, "energy", o->energy, o->len);
    rc |= grains_ckpt_get_u64s(file, group, "collisions", o->collisions, o->len);
    rc |= grains_ckpt_get_u64s(file, group, "heatings", o->heatings, o->len);
    return rc ? -1 : 0;
}

static int timeseries_write(const void *self, const grains_sim *sim, hid_t file)
{
    (void)sim;
    const grains_timeseries_obs *o = self;
    int rc = 0;
    rc |= grains_h5_write_doubles(file, GRAINS_DF_TIMESERIES_TIME, o->time, o->len);
    rc |= grains_h5_write_doubles(file, GRAINS_DF_TIMESERIES_ENERGY, o->energy, o->len);
    rc |= grains_h5_write_u64s(file, GRAINS_DF_TIMESERIES_COLLISIONS, o->collisions, o->len);
    rc |= grains_h5_write_u64s(file, GRAINS_DF_TIMESERIES_HEATINGS, o->heatings, o->len);
    return rc ? -1 : 0;
}

const grains_observer_kind grains_timeseries_observer_kind = {
    .name = "timeseries", .ops = &timeseries_ops, .create = timeseries_create, .destroy = timeseries_destroy,
    .save = timeseries_save, .load = timeseries_load, .write = timeseries_write};
