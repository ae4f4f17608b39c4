#include "grains/checkpoint.h"
#include "scan.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/output.h"

static void join(char *buf, size_t len, const char *group, const char *name)
{
    snprintf(buf, len, "%s/%s", group, name);
}

int grains_sim_save(hid_t file, const char *group, const grains_sim *sim)
{
    char path[512];
    int rc = 0;
    size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    join(path, sizeof path, group, "sim");
    rc |= grains_h5_write_blob(file, path, sim, sizeof *sim);
    join(path, sizeof path, group, "particles");
    rc |= grains_h5_write_blob(file, path, sim->p, (size_t)sim->n * sizeof *sim->p);
    join(path, sizeof path, group, "particles_local");
    rc |= grains_h5_write_blob(file, path, sim->loc, (size_t)sim->n * sizeof *sim->loc);
    join(path, sizeof path, group, "cells");
    rc |= grains_h5_write_blob(file, path, sim->cells, ncells * sizeof *sim->cells);
    /* The calendar orders particles by (key, index), a total order, so rebuilding it
     * from the keys gives the same event sequence whatever its internal state was. */
    join(path, sizeof path, group, "calendar_key");
    rc |= grains_h5_write_blob(file, path, sim->calendar.key, (size_t)sim->n * sizeof(double));
    if (rc) return -1;
    hid_t g = H5Gopen2(file, group, H5P_DEFAULT);
    if (g < 0) return -1;
    rc |= grains_h5_set_attr_string(g, "git_revision", grains_git_revision());
    rc |= grains_h5_set_attr_double(g, "sizeof_sim", (double)sizeof *sim);
    rc |= grains_h5_set_attr_double(g, "sizeof_particle", (double)sizeof *sim->p);
    H5Gclose(g);
    return rc ? -1 : 0;
}

int grains_sim_load(hid_t file, const char *group, grains_sim *sim, char *err, size_t errlen)
{
    char path[512];
    double size_sim = 0, size_particle = 0;
    if (grains_h5_get_attr_double(file, group, "sizeof_sim", &size_sim) != 0 ||
        grains_h5_get_attr_double(file, group, "sizeof_particle", &size_particle) != 0 ||
        size_sim != (double)sizeof *sim || size_particle != (double)sizeof(grains_particle)) {
        snprintf(err, errlen, "checkpoint was written by a different build of grains (state layout differs)");
        return -1;
    }
    join(path, sizeof path, group, "sim");
    if (grains_h5_read_blob(file, path, sim, sizeof *sim) != 0) {
        snprintf(err, errlen, "checkpoint: cannot read the engine state");
        return -1;
    }
    if (grains_sim_check_scalars(sim, err, errlen) != 0) return -1;
    size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    /* the pointers saved with the struct are meaningless now */
    sim->p = grains_particles_alloc(sim->n);
    sim->loc = malloc((size_t)sim->n * sizeof *sim->loc);
    sim->cells = malloc(ncells * sizeof *sim->cells);
    memset(&sim->calendar, 0, sizeof sim->calendar);
    sim->dirty = malloc((size_t)sim->n * sizeof *sim->dirty);
    sim->is_dirty = calloc((size_t)sim->n, 1);
    sim->driver.ops = NULL;
    sim->driver.self = NULL;
    sim->wall_rule.ops = NULL;
    sim->wall_rule.self = NULL;
    sim->n_observers = 0;
    sim->progress = NULL;
    sim->progress_ctx = NULL;
    sim->scan_avx2 = grains_scan_avx2_available(); /* this machine, not the saving one */
    sim->scan_fast = 1; /* this build's scans (the same bits as the reference) */
    sim->nbr = NULL; /* built again when first needed (an index only: the trajectory does not depend on it) */
    sim->n_dirty = 0;
    int rc = 0;
    if (!sim->p || !sim->loc || !sim->cells || !sim->dirty || !sim->is_dirty ||
        grains_calendar_init(&sim->calendar, sim->n) != 0)
        rc = -1;
    if (!rc) {
        join(path, sizeof path, group, "particles");
        rc |= grains_h5_read_blob(file, path, sim->p, (size_t)sim->n * sizeof *sim->p);
        join(path, sizeof path, group, "particles_local");
        rc |= grains_h5_read_blob(file, path, sim->loc, (size_t)sim->n * sizeof *sim->loc);
        join(path, sizeof path, group, "cells");
        rc |= grains_h5_read_blob(file, path, sim->cells, ncells * sizeof *sim->cells);
        join(path, sizeof path, group, "calendar_key");
        rc |= grains_h5_read_blob(file, path, sim->calendar.key, (size_t)sim->n * sizeof(double));
    }
    if (rc) {
        grains_sim_free(sim);
        snprintf(err, errlen, "checkpoint: cannot read the engine state");
        return -1;
    }
    if (grains_sim_check_state(sim, err, errlen) != 0) {
        grains_sim_free(sim);
        return -1;
    }
    grains_calendar_rebuild(&sim->calendar);
    return 0;
}

