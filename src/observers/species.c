/* The species of a mixture (n2 > 0; docs/engine.md, "Mixtures"): each species' velocity
 * components in the centre-of-mass frame (the mass-weighted mean velocity removed) at
 * every velocity sample, as a histogram, as a histogram scaled by the species' own
 * <v_x^2> of that sample (the cooling state's scaled distribution), and per sample the
 * blocked series (blocking.h) [0] <v_x^2>_s, [1] <v_x^4>_s, [2] <c_x^4>_s (the scaled
 * kurtosis), with T_s = m_s <v_x^2>_s (= m_s <v^2>_s / 2 in 2D). The ratio T_1/T_2 of
 * each sample is blocked on its own: it is steady in free cooling while both decay.
 * One species: nothing is observed or written. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

static int species_init(grains_species_obs *o, const grains_sim *sim, double sigma)
{
    o->active = sim->mixture;
    o->n[0] = sim->n1;
    o->n[1] = sim->n - sim->n1;
    o->mass[0] = 1.0;
    o->mass[1] = sim->mass2;
    grains_blocking_init(&o->ratio, 1);
    for (int s = 0; s < 2; ++s) {
        grains_blocking_init(&o->moments[s], 3);
        /* bins of 0.01 sigma_s over +-40 sigma_s, sigma_s = sigma / sqrt(m_s) (equipartition's scale) */
        double ss = sigma / sqrt(o->mass[s]);
        if (grains_histogram_init(&o->hist[s], -40.0 * ss, 40.0 * ss, 8000) != 0 ||
            grains_histogram_init(&o->scaled[s], -40.0, 40.0, 8000) != 0)
            return -1;
    }
    return 0;
}

void grains_species_obs_free(grains_species_obs *o)
{
    for (int s = 0; s < 2; ++s) {
        grains_histogram_free(&o->hist[s]);
        grains_histogram_free(&o->scaled[s]);
    }
}

double grains_species_obs_temperature(const grains_species_obs *o, int s, double *err)
{
    double w[3] = {o->mass[s], 0.0, 0.0};
    if (err) *err = grains_blocking_error(&o->moments[s], w, NULL);
    return o->mass[s] * grains_blocking_mean(&o->moments[s], 0);
}

double grains_species_obs_ratio(const grains_species_obs *o, double *err)
{
    double w[1] = {1.0};
    if (err) *err = grains_blocking_error(&o->ratio, w, NULL);
    return grains_blocking_mean(&o->ratio, 0);
}

double grains_species_obs_scaled_kurtosis(const grains_species_obs *o, int s, double *err)
{
    double w[3] = {0.0, 0.0, 1.0};
    if (err) *err = grains_blocking_error(&o->moments[s], w, NULL);
    return grains_blocking_mean(&o->moments[s], 2);
}

static void species_on_sample(void *self, const grains_sim *sim)
{
    grains_species_obs *o = self;
    if (!o->active) return;
    grains_vec2 cm = grains_sim_cm_velocity(sim);
    double m2[2] = {0.0, 0.0}, m4[2] = {0.0, 0.0};
    for (int32_t i = 0; i < sim->n; ++i) {
        int s = grains_sim_species(sim, i);
        grains_vec2 v = grains_sim_velocity(sim, i);
        double vx = v.x - cm.x, vy = v.y - cm.y;
        grains_histogram_add(&o->hist[s], vx);
        grains_histogram_add(&o->hist[s], vy);
        m2[s] += vx * vx + vy * vy;
        m4[s] += vx * vx * vx * vx + vy * vy * vy * vy;
    }
    double x[2][3];
    for (int s = 0; s < 2; ++s) {
        m2[s] /= 2.0 * o->n[s];
        m4[s] /= 2.0 * o->n[s];
        if (!(m2[s] > 0.0)) return; /* a species at rest: nothing to scale */
        x[s][0] = m2[s];
        x[s][1] = m4[s];
        x[s][2] = m4[s] / (m2[s] * m2[s]);
    }
    for (int s = 0; s < 2; ++s) grains_blocking_add(&o->moments[s], x[s]);
    double r = o->mass[0] * m2[0] / (o->mass[1] * m2[1]);
    grains_blocking_add(&o->ratio, &r);
    double inv[2] = {1.0 / sqrt(m2[0]), 1.0 / sqrt(m2[1])};
    for (int32_t i = 0; i < sim->n; ++i) {
        int s = grains_sim_species(sim, i);
        grains_vec2 v = grains_sim_velocity(sim, i);
        grains_histogram_add(&o->scaled[s], (v.x - cm.x) * inv[s]);
        grains_histogram_add(&o->scaled[s], (v.y - cm.y) * inv[s]);
    }
}

