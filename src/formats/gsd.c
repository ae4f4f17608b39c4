/* GSD file layer 2.0 and the HOOMD schema 1.4, from their published specification
 * (include/grains/gsd.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/gsd.h"
#include "grains/output.h"

#define GSD_MAGIC 0x65DF65DF65DF65DFull
#define GSD_HEADER_BYTES 256
#define GSD_ENTRY_BYTES 32
#define GSD_NAME_SEGMENT 64         /* the name list is allocated in segments of 64 bytes */
#define GSD_FILE_VERSION 0x00020000u /* file layer 2.0 (readers of 2.x and 3.x take it) */

static size_t sizeof_type(grains_gsd_type t)
{
    switch (t) {
    case GRAINS_GSD_UINT8: case GRAINS_GSD_INT8: return 1;
    case GRAINS_GSD_UINT16: case GRAINS_GSD_INT16: return 2;
    case GRAINS_GSD_UINT32: case GRAINS_GSD_INT32: case GRAINS_GSD_FLOAT: return 4;
    case GRAINS_GSD_UINT64: case GRAINS_GSD_INT64: case GRAINS_GSD_DOUBLE: return 8;
    }
    return 0;
}

static int reserve(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return 0;
    size_t c = *cap ? *cap : 256;
    while (c < need) c *= 2;
    void *q = realloc(*p, c * elem);
    if (!q) return -1;
    *p = q;
    *cap = c;
    return 0;
}

/* Append little-endian bytes of an unsigned value of `bytes` bytes. */
static void put_le(grains_gsd_writer *w, uint64_t v, size_t bytes)
{
    if (w->failed || reserve((void **)&w->buf, &w->cap, w->len + bytes, 1) != 0) {
        w->failed = 1;
        return;
    }
    for (size_t k = 0; k < bytes; ++k) w->buf[w->len++] = (unsigned char)(v >> (8 * k));
}

static void put_bytes(grains_gsd_writer *w, const void *data, size_t bytes)
{
    if (w->failed || reserve((void **)&w->buf, &w->cap, w->len + bytes, 1) != 0) {
        w->failed = 1;
        return;
    }
    memcpy(w->buf + w->len, data, bytes);
    w->len += bytes;
}

int grains_gsd_begin(grains_gsd_writer *w, const char *application, const char *schema, uint32_t schema_version)
{
    memset(w, 0, sizeof *w);
    if (strlen(application) > 63 || strlen(schema) > 63) return -1;
    strcpy(w->application, application);
    strcpy(w->schema, schema);
    w->schema_version = schema_version;
    /* the header is written last, when the index and name list are placed */
    for (size_t k = 0; k < GSD_HEADER_BYTES; ++k) put_le(w, 0, 1);
    return w->failed ? -1 : 0;
}

/* The id of a name in the name list, added if new. */
static int name_id(grains_gsd_writer *w, const char *name, uint16_t *id)
{
    size_t at = 0;
    for (uint16_t k = 0; k < w->nnames; ++k) {
        if (strcmp(w->names + at, name) == 0) {
            *id = k;
            return 0;
        }
        at += strlen(w->names + at) + 1;
    }
    size_t len = strlen(name);
    if (len == 0 || w->nnames == UINT16_MAX ||
        reserve((void **)&w->names, &w->names_cap, w->names_len + len + 1, 1) != 0)
        return -1;
    memcpy(w->names + w->names_len, name, len + 1);
    w->names_len += len + 1;
    *id = w->nnames++;
    return 0;
}

void grains_gsd_chunk(grains_gsd_writer *w, const char *name, grains_gsd_type type, uint64_t n, uint32_t m,
                      const void *data)
{
    if (w->failed) return;
    size_t size = sizeof_type(type);
    uint16_t id;
    if (size == 0 || name_id(w, name, &id) != 0 ||
        reserve((void **)&w->entries, &w->entries_cap, w->nentries + 1, sizeof *w->entries) != 0) {
        w->failed = 1;
        return;
    }
    grains_gsd_entry e = {.frame = w->frame, .n = n, .location = w->len, .m = m, .id = id, .type = (uint8_t)type};
    w->entries[w->nentries++] = e;
    const unsigned char *bytes = data;
    uint64_t count = n * m;
    for (uint64_t k = 0; k < count; ++k) {
        uint64_t v = 0;
        /* the value's bit pattern, then its bytes from the least significant */
        switch (size) {
        case 1: { uint8_t x; memcpy(&x, bytes + k, 1); v = x; break; }
        case 2: { uint16_t x; memcpy(&x, bytes + 2 * k, 2); v = x; break; }
        case 4: { uint32_t x; memcpy(&x, bytes + 4 * k, 4); v = x; break; }
        default: memcpy(&v, bytes + 8 * k, 8); break;
        }
        put_le(w, v, size);
    }
}

