/* H5MD 1.1 groups in data.h5 (include/grains/h5md.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/datafile.h"
#include "grains/h5md.h"
#include "grains/output.h"

/* A group and its missing parents, each created here without timestamps (same run,
 * same bytes; HDF5's own intermediate groups would carry them). */
static hid_t make_group(hid_t file, const char *path)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", path);
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    if (gcpl < 0 || H5Pset_obj_track_times(gcpl, 0) < 0) {
        if (gcpl >= 0) H5Pclose(gcpl);
        return -1;
    }
    hid_t g = -1;
    for (char *slash = buf;; ++slash) {
        slash = strchr(slash, '/');
        if (slash) *slash = '\0';
        htri_t exists = H5Lexists(file, buf, H5P_DEFAULT);
        if (g >= 0) H5Gclose(g);
        g = exists > 0 ? H5Gopen2(file, buf, H5P_DEFAULT) : H5Gcreate2(file, buf, H5P_DEFAULT, gcpl, H5P_DEFAULT);
        if (g < 0 || !slash) break;
        *slash = '/';
    }
    H5Pclose(gcpl);
    return g;
}

static int attr_ints(hid_t loc, const char *name, const int *v, hsize_t n, int scalar)
{
    hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, NULL);
    hid_t a = H5Acreate2(loc, name, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
    int rc = (a >= 0 && H5Awrite(a, H5T_NATIVE_INT, v) >= 0) ? 0 : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    return rc;
}

/* An attribute of n fixed-length strings (H5MD's String[D]). */
static int attr_strings(hid_t loc, const char *name, const char *const *v, size_t n)
{
    size_t width = 1;
    for (size_t k = 0; k < n; ++k)
        if (strlen(v[k]) + 1 > width) width = strlen(v[k]) + 1;
    char *buf = calloc(n, width);
    if (!buf) return -1;
    for (size_t k = 0; k < n; ++k) memcpy(buf + k * width, v[k], strlen(v[k]));
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, width);
    H5Tset_strpad(type, H5T_STR_NULLTERM);
    hsize_t dims = n;
    hid_t space = H5Screate_simple(1, &dims, NULL);
    hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    int rc = (a >= 0 && H5Awrite(a, type, buf) >= 0) ? 0 : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    free(buf);
    return rc;
}

/* The steps of an element: the collision count at each entry, raised where needed so
 * that they strictly increase, as H5MD asks (step_k = max(collisions_k, step_{k-1} + 1),
 * the rule of trajectory.gsd's configuration/step, which thus has the same steps for
 * the same frames). NULL if out of memory. */
static uint64_t *increasing_steps(const uint64_t *collisions, size_t len, size_t stride)
{
    uint64_t *step = malloc((len > 0 ? len : 1) * sizeof *step);
    if (!step) return NULL;
    for (size_t k = 0; k < len; ++k) {
        uint64_t c = collisions[k * stride];
        step[k] = k == 0 || c > step[k - 1] ? c : step[k - 1] + 1;
    }
    return step;
}

/* The H5MD `unit` attribute of the dataset at path (include/grains/h5md.h: the units). */
static int set_unit(hid_t file, const char *path, const char *unit)
{
    hid_t ds = H5Oopen(file, path, H5P_DEFAULT);
    if (ds < 0) return -1;
    int rc = grains_h5_set_attr_string(ds, "unit", unit);
    H5Oclose(ds);
    return rc;
}

