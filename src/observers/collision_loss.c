/* The kinetic energy lost in each collision. */
#include <stdio.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

#define COLLISION_LOSS_RANGE 20.0 /* energy scales */
#define COLLISION_LOSS_BINS 2000

int grains_collision_loss_obs_init(grains_collision_loss_obs *o, double eta, double temperature)
{
    o->temperature_start = temperature;
    o->energy_scale = (eta < 1.0 ? 1.0 - eta * eta : 1.0) * temperature;
    if (!(o->energy_scale > 0.0)) o->energy_scale = 1.0;
    return grains_histogram_init(&o->hist, 0.0, COLLISION_LOSS_RANGE * o->energy_scale, COLLISION_LOSS_BINS);
}

void grains_collision_loss_obs_free(grains_collision_loss_obs *o) { grains_histogram_free(&o->hist); }

static void collision_loss_on_collision(void *self, const grains_sim *sim, int32_t i, int32_t j, double lost)
{
    (void)sim; (void)i; (void)j;
    grains_collision_loss_obs *o = self;
    grains_histogram_add(&o->hist, lost);
}

static const grains_observer_ops collision_loss_ops = {.on_collision = collision_loss_on_collision};

grains_observer grains_collision_loss_observer(grains_collision_loss_obs *o)
{
    grains_observer obs = {&collision_loss_ops, o};
    return obs;
}

/* ---- the kind: bins in units of (1 - eta^2) T at the start ---- */

static void *collision_loss_create(const grains_observer_setup *s)
{
    grains_collision_loss_obs *o = calloc(1, sizeof *o);
    if (o && grains_collision_loss_obs_init(o, s->sim->eta, s->sigma * s->sigma) != 0) {
        free(o);
        o = NULL;
    }
    return o;
}

static void collision_loss_destroy(void *self)
{
    if (!self) return;
    grains_collision_loss_obs_free(self);
    free(self);
}

static int collision_loss_save(const void *self, hid_t file, const char *group)
{
    const grains_collision_loss_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    return grains_histogram_save(file, path, &o->hist);
}

static int collision_loss_load(void *self, hid_t file, const char *group)
{
    grains_collision_loss_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    return grains_histogram_load(file, path, &o->hist);
}

static int collision_loss_write(const void *self, const grains_sim *sim, hid_t f)
{
    (void)sim;
    const grains_collision_loss_obs *o = self;
    int rc = grains_h5_write_histogram(f, GRAINS_DF_COLLISION_LOSS_HISTOGRAM, &o->hist);
    hid_t ds = H5Dopen2(f, GRAINS_DF_COLLISION_LOSS_HISTOGRAM, H5P_DEFAULT);
    if (ds < 0) return -1;
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_ENERGY_SCALE, o->energy_scale);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_TEMPERATURE_START, o->temperature_start);
    H5Dclose(ds);
    return rc ? -1 : 0;
}

const grains_observer_kind grains_collision_loss_observer_kind = {
    .name = "collision_loss", .ops = &collision_loss_ops, .create = collision_loss_create,
    .destroy = collision_loss_destroy, .save = collision_loss_save, .load = collision_loss_load,
    .write = collision_loss_write};
