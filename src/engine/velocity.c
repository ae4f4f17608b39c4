/* The velocity-change API for drives (include/grains/sim.h) and the co-moving frame
 * the engine keeps its state in. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"
#include "grains/kinematics.h"

/* ---- the co-moving frame ---------------------------------------------------
 * The drives remove the centre-of-mass velocity u after every heating step (the paper,
 * eq. (2)); disk by disk that is O(N) for the K disks kicked. Instead the periodic
 * box's state is kept in a frame moving at U relative to the lab (sim->frame_u): lab
 * v = v_i + U, lab x = x_i + D(t) with D' = U (frame_x at frame_t), and a removal is
 * U -> U - u, O(1). Why the dynamics is the same (exactly, in real arithmetic):
 *  - free flight: x_i' = v_i, so the lab x' = v_i + U = lab v; at a removal every lab
 *    velocity jumps by -u, no stored one does, and D is continuous;
 *  - collisions (collision_rule) and a pair's contact time (pair_contact_time) depend
 *    on relative positions and velocities only: no pair prediction changes;
 *  - the periodic box is invariant under translations: the stored positions wrapped
 *    into [0, L) have the lab's minimum images, so the cells are fixed in the frame
 *    (the grid moves through the lab at D(t)) and a disk's crossings depend on its
 *    stored velocity only: no local prediction changes either;
 *  - the circle box's wall is fixed in the lab: no frame there (every disk shifted).
 * What depends on the frame: where a lab-fixed region lies among the cells
 * (grains_sim_lab_to_frame) and what is read out (grains_sim_position and
 * grains_sim_velocity give lab values; kinetic_energy and energy_in are lab sums).
 * Round-off: stored = lab - U, so trajectories agree with shifting every disk to
 * round-off, not to the bit. */

/* x wrapped into [0, L) (x is within a few L of the box in practice); *k: the number
 * of L taken off (x = result + k L up to round-off) */
static inline double wrap_into_box_count(double x, double L, int32_t *k)
{
    *k = 0;
    if (x >= L) x -= L, *k = 1;
    else if (x < 0.0) x += L, *k = -1;
    if (!(x >= 0.0 && x < L)) {
        double f = floor(x / L);
        x -= L * f;
        *k += (int32_t)f;
        if (x >= L) x = 0.0, ++*k; /* round-off of the line above */
    }
    return x;
}

static inline double wrap_into_box(double x, double L)
{
    int32_t k;
    return wrap_into_box_count(x, L, &k);
}

/* The frame's displacement D at sim->time (not wrapped). */
static inline grains_vec2 frame_displacement(const grains_sim *sim)
{
    double s = sim->time - sim->frame_t;
    return vec2(sim->frame_x.x + sim->frame_u.x * s, sim->frame_x.y + sim->frame_u.y * s);
}

grains_vec2 grains_sim_position(const grains_sim *sim, int32_t i)
{
    grains_vec2 x = position_at(&sim->p[i], sim->time);
    if (!sim->frame_moved) return x;
    grains_vec2 d = frame_displacement(sim);
    return vec2(wrap_into_box(x.x + d.x, sim->size), wrap_into_box(x.y + d.y, sim->size));
}

/* lab image = the stored position's + the frame's + the wrap of their sum above */
void grains_sim_image(const grains_sim *sim, int32_t i, int32_t image[2])
{
    image[0] = sim->image[2 * i];
    image[1] = sim->image[2 * i + 1];
    if (!sim->frame_moved) return;
    grains_vec2 x = position_at(&sim->p[i], sim->time), d = frame_displacement(sim);
    int32_t kx, ky;
    (void)wrap_into_box_count(x.x + d.x, sim->size, &kx);
    (void)wrap_into_box_count(x.y + d.y, sim->size, &ky);
    image[0] += sim->frame_image_x + kx;
    image[1] += sim->frame_image_y + ky;
}

