#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/observers.h"
#include "grains/output.h"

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
    o->image = malloc((max_frames + 1) * 2 * (size_t)sim->n * sizeof *o->image);
    o->spin = sim->w ? malloc((max_frames + 1) * (size_t)sim->n * sizeof *o->spin) : NULL;
    if (!o->time || !o->state || !o->counters || !o->image || (sim->w && !o->spin)) {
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
    free(o->image);
    free(o->spin);
    o->time = o->state = o->spin = NULL;
    o->counters = NULL;
    o->image = NULL;
}

void grains_snapshot_take(grains_snapshot_obs *o, const grains_sim *sim)
{
    double *frame = o->state + o->frames * 4 * (size_t)o->n;
    int32_t *image = o->image + o->frames * 2 * (size_t)o->n;
    for (int32_t i = 0; i < sim->n; ++i) {
        int32_t k[2];
        grains_sim_image(sim, i, k);
        image[i] = k[0];
        image[sim->n + i] = k[1];
        grains_vec2 x = grains_sim_position(sim, i);
        frame[i] = x.x;
        frame[sim->n + i] = x.y;
        grains_vec2 v = grains_sim_velocity(sim, i); /* lab */
        frame[2 * sim->n + i] = v.x;
        frame[3 * sim->n + i] = v.y;
    }
    if (o->spin) memcpy(o->spin + o->frames * (size_t)o->n, sim->w, (size_t)o->n * sizeof *o->spin);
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
    /* More occasions than max_frames: thinned evenly, never the later ones dropped. Of
     * the M occasions so far every s-th is kept (occasions 0, s, 2s, ...), s the smallest
     * power of two with ceil(M / s) <= max_frames; when the frames are full, every other
     * one goes and s doubles. s follows from frames + skipped = M, so a checkpoint needs
     * no field for it. */
    uint64_t m = (uint64_t)o->frames + o->skipped, stride = 1;
    if (o->max_frames == 0) {
        o->skipped++;
        return;
    }
    while ((m + stride - 1) / stride > o->max_frames) stride <<= 1;
    if (m % stride == 0 && o->frames == o->max_frames) { /* full: keep frames 0, 2, 4, ... */
        size_t block = 4 * (size_t)o->n, kept = (o->frames + 1) / 2;
        for (size_t j = 1; j < kept; ++j) {
            memmove(o->state + j * block, o->state + 2 * j * block, block * sizeof *o->state);
            memmove(o->image + j * block / 2, o->image + j * block, block / 2 * sizeof *o->image);
            if (o->spin)
                memmove(o->spin + j * (size_t)o->n, o->spin + 2 * j * (size_t)o->n, (size_t)o->n * sizeof *o->spin);
            o->time[j] = o->time[2 * j];
            o->counters[2 * j] = o->counters[4 * j];
            o->counters[2 * j + 1] = o->counters[4 * j + 1];
        }
        o->skipped += o->frames - kept;
        o->frames = kept;
        stride <<= 1;
    }
    if (m % stride != 0) {
        o->skipped++;
        return;
    }
    grains_snapshot_take(o, sim);
}

static const grains_observer_ops snapshot_ops = {.on_sample = snapshot_on_sample};

grains_observer grains_snapshot_observer(grains_snapshot_obs *o)
{
    grains_observer obs = {&snapshot_ops, o};
    return obs;
}

/* ---- the kind: every snapshot_every of the measurement, at most max_snapshots ---- */

static void *snapshot_create(const grains_observer_setup *s)
{
    const grains_run_params *p = s->params;
    grains_snapshot_obs *o = calloc(1, sizeof *o);
    if (o && grains_snapshot_obs_init(o, s->sim, p->snapshot_every,
                                      p->snapshot_every > 0.0 ? (size_t)p->max_snapshots : 0) != 0) {
        free(o);
        o = NULL;
    }
    return o;
}

static void snapshot_destroy(void *self)
{
    if (!self) return;
    grains_snapshot_obs_free(self);
    free(self);
}

/* the image counts of every frame: one int32 field (a group of its own: a load lists
 * its members) */
static const grains_ckpt_field image_field[] = {{"image", GRAINS_CKPT_I32, 0, 1}};

static int snapshot_save(const void *self, hid_t file, const char *group)
{
    const grains_snapshot_obs *o = self;
    int rc = 0;
    rc |= grains_ckpt_put_double(file, group, "next", o->next);
    rc |= grains_ckpt_put_u64(file, group, "frames", (uint64_t)o->frames);
    rc |= grains_ckpt_put_u64(file, group, "skipped", o->skipped);
    rc |= grains_ckpt_put_doubles(file, group, "time", o->time, o->frames);
    rc |= grains_ckpt_put_doubles(file, group, "state", o->state, o->frames * 4 * (size_t)o->n);
    rc |= grains_ckpt_put_u64s(file, group, "counters", o->counters, o->frames * 2);
    char path[512];
    snprintf(path, sizeof path, "%s/images", group);
    rc |= grains_ckpt_save_fields(file, path, image_field, 1, o->image, sizeof *o->image, o->frames * 2 * (size_t)o->n);
    if (o->spin) rc |= grains_ckpt_put_doubles(file, group, "spin", o->spin, o->frames * (size_t)o->n);
    return rc ? -1 : 0;
}