static int field_path(char *buf, size_t len, const char *group, const char *name)
{
    return snprintf(buf, len, "%s/%s", group, name) < (int)len ? 0 : -1;
}

int grains_ckpt_put_u64s(hid_t file, const char *group, const char *name, const uint64_t *x, size_t n)
{
    char path[512];
    return field_path(path, sizeof path, group, name) ? -1 : grains_h5_write_u64s(file, path, x, n);
}

int grains_ckpt_put_doubles(hid_t file, const char *group, const char *name, const double *x, size_t n)
{
    char path[512];
    return field_path(path, sizeof path, group, name) ? -1 : grains_h5_write_doubles(file, path, x, n);
}

int grains_ckpt_get_u64s(hid_t file, const char *group, const char *name, uint64_t *x, size_t n)
{
    char path[512];
    uint64_t *buf = NULL;
    size_t got = 0;
    if (field_path(path, sizeof path, group, name) || grains_h5_read_u64s(file, path, &buf, &got) != 0) return -1;
    int rc = got == n ? 0 : -1;
    if (!rc && n) memcpy(x, buf, n * sizeof *x);
    free(buf);
    return rc;
}

int grains_ckpt_get_doubles(hid_t file, const char *group, const char *name, double *x, size_t n)
{
    char path[512];
    double *buf = NULL;
    size_t got = 0;
    if (field_path(path, sizeof path, group, name) || grains_h5_read_doubles(file, path, &buf, &got) != 0) return -1;
    int rc = got == n ? 0 : -1;
    if (!rc && n) memcpy(x, buf, n * sizeof *x);
    free(buf);
    return rc;
}

int grains_ckpt_put_u64(hid_t file, const char *group, const char *name, uint64_t v)
{
    return grains_ckpt_put_u64s(file, group, name, &v, 1);
}

int grains_ckpt_get_u64(hid_t file, const char *group, const char *name, uint64_t *v)
{
    return grains_ckpt_get_u64s(file, group, name, v, 1);
}

int grains_ckpt_put_double(hid_t file, const char *group, const char *name, double v)
{
    return grains_ckpt_put_doubles(file, group, name, &v, 1);
}

int grains_ckpt_get_double(hid_t file, const char *group, const char *name, double *v)
{
    return grains_ckpt_get_doubles(file, group, name, v, 1);
}

int grains_histogram_save(hid_t file, const char *path, const grains_histogram *h)
{
    int rc = 0;
    rc |= grains_ckpt_put_double(file, path, "lo", h->lo);
    rc |= grains_ckpt_put_double(file, path, "hi", h->hi);
    rc |= grains_ckpt_put_u64(file, path, "nbins", (uint64_t)h->nbins);
    rc |= grains_ckpt_put_u64(file, path, "underflow", h->underflow);
    rc |= grains_ckpt_put_u64(file, path, "overflow", h->overflow);
    rc |= grains_ckpt_put_u64(file, path, "n", h->n);
    rc |= grains_ckpt_put_double(file, path, "sum1", h->sum1);
    rc |= grains_ckpt_put_double(file, path, "sum2", h->sum2);
    rc |= grains_ckpt_put_double(file, path, "sum4", h->sum4);
    rc |= grains_ckpt_put_u64s(file, path, "counts", h->counts, (size_t)h->nbins);
    return rc ? -1 : 0;
}

int grains_histogram_load(hid_t file, const char *path, grains_histogram *h)
{
    double lo, hi;
    uint64_t nbins;
    if (grains_ckpt_get_double(file, path, "lo", &lo) || grains_ckpt_get_double(file, path, "hi", &hi) ||
        grains_ckpt_get_u64(file, path, "nbins", &nbins))
        return -1;
    /* the binning comes from create (the same parameters): a checkpoint of another one is not ours */
    if (nbins != (uint64_t)h->nbins || lo != h->lo || hi != h->hi) return -1;
    int rc = 0;
    rc |= grains_ckpt_get_u64(file, path, "underflow", &h->underflow);
    rc |= grains_ckpt_get_u64(file, path, "overflow", &h->overflow);
    rc |= grains_ckpt_get_u64(file, path, "n", &h->n);
    rc |= grains_ckpt_get_double(file, path, "sum1", &h->sum1);
    rc |= grains_ckpt_get_double(file, path, "sum2", &h->sum2);
    rc |= grains_ckpt_get_double(file, path, "sum4", &h->sum4);
    rc |= grains_ckpt_get_u64s(file, path, "counts", h->counts, (size_t)h->nbins);
    return rc ? -1 : 0;
}
