/* The table of drives (one row each in GRAINS_DRIVES, drivers.h) and what all drives share:
 * set-up, the periodic clock, the timed forms. Each drive's own code and
 * descriptor are in its own file here (uniform.c, central_disc.c, ...). */
#include "grains/drivers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drive_internal.h"

#define GRAINS_DRIVE_NAME(kind, name, desc) name,
const char *const grains_drive_names[GRAINS_DRIVE_COUNT + 1] = {GRAINS_DRIVES(GRAINS_DRIVE_NAME) NULL};
#undef GRAINS_DRIVE_NAME

#define GRAINS_DRIVE_ROW(kind, name, desc) [GRAINS_DRIVE_##kind] = &desc,
const grains_drive_desc *const grains_drive_table[GRAINS_DRIVE_COUNT] = {GRAINS_DRIVES(GRAINS_DRIVE_ROW)};
#undef GRAINS_DRIVE_ROW
_Static_assert(sizeof grains_drive_table / sizeof grains_drive_table[0] == GRAINS_DRIVE_COUNT,
               "one descriptor per drive kind");
_Static_assert(sizeof grains_drive_names / sizeof grains_drive_names[0] == GRAINS_DRIVE_COUNT + 1,
               "one name per drive kind");

const grains_drive_desc grains_drive_none_desc = {
    .doc = "free cooling: no heating",
    .boxes = GRAINS_BOXES_PERIODIC | GRAINS_BOXES_CIRCLE, .wall = GRAINS_WALL_ELASTIC, .cell_occupancy = 1.0};

void grains_drives_print_help(FILE *stream)
{
    for (int k = 0; k < GRAINS_DRIVE_COUNT; ++k) {
        const grains_drive_desc *desc = grains_drive_table[k];
        unsigned b = desc->boxes;
        fprintf(stream, "  %-14s (%s) %s\n", grains_drive_names[k],
                b == (GRAINS_BOXES_PERIODIC | GRAINS_BOXES_CIRCLE) ? "any box"
                : b == GRAINS_BOXES_PERIODIC                      ? "periodic"
                                                                  : "circle",
                desc->doc);
    }
}

int grains_drive_init(grains_drive_state *d, grains_drive_kind kind, double h, double dt,
                      double heat_radius, uint64_t seed, int32_t n)
{
    const grains_drive_desc *desc = grains_drive_table[kind];
    d->kind = kind;
    d->wall_kick = GRAINS_WALL_KICK_NORMAL;
    d->kicks = GRAINS_KICKS_VELOCITY;
    d->h = h;
    d->dt = dt;
    d->heat_radius = heat_radius;
    d->steps = 0;
    d->next_event = INFINITY;
    grains_rng_init(&d->rng, seed, "drive");
    d->kick = NULL;
    d->marked = NULL;
    d->kicked = NULL;
    if (desc->kick_scratch) {
        d->kick = malloc(2 * (size_t)n * sizeof *d->kick);
        d->marked = calloc(((size_t)n + 63) / 64, sizeof *d->marked);
        d->kicked = malloc((size_t)n * sizeof *d->kicked);
        if (!d->kick || !d->marked || !d->kicked) {
            grains_drive_free(d);
            return -1;
        }
    }
    if (desc->init) desc->init(d, n);
    return 0;
}

void grains_drive_set_kicks(grains_drive_state *d, grains_kicks_kind kicks) { d->kicks = kicks; }

void grains_drive_set_wall_kick(grains_drive_state *d, grains_wall_kick kick)
{
    d->wall_kick = kick;
}

void grains_drive_free(grains_drive_state *d)
{
    free(d->kick);
    free(d->marked);
    free(d->kicked);
    d->kick = NULL;
    d->marked = NULL;
    d->kicked = NULL;
}

double grains_drive_periodic_next_time(void *self, const grains_sim *sim)
{
    (void)sim;
    grains_drive_state *d = self;
    return (double)(d->steps + 1) * d->dt; /* k dt, not a running sum: no drift */
}