static int by_id(const void *a, const void *b)
{
    const grains_gsd_entry *x = a, *y = b;
    return (x->id > y->id) - (x->id < y->id);
}

void grains_gsd_end_frame(grains_gsd_writer *w)
{
    /* the index is sorted by frame, then by name id (file layer 2.x) */
    qsort(w->entries + w->frame_first, w->nentries - w->frame_first, sizeof *w->entries, by_id);
    w->frame_first = w->nentries;
    w->frame++;
}

void grains_gsd_discard(grains_gsd_writer *w)
{
    free(w->buf);
    free(w->entries);
    free(w->names);
    memset(w, 0, sizeof *w);
}

static void put_header_u64(unsigned char *at, uint64_t v)
{
    for (int k = 0; k < 8; ++k) at[k] = (unsigned char)(v >> (8 * k));
}

int grains_gsd_commit(grains_gsd_writer *w, const char *final_path, char *err, size_t errlen)
{
    if (w->nentries > w->frame_first) grains_gsd_end_frame(w);
    /* the index: every entry, then one with location 0 marking the end */
    uint64_t index_location = w->len, index_entries = w->nentries + 1;
    for (size_t k = 0; k < w->nentries; ++k) {
        const grains_gsd_entry *e = &w->entries[k];
        put_le(w, e->frame, 8);
        put_le(w, e->n, 8);
        put_le(w, e->location, 8);
        put_le(w, e->m, 4);
        put_le(w, e->id, 2);
        put_le(w, e->type, 1);
        put_le(w, 0, 1); /* flags: reserved, 0 */
    }
    for (int k = 0; k < GSD_ENTRY_BYTES; ++k) put_le(w, 0, 1);
    /* the name list: the names, an empty one ending the list, padded with 0 bytes to
     * whole 64-byte segments */
    uint64_t namelist_location = w->len;
    size_t segments = (w->names_len + 1 + GSD_NAME_SEGMENT - 1) / GSD_NAME_SEGMENT;
    put_bytes(w, w->names, w->names_len);
    for (size_t k = w->names_len; k < segments * GSD_NAME_SEGMENT; ++k) put_le(w, 0, 1);
    if (w->failed) {
        snprintf(err, errlen, "cannot write '%s': out of memory", final_path);
        grains_gsd_discard(w);
        return -1;
    }
    unsigned char *h = w->buf;
    put_header_u64(h + 0, GSD_MAGIC);
    put_header_u64(h + 8, index_location);
    put_header_u64(h + 16, index_entries);
    put_header_u64(h + 24, namelist_location);
    put_header_u64(h + 32, segments);
    for (int k = 0; k < 4; ++k) h[40 + k] = (unsigned char)(w->schema_version >> (8 * k));
    for (int k = 0; k < 4; ++k) h[44 + k] = (unsigned char)(GSD_FILE_VERSION >> (8 * k));
    memcpy(h + 48, w->application, strlen(w->application));
    memcpy(h + 112, w->schema, strlen(w->schema));
    /* bytes 176..255: reserved, 0 */
    int rc = grains_write_file_atomic(final_path, w->buf, w->len, err, errlen);
    grains_gsd_discard(w);
    return rc;
}

/* ---- the HOOMD schema ---------------------------------------------------------- */

