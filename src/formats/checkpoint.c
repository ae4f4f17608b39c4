/* The engine state as checkpoint fields (include/grains/checkpoint.h); the field
 * layer itself is src/core/ckpt_fields.c. */
#include "grains/checkpoint.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/output.h"

/* group/name; a path that does not fit becomes "" so that the HDF5 call on it
 * fails with an error instead of using a truncated, wrong name. */
static void join(char *buf, size_t len, const char *group, const char *name)
{
    int n = snprintf(buf, len, "%s/%s", group, name);
    if (n < 0 || (size_t)n >= len) buf[0] = '\0';
}

/* ---- the engine state ---- */

/* The scalars of grains_sim that are its state. Not stored, on purpose: the arrays
 * (stored below, field by field), the calendar's buckets (rebuilt from its keys), the
 * plug-ins (driver, wall rule, observers, progress callback: re-plugged by their owners),
 * the dirty list (empty between events), the neighbour lists and the disc's occupants
 * (indexes, rebuilt when needed) and the speed bound (found again when needed).
 * tests/unit/test_checkpoint_fields.c compares every other byte of the struct after a
 * round trip.
 * Three fields of older builds, the switches neighbour_lists, heating_fused and
 * comoving_frame (issue 25 retired them: their paths are the only ones), are still
 * written, as 1, so that those builds read these files, and read and ignored, so that
 * their files resume here: the record below is grains_sim followed by them. */
typedef struct sim_record {
    grains_sim sim; /* first: the offsets of its fields are grains_sim's */
    int neighbour_lists, heating_fused, comoving_frame;
} sim_record;
#define SIM_FIELD(m) GRAINS_CKPT_FIELD(grains_sim, m)
#define RETIRED_FIELD(m) GRAINS_CKPT_FIELD(sim_record, m)
static const grains_ckpt_field sim_fields[] = {
    SIM_FIELD(n), SIM_FIELD(radius), SIM_FIELD(diameter), SIM_FIELD(eta), SIM_FIELD(tc), SIM_FIELD(box),
    SIM_FIELD(size), SIM_FIELD(wall_radius), SIM_FIELD(cell_width), SIM_FIELD(cells_per_side),
    SIM_FIELD(cell_origin), SIM_FIELD(time), SIM_FIELD(horizon), SIM_FIELD(sample_dt), SIM_FIELD(next_sample_time),
    SIM_FIELD(next_driver_time), SIM_FIELD(galilean_shift), SIM_FIELD(events), SIM_FIELD(collisions),
    SIM_FIELD(wall_contacts), SIM_FIELD(cell_crossings), SIM_FIELD(stale_events), SIM_FIELD(driver_events),
    SIM_FIELD(samples), SIM_FIELD(overlaps), SIM_FIELD(tc_elastic), SIM_FIELD(heatings), SIM_FIELD(energy_lost),
    SIM_FIELD(energy_in), SIM_FIELD(virial), SIM_FIELD(kinetic_energy), SIM_FIELD(guard_window),
    SIM_FIELD(guard_events), SIM_FIELD(guard_time), SIM_FIELD(next_progress_work), GRAINS_CKPT_RNG(grains_sim, rng_init),
    RETIRED_FIELD(neighbour_lists), RETIRED_FIELD(heating_fused), SIM_FIELD(nbr_active),
    /* the co-moving frame (sim.h): the stored state is relative to it */
    SIM_FIELD(frame_u.x), SIM_FIELD(frame_u.y), SIM_FIELD(frame_x.x), SIM_FIELD(frame_x.y), SIM_FIELD(frame_t),
    SIM_FIELD(frame_moved), RETIRED_FIELD(comoving_frame), SIM_FIELD(frame_image_x), SIM_FIELD(frame_image_y),
    /* the species (sim.h) */
    SIM_FIELD(n1), SIM_FIELD(mixture), SIM_FIELD(radius1), SIM_FIELD(radius2), SIM_FIELD(mass2),
};
#undef SIM_FIELD
#undef RETIRED_FIELD

#define PARTICLE_FIELD(m) GRAINS_CKPT_FIELD(grains_particle, m)
static const grains_ckpt_field particle_fields[] = {
    PARTICLE_FIELD(x), PARTICLE_FIELD(y), PARTICLE_FIELD(vx), PARTICLE_FIELD(vy), PARTICLE_FIELD(t),
    PARTICLE_FIELD(pair_time), PARTICLE_FIELD(count), PARTICLE_FIELD(cell_next), PARTICLE_FIELD(partner),
    PARTICLE_FIELD(partner_count),
};
#undef PARTICLE_FIELD

static const grains_ckpt_field local_fields[] = {
    GRAINS_CKPT_FIELD(grains_particle_local, local_time), GRAINS_CKPT_FIELD(grains_particle_local, last_collision),
    GRAINS_CKPT_FIELD(grains_particle_local, cell), GRAINS_CKPT_FIELD(grains_particle_local, local_kind),
};