/* q per species (summary.json species[].q) needs each species' collisions per particle */
static void species_on_collision(void *self, const grains_sim *sim, int32_t i, int32_t j, double energy_lost)
{
    (void)energy_lost;
    grains_species_obs *o = self;
    if (!o->active) return;
    ++o->collisions[grains_sim_species(sim, i)];
    ++o->collisions[grains_sim_species(sim, j)];
}

static const grains_observer_ops species_ops = {.on_collision = species_on_collision, .on_sample = species_on_sample};

static void *species_create(const grains_observer_setup *s)
{
    grains_species_obs *o = calloc(1, sizeof *o);
    if (o && species_init(o, s->sim, s->sigma) != 0) {
        grains_species_obs_free(o);
        free(o);
        o = NULL;
    }
    return o;
}

static void species_destroy(void *self)
{
    if (!self) return;
    grains_species_obs_free(self);
    free(self);
}

static int species_save(const void *self, hid_t file, const char *group)
{
    const grains_species_obs *o = self;
    char path[512];
    int rc = 0;
    for (int s = 0; s < 2; ++s) {
        snprintf(path, sizeof path, "%s/%d/histogram", group, s + 1);
        rc |= grains_histogram_save(file, path, &o->hist[s]);
        snprintf(path, sizeof path, "%s/%d/scaled", group, s + 1);
        rc |= grains_histogram_save(file, path, &o->scaled[s]);
        snprintf(path, sizeof path, "%s/%d/moments", group, s + 1);
        rc |= grains_blocking_save(&o->moments[s], file, path);
    }
    snprintf(path, sizeof path, "%s/ratio", group);
    rc |= grains_blocking_save(&o->ratio, file, path);
    rc |= grains_ckpt_put_u64s(file, group, "collisions", o->collisions, 2);
    return rc ? -1 : 0;
}

static int species_load(void *self, hid_t file, const char *group)
{
    grains_species_obs *o = self;
    char path[512];
    int rc = 0;
    for (int s = 0; s < 2; ++s) {
        snprintf(path, sizeof path, "%s/%d/histogram", group, s + 1);
        rc |= grains_histogram_load(file, path, &o->hist[s]);
        snprintf(path, sizeof path, "%s/%d/scaled", group, s + 1);
        rc |= grains_histogram_load(file, path, &o->scaled[s]);
        snprintf(path, sizeof path, "%s/%d/moments", group, s + 1);
        rc |= grains_blocking_load(&o->moments[s], file, path);
    }
    snprintf(path, sizeof path, "%s/ratio", group);
    rc |= grains_blocking_load(&o->ratio, file, path);
    rc |= grains_ckpt_get_u64s(file, group, "collisions", o->collisions, 2);
    return rc ? -1 : 0;
}

/* data.h5: species/<k>/histogram and species/<k>/scaled_histogram (k = 1, 2), with the
 * species' mass, number and temperature as attributes of the histogram; nothing for
 * one species (the file keeps its bytes). */
static int species_write(const void *self, const grains_sim *sim, hid_t file)
{
    const grains_species_obs *o = self;
    if (!o->active) return 0;
    int rc = 0;
    for (int s = 0; s < 2 && !rc; ++s) {
        char path[128];
        snprintf(path, sizeof path, GRAINS_DF_SPECIES_HISTOGRAM_FMT, s + 1);
        rc |= grains_h5_write_histogram(file, path, &o->hist[s]);
        hid_t ds = rc ? -1 : H5Dopen2(file, path, H5P_DEFAULT);
        if (ds < 0) return -1;
        rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_MASS, o->mass[s]);
        rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_RADIUS, s == 0 ? sim->radius1 : sim->radius2);
        rc |= grains_h5_set_attr_int64(ds, GRAINS_DF_ATTR_DISKS, o->n[s]);
        rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_TEMPERATURE, grains_species_obs_temperature(o, s, NULL));
        H5Dclose(ds);
        snprintf(path, sizeof path, GRAINS_DF_SPECIES_SCALED_FMT, s + 1);
        rc |= grains_h5_write_histogram(file, path, &o->scaled[s]);
        /* the statistical inefficiency of the species' kurtosis, as the whole gas's
         * (grains_velocity_obs_inefficiency: the same series [0] <v_x^2>, [1] <v_x^4>) */
        grains_velocity_obs *v = malloc(sizeof *v);
        if (!v) return -1;
        v->hist = o->hist[s];
        v->moments = o->moments[s];
        double g = grains_velocity_obs_inefficiency(v);
        free(v);
        char raw[128];
        snprintf(raw, sizeof raw, GRAINS_DF_SPECIES_HISTOGRAM_FMT, s + 1);
        rc |= grains_velocity_set_inefficiency_attr(file, raw, g);
        rc |= grains_velocity_set_inefficiency_attr(file, path, g);
    }
    return rc ? -1 : 0;
}

const grains_observer_kind grains_species_observer_kind = {
    .name = "species", .ops = &species_ops, .create = species_create, .destroy = species_destroy,
    .save = species_save, .load = species_load, .write = species_write};
