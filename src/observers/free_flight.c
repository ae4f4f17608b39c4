/* Free-flight times: the time between successive collisions of each disk. */
#include <stdio.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

#define FREE_FLIGHT_RANGE 20.0   /* time scales */
#define FREE_FLIGHT_BINS 2000

int grains_free_flight_obs_init(grains_free_flight_obs *o, const grains_sim *sim, double time_scale)
{
    o->time_scale = time_scale > 0.0 ? time_scale : 1.0;
    o->t_start = sim->time;
    o->n = sim->n;
    o->disk_collisions = 0;
    o->last = malloc((size_t)sim->n * sizeof *o->last);
    if (!o->last || grains_histogram_init(&o->hist, 0.0, FREE_FLIGHT_RANGE * o->time_scale, FREE_FLIGHT_BINS) != 0) {
        free(o->last);
        o->last = NULL;
        return -1;
    }
    for (int32_t i = 0; i < sim->n; ++i) o->last[i] = -1.0;
    return 0;
}

void grains_free_flight_obs_free(grains_free_flight_obs *o)
{
    grains_histogram_free(&o->hist);
    free(o->last);
    o->last = NULL;
}

static void free_flight_on_collision(void *self, const grains_sim *sim, int32_t i, int32_t j, double lost)
{
    (void)lost;
    grains_free_flight_obs *o = self;
    int32_t disk[2] = {i, j};
    for (int k = 0; k < 2; ++k) {
        double *last = &o->last[disk[k]];
        if (*last >= 0.0) grains_histogram_add(&o->hist, sim->time - *last);
        *last = sim->time;
    }
    o->disk_collisions += 2;
}

static const grains_observer_ops free_flight_ops = {.on_collision = free_flight_on_collision};

grains_observer grains_free_flight_observer(grains_free_flight_obs *o)
{
    grains_observer obs = {&free_flight_ops, o};
    return obs;
}

/* ---- the kind: bins in units of the Enskog mean free time at the start ---- */

static void *free_flight_create(const grains_observer_setup *s)
{
    grains_free_flight_obs *o = calloc(1, sizeof *o);
    if (o && grains_free_flight_obs_init(o, s->sim, s->mean_free_time) != 0) {
        free(o);
        o = NULL;
    }
    return o;
}

static void free_flight_destroy(void *self)
{
    if (!self) return;
    grains_free_flight_obs_free(self);
    free(self);
}

static int free_flight_save(const void *self, hid_t file, const char *group)
{
    const grains_free_flight_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    int rc = grains_histogram_save(file, path, &o->hist);
    rc |= grains_ckpt_put_double(file, group, "t_start", o->t_start);
    rc |= grains_ckpt_put_u64(file, group, "disk_collisions", o->disk_collisions);
    rc |= grains_ckpt_put_doubles(file, group, "last", o->last, (size_t)o->n);
    return rc ? -1 : 0;
}

static int free_flight_load(void *self, hid_t file, const char *group)
{
    grains_free_flight_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    int rc = grains_histogram_load(file, path, &o->hist);
    rc |= grains_ckpt_get_double(file, group, "t_start", &o->t_start);
    rc |= grains_ckpt_get_u64(file, group, "disk_collisions", &o->disk_collisions);
    rc |= grains_ckpt_get_doubles(file, group, "last", o->last, (size_t)o->n);
    return rc ? -1 : 0;
}

/* free_flight/histogram with what the per-disk collision frequency needs */
static int free_flight_write(const void *self, const grains_sim *sim, hid_t f)
{
    const grains_free_flight_obs *o = self;
    int rc = grains_h5_write_histogram(f, GRAINS_DF_FREE_FLIGHT_HISTOGRAM, &o->hist);
    hid_t ds = H5Dopen2(f, GRAINS_DF_FREE_FLIGHT_HISTOGRAM, H5P_DEFAULT);
    if (ds < 0) return -1;
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_MEAN_FREE_TIME_SCALE, o->time_scale);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_DISK_COLLISIONS, (double)o->disk_collisions);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_DISKS, (double)o->n);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_DURATION, sim->time - o->t_start);
    H5Dclose(ds);
    return rc ? -1 : 0;
}

const grains_observer_kind grains_free_flight_observer_kind = {
    .name = "free_flight", .ops = &free_flight_ops, .create = free_flight_create, .destroy = free_flight_destroy,
    .save = free_flight_save, .load = free_flight_load, .write = free_flight_write};
