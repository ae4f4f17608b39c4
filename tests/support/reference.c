/* The reference engine of the tests: the O(N^2) brute-force event finder the engine
 * (cells, calendar, lazy clocks, cached predictions, neighbour lists, the co-moving
 * frame) is tested against. It looks at every pair and every wall with the same
 * primitive kinematics (kinematics.h) and no caching; test_support.c steps the engine
 * beside it (ts_step_against_reference). */
#include <math.h>

#include "test_support.h"
#include "grains/kinematics.h"

double ts_reference_next_event(const grains_sim *sim, int32_t *ei, int32_t *ej)
{
    double best = INFINITY;
    *ei = *ej = -1;
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 vi = grains_sim_velocity(sim, i);
        for (int32_t j = i + 1; j < sim->n; ++j) {
            grains_vec2 dr = grains_sim_separation(sim, i, j);
            grains_vec2 dv = vec2_sub(vi, grains_sim_velocity(sim, j));
            double t = pair_contact_time(dr, dv, grains_sim_contact_distance(sim, i, j)); /* r_i + r_j */
            if (t < best) { best = t; *ei = i; *ej = j; }
        }
        if (sim->box == GRAINS_BOX_CIRCLE) {
            double t = circle_wall_contact_time(grains_sim_position(sim, i), vi, sim->size - grains_sim_disk_radius(sim, i));
            if (t < best) { best = t; *ei = i; *ej = -1; }
        }
    }
    return sim->time + best;
}

uint64_t ts_count_overlaps(const grains_sim *sim)
{
    uint64_t count = 0;
    for (int32_t i = 0; i < sim->n; ++i)
        for (int32_t j = i + 1; j < sim->n; ++j) {
            double c = grains_sim_contact_distance(sim, i, j); /* r_i + r_j */
            if (vec2_norm2(grains_sim_separation(sim, i, j)) < c * c * (1.0 - 1e-9)) ++count;
        }
    return count;
}
