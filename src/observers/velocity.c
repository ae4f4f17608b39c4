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
    const double total = grains_sim_total_mass(sim); /* (n for one species: the same bits) */
    return vec2(m.x / total, m.y / total);
}

int grains_velocity_obs_init(grains_velocity_obs *o, double sigma, double range_sigma, double bin_sigma)
{
    int64_t nbins = (int64_t)llround(2.0 * range_sigma / bin_sigma);
    o->view = NULL;
    o->c = NULL;
    grains_blocking_init(&o->moments, 4);
    if (grains_histogram_init(&o->scaled, -range_sigma, range_sigma, nbins) != 0) return -1;
    if (grains_histogram_init(&o->speed, 0.0, 10.0, 1000) != 0) {
        grains_histogram_free(&o->scaled);
        return -1;
    }
    if (grains_histogram_init(&o->hist, -range_sigma * sigma, range_sigma * sigma, nbins) != 0) {
        grains_histogram_free(&o->scaled);
        grains_histogram_free(&o->speed);
        return -1;
    }
    return 0;
}

void grains_velocity_obs_free(grains_velocity_obs *o)
{
    grains_histogram_free(&o->hist);
    grains_histogram_free(&o->scaled);
    grains_histogram_free(&o->speed);
    free(o->c);
    o->c = NULL;
}

/* The sample's moments and its components scaled by its own temperature: sums over
 * the 2n components v[k] (centre-of-mass frame) of v^2 and v^4, and over the n disks
 * of |v|^4. T = <v_x^2> of the sample; c = v / sqrt(T). */
static void scaled_sample(grains_velocity_obs *o, const double *v, int32_t n)
{
    double s2 = 0.0, s4 = 0.0, q4 = 0.0;
    for (int32_t i = 0; i < n; ++i) {
        double x2 = v[2 * i] * v[2 * i], y2 = v[2 * i + 1] * v[2 * i + 1];
        s2 += x2 + y2;
        s4 += x2 * x2 + y2 * y2;
        q4 += (x2 + y2) * (x2 + y2);
    }
    double m2 = s2 / (2.0 * n), m4 = s4 / (2.0 * n);
    if (!(m2 > 0.0)) return; /* a gas at rest: nothing to scale */
    double inv = 1.0 / sqrt(m2);
    for (int32_t k = 0; k < 2 * n; ++k) o->c[k] = v[k] * inv;
    grains_histogram_add_array(&o->scaled, o->c, 2 * (size_t)n);
    /* the speeds c = |v| / sqrt(2 m2) */
    double *c = o->c + 2 * (size_t)n, inv2 = 0.5 / m2;
    for (int32_t i = 0; i < n; ++i)
        c[i] = sqrt((v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1]) * inv2);
    grains_histogram_add_array(&o->speed, c, (size_t)n);
    /* <|v|^4> / <|v|^2>^2 = 2 (1 + a2) in 2D, <|v|^2> = 2 m2. A sample normalised by its
     * own temperature has E[q] = 2 N / (N + 1) for a Maxwellian (|v|^2 exponential, so
     * |v_i|^2 / sum |v|^2 is Dirichlet(1, ..., 1): E[(x_1 / S)^2] = 2 / (N (N + 1))): the
     * factor (N + 1) / N makes a2 and the scaled kurtosis exact there (the bias left
     * is of order a2 / N) */
    double fix = (double)(n + 1) / (double)n;
    double x[4] = {m2, m4, fix * (q4 / n) / (8.0 * m2 * m2) - 1.0, fix * m4 / (m2 * m2)};
    grains_blocking_add(&o->moments, x);
}

/* The variance of the kurtosis K = <v^4>/<v^2>^2 from blocking over its variance if the
 * histogram's values were independent: the delta method with the moments mu_k of the
 * histogram (bin centres), Var K = [(mu8 - mu4^2)/mu2^4 - 4 mu4 (mu6 - mu2 mu4)/mu2^5
 * + 4 mu4^2 (mu4 - mu2^2)/mu2^6] / n. NaN when the run is too short for blocking. */