static int snapshot_load(void *self, hid_t file, const char *group)
{
    grains_snapshot_obs *o = self;
    uint64_t frames;
    /* room for max_frames, and one more reserved for the final state */
    if (grains_ckpt_get_u64(file, group, "frames", &frames) || frames > o->max_frames) return -1;
    o->frames = (size_t)frames;
    int rc = 0;
    rc |= grains_ckpt_get_double(file, group, "next", &o->next);
    rc |= grains_ckpt_get_u64(file, group, "skipped", &o->skipped);
    rc |= grains_ckpt_get_doubles(file, group, "time", o->time, o->frames);
    rc |= grains_ckpt_get_doubles(file, group, "state", o->state, o->frames * 4 * (size_t)o->n);
    rc |= grains_ckpt_get_u64s(file, group, "counters", o->counters, o->frames * 2);
    char path[512], err[256];
    snprintf(path, sizeof path, "%s/images", group);
    rc |= grains_ckpt_load_fields(file, path, image_field, 1, o->image, sizeof *o->image, o->frames * 2 * (size_t)o->n,
                                  err, sizeof err);
    if (o->spin) rc |= grains_ckpt_get_doubles(file, group, "spin", o->spin, o->frames * (size_t)o->n);
    return rc ? -1 : 0;
}

static void snapshot_finish(void *self, const grains_sim *sim) { grains_snapshot_take(self, sim); }

/* snapshots/time [frames], snapshots/state [frames][4][n] (x, y, vx, vy), snapshots/image
 * [frames][2][n] (image_x, image_y: x + L image_x unwrapped); the final state also as
 * snapshot/x, snapshot/y, snapshot/vx, snapshot/vy; rough disks also snapshots/spin
 * [frames][n] and snapshot/spin */
static int snapshot_write(const void *self, const grains_sim *sim, hid_t f)
{
    const grains_snapshot_obs *o = self;
    if (o->frames == 0) return -1; /* finish takes the final state */
    int rc = 0;
    rc |= grains_h5_write_doubles(f, GRAINS_DF_SNAPSHOTS_TIME, o->time, o->frames);
    rc |= grains_h5_write_doubles_2d(f, GRAINS_DF_SNAPSHOTS_STATE, o->state, o->frames, 4 * (size_t)o->n);
    hsize_t idims[2] = {(hsize_t)o->frames, 2 * (hsize_t)o->n};
    rc |= grains_h5_write_array(f, GRAINS_DF_SNAPSHOTS_IMAGE, H5T_NATIVE_INT32, o->image, 2, idims);
    const double *last = o->state + (o->frames - 1) * 4 * (size_t)o->n;
    rc |= grains_h5_write_doubles(f, GRAINS_DF_SNAPSHOT_X, last, (size_t)sim->n);
    rc |= grains_h5_write_doubles(f, GRAINS_DF_SNAPSHOT_Y, last + sim->n, (size_t)sim->n);
    rc |= grains_h5_write_doubles(f, GRAINS_DF_SNAPSHOT_VX, last + 2 * sim->n, (size_t)sim->n);
    rc |= grains_h5_write_doubles(f, GRAINS_DF_SNAPSHOT_VY, last + 3 * sim->n, (size_t)sim->n);
    if (o->spin) {
        rc |= grains_h5_write_doubles_2d(f, GRAINS_DF_SNAPSHOTS_SPIN, o->spin, o->frames, (size_t)o->n);
        rc |= grains_h5_write_doubles(f, GRAINS_DF_SNAPSHOT_SPIN, o->spin + (o->frames - 1) * (size_t)o->n,
                                      (size_t)o->n);
    }
    hid_t ds = H5Dopen2(f, GRAINS_DF_SNAPSHOT_X, H5P_DEFAULT);
    if (ds >= 0) {
        rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_TIME, o->time[o->frames - 1]);
        rc |= grains_h5_set_attr_double(ds, GRAINS_DF_ATTR_RADIUS, sim->radius);
        H5Dclose(ds);
    }
    return rc ? -1 : 0;
}

const grains_observer_kind grains_snapshot_observer_kind = {
    .name = "snapshots", .ops = &snapshot_ops, .create = snapshot_create, .destroy = snapshot_destroy,
    .save = snapshot_save, .load = snapshot_load, .finish = snapshot_finish, .write = snapshot_write};
