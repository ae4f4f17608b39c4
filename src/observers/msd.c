/* The mean-squared displacement and self-diffusion (include/grains/msd.h). */
#include "grains/msd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/output.h"

double grains_msd_slope_d(const double *tau, const double *m, size_t n, double tau_from)
{
    double st = 0.0, sm = 0.0;
    size_t k = 0;
    for (size_t j = 0; j < n; ++j)
        if (tau[j] >= tau_from) st += tau[j], sm += m[j], ++k;
    if (k < 2) return NAN;
    double mt = st / (double)k, mm = sm / (double)k, stt = 0.0, stm = 0.0;
    for (size_t j = 0; j < n; ++j)
        if (tau[j] >= tau_from) stt += (tau[j] - mt) * (tau[j] - mt), stm += (tau[j] - mt) * (m[j] - mm);
    return stt > 0.0 ? 0.25 * stm / stt : NAN;
}

int grains_msd_obs_init(grains_msd_obs *o, const grains_sim *sim, double time_scale)
{
    memset(o, 0, sizeof *o);
    o->n = sim->n;
    o->active = sim->box == GRAINS_BOX_PERIODIC;
    o->segment = GRAINS_MSD_SEGMENT * (time_scale > 0.0 ? time_scale : 1.0);
    o->L = sim->size;
    o->t0 = -INFINITY; /* no segment yet: the first moment starts one */
    o->x0 = malloc(4 * (size_t)sim->n * sizeof *o->x0); /* x0, then the scratch of a sample */
    return o->x0 ? 0 : -1;
}

void grains_msd_obs_free(grains_msd_obs *o)
{
    free(o->x0);
    o->x0 = NULL;
}

void grains_msd_obs_add(grains_msd_obs *o, double t, const double *x)
{
    const size_t n = (size_t)o->n;
    if (o->t0 == -INFINITY) {
        memcpy(o->x0, x, 2 * n * sizeof *x);
        o->t0 = t;
        o->ticks = 0;
        return;
    }
    /* m = <|d|^2> - |<d>|^2 (the centre of mass's displacement taken off) */
    double sx = 0.0, sy = 0.0, s2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double dx = x[i] - o->x0[i], dy = x[n + i] - o->x0[n + i];
        sx += dx, sy += dy, s2 += dx * dx + dy * dy;
    }
    double inv = 1.0 / (double)n;
    int32_t j = o->ticks++;
    o->tau[j] = t - o->t0;
    o->m[j] = s2 * inv - (sx * inv) * (sx * inv) - (sy * inv) * (sy * inv);
    if (o->tau[j] < o->segment && o->ticks <= GRAINS_MSD_TICKS) return;
    /* the segment is complete: its D_k, its curve; the next one starts here */
    double d = grains_msd_slope_d(o->tau, o->m, (size_t)o->ticks, 0.5 * o->segment);
    if (isfinite(d)) {
        o->segments++;
        o->d_sum += d;
        o->d_sum2 += d * d;
        for (int32_t k = 0; k < o->ticks; ++k) o->lag_sum[k] += o->tau[k], o->m_sum[k] += o->m[k], o->tick_count[k]++;
    } else {
        o->segments_failed++; /* samples too sparse for the segment (fewer than 2 late moments) */
    }
    memcpy(o->x0, x, 2 * n * sizeof *x);
    o->t0 = t;
    o->ticks = 0;
}

double grains_msd_obs_d(const grains_msd_obs *o, double *err)
{
    double K = (double)o->segments;
    double mean = o->segments ? o->d_sum / K : NAN;
    if (err) {
        double var = o->segments > 1 ? (o->d_sum2 - K * mean * mean) / (K - 1.0) : NAN;
        *err = o->segments > 1 ? sqrt(fmax(var, 0.0) / K) : NAN;
    }
    return mean;
}

/* at the first sample at or after each of the segment's GRAINS_MSD_TICKS moments */
static void msd_on_sample(void *self, const grains_sim *sim)
{
    grains_msd_obs *o = self;
    if (!o->active) return;
    if (o->t0 != -INFINITY && sim->time < o->t0 + o->segment * (double)(o->ticks + 1) / GRAINS_MSD_TICKS) return;
    const int32_t n = sim->n;
    double *x = o->x0 + 2 * (size_t)n;
    for (int32_t i = 0; i < n; ++i) {
        int32_t k[2];
        grains_sim_image(sim, i, k);
        grains_vec2 p = grains_sim_position(sim, i);
        x[i] = p.x + o->L * k[0];
        x[n + i] = p.y + o->L * k[1];
    }
    grains_msd_obs_add(o, sim->time, x);
}

static const grains_observer_ops msd_ops = {.on_sample = msd_on_sample};

/* ---- the kind: segments in units of the Enskog mean free time at the start ---- */

