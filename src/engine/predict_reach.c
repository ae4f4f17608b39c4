/* Predictions within reach: the disks a driver will change again at its next event,
 * predicted only up to it, through the cells they can reach before it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"
#include "grains/kinematics.h"
#include "neighbour.h"
#include "scan.h"

/* scan_block_cells for a disk predicted only up to the horizon H = sim->horizon (a disk
 * kicked again at the next driver event), testing only the cells of its
 * 3x3 block that hold a partner it can meet before H: those whose rectangle (at the image
 * the block sees it in) comes within `reach` of the disk at sim->time, where
 *   reach = d + 2 V tau (1 + 1e-6) + 1e-9 L,  tau = H - now,
 * and V^2 = sim->speed2_bound bounds every disk's stored |v|^2 (speed_bound_reach).
 * Nothing is missed: the result is the whole block's scan's to the bit. Take a disk j
 * in a skipped cell C and suppose the whole block's test of j (the same image) gives a
 * contact at t <= H. Its computed dr, dv satisfy |dr + dv s| = d at s = t - now (to the
 * root's few ulps), so |dr| <= d + |dv| s, with |dv| <= |v_a| + |v_j| <= 2V and
 * s <= tau + ulp(H):  (1) |dr| <= d + 2V (tau + ulp(H)) (1 + 1e-15).
 * But at sim->time j lies in C and a in its own cell (every crossing before now has been
 * processed: scan_cells), up to the round-off of positions computed from clocks (a
 * crossing's time is rounded: |v| ulp(H) for each disk, and a few ulp(L)), and C's
 * rectangle is at least `reach` from a (along x or y for the cells beside a's, by the
 * corner distance for the corners; a's offsets from its cell's sides, negative by
 * round-off at most, squared for the corners: far below the margin), so
 * (2) |dr| >= reach - 2V ulp(H) - a few ulp(L). (1) and (2) together need
 * 2V tau 1e-6 + 1e-9 L <= 2V (3 ulp(H) + 1e-15 tau) + a few ulp(L), which is false when
 * ulp(H) <= 2.2e-16 H < 2.2e-8 tau, i.e. tau > 1e-8 H (checked: else the whole block).
 * So every skipped disk's test is a miss (INFINITY), which the whole block's scan applies to
 * nothing: the same pairs hit, tested in the same order (scan_block_cells with a mask
 * of the cells kept), the same best, partner and count.
 * The scan invariant (scan_cells) then holds for collisions up to H; after H the disk is
 * kicked and predicted again (the kick horizon's argument, sim.h), and a collision or
 * crossing of it before H rescans with the horizon infinite.
 * Form: the block's cells in reach are a 9-bit mask (bit 3 (dy + 1) + dx + 1: increasing
 * index): the columns and rows whose side is nearer than reach, less the corners
 * farther than reach, made without a branch; at the bench's reach (~1.07 d, cells 2.2 d
 * wide) ~3.5 of the 9 cells. */
typedef struct kick_reach {
    double reach, reach2;
    double tau_margin, slack;       /* tau (1 + 1e-6), 1e-9 L */
} kick_reach;

static inline __attribute__((always_inline)) void scan_block_within_reach(grains_sim *sim, int32_t i, int32_t cx, int32_t cy, const kick_reach *kr)
{
    /* rows of the block by their three bits (below, a's, above) as a 9-bit mask */
    static const uint16_t rows_mask[8] = {0x000, 0x007, 0x038, 0x03f, 0x1c0, 0x1c7, 0x1f8, 0x1ff};
    const double w = sim->cell_width, r2 = kr->reach2;
    sim->kick_reach_scans++;
    pair_scan ps = scan_start(sim, i, -1, 0);
    /* a's distances to its cell's sides, >= 0 up to round-off */
    const double left = ps.ax - (sim->cell_origin + cx * w), below = ps.ay - (sim->cell_origin + cy * w);
    const double right = w - left, above = w - below;
    const unsigned cols = 2u | (unsigned)(left < kr->reach) | (unsigned)(right < kr->reach) << 2;
    const unsigned rows = 2u | (unsigned)(below < kr->reach) | (unsigned)(above < kr->reach) << 2;
    /* the columns and rows in reach, less the corners (in the mask only when their column
     * and row are) farther than reach */
    const unsigned far_corners = (unsigned)(left * left + below * below >= r2) | (unsigned)(right * right + below * below >= r2) << 2 |
                                 (unsigned)(left * left + above * above >= r2) << 6 | (unsigned)(right * right + above * above >= r2) << 8;
    scan_block_cells(sim, &ps, cx, cy, (cols * 0x49u) & rows_mask[rows] & ~far_corners);
}



/* The reach of scan_block_within_reach for predictions up to sim->horizon: d + 2 V tau
 * (1 + 1e-6) + 1e-9 L, with V^2 found again by an O(N) pass over the stored speeds when
 * not known or every 64 driver events (so it stays near the largest speed). Returns 0
 * when the horizon is too close for the margins (tau <= 1e-8 H: the whole block). */
static int speed_bound_reach(grains_sim *sim, kick_reach *kr)
{
    if (!sim->speed_bound_known || sim->driver_events % 64 == 0) {
        double b = 0.0;
        for (int32_t i = 0; i < sim->n; ++i) {
            double s = sim->p[i].vx * sim->p[i].vx + sim->p[i].vy * sim->p[i].vy;
            b = s > b ? s : b;
        }
        sim->speed2_bound = b;
        sim->speed_bound_known = 1;
    }
    const double tau = sim->horizon - sim->time;
    if (!(tau > 1e-8 * fabs(sim->horizon))) return 0;
    kr->reach = sim->diameter + 2.0 * sqrt(sim->speed2_bound) * tau * (1.0 + 1e-6) + 1e-9 * sim->size;
    kr->reach2 = kr->reach * kr->reach;
    kr->tau_margin = tau * (1.0 + 1e-6);
    kr->slack = 1e-9 * sim->size;
    return 1;
}