int grains_gsd_write_trajectory(const char *dir, const char *name, const grains_sim *sim,
                                const grains_snapshot_obs *o, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    int periodic = sim->box == GRAINS_BOX_PERIODIC;
    /* periodic: the box itself. circle: a square of side 4R about its centre, twice the
     * circle's bounding square: any two centres in the circle are less than 2R = L/2
     * apart, so the minimum image of every pair is the pair itself and periodic tools
     * (freud, HOOMD) find no neighbours through the square's edges (with 2R they found
     * spurious pairs across the circle); R in log/radius */
    double L = periodic ? sim->size : 4.0 * sim->size;
    /* positions relative to the box centre (HOOMD: the box spans [-L/2, L/2)) */
    double centre = periodic ? 0.5 * sim->size : 0.0;
    size_t n = (size_t)o->n;
    float *xyz = malloc(3 * n * sizeof *xyz), *vel = malloc(3 * n * sizeof *vel);
    float *diameter = malloc(n * sizeof *diameter), *mass = malloc(n * sizeof *mass);
    uint32_t *typeid = malloc(n * sizeof *typeid);
    int32_t *image = calloc(3 * n, sizeof *image);
    /* rough disks: HOOMD's angmom, the quaternion 2 q (0, L_body) with the orientation q
     * = (1, 0, 0, 0) (grains does not follow the disks' orientations), so (0, 0, 0, 2 I w),
     * and moment_inertia (0, 0, I) (unit masses, I = inertia r^2) */
    float *angmom = o->spin ? malloc(4 * n * sizeof *angmom) : NULL, *moment = o->spin ? malloc(3 * n * sizeof *moment) : NULL;
    double I = sim->inertia * sim->radius * sim->radius;
    grains_gsd_writer w;
    char application[64];
    snprintf(application, sizeof application, "grains %s", grains_version());
    if (!xyz || !vel || !diameter || !mass || !typeid || !image || (o->spin && (!angmom || !moment)) ||
        grains_gsd_begin(&w, application, "hoomd", 0x00010004u) != 0) {
        free(xyz); free(vel); free(diameter); free(mass); free(typeid); free(image); free(angmom); free(moment);
        snprintf(err, errlen, "cannot write '%s': out of memory", path);
        return -1;
    }
    float box[6] = {(float)L, (float)L, 0.0f, 0.0f, 0.0f, 0.0f}; /* Lz = 0: a 2D box (HOOMD 3, freud) */
    float half = 0.5f * (float)L;
    uint8_t dimensions = 2;
    uint32_t count = (uint32_t)n;
    const char types[] = "disk"; /* one type: NT = 1 row of M = 5 bytes */
    const char types2[] = "disk1\0disk2"; /* a mixture: NT = 2 rows of M = 6 bytes, typeid 0 and 1 */
    for (size_t i = 0; i < n; ++i) {
        diameter[i] = (float)(2.0 * grains_sim_disk_radius(sim, (int32_t)i));
        mass[i] = (float)grains_sim_mass(sim, (int32_t)i);
        typeid[i] = (uint32_t)grains_sim_species(sim, (int32_t)i);
    }
    for (size_t i = 0; moment && i < n; ++i) {
        moment[3 * i] = moment[3 * i + 1] = 0.0f;
        moment[3 * i + 2] = (float)I;
    }
    uint64_t step = 0;
    for (size_t k = 0; k < o->frames; ++k) {
        const double *x = o->state + k * 4 * n, *y = x + n, *vx = x + 2 * n, *vy = x + 3 * n;
        const int32_t *ix = o->image + k * 2 * n, *iy = ix + n;
        double svx = 0.0, svy = 0.0, sv2 = 0.0;
        for (size_t i = 0; i < n; ++i) {
            double u = x[i] - centre, v = y[i] - centre;
            /* HOOMD's particles/image: position + image * L unwrapped, the snapshot's
             * counts plus the wraps into [-L/2, L/2) here */
            int32_t ku = 0, kv = 0;
            if (periodic) { /* the image in [-L/2, L/2) */
                double su = floor(u / L + 0.5), sv = floor(v / L + 0.5);
                u -= L * su;
                v -= L * sv;
                ku = ix[i] + (int32_t)su, kv = iy[i] + (int32_t)sv;
            }
            float fu = (float)u, fv = (float)v;
            if (periodic) { /* rounding to float may land on +L/2 */
                if (fu >= half) fu -= (float)L, ++ku;
                if (fv >= half) fv -= (float)L, ++kv;
            }
            image[3 * i] = ku;
            image[3 * i + 1] = kv;
            xyz[3 * i] = fu;
            xyz[3 * i + 1] = fv;
            xyz[3 * i + 2] = 0.0f;
            vel[3 * i] = (float)vx[i];
            vel[3 * i + 1] = (float)vy[i];
            vel[3 * i + 2] = 0.0f;
            double m = grains_sim_mass(sim, (int32_t)i); /* (1: the one-species sums' bits) */
            svx += m * vx[i];
            svy += m * vy[i];
            sv2 += m * (vx[i] * vx[i] + vy[i] * vy[i]);
        }
        /* temperature in the centre-of-mass frame, T = (sum m v^2 - M v_cm^2) / 2N, M the
         * total mass (N for one species: mass 1) */
        double temperature = n ? (sv2 - (svx * svx + svy * svy) / grains_sim_total_mass(sim)) / (2.0 * (double)n) : 0.0;
        /* the collision count, but strictly increasing (GSD readers and HOOMD expect it):
         * one more than the previous frame's when no collision came in between */
        uint64_t collisions = o->counters[2 * k];
        step = k == 0 || collisions > step ? collisions : step + 1;
        grains_gsd_chunk(&w, "configuration/step", GRAINS_GSD_UINT64, 1, 1, &step);
        grains_gsd_chunk(&w, "configuration/dimensions", GRAINS_GSD_UINT8, 1, 1, &dimensions);
        grains_gsd_chunk(&w, "configuration/box", GRAINS_GSD_FLOAT, 6, 1, box);
        grains_gsd_chunk(&w, "particles/N", GRAINS_GSD_UINT32, 1, 1, &count);
        if (k == 0) { /* attributes: later frames take them from frame 0 (the schema's rule) */
            if (!sim->mixture) grains_gsd_chunk(&w, "particles/types", GRAINS_GSD_INT8, 1, sizeof types, types);
            else {
                grains_gsd_chunk(&w, "particles/types", GRAINS_GSD_INT8, 2, sizeof types2 / 2, types2);
                grains_gsd_chunk(&w, "particles/typeid", GRAINS_GSD_UINT32, n, 1, typeid);
                grains_gsd_chunk(&w, "particles/mass", GRAINS_GSD_FLOAT, n, 1, mass);
            }
            grains_gsd_chunk(&w, "particles/diameter", GRAINS_GSD_FLOAT, n, 1, diameter);
            if (moment) grains_gsd_chunk(&w, "particles/moment_inertia", GRAINS_GSD_FLOAT, n, 3, moment);
        }
        if (angmom) {
            const double *spin = o->spin + k * n;
            for (size_t i = 0; i < n; ++i) {
                angmom[4 * i] = angmom[4 * i + 1] = angmom[4 * i + 2] = 0.0f;
                angmom[4 * i + 3] = (float)(2.0 * I * spin[i]);
            }
            grains_gsd_chunk(&w, "particles/angmom", GRAINS_GSD_FLOAT, n, 4, angmom);
        }
        grains_gsd_chunk(&w, "particles/position", GRAINS_GSD_FLOAT, n, 3, xyz);
        grains_gsd_chunk(&w, "particles/velocity", GRAINS_GSD_FLOAT, n, 3, vel);
        if (periodic) grains_gsd_chunk(&w, "particles/image", GRAINS_GSD_INT32, n, 3, image);
        grains_gsd_chunk(&w, "log/time", GRAINS_GSD_DOUBLE, 1, 1, &o->time[k]);
        grains_gsd_chunk(&w, "log/temperature", GRAINS_GSD_DOUBLE, 1, 1, &temperature);
        grains_gsd_chunk(&w, "log/collisions", GRAINS_GSD_UINT64, 1, 1, &o->counters[2 * k]);
        grains_gsd_chunk(&w, "log/heatings", GRAINS_GSD_UINT64, 1, 1, &o->counters[2 * k + 1]);
        if (!periodic) grains_gsd_chunk(&w, "log/radius", GRAINS_GSD_DOUBLE, 1, 1, &sim->size);
        grains_gsd_end_frame(&w);
    }
    free(xyz); free(vel); free(diameter); free(mass); free(typeid); free(image); free(angmom); free(moment);
    return grains_gsd_commit(&w, path, err, errlen);
}