static void *msd_create(const grains_observer_setup *s)
{
    grains_msd_obs *o = malloc(sizeof *o);
    if (o && grains_msd_obs_init(o, s->sim, s->mean_free_time) != 0) {
        free(o);
        o = NULL;
    }
    return o;
}

static void msd_destroy(void *self)
{
    if (!self) return;
    grains_msd_obs_free(self);
    free(self);
}

#define TICKS1 (GRAINS_MSD_TICKS + 1)

static int msd_save(const void *self, hid_t file, const char *group)
{
    const grains_msd_obs *o = self;
    int rc = 0;
    rc |= grains_ckpt_put_double(file, group, "t0", o->t0);
    rc |= grains_ckpt_put_u64(file, group, "ticks", (uint64_t)o->ticks);
    rc |= grains_ckpt_put_doubles(file, group, "tau", o->tau, TICKS1);
    rc |= grains_ckpt_put_doubles(file, group, "m", o->m, TICKS1);
    rc |= grains_ckpt_put_u64(file, group, "segments", o->segments);
    rc |= grains_ckpt_put_u64(file, group, "segments_failed", o->segments_failed);
    rc |= grains_ckpt_put_double(file, group, "d_sum", o->d_sum);
    rc |= grains_ckpt_put_double(file, group, "d_sum2", o->d_sum2);
    rc |= grains_ckpt_put_doubles(file, group, "lag_sum", o->lag_sum, TICKS1);
    rc |= grains_ckpt_put_doubles(file, group, "m_sum", o->m_sum, TICKS1);
    rc |= grains_ckpt_put_u64s(file, group, "tick_count", o->tick_count, TICKS1);
    rc |= grains_ckpt_put_doubles(file, group, "x0", o->x0, 2 * (size_t)o->n);
    return rc ? -1 : 0;
}

static int msd_load(void *self, hid_t file, const char *group)
{
    grains_msd_obs *o = self;
    uint64_t ticks;
    int rc = 0;
    rc |= grains_ckpt_get_double(file, group, "t0", &o->t0);
    rc |= grains_ckpt_get_u64(file, group, "ticks", &ticks);
    if (rc || ticks > GRAINS_MSD_TICKS) return -1;
    o->ticks = (int32_t)ticks;
    rc |= grains_ckpt_get_doubles(file, group, "tau", o->tau, TICKS1);
    rc |= grains_ckpt_get_doubles(file, group, "m", o->m, TICKS1);
    rc |= grains_ckpt_get_u64(file, group, "segments", &o->segments);
    rc |= grains_ckpt_get_u64(file, group, "segments_failed", &o->segments_failed);
    rc |= grains_ckpt_get_double(file, group, "d_sum", &o->d_sum);
    rc |= grains_ckpt_get_double(file, group, "d_sum2", &o->d_sum2);
    rc |= grains_ckpt_get_doubles(file, group, "lag_sum", o->lag_sum, TICKS1);
    rc |= grains_ckpt_get_doubles(file, group, "m_sum", o->m_sum, TICKS1);
    rc |= grains_ckpt_get_u64s(file, group, "tick_count", o->tick_count, TICKS1);
    rc |= grains_ckpt_get_doubles(file, group, "x0", o->x0, 2 * (size_t)o->n);
    return rc ? -1 : 0;
}

/* msd/lag, msd/value: the mean over the segments at each tick (the ticks no segment
 * reached left out); attributes segments, segment_length. Nothing in a circle box. */
static int msd_write(const void *self, const grains_sim *sim, hid_t f)
{
    (void)sim;
    const grains_msd_obs *o = self;
    if (!o->active) return 0;
    double lag[TICKS1], value[TICKS1];
    size_t k = 0;
    for (int32_t j = 0; j < TICKS1; ++j)
        if (o->tick_count[j]) {
            lag[k] = o->lag_sum[j] / (double)o->tick_count[j];
            value[k++] = o->m_sum[j] / (double)o->tick_count[j];
        }
    int rc = grains_h5_write_doubles(f, GRAINS_DF_MSD_LAG, lag, k);
    rc |= grains_h5_write_doubles(f, GRAINS_DF_MSD_VALUE, value, k);
    hid_t ds = H5Dopen2(f, GRAINS_DF_MSD_VALUE, H5P_DEFAULT);
    if (ds >= 0) {
        rc |= grains_h5_set_attr_u64(ds, "segments", o->segments);
        rc |= grains_h5_set_attr_double(ds, "segment_length", o->segment);
        H5Dclose(ds);
    } else rc = -1;
    return rc ? -1 : 0;
}

const grains_observer_kind grains_msd_observer_kind = {
    .name = "msd", .ops = &msd_ops, .create = msd_create, .destroy = msd_destroy,
    .save = msd_save, .load = msd_load, .write = msd_write};