double grains_velocity_obs_inefficiency(const grains_velocity_obs *o)
{
    const grains_histogram *h = &o->hist;
    double M2 = grains_blocking_mean(&o->moments, GRAINS_VM_V2), M4 = grains_blocking_mean(&o->moments, GRAINS_VM_V4);
    double w[4] = {-2.0 * M4 / (M2 * M2 * M2), 1.0 / (M2 * M2), 0.0, 0.0};
    double err = grains_blocking_error(&o->moments, w, NULL);
    double n = 0.0, mu[5] = {0}; /* mu[k]: sum of x^(2k) */
    for (int64_t b = 0; b < h->nbins; ++b) {
        double c = (double)h->counts[b], x2 = grains_histogram_bin_centre(h, b);
        x2 *= x2;
        n += c;
        mu[1] += c * x2;
        mu[2] += c * x2 * x2;
        mu[3] += c * x2 * x2 * x2;
        mu[4] += c * x2 * x2 * x2 * x2;
    }
    if (!(n > 0.0) || isnan(err)) return NAN;
    double m2 = mu[1] / n, m4 = mu[2] / n, m6 = mu[3] / n, m8 = mu[4] / n;
    double var = ((m8 - m4 * m4) / pow(m2, 4) - 4.0 * m4 * (m6 - m2 * m4) / pow(m2, 5) +
                  4.0 * m4 * m4 * (m4 - m2 * m2) / pow(m2, 6)) / n;
    return var > 0.0 ? err * err / var : NAN;
}

static void velocity_on_sample(void *self, const grains_sim *sim)
{
    grains_velocity_obs *o = self;
    if (o->view) { /* the same values in the same order: v_x, v_y of disk 0, 1, ... */
        const grains_sample_view *v = grains_sample_view_of(o->view, sim);
        grains_histogram_add_array(&o->hist, v->v, 2 * (size_t)v->n);
        if (o->c) scaled_sample(o, v->v, v->n);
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
    if (o && s->view) {
        o->view = s->view;
        o->c = malloc(3 * (size_t)(s->sim->n > 0 ? s->sim->n : 1) * sizeof *o->c);
        if (!o->c) {
            grains_velocity_obs_free(o);
            free(o);
            o = NULL;
        }
    }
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
    int rc = grains_histogram_save(file, path, &o->hist);
    snprintf(path, sizeof path, "%s/scaled", group);
    rc |= grains_histogram_save(file, path, &o->scaled);
    snprintf(path, sizeof path, "%s/speed", group);
    rc |= grains_histogram_save(file, path, &o->speed);
    snprintf(path, sizeof path, "%s/moments", group);
    rc |= grains_blocking_save(&o->moments, file, path);
    return rc ? -1 : 0;
}

static int velocity_load(void *self, hid_t file, const char *group)
{
    grains_velocity_obs *o = self;
    char path[512];
    snprintf(path, sizeof path, "%s/histogram", group);
    int rc = grains_histogram_load(file, path, &o->hist);
    snprintf(path, sizeof path, "%s/scaled", group);
    rc |= grains_histogram_load(file, path, &o->scaled);
    snprintf(path, sizeof path, "%s/speed", group);
    rc |= grains_histogram_load(file, path, &o->speed);
    snprintf(path, sizeof path, "%s/moments", group);
    rc |= grains_blocking_load(&o->moments, file, path);
    return rc ? -1 : 0;
}

static int velocity_write(const void *self, const grains_sim *sim, hid_t file)
{
    (void)sim;
    const grains_velocity_obs *o = self;
    int rc = grains_h5_write_histogram(file, GRAINS_DF_VELOCITY_HISTOGRAM, &o->hist);
    rc |= grains_h5_write_histogram(file, GRAINS_DF_VELOCITY_SCALED, &o->scaled);
    rc |= grains_h5_write_histogram(file, GRAINS_DF_VELOCITY_SPEED, &o->speed);
    double g = grains_velocity_obs_inefficiency(o);
    const char *const paths[] = {GRAINS_DF_VELOCITY_HISTOGRAM, GRAINS_DF_VELOCITY_SCALED, GRAINS_DF_VELOCITY_SPEED};
    for (int k = 0; k < 3 && !rc; ++k) rc |= grains_velocity_set_inefficiency_attr(file, paths[k], g);
    return rc ? -1 : 0;
}

int grains_velocity_set_inefficiency_attr(hid_t file, const char *path, double g)
{
    hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
    if (ds < 0) return -1;
    int rc = grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_INEFFICIENCY, g);
    H5Dclose(ds);
    return rc ? -1 : 0;
}

const grains_observer_kind grains_velocity_observer_kind = {
    .name = "velocity", .ops = &velocity_ops, .create = velocity_create, .destroy = velocity_destroy,
    .save = velocity_save, .load = velocity_load, .write = velocity_write};