/* the image counts: two int32 per disk (sim->image) */
static const grains_ckpt_field image_field[] = {{"image", GRAINS_CKPT_I32, 0, 2}};

static const grains_ckpt_field cell_fields[] = {
    GRAINS_CKPT_ARRAY(grains_cell, slot), GRAINS_CKPT_FIELD(grains_cell, count), GRAINS_CKPT_FIELD(grains_cell, overflow),
};

/* the calendar's keys: an array of doubles (one field, stride one double) */
static const grains_ckpt_field key_field[] = {{"key", GRAINS_CKPT_F64, 0, 1}};

#define NFIELDS(a) (sizeof a / sizeof *a)

/* the members of the engine's group; "material" and "spins" (the last two) only when the
 * disks leave the paper's material (rough or viscoelastic; spins: rough), so that files of
 * smooth runs stay as before and older builds read them */
static const char *const engine_parts[] = {"sim", "particles", "particles_local", "cells", "calendar", "images", "material", "spins"};
#define ENGINE_PARTS_SMOOTH (NFIELDS(engine_parts) - 2)

/* rough disks and viscoelastic restitution (sim.h): the scalars, and the spins (one double
 * per disk, as the calendar's keys) */
#define MATERIAL_FIELD(m) GRAINS_CKPT_FIELD(grains_sim, m)
static const grains_ckpt_field material_fields[] = {
    MATERIAL_FIELD(beta), MATERIAL_FIELD(inertia), MATERIAL_FIELD(rotational_energy), MATERIAL_FIELD(viscoelastic),
    MATERIAL_FIELD(visco_delta), MATERIAL_FIELD(visco_scale),
};
#undef MATERIAL_FIELD
static const grains_ckpt_field spin_field[] = {{"spin", GRAINS_CKPT_F64, 0, 1}};

static int save_material(hid_t file, const char *group, const grains_sim *sim)
{
    if (!sim->w && !sim->viscoelastic) return 0;
    char path[512];
    join(path, sizeof path, group, "material");
    int rc = grains_ckpt_save_fields(file, path, material_fields, NFIELDS(material_fields), sim, 0, 1);
    join(path, sizeof path, group, "spins");
    if (sim->w) rc |= grains_ckpt_save_fields(file, path, spin_field, 1, sim->w, sizeof(double), (size_t)sim->n);
    return rc ? -1 : 0;
}

/* The engine group's parts: the smooth ones, and "material" / "spins" when present. */
static int check_engine_parts(hid_t file, const char *group, int *material, int *spins, char *err, size_t errlen)
{
    char path[512];
    join(path, sizeof path, group, "material");
    *material = H5Lexists(file, path, H5P_DEFAULT) > 0;
    join(path, sizeof path, group, "spins");
    *spins = H5Lexists(file, path, H5P_DEFAULT) > 0;
    const char *parts[NFIELDS(engine_parts)];
    size_t count = ENGINE_PARTS_SMOOTH;
    memcpy(parts, engine_parts, count * sizeof *parts);
    if (*material) parts[count++] = "material";
    if (*spins) parts[count++] = "spins";
    return grains_ckpt_check_members(file, group, parts, count, err, errlen);
}

/* The material of a file: its group, or the paper's (smooth, constant eta) without one. */
static int load_material(hid_t file, const char *group, grains_sim *sim, int material, int spins, char *err,
                         size_t errlen)
{
    sim->beta = -1.0;
    sim->inertia = 0.5;
    char path[512];
    join(path, sizeof path, group, "material");
    if (material &&
        grains_ckpt_load_fields(file, path, material_fields, NFIELDS(material_fields), sim, 0, 1, err, errlen) != 0)
        return -1;
    int rough = sim->beta > -1.0;
    if (!(sim->beta >= -1.0 && sim->beta <= 1.0) || !(sim->inertia > 0.0 && sim->inertia <= 1.0) || rough != spins ||
        (sim->viscoelastic != 0 && sim->viscoelastic != 1) || !(sim->visco_delta >= 0.0) ||
        !isfinite(sim->visco_delta) || !(sim->visco_scale >= 0.0) || !isfinite(sim->visco_scale) ||
        !isfinite(sim->rotational_energy) || (material && !rough && !sim->viscoelastic)) {
        snprintf(err, errlen, "checkpoint: '%.300s' holds an impossible material (beta, inertia, delta, spins)", path);
        return -1;
    }
    if (!rough) return 0;
    sim->w = malloc((size_t)sim->n * sizeof *sim->w);
    if (!sim->w) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    join(path, sizeof path, group, "spins");
    if (grains_ckpt_load_fields(file, path, spin_field, 1, sim->w, sizeof(double), (size_t)sim->n, err, errlen) != 0)
        return -1;
    for (int32_t i = 0; i < sim->n; ++i)
        if (!isfinite(sim->w[i])) {
            snprintf(err, errlen, "checkpoint: '%.300s' holds a spin that is not finite", path);
            return -1;
        }
    return 0;
}