grains_vec2 grains_sim_lab_to_frame(const grains_sim *sim, grains_vec2 x)
{
    if (!sim->frame_moved) return x;
    grains_vec2 d = frame_displacement(sim);
    return vec2(wrap_into_box(x.x - d.x, sim->size), wrap_into_box(x.y - d.y, sim->size));
}

void grains_sim_set_velocity(grains_sim *sim, int32_t i, grains_vec2 v)
{
    /* (v's components as scalars: GCC otherwise stores the two argument registers and
     * reloads them as one 16-byte vector, a load no store can forward to: a ~15-cycle
     * stall per call, measured as ~half of this function's time in central-disc) */
    double vx = v.x, vy = v.y;
#if defined(__GNUC__) && defined(__SSE2__)
    __asm__("" : "+x"(vx), "+x"(vy)); /* (no code: keeps them in their registers) */
#endif
    grains_particle *p = &sim->p[i];
    advance_particle(sim, p);
    grains_vec2 old = grains_sim_velocity(sim, i); /* lab (the frame: stored + frame_u) */
    double old_v2 = old.x * old.x + old.y * old.y;
    p->vx = vx - sim->frame_u.x;
    p->vy = vy - sim->frame_u.y;
    /* (the speed bound is raised for the dirty disks at the driver event's predictions:
     * raised here, it cost central-disc 7% in time, measured) */
    p->count++;
    /* m v^2 / 2 (m = 1: exact); with the frame at rest the same sums as
     * count_velocity_change: the same bits */
    const double v2 = vx * vx + vy * vy; /* (vec2_norm2(v): the same expression) */
    const double de = 0.5 * (grains_sim_mass(sim, i) * (v2 - old_v2));
    sim->kinetic_energy += de;
    sim->energy_in += de;
    if (!sim->is_dirty[i]) {
        sim->is_dirty[i] = 1;
        sim->dirty[sim->n_dirty++] = i;
    }
}

grains_vec2 grains_sim_kick_velocities(grains_sim *sim, const int32_t *idx, size_t n, const double *kick, double amp)
{
    /* (the sums and the bound in registers: the same additions and maxima, in the same
     * order, as grains_sim_set_velocity's stores and the driver event's pass) */
    const double ux = sim->frame_u.x, uy = sim->frame_u.y, now = sim->time;
    double ke = sim->kinetic_energy, e_in = sim->energy_in, b = sim->speed2_bound, sx = 0.0, sy = 0.0;
    const int all_raised = sim->n_dirty_bound_raised == sim->n_dirty;
    for (size_t q = 0; q < n; ++q) {
        const int32_t i = idx[q];
        const double kx = amp * kick[2 * q], ky = amp * kick[2 * q + 1];
        grains_particle *p = &sim->p[i];
        const double ox = p->vx + ux, oy = p->vy + uy; /* lab (grains_sim_velocity) */
        const double vx = ox + kx, vy = oy + ky;
        const double dt = now - p->t; /* advance_particle */
        p->x += p->vx * dt;
        p->y += p->vy * dt;
        p->t = now;
        const double old_v2 = ox * ox + oy * oy;
        const double svx = vx - ux, svy = vy - uy;
        p->vx = svx;
        p->vy = svy;
        p->count++;
        const double v2 = vx * vx + vy * vy;
        ke += 0.5 * (v2 - old_v2);
        e_in += 0.5 * (v2 - old_v2);
        const double s2 = svx * svx + svy * svy;
        b = s2 > b ? s2 : b;
        if (!sim->is_dirty[i]) {
            sim->is_dirty[i] = 1;
            sim->dirty[sim->n_dirty++] = i;
        }
        sx += kx;
        sy += ky;
    }
    sim->kinetic_energy = ke;
    sim->energy_in = e_in;
    sim->speed2_bound = b;
    if (all_raised) sim->n_dirty_bound_raised = sim->n_dirty;
    return vec2(sx, sy);
}