grains_vec2 grains_drive_uniform_kick(grains_drive_state *d)
{
    double amp = sqrt(d->h * d->dt);
    double kx = amp * grains_rng_centered(&d->rng);
    double ky = amp * grains_rng_centered(&d->rng);
    return vec2(kx, ky);
}

static grains_driver drive_driver(grains_drive_state *d, const grains_driver_ops *ops)
{
    grains_driver drv = {NULL, NULL};
    if (!ops) return drv;
    drv.ops = ops;
    drv.self = d;
    return drv;
}

grains_driver grains_drive_driver(grains_drive_state *d)
{
    return drive_driver(d, grains_drive_table[d->kind]->ops);
}

grains_driver grains_drive_timed_driver(grains_drive_state *d)
{
    return grains_drive_driver(d);
}

grains_driver grains_drive_driver_full_rebuild(grains_drive_state *d)
{
    const grains_drive_desc *desc = grains_drive_table[d->kind];
    return drive_driver(d, desc->ops_full_rebuild ? desc->ops_full_rebuild : desc->ops);
}

/* ---- restart data ---- */

/* What every drive saves: its configuration (checked against the run's on load), its
 * count of timed events and its stream. A drive's own extra fields are its descriptor's
 * state_fields. */
#define DRIVE_FIELD(m) GRAINS_CKPT_FIELD(grains_drive_state, m)
static const grains_ckpt_field drive_common_fields[] = {
    DRIVE_FIELD(kind), DRIVE_FIELD(wall_kick), DRIVE_FIELD(h), DRIVE_FIELD(dt), DRIVE_FIELD(heat_radius),
    DRIVE_FIELD(steps), GRAINS_CKPT_RNG(grains_drive_state, rng),
};
#undef DRIVE_FIELD
#define DRIVE_COMMON_FIELDS (sizeof drive_common_fields / sizeof *drive_common_fields)
#define DRIVE_MAX_FIELDS 32

/* The fields of a drive of this kind: the common ones, then its own. 0 or -1 (too many). */
static int drive_fields(grains_drive_kind kind, grains_ckpt_field *fields, size_t *count)
{
    const grains_drive_desc *desc = grains_drive_table[kind];
    if (DRIVE_COMMON_FIELDS + desc->n_state_fields > DRIVE_MAX_FIELDS) return -1;
    memcpy(fields, drive_common_fields, sizeof drive_common_fields);
    for (size_t k = 0; k < desc->n_state_fields; ++k) fields[DRIVE_COMMON_FIELDS + k] = desc->state_fields[k];
    *count = DRIVE_COMMON_FIELDS + desc->n_state_fields;
    return 0;
}

int grains_drive_save(const grains_drive_state *d, hid_t file, const char *group)
{
    grains_ckpt_field fields[DRIVE_MAX_FIELDS];
    size_t count;
    if ((unsigned)d->kind >= GRAINS_DRIVE_COUNT || drive_fields(d->kind, fields, &count) != 0) return -1;
    return grains_ckpt_save_fields(file, group, fields, count, d, 0, 1);
}

int grains_drive_load(grains_drive_state *d, grains_drive_kind kind, int32_t n, hid_t file, const char *group,
                      char *err, size_t errlen)
{
    grains_ckpt_field fields[DRIVE_MAX_FIELDS];
    size_t count;
    grains_drive_state saved;
    memset(&saved, 0, sizeof saved);
    if ((unsigned)kind >= GRAINS_DRIVE_COUNT || drive_fields(kind, fields, &count) != 0) {
        snprintf(err, errlen, "checkpoint: no such drive");
        return -1;
    }
    if (grains_ckpt_load_fields(file, group, fields, count, &saved, 0, 1, err, errlen) != 0) return -1;
    if (saved.kind != kind) {
        snprintf(err, errlen, "checkpoint: field '%.200s/kind' is not the run's drive (%s)", group, grains_drive_names[kind]);
        return -1;
    }
    if (grains_drive_init(d, kind, saved.h, saved.dt, saved.heat_radius, 0, n) != 0) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    /* every saved field over the fresh drive (init set the rest: scratch, defaults) */
    grains_ckpt_copy_fields(d, &saved, fields, count);
    return 0;
}