int grains_sim_save(hid_t file, const char *group, const grains_sim *sim)
{
    char path[512];
    int rc = 0;
    size_t n = (size_t)sim->n, ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    join(path, sizeof path, group, "sim");
    sim_record *rec = malloc(sizeof *rec);
    if (!rec) return -1;
    rec->sim = *sim;
    rec->neighbour_lists = rec->heating_fused = rec->comoving_frame = 1;
    rc |= grains_ckpt_save_fields(file, path, sim_fields, NFIELDS(sim_fields), rec, 0, 1);
    free(rec);
    join(path, sizeof path, group, "particles");
    rc |= grains_ckpt_save_fields(file, path, particle_fields, NFIELDS(particle_fields), sim->p, sizeof *sim->p, n);
    join(path, sizeof path, group, "particles_local");
    rc |= grains_ckpt_save_fields(file, path, local_fields, NFIELDS(local_fields), sim->loc, sizeof *sim->loc, n);
    join(path, sizeof path, group, "images");
    rc |= grains_ckpt_save_fields(file, path, image_field, 1, sim->image, 2 * sizeof *sim->image, n);
    join(path, sizeof path, group, "cells");
    rc |= grains_ckpt_save_fields(file, path, cell_fields, NFIELDS(cell_fields), sim->cells, sizeof *sim->cells,
                                  ncells);
    /* The calendar orders particles by (key, index), a total order, so rebuilding it
     * from the keys gives the same event sequence whatever its internal state was. */
    join(path, sizeof path, group, "calendar");
    rc |= grains_ckpt_save_fields(file, path, key_field, 1, sim->calendar.key, sizeof(double), n);
    rc |= save_material(file, group, sim);
    if (rc) return -1;
    hid_t g = H5Gopen2(file, group, H5P_DEFAULT);
    if (g < 0) return -1;
    rc |= grains_h5_set_attr_string(g, "git_revision", grains_git_revision());
    H5Gclose(g);
    return rc ? -1 : 0;
}

int grains_sim_load(hid_t file, const char *group, grains_sim *sim, char *err, size_t errlen)
{
    char path[512];
    memset(sim, 0, sizeof *sim);
    int material, spins;
    if (check_engine_parts(file, group, &material, &spins, err, errlen) != 0) return -1;
    join(path, sizeof path, group, "sim");
    sim_record *rec = calloc(1, sizeof *rec);
    if (!rec) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    int loaded = grains_ckpt_load_fields(file, path, sim_fields, NFIELDS(sim_fields), rec, 0, 1, err, errlen);
    *sim = rec->sim; /* (the retired fields ignored) */
    free(rec);
    if (loaded != 0) return -1;
    if (grains_sim_check_scalars(sim, err, errlen) != 0) return -1;
    size_t n = (size_t)sim->n, ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    sim->p = grains_particles_alloc(sim->n);
    sim->loc = malloc(n * sizeof *sim->loc);
    sim->image = malloc(2 * n * sizeof *sim->image);
    sim->cells = malloc(ncells * sizeof *sim->cells);
    sim->dirty = malloc(n * sizeof *sim->dirty);
    sim->is_dirty = calloc(n, 1);
    /* the rest stays zero: no plug-ins, an empty dirty list, no neighbour lists yet (built
     * again when first needed: an index only, the trajectory does not depend on it) */
    if (!sim->p || !sim->loc || !sim->image || !sim->cells || !sim->dirty || !sim->is_dirty ||
        grains_calendar_init(&sim->calendar, sim->n) != 0) {
        grains_sim_free(sim);
        snprintf(err, errlen, "out of memory for the engine state of %zu disks", n);
        return -1;
    }
    int rc = 0;
    join(path, sizeof path, group, "particles");
    rc = rc ? rc
            : grains_ckpt_load_fields(file, path, particle_fields, NFIELDS(particle_fields), sim->p, sizeof *sim->p, n,
                                      err, errlen);
    join(path, sizeof path, group, "particles_local");
    rc = rc ? rc
            : grains_ckpt_load_fields(file, path, local_fields, NFIELDS(local_fields), sim->loc, sizeof *sim->loc, n,
                                      err, errlen);
    join(path, sizeof path, group, "images");
    rc = rc ? rc
            : grains_ckpt_load_fields(file, path, image_field, 1, sim->image, 2 * sizeof *sim->image, n, err, errlen);
    join(path, sizeof path, group, "cells");
    rc = rc ? rc
            : grains_ckpt_load_fields(file, path, cell_fields, NFIELDS(cell_fields), sim->cells, sizeof *sim->cells,
                                      ncells, err, errlen);
    join(path, sizeof path, group, "calendar");
    rc = rc ? rc : grains_ckpt_load_fields(file, path, key_field, 1, sim->calendar.key, sizeof(double), n, err, errlen);
    rc = rc ? rc : load_material(file, group, sim, material, spins, err, errlen);
    if (rc || grains_sim_check_state(sim, err, errlen) != 0) {
        grains_sim_free(sim);
        return -1;
    }
    grains_calendar_rebuild(&sim->calendar);
    return 0;
}
