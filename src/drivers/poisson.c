/* poisson: each disk is kicked at its own Poisson times of rate 1/dt with the uniform kick
 * v += sqrt(h dt) f: the continuous-time counterpart of uniform heating (no global step).
 *
 * Exact and cheap: the superposition of N independent Poisson processes of rate 1/dt is one
 * Poisson process of rate N/dt whose events each pick a disk uniformly at random (and
 * independently), so the drive has one timed event, the next at t + Exp(mean dt/N), and an
 * event changes one velocity (changes_all = 0: one disk re-predicted).
 *
 * Power in: a kick changes v^2/2 by sqrt(h dt) v.f + h dt |f|^2 / 2; <f> = 0 and
 * <|f|^2> = 2/12, so the mean is h dt / 12 per kick and h / 12 per disk per unit time.
 * The centre-of-mass momentum is left alone (drivers.h: its 1/N share of the power). */
#include <math.h>

#include "drive_internal.h"

/* Exp(mean): -mean log(1 - u), u uniform on [0, 1) */
static double exponential(grains_rng *rng, double mean)
{
    return -mean * log1p(-grains_rng_uniform(rng));
}

static void poisson_init(grains_drive_state *d, int32_t n)
{
    d->next_event = exponential(&d->rng, d->dt / n);
}

static double poisson_next_time(void *self, const grains_sim *sim)
{
    (void)sim;
    const grains_drive_state *d = self;
    return d->next_event;
}

static void poisson_kick(void *self, grains_sim *sim)
{
    grains_drive_state *d = self;
    int32_t i = (int32_t)grains_rng_below(&d->rng, (uint64_t)sim->n);
    grains_vec2 k = grains_drive_uniform_kick(d);
    if (sim->mixture && d->kicks == GRAINS_KICKS_MOMENTUM) k = vec2_scale(k, 1.0 / grains_sim_mass(sim, i));
    grains_vec2 v = grains_sim_velocity(sim, i);
    grains_sim_set_velocity(sim, i, vec2(v.x + k.x, v.y + k.y));
    sim->heatings++;
    d->steps++;
    d->next_event += exponential(&d->rng, d->dt / sim->n);
}

static const grains_driver_ops poisson_ops = {
    .name = "poisson", .next_time = poisson_next_time, .apply = poisson_kick};

/* its own clock: the time of the next kick (restart data beside the common fields) */
static const grains_ckpt_field poisson_state_fields[] = {GRAINS_CKPT_FIELD(grains_drive_state, next_event)};

const grains_drive_desc grains_drive_poisson_desc = {
    .doc = "each disk gets v += sqrt(h dt) f at its own Poisson times of rate 1/dt (continuous-time uniform); "
           "the centre-of-mass momentum is not removed",
    .boxes = GRAINS_BOXES_PERIODIC | GRAINS_BOXES_CIRCLE, .wall = GRAINS_WALL_ELASTIC, .uses_dt = 1,
    .random_heatings = 1, .cell_occupancy = 1.0, .ops = &poisson_ops, .init = poisson_init,
    .state_fields = poisson_state_fields, .n_state_fields = 1};