/* N values of a per-particle, time-independent element (H5MD: a dataset in particles/all). */
static int write_particle_ints(hid_t file, const char *path, const int32_t *v, size_t n)
{
    hsize_t dims = (hsize_t)n;
    hid_t space = H5Screate_simple(1, &dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    hid_t ds = H5Dcreate2(file, path, H5T_STD_I32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    int rc = ds >= 0 ? 0 : -1;
    if (ds >= 0 && n > 0 && H5Dwrite(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0) rc = -1;
    if (ds >= 0) H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    return rc;
}

/* value [frames][n][2] as a view of a source [frames][blocks n] of type (snapshots/state:
 * 4 blocks x, y, vx, vy; snapshots/image: 2 blocks image_x, image_y), an HDF5 virtual
 * dataset in the same file: H5MD's layout without a second copy of the data. Axis a of
 * disk i in frame k is source[k][(first + a) n + i]; first = 0 for the positions and
 * images, 2 for the velocities. */
static int write_view(hid_t file, const char *path, const char *source, hid_t type, int blocks, size_t frames,
                      size_t n, int first)
{
    hsize_t vdims[3] = {(hsize_t)frames, (hsize_t)n, 2}, sdims[2] = {(hsize_t)frames, (hsize_t)blocks * (hsize_t)n};
    hid_t vspace = H5Screate_simple(3, vdims, NULL), sspace = H5Screate_simple(2, sdims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    int rc = vspace >= 0 && sspace >= 0 && dcpl >= 0 && H5Pset_obj_track_times(dcpl, 0) >= 0 ? 0 : -1;
    for (int a = 0; a < 2 && rc == 0 && frames * n > 0; ++a) {
        hsize_t vstart[3] = {0, 0, (hsize_t)a}, vcount[3] = {(hsize_t)frames, (hsize_t)n, 1};
        hsize_t sstart[2] = {0, (hsize_t)(first + a) * n}, scount[2] = {(hsize_t)frames, (hsize_t)n};
        if (H5Sselect_hyperslab(vspace, H5S_SELECT_SET, vstart, NULL, vcount, NULL) < 0 ||
            H5Sselect_hyperslab(sspace, H5S_SELECT_SET, sstart, NULL, scount, NULL) < 0 ||
            H5Pset_virtual(dcpl, vspace, ".", source, sspace) < 0)
            rc = -1;
    }
    if (rc == 0) {
        H5Sselect_all(vspace);
        hid_t ds = H5Dcreate2(file, path, type, vspace, H5P_DEFAULT, dcpl, H5P_DEFAULT);
        if (ds < 0) rc = -1;
        else H5Dclose(ds);
    }
    if (dcpl >= 0) H5Pclose(dcpl);
    if (sspace >= 0) H5Sclose(sspace);
    if (vspace >= 0) H5Sclose(vspace);
    return rc;
}

/* An element's step and time as hard links to those of another element (sampled at
 * the same instants: the specification's way of sharing them). */
static int link_step_time(hid_t file, const char *from, const char *to)
{
    char src[128], dst[128];
    int rc = 0;
    const char *names[] = {"step", "time"};
    for (int k = 0; k < 2; ++k) {
        snprintf(src, sizeof src, "%s/%s", from, names[k]);
        snprintf(dst, sizeof dst, "%s/%s", to, names[k]);
        if (H5Lcreate_hard(file, src, file, dst, H5P_DEFAULT, H5P_DEFAULT) < 0) rc = -1;
    }
    return rc;
}

static int write_metadata(hid_t file)
{
    int rc = 0;
    hid_t h = make_group(file, "h5md");
    const int version[2] = {1, 1};
    rc |= h >= 0 ? attr_ints(h, "version", version, 2, 0) : -1;
    hid_t author = make_group(file, "h5md/author"), creator = make_group(file, "h5md/creator");
    const char *name = getenv("GRAINS_AUTHOR");
    rc |= author >= 0 ? grains_h5_set_attr_string(author, "name", name && *name ? name : "unknown") : -1;
    rc |= creator >= 0 ? grains_h5_set_attr_string(creator, "name", "grains") : -1;
    rc |= creator >= 0 ? grains_h5_set_attr_string(creator, "version", grains_version()) : -1;
    if (author >= 0) H5Gclose(author);
    if (creator >= 0) H5Gclose(creator);
    if (h >= 0) H5Gclose(h);
    return rc;
}

/* name -> existing: the same dataset under a second name (HDF5 hard link), so that the
 * H5MD elements and grains' own groups share their data instead of holding it twice. */
static int link_to(hid_t file, const char *existing, const char *name)
{
    return H5Lcreate_hard(file, existing, file, name, H5P_DEFAULT, H5P_DEFAULT) < 0 ? -1 : 0;
}

static int write_particles(hid_t file, const grains_sim *sim, const grains_snapshot_obs *o)
{
    int rc = 0;
    int periodic = sim->box == GRAINS_BOX_PERIODIC;
    hid_t box = make_group(file, "particles/all/box");
    const int dimension = 2;
    const char *const periodic_boundary[] = {"periodic", "periodic"}, *const no_boundary[] = {"none", "none"};
    rc |= box >= 0 ? attr_ints(box, "dimension", &dimension, 1, 1) : -1;
    rc |= box >= 0 ? attr_strings(box, "boundary", periodic ? periodic_boundary : no_boundary, 2) : -1;
    if (box >= 0) H5Gclose(box);
    double L = periodic ? sim->size : 2.0 * sim->size;
    const double edges[2] = {L, L};
    rc |= grains_h5_write_doubles(file, "particles/all/box/edges", edges, 2);

    rc |= set_unit(file, "particles/all/box/edges", GRAINS_H5MD_UNIT_LENGTH);

    size_t n = (size_t)o->n, frames = o->frames;
    uint64_t *step = increasing_steps(o->counters, frames, 2);
    double *per_disk = malloc((n > 0 ? n : 1) * sizeof *per_disk);
    int32_t *ints = malloc((n > 0 ? n : 1) * sizeof *ints);
    if (!step || !per_disk || !ints) rc = -1;
    else {
        /* time-independent elements: species (0; a mixture's second species 1), id (the
         * disk's index, as the XYZ files' id), mass (1; mass2 for the second species), and
         * radius (each disk's; not an H5MD name, an element of grains' own beside them) */
        for (size_t i = 0; i < n; ++i) ints[i] = grains_sim_species(sim, (int32_t)i);
        rc |= write_particle_ints(file, "particles/all/species", ints, n);
        for (size_t i = 0; i < n; ++i) ints[i] = (int32_t)i;
        rc |= write_particle_ints(file, "particles/all/id", ints, n);
        for (size_t i = 0; i < n; ++i) per_disk[i] = grains_sim_mass(sim, (int32_t)i);
        rc |= grains_h5_write_doubles(file, "particles/all/mass", per_disk, n);
        rc |= set_unit(file, "particles/all/mass", GRAINS_H5MD_UNIT_MASS);
        for (size_t i = 0; i < n; ++i) per_disk[i] = grains_sim_disk_radius(sim, (int32_t)i);
        rc |= grains_h5_write_doubles(file, "particles/all/radius", per_disk, n);
        rc |= set_unit(file, "particles/all/radius", GRAINS_H5MD_UNIT_LENGTH);
        hid_t g1 = make_group(file, "particles/all/position"), g2 = make_group(file, "particles/all/velocity");
        if (g1 < 0 || g2 < 0) rc = -1;
        if (g1 >= 0) H5Gclose(g1);
        if (g2 >= 0) H5Gclose(g2);
        rc |= grains_h5_write_u64s(file, "particles/all/position/step", step, frames);
        rc |= link_to(file, GRAINS_DF_SNAPSHOTS_TIME, "particles/all/position/time");
        rc |= write_view(file, "particles/all/position/value", GRAINS_DF_SNAPSHOTS_STATE, H5T_IEEE_F64LE, 4, frames, n, 0);
        rc |= link_step_time(file, "particles/all/position", "particles/all/velocity");
        rc |= write_view(file, "particles/all/velocity/value", GRAINS_DF_SNAPSHOTS_STATE, H5T_IEEE_F64LE, 4, frames, n, 2);
        if (periodic) { /* H5MD's image: position + image * edges is the unwrapped position */
            hid_t g3 = make_group(file, "particles/all/image");
            if (g3 < 0) rc = -1;
            else H5Gclose(g3);
            rc |= link_step_time(file, "particles/all/position", "particles/all/image");
            rc |= write_view(file, "particles/all/image/value", GRAINS_DF_SNAPSHOTS_IMAGE, H5T_STD_I32LE, 2, frames, n, 0);
        }
        rc |= set_unit(file, "particles/all/position/time", GRAINS_H5MD_UNIT_TIME);
        rc |= set_unit(file, "particles/all/position/value", GRAINS_H5MD_UNIT_LENGTH);
        rc |= set_unit(file, "particles/all/velocity/value", GRAINS_H5MD_UNIT_VELOCITY);
        if (o->spin) {
            /* rough disks: the spin (z component of the angular velocity) of every disk,
             * [frames][n], a link to snapshots/spin (not an H5MD name: grains' own element) */
            hid_t g3 = make_group(file, "particles/all/angular_velocity");
            if (g3 < 0) rc = -1;
            else H5Gclose(g3);
            rc |= link_step_time(file, "particles/all/position", "particles/all/angular_velocity");
            rc |= link_to(file, GRAINS_DF_SNAPSHOTS_SPIN, "particles/all/angular_velocity/value");
            rc |= set_unit(file, "particles/all/angular_velocity/value", GRAINS_H5MD_UNIT_ANGULAR_VELOCITY);
        }
    }
    free(step); free(per_disk); free(ints);
    return rc;
}

/* The observables: value and time are grains' own time series (timeseries/, written
 * before), linked; step is the collision count raised to strictly increasing. */
static int write_observables(hid_t file, const grains_timeseries_obs *ts)
{
    int rc = 0;
    hid_t g0 = make_group(file, "observables/kinetic_energy");
    if (g0 < 0) rc = -1;
    else H5Gclose(g0);
    uint64_t *step = increasing_steps(ts->collisions, ts->thin.len, 1);
    if (!step) return -1;
    rc |= grains_h5_write_u64s(file, "observables/kinetic_energy/step", step, ts->thin.len);
    free(step);
    rc |= link_to(file, GRAINS_DF_TIMESERIES_TIME, "observables/kinetic_energy/time");
    rc |= link_to(file, GRAINS_DF_TIMESERIES_ENERGY, "observables/kinetic_energy/value");
    hid_t g1 = make_group(file, "observables/collisions"), g2 = make_group(file, "observables/heatings");
    if (g1 < 0 || g2 < 0) rc = -1;
    if (g1 >= 0) H5Gclose(g1);
    if (g2 >= 0) H5Gclose(g2);
    rc |= link_step_time(file, "observables/kinetic_energy", "observables/collisions");
    rc |= link_to(file, GRAINS_DF_TIMESERIES_COLLISIONS, "observables/collisions/value");
    rc |= link_step_time(file, "observables/kinetic_energy", "observables/heatings");
    rc |= link_to(file, GRAINS_DF_TIMESERIES_HEATINGS, "observables/heatings/value");
    rc |= set_unit(file, "observables/kinetic_energy/time", GRAINS_H5MD_UNIT_TIME);
    rc |= set_unit(file, "observables/kinetic_energy/value", GRAINS_H5MD_UNIT_ENERGY);
    return rc;
}

int grains_h5md_write(hid_t file, const grains_sim *sim, const grains_snapshot_obs *snapshots,
                      const grains_timeseries_obs *ts)
{
    int rc = write_metadata(file);
    rc |= write_particles(file, sim, snapshots);
    rc |= write_observables(file, ts);
    return rc ? -1 : 0;
}
