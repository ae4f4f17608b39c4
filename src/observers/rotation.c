/* The spins of rough disks (sim.h, grains_sim.w): at every velocity sample the
 * translational and rotational temperatures, T_tr = <|v - v_cm|^2>/2 and T_rot = I <w^2>
 * (unit masses, I = inertia r^2; one degree of freedom each, so equipartition is T_rot =
 * T_tr), their ratio, and the distribution of the scaled spin c_w = w sqrt(I / T_rot(t)),
 * each sample scaled by its own T_rot (a Gaussian has unit variance and kurtosis 3). A
 * run of smooth disks (no spins) records and writes nothing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

#define ROTATION_SERIES_CAP (1u << 16)
#define ROTATION_HIST_HALF_WIDTH 8.0 /* units of sqrt(T_rot / I) */
#define ROTATION_HIST_BINS 1600

static void rotation_free(grains_rotation_obs *o)
{
    grains_histogram_free(&o->scaled);
    free(o->time);
    free(o->t_tr);
    free(o->t_rot);
    o->time = o->t_tr = o->t_rot = NULL;
}

int grains_rotation_obs_init(grains_rotation_obs *o, const grains_sim *sim, grains_sample_view *view)
{
    *o = (grains_rotation_obs){0};
    o->active = sim->w != NULL;
    o->view = view;
    o->inertia = sim->inertia * sim->radius * sim->radius;
    grains_blocking_init(&o->ratios, GRAINS_ROT_DIM);
    if (!o->active) return 0;
    grains_thinning_init(&o->thin, ROTATION_SERIES_CAP);
    o->time = malloc(ROTATION_SERIES_CAP * sizeof *o->time);
    o->t_tr = malloc(ROTATION_SERIES_CAP * sizeof *o->t_tr);
    o->t_rot = malloc(ROTATION_SERIES_CAP * sizeof *o->t_rot);
    if (!o->time || !o->t_tr || !o->t_rot ||
        grains_histogram_init(&o->scaled, -ROTATION_HIST_HALF_WIDTH, ROTATION_HIST_HALF_WIDTH, ROTATION_HIST_BINS) != 0) {
        rotation_free(o);
        return -1;
    }
    return 0;
}

void grains_rotation_obs_free(grains_rotation_obs *o) { rotation_free(o); }

/* T_tr of the sample: the shared view's, else the same sum here (sample_view.h) */
static double translational_temperature(grains_rotation_obs *o, const grains_sim *sim)
{
    if (o->view) return grains_sample_view_of(o->view, sim)->temperature;
    grains_vec2 cm = vec2_scale(grains_sim_momentum(sim), 1.0 / sim->n);
    double v2 = 0.0;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 v = vec2_sub(grains_sim_velocity(sim, i), cm);
        v2 += v.x * v.x + v.y * v.y;
    }
    return v2 / (2.0 * sim->n);
}

static void rotation_on_sample(void *self, const grains_sim *sim)
{
    grains_rotation_obs *o = self;
    if (!o->active) return;
    double w2 = 0.0;
    for (int32_t i = 0; i < sim->n; ++i) w2 += sim->w[i] * sim->w[i];
    double t_rot = o->inertia * w2 / sim->n, t_tr = translational_temperature(o, sim);
    double x[GRAINS_ROT_DIM] = {t_tr, t_rot, t_tr > 0.0 ? t_rot / t_tr : 0.0};
    grains_blocking_add(&o->ratios, x);
    if (t_rot > 0.0) {
        double scale = sqrt(o->inertia / t_rot);
        for (int32_t i = 0; i < sim->n; ++i) grains_histogram_add(&o->scaled, sim->w[i] * scale);
    }
    size_t full = o->thin.len;
    int halve;
    long k = grains_thinning_slot(&o->thin, &halve);
    if (halve) {
        grains_thinning_halve_doubles(o->time, full);
        grains_thinning_halve_doubles(o->t_tr, full);
        grains_thinning_halve_doubles(o->t_rot, full);
    }
    if (k < 0) return;
    o->time[k] = sim->time;
    o->t_tr[k] = t_tr;
    o->t_rot[k] = t_rot;
}

