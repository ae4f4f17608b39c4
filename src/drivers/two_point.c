/* two-point (Moon et al.): every dt two distinct random disks get +sqrt(h dt) f and
 * -sqrt(h dt) f: momentum is conserved. */
#include "drive_internal.h"

static void two_point_step(void *self, grains_sim *sim)
{
    grains_drive_state *d = self;
    int32_t i = (int32_t)grains_rng_below(&d->rng, (uint64_t)sim->n);
    int32_t j = (int32_t)grains_rng_below(&d->rng, (uint64_t)sim->n - 1);
    if (j >= i) ++j; /* distinct, uniform over the other n - 1 */
    grains_vec2 k = grains_drive_uniform_kick(d);
    grains_vec2 vi = grains_sim_velocity(sim, i), vj = grains_sim_velocity(sim, j);
    grains_sim_set_velocity(sim, i, vec2(vi.x + k.x, vi.y + k.y));
    grains_sim_set_velocity(sim, j, vec2(vj.x - k.x, vj.y - k.y));
    sim->heatings += 2;
    d->steps++;
}

static const grains_driver_ops two_point_ops = {
    .name = "two-point", .next_time = grains_drive_periodic_next_time, .apply = two_point_step};

const grains_drive_desc grains_drive_two_point_desc = {
    .doc = "every dt two distinct random disks get +sqrt(h dt) f and -sqrt(h dt) f (Moon et al.); momentum is conserved",
    .boxes = GRAINS_BOXES_PERIODIC | GRAINS_BOXES_CIRCLE, .wall = GRAINS_WALL_ELASTIC, .uses_dt = 1,
    .cell_occupancy = 1.0, .ops = &two_point_ops};
