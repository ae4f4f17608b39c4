#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

int grains_timeseries_obs_init(grains_timeseries_obs *o, size_t cap)
{
    grains_thinning_init(&o->thin, cap);
    size_t n = o->thin.cap;
    o->time = malloc(n * sizeof *o->time);
    o->energy = malloc(n * sizeof *o->energy);
    o->collisions = malloc(n * sizeof *o->collisions);
    o->heatings = malloc(n * sizeof *o->heatings);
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
    size_t full = o->thin.len;
    int halve;
    long k = grains_thinning_slot(&o->thin, &halve);
    if (halve) {
        grains_thinning_halve_doubles(o->time, full);
        grains_thinning_halve_doubles(o->energy, full);
        grains_thinning_halve_u64s(o->collisions, full);
        grains_thinning_halve_u64s(o->heatings, full);
    }
    if (k < 0) return;
    o->time[k] = sim->time;
    o->energy[k] = sim->kinetic_energy;
    o->collisions[k] = sim->collisions;
    o->heatings[k] = sim->heatings;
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
    size_t len = o->thin.len;
    int rc = grains_thinning_save(&o->thin, file, group);
    rc |= grains_ckpt_put_doubles(file, group, "time", o->time, len);
    rc |= grains_ckpt_put_doubles(file, group, "energy", o->energy, len);
    rc |= grains_ckpt_put_u64s(file, group, "collisions", o->collisions, len);
    rc |= grains_ckpt_put_u64s(file, group, "heatings", o->heatings, len);
    return rc ? -1 : 0;
}

static int timeseries_load(void *self, hid_t file, const char *group)
{
    grains_timeseries_obs *o = self;
    if (grains_thinning_load(&o->thin, file, group) != 0) return -1;
    size_t len = o->thin.len;
    int rc = 0;
    rc |= grains_ckpt_get_doubles(file, group, "time", o->time, len);
    rc |= grains_ckpt_get_doubles(file, group, "energy", o->energy, len);
    rc |= grains_ckpt_get_u64s(file, group, "collisions", o->collisions, len);
    rc |= grains_ckpt_get_u64s(file, group, "heatings", o->heatings, len);
    return rc ? -1 : 0;
}

static int timeseries_write(const void *self, const grains_sim *sim, hid_t file)
{
    (void)sim;
    const grains_timeseries_obs *o = self;
    int rc = 0;
    size_t len = o->thin.len;
    rc |= grains_h5_write_doubles(file, GRAINS_DF_TIMESERIES_TIME, o->time, len);
    rc |= grains_h5_write_doubles(file, GRAINS_DF_TIMESERIES_ENERGY, o->energy, len);
    rc |= grains_h5_write_u64s(file, GRAINS_DF_TIMESERIES_COLLISIONS, o->collisions, len);
    rc |= grains_h5_write_u64s(file, GRAINS_DF_TIMESERIES_HEATINGS, o->heatings, len);
    return rc ? -1 : 0;
}

const grains_observer_kind grains_timeseries_observer_kind = {
    .name = "timeseries", .ops = &timeseries_ops, .create = timeseries_create, .destroy = timeseries_destroy,
    .save = timeseries_save, .load = timeseries_load, .write = timeseries_write};