static const grains_observer_ops rotation_ops = {.on_sample = rotation_on_sample};

grains_observer grains_rotation_observer(grains_rotation_obs *o)
{
    grains_observer obs = {&rotation_ops, o};
    return obs;
}

/* ---- the kind ---- */

static void *rotation_create(const grains_observer_setup *s)
{
    grains_rotation_obs *o = calloc(1, sizeof *o);
    if (o && grains_rotation_obs_init(o, s->sim, s->view) != 0) {
        free(o);
        o = NULL;
    }
    return o;
}

static void rotation_destroy(void *self)
{
    if (!self) return;
    grains_rotation_obs_free(self);
    free(self);
}

static int rotation_save(const void *self, hid_t file, const char *group)
{
    const grains_rotation_obs *o = self;
    /* (an inactive one saves only that it is: every kind has its group) */
    if (grains_ckpt_put_u64(file, group, "active", (uint64_t)o->active) != 0) return -1;
    if (!o->active) return 0;
    char path[512];
    int rc = 0;
    snprintf(path, sizeof path, "%s/ratios", group);
    rc |= grains_blocking_save(&o->ratios, file, path);
    snprintf(path, sizeof path, "%s/scaled_histogram", group);
    rc |= grains_histogram_save(file, path, &o->scaled);
    rc |= grains_thinning_save(&o->thin, file, group);
    rc |= grains_ckpt_put_doubles(file, group, "time", o->time, o->thin.len);
    rc |= grains_ckpt_put_doubles(file, group, "t_tr", o->t_tr, o->thin.len);
    rc |= grains_ckpt_put_doubles(file, group, "t_rot", o->t_rot, o->thin.len);
    return rc ? -1 : 0;
}

static int rotation_load(void *self, hid_t file, const char *group)
{
    grains_rotation_obs *o = self;
    uint64_t active;
    if (grains_ckpt_get_u64(file, group, "active", &active) != 0 || active != (uint64_t)o->active) return -1;
    if (!o->active) return 0;
    char path[512];
    snprintf(path, sizeof path, "%s/ratios", group);
    if (grains_blocking_load(&o->ratios, file, path) != 0 || o->ratios.dim != GRAINS_ROT_DIM) return -1;
    snprintf(path, sizeof path, "%s/scaled_histogram", group);
    if (grains_histogram_load(file, path, &o->scaled) != 0) return -1;
    if (grains_thinning_load(&o->thin, file, group) != 0) return -1;
    int rc = 0;
    rc |= grains_ckpt_get_doubles(file, group, "time", o->time, o->thin.len);
    rc |= grains_ckpt_get_doubles(file, group, "t_tr", o->t_tr, o->thin.len);
    rc |= grains_ckpt_get_doubles(file, group, "t_rot", o->t_rot, o->thin.len);
    return rc ? -1 : 0;
}

static int rotation_write(const void *self, const grains_sim *sim, hid_t file)
{
    (void)sim;
    const grains_rotation_obs *o = self;
    if (!o->active) return 0;
    int rc = 0;
    rc |= grains_h5_write_histogram(file, GRAINS_DF_ROTATION_SCALED, &o->scaled);
    rc |= grains_h5_write_doubles(file, GRAINS_DF_ROTATION_TIME, o->time, o->thin.len);
    rc |= grains_h5_write_doubles(file, GRAINS_DF_ROTATION_T_TR, o->t_tr, o->thin.len);
    rc |= grains_h5_write_doubles(file, GRAINS_DF_ROTATION_T_ROT, o->t_rot, o->thin.len);
    hid_t ds = rc ? -1 : H5Dopen2(file, GRAINS_DF_ROTATION_SCALED, H5P_DEFAULT);
    if (ds < 0) return -1;
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_INERTIA, sim->inertia);
    rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_BETA, sim->beta);
    H5Dclose(ds);
    return rc ? -1 : 0;
}

const grains_observer_kind grains_rotation_observer_kind = {
    .name = "rotation", .ops = &rotation_ops, .create = rotation_create, .destroy = rotation_destroy,
    .save = rotation_save, .load = rotation_load, .write = rotation_write};