/* For a disk predicted up to H = sim->horizon, periodic box: if its gaps to the sides of
 * its cell it moves towards exceed |v_x| tau (1 + 1e-6) + 1e-9 L and |v_y| tau (1 +
 * 1e-6) + 1e-9 L, predict_local's result without its divisions: no event (+inf, NONE),
 * and returns 1. The same bits: predict_local's time to that side is the same gap over
 * v, > tau (1 + 1e-6) (1 - 1e-15), so time + it rounds above H (ulp(H) < 2.2e-8 tau:
 * speed_bound_reach's check) and is dropped as beyond the horizon; a zero velocity
 * component has no crossing there. (The divisions sit on the path to the disk's calendar
 * key; at ~1e-3 d per step almost no kicked disk crosses a side before the next step.) */
static inline __attribute__((always_inline)) int no_crossing_before_horizon(grains_sim *sim, int32_t i, int32_t cx, int32_t cy, const kick_reach *kr)
{
    const grains_particle *p = &sim->p[i];
    if (sim->box != GRAINS_BOX_PERIODIC || sim->cells_per_side <= 1) return 0;
    grains_vec2 x = position_at(p, sim->time);
    const double w = sim->cell_width, lo_x = sim->cell_origin + cx * w, lo_y = sim->cell_origin + cy * w;
    const double gx = p->vx > 0.0 ? lo_x + w - x.x : x.x - lo_x, gy = p->vy > 0.0 ? lo_y + w - x.y : x.y - lo_y;
    if (!(gx > fabs(p->vx) * kr->tau_margin + kr->slack && gy > fabs(p->vy) * kr->tau_margin + kr->slack)) return 0;
    sim->loc[i].local_time = INFINITY;
    sim->loc[i].local_kind = GRAINS_LOCAL_NONE;
    return 1;
}

/* 1 where the reach-limited prediction applies: sparse cells (predict_full's
 * condition) and no neighbour lists active. */
static inline int grains_engine_within_reach_applies(const grains_sim *sim)
{
    size_t ncells = (size_t)sim->cells_per_side * (size_t)sim->cells_per_side;
    return !sim->nbr_active && 2 * (size_t)sim->n < ncells;
}

/* predict_within_reach where it applies (within_reach_applies, kr not NULL) */
static inline __attribute__((always_inline)) void predict_in_reach(grains_sim *sim, int32_t i, const kick_reach *kr)
{
    grains_particle *p = &sim->p[i];
    int32_t cx, cy;
    cell_xy(sim, sim->loc[i].cell, &cx, &cy);
    p->pair_time = INFINITY;
    p->partner = -1;
    scan_block_within_reach(sim, i, cx, cy, kr);
    if (!no_crossing_before_horizon(sim, i, cx, cy, kr)) grains_engine_predict_local(sim, i, cx, cy);
    /* most of these disks have no event before the next step, as at the step before:
     * a key that stays +inf needs no calendar update (the order of events is that of
     * (key, index), whatever the calendar's internal state) */
    if (particle_key(sim, i) == INFINITY && sim->calendar.key[i] == INFINITY) return;
    schedule(sim, i);
}

/* The speed bound raised for the disks the driver gave new velocities at this event
 * (those of grains_sim_kick_velocities, dirty[0 .. n_dirty_bound_raised - 1], already). */
static inline void raise_speed_bound_for_dirty(grains_sim *sim)
{
    double b = sim->speed2_bound;
    for (int32_t k = sim->n_dirty_bound_raised; k < sim->n_dirty; ++k) {
        const grains_particle *p = &sim->p[sim->dirty[k]];
        double s2 = p->vx * p->vx + p->vy * p->vy;
        b = s2 > b ? s2 : b;
    }
    sim->speed2_bound = b;
}

/* The driver event's predictions of its dirty disks (a driver that keeps the others'
 * predictions: central-disc with the co-moving frame): a disk the driver will change
 * again at its next event (GRAINS_DIRTY_UNTIL_NEXT_EVENT) is predicted up to that event,
 * through the cells in reach where that applies, the others to any time. */
void grains_engine_predict_kicked_disks(grains_sim *sim)
{
    raise_speed_bound_for_dirty(sim);
    kick_reach kr;
    int reach_known = -1; /* (-1: not found yet at this event; 0: the whole blocks) */
    const int32_t n_dirty = sim->n_dirty;
    const double next = sim->next_driver_time;
    sim->horizon = next; /* (infinite outside this loop) */
    for (int32_t k = 0; k < n_dirty; ++k) {
        const int32_t i = sim->dirty[k];
        const int until_next = sim->is_dirty[i] == GRAINS_DIRTY_UNTIL_NEXT_EVENT;
        sim->is_dirty[i] = 0;
        if (until_next) {
            if (reach_known < 0) reach_known = speed_bound_reach(sim, &kr);
            if (reach_known && grains_engine_within_reach_applies(sim)) predict_in_reach(sim, i, &kr);
            else grains_engine_predict_full(sim, i, -1);
        } else {
            sim->horizon = INFINITY;
            grains_engine_predict_full(sim, i, -1);
            sim->horizon = next;
        }
    }
    sim->horizon = INFINITY;
}

