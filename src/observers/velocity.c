#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

grains_vec2 grains_sim_cm_velocity(const grains_sim *sim)
{
    grains_vec2 m = grains_sim_momentum(sim);
    return vec2(m.x / sim->n, m.y / sim->n);
}

int grains_velocity_obs_init(grains_velocity_obs *o, double sigma, double range_sigma, double bin_sigma)
{
    int64_t nbins = (int64_t)llround(2.0 * range_sigma / bin_sigma);
    o->view = NULL;
    return grains_histogram_init(&o->hist, -range_sigma * sigma, range_sigma * sigma, nbins);
}

void grains_velocity_obs_free(grains_velocity_obs *o) { grains_histogram_free(&o->hist); }

static void velocity_on_sample(void *self, const grains_sim *sim)
{
    grains_velocity_obs *o = self;
    if (o->view) { /* the same values in the same order: v_x, v_y of disk 0, 1, ... */
        const grains_sample_view *v = grains_sample_view_of(o->view, sim);
        grains_histogram_add_array(&o->hist, v->v, 2 * (size_t)v->n);
        return;
    }
    grains_vec2 cm = grains_sim_cm_velocity(sim);
    double scale = grains_histogram_scale(&o->hist);
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 v = grains_sim_velocity(sim, i); /* lab (the engine may store them in a moving frame) */
        grains_histogram_add_scaled(&o->hist, v.x - cm.x, scale);
        grains_histogram_add_scaled(&o->hist, v.y - cm.y, scale);
    }
}

static const grains_observer_ops velocity_ops = {.on_sample = velocity_on_sample};

grains_observer grains_velocity_observer(grains_velocity_obs *o)
{
    grains_observer obs = {&velocity_ops, o};
    return obs;
}

/* ---- the kind: one histogram, bins of 0.01 sigma over +-40 sigma ---- */

static void *velocity_create(const grains_observer_setup *s)
{
    grains_velocity_obs *o = calloc(1, sizeof *o);
    if (o && grains_velocity_obs_init(o, s->sigma, 40.0, 0.01) != 0) {
        free(o);
        o = NULL;
    }
    if (o) o->view = s->view;
    return o;
}

static void velocity_destroy(void *self)
{
    if (!self) return;
    grains_velocity_obs_free(self);
    free(self);
}

static int velocity_save(const void *self, hid_t file, const char *group)
{
    const grains_velocity_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    return grains_histogram_save(file, path, &o->hist);
}

static int velocity_load(void *self, hid_t file, const char *group)
{
    grains_velocity_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    return grains_histogram_load(file, path, &o->hist);
}

static int velocity_write(const void *self, const grains_sim *sim, hid_t file)
{
    (void)sim;
    const grains_velocity_obs *o = self;
    return grains_h5_write_histogram(file, GRAINS_DF_VELOCITY_HISTOGRAM, &o->hist);
}

const grains_observer_kind grains_velocity_observer_kind = {
    .name = "velocity", .ops = &velocity_ops, .create = velocity_create, .destroy = velocity_destroy,
    .save = velocity_save, .load = velocity_load, .write = velocity_write};
