/* The wall rules (wall_rules.h): the run's wall slot, independent of its timed driver. */
#include "grains/wall_rules.h"

#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "grains/checkpoint.h"

const char *const grains_wall_names[GRAINS_WALL_COUNT + 1] = {"auto", "elastic", "heated", "thermal", NULL};

void grains_wall_init(grains_wall_state *w, grains_wall_kind kind, grains_wall_kick kick, double h,
                      uint64_t seed, const char *stream)
{
    w->kind = kind;
    w->kick = kick;
    w->h = h;
    grains_rng_init(&w->rng, seed, stream);
}

static void heated_contact(void *self, grains_sim *sim, int32_t i, grains_vec2 n, grains_vec2 *v)
{
    (void)i;
    grains_wall_state *w = self;
    sim->heatings += (uint64_t)grains_wall_kick_velocity(w->kick, w->h, &w->rng, n, v);
}

static void thermal_contact(void *self, grains_sim *sim, int32_t i, grains_vec2 n, grains_vec2 *v)
{
    (void)i;
    grains_wall_state *w = self;
    grains_wall_thermal_velocity(w->h, &w->rng, n, v);
    sim->heatings++;
}

grains_wall_rule grains_wall_rule_of(grains_wall_state *w)
{
    static const grains_wall_rule_ops heated_ops = {.name = "heated", .contact = heated_contact};
    static const grains_wall_rule_ops thermal_ops = {.name = "thermal", .contact = thermal_contact};
    grains_wall_rule rule = {NULL, NULL};
    if (w->kind == GRAINS_WALL_HEATED) rule.ops = &heated_ops;
    else if (w->kind == GRAINS_WALL_THERMAL) rule.ops = &thermal_ops;
    else return rule;
    rule.self = w;
    return rule;
}

/* ---- restart data ---- */

#define WALL_FIELD(m) GRAINS_CKPT_FIELD(grains_wall_state, m)
static const grains_ckpt_field wall_fields[] = {
    WALL_FIELD(kind), WALL_FIELD(kick), WALL_FIELD(h), GRAINS_CKPT_RNG(grains_wall_state, rng),
};
#undef WALL_FIELD
#define WALL_FIELDS (sizeof wall_fields / sizeof *wall_fields)

int grains_wall_save(const grains_wall_state *w, hid_t file, const char *group)
{
    return grains_ckpt_save_fields(file, group, wall_fields, WALL_FIELDS, w, 0, 1);
}

int grains_wall_load(grains_wall_state *w, grains_wall_kind kind, hid_t file, const char *group, char *err,
                     size_t errlen)
{
    grains_wall_state saved;
    memset(&saved, 0, sizeof saved);
    if (grains_ckpt_load_fields(file, group, wall_fields, WALL_FIELDS, &saved, 0, 1, err, errlen) != 0) return -1;
    if (saved.kind != kind) {
        snprintf(err, errlen, "checkpoint: field '%.200s/kind' is not the run's wall rule (%s)", group,
                 (unsigned)kind < GRAINS_WALL_COUNT ? grains_wall_names[kind] : "?");
        return -1;
    }
    memset(w, 0, sizeof *w);
    grains_ckpt_copy_fields(w, &saved, wall_fields, WALL_FIELDS);
    return 0;
}