void grains_sim_shift_velocity(grains_sim *sim, int32_t i, grains_vec2 v)
{
    grains_particle *p = &sim->p[i];
    advance_particle(sim, p);
    grains_vec2 old = grains_sim_velocity(sim, i);
    double old_v2 = old.x * old.x + old.y * old.y;
    p->vx = v.x - sim->frame_u.x;
    p->vy = v.y - sim->frame_u.y;
    raise_speed_bound(sim, p->vx, p->vy);
    /* the same sums, in the same order, as grains_sim_set_velocity (same bits); no count++ */
    const double mass = grains_sim_mass(sim, i); /* (1: exact) */
    sim->kinetic_energy += 0.5 * (mass * (v.x * v.x + v.y * v.y - old_v2));
    sim->energy_in += 0.5 * (mass * (vec2_norm2(v) - old_v2));
    sim->galilean_shift = 1;
}

void grains_sim_remove_cm_velocity(grains_sim *sim, grains_vec2 u)
{
    if (sim->box != GRAINS_BOX_PERIODIC) {
        /* no frame in the circle box (the wall is fixed in the lab): every disk shifted */
        for (int32_t i = 0; i < sim->n; ++i) {
            grains_vec2 v = grains_sim_velocity(sim, i);
            if (!sim->is_dirty[i]) grains_sim_shift_velocity(sim, i, vec2(v.x - u.x, v.y - u.y));
            else grains_sim_set_velocity(sim, i, vec2(v.x - u.x, v.y - u.y));
        }
        return;
    }
    /* the displacement so far, at the old velocity, then the new velocity */
    grains_vec2 d = frame_displacement(sim);
    int32_t kx, ky;
    sim->frame_x = vec2(wrap_into_box_count(d.x, sim->size, &kx), wrap_into_box_count(d.y, sim->size, &ky));
    sim->frame_image_x += kx;
    sim->frame_image_y += ky;
    sim->frame_t = sim->time;
    sim->frame_u.x -= u.x;
    sim->frame_u.y -= u.y;
    sim->frame_moved = 1;
    /* sum_i |v_i - u|^2 - |v_i|^2 = -2 u.sum_i v_i + N |u|^2 = -N |u|^2 (sum_i v_i = N u);
     * with masses M = sum_i m_i in place of N (sum_i m_i v_i = M u) */
    double de = -0.5 * grains_sim_total_mass(sim) * (u.x * u.x + u.y * u.y);
    sim->kinetic_energy += de;
    sim->energy_in += de;
}

/* After a Galilean shift (every disk not in the dirty list got v - u, the same u; the
 * dirty ones got new velocities). The shifted disks' pair predictions stay valid: a
 * pair's contact time solves |dr + dv s| = d, and v -> v - u for both leaves dv and
 * dr(t) unchanged for all t (exactly in real arithmetic), across periodic images too
 * (the minimum image is a function of dr alone). What changes is each shifted disk's
 * motion relative to the cells and the circle's wall: its local event is predicted
 * again. The scan invariant (scan_cells) holds: the cell list still records where every
 * disk is, a disk entering another's 3x3 block scans it at its re-predicted crossing,
 * a dirty disk scans its whole block now, and predictions with a dirty partner are
 * stale (its counter moved). The predictions kept must not be cut at a horizon:
 * drivers using the shift have changes_all = 0 (process_driver_event rebuilds every
 * prediction otherwise). */
void grains_engine_repredict_after_shift(grains_sim *sim)
{
    sim->speed_bound_known = 0; /* (the dirty disks' new speeds not raised) */
    for (int32_t i = 0; i < sim->n; ++i) {
        int32_t cx, cy;
        cell_xy(sim, sim->loc[i].cell, &cx, &cy);
        if (sim->is_dirty[i]) {
            grains_particle *p = &sim->p[i];
            p->pair_time = INFINITY;
            p->partner = -1;
            grains_engine_scan_cells(sim, i, -1, cx, cy, -1, 1, -1, 1);
        }
        grains_engine_predict_local(sim, i, cx, cy);
        sim->calendar.key[i] = particle_key(sim, i);
    }
    grains_calendar_rebuild(&sim->calendar);
    for (int32_t k = 0; k < sim->n_dirty; ++k) sim->is_dirty[sim->dirty[k]] = 0;
}
