/* uniform: every dt every disk gets v += sqrt(h dt) f, then the centre-of-mass velocity is
 * removed (the paper's eq. (2)). The step is shared with central-disc (central_disc.c). */
#include <math.h>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "drive_internal.h"

static int in_heated_disc(const grains_drive_state *d, const grains_sim *sim, int32_t i)
{
    if (d->kind != GRAINS_DRIVE_CENTRAL_DISC) return 1;
    grains_vec2 x = grains_sim_position(sim, i);
    double dx = x.x - 0.5 * sim->size, dy = x.y - 0.5 * sim->size;
    return dx * dx + dy * dy < d->heat_radius * d->heat_radius;
}

/* uniform and central-disc's reference form: kick (all or the disks in the disc), then
 * remove the centre-of-mass velocity of the whole system. Each disk's velocity is set
 * once (a changes_all driver: every prediction is rebuilt after it). */
/* A mixture's step (uniform only): kicks equal in velocity or in momentum (d->kicks),
 * then the centre-of-mass velocity sum m_i w_i / M removed. */
static void heat_step_mixture(grains_drive_state *d, grains_sim *sim, double amp)
{
    const double total = grains_sim_total_mass(sim);
    grains_vec2 mean = vec2(0.0, 0.0);
    grains_rng_centered_fill(&d->rng, d->kick, 2 * (size_t)sim->n);
    for (int32_t i = 0; i < sim->n; ++i) {
        const double mi = grains_sim_mass(sim, i);
        const double a = d->kicks == GRAINS_KICKS_MOMENTUM ? amp / mi : amp;
        grains_vec2 v = grains_sim_velocity(sim, i);
        d->kick[2 * i] = v.x + a * d->kick[2 * i];
        d->kick[2 * i + 1] = v.y + a * d->kick[2 * i + 1];
        mean.x += mi * d->kick[2 * i] / total;
        mean.y += mi * d->kick[2 * i + 1] / total;
    }
    sim->heatings += (uint64_t)sim->n;
    for (int32_t i = 0; i < sim->n; ++i)
        grains_sim_set_velocity(sim, i, vec2(d->kick[2 * i] - mean.x, d->kick[2 * i + 1] - mean.y));
    d->steps++;
}

void grains_drive_heat_step(void *self, grains_sim *sim)
{
    grains_drive_state *d = self;
    double amp = sqrt(d->h * d->dt);
    if (sim->mixture && d->kind == GRAINS_DRIVE_UNIFORM) {
        heat_step_mixture(d, sim, amp);
        return;
    }
    grains_vec2 mean = vec2(0.0, 0.0);
    int all = d->kind == GRAINS_DRIVE_UNIFORM;
    if (all) grains_rng_centered_fill(&d->rng, d->kick, 2 * (size_t)sim->n); /* the same draws, at once */
    for (int32_t i = 0; i < sim->n; ++i) {
        double kx = 0.0, ky = 0.0;
        if (all) {
            kx = amp * d->kick[2 * i];
            ky = amp * d->kick[2 * i + 1];
            sim->heatings++;
        } else if (in_heated_disc(d, sim, i)) {
            kx = amp * grains_rng_centered(&d->rng);
            ky = amp * grains_rng_centered(&d->rng);
            sim->heatings++;
        }
        d->kick[2 * i] = sim->p[i].vx + kx;
        d->kick[2 * i + 1] = sim->p[i].vy + ky;
        mean.x += d->kick[2 * i];
        mean.y += d->kick[2 * i + 1];
    }
    mean.x /= sim->n;
    mean.y /= sim->n;
    for (int32_t i = 0; i < sim->n; ++i)
        grains_sim_set_velocity(sim, i, vec2(d->kick[2 * i] - mean.x, d->kick[2 * i + 1] - mean.y));
    d->steps++;
}

/* uniform's step for the engine's fused pass (grains_driver_ops.new_velocities): the
 * kicked velocities w = v + sqrt(h dt) f and their mean, the same expressions in the
 * same order as grains_drive_heat_step; the engine sets v = w - mean. */
static const double *uniform_new_velocities(void *self, grains_sim *sim, grains_vec2 *mean)
{
    grains_drive_state *d = self;
    double amp = sqrt(d->h * d->dt);
    double *w = d->kick;
    const int32_t n = sim->n;
    grains_rng_centered_fill(&d->rng, w, 2 * (size_t)n);
    grains_vec2 m = vec2(0.0, 0.0);
#ifdef __SSE2__
    /* (vx, vy) and (w_x, w_y) side by side in one register: the same adds and multiplies
     * per component, the sums in index order */
    const __m128d a = _mm_set1_pd(amp);
    __m128d sum = _mm_setzero_pd();
    for (int32_t i = 0; i < n; ++i) {
        __m128d wi = _mm_add_pd(_mm_loadu_pd(&sim->p[i].vx), _mm_mul_pd(a, _mm_loadu_pd(w + 2 * i)));
        _mm_storeu_pd(w + 2 * i, wi);
        sum = _mm_add_pd(sum, wi);
    }
    m.x = _mm_cvtsd_f64(sum);
    m.y = _mm_cvtsd_f64(_mm_unpackhi_pd(sum, sum));
#else
    for (int32_t i = 0; i < n; ++i) {
        w[2 * i] = sim->p[i].vx + amp * w[2 * i];
        w[2 * i + 1] = sim->p[i].vy + amp * w[2 * i + 1];
        m.x += w[2 * i];
        m.y += w[2 * i + 1];
    }
#endif
    mean->x = m.x / n;
    mean->y = m.y / n;
    sim->heatings += (uint64_t)n;
    d->steps++;
    return w;
}

static const grains_driver_ops uniform_ops = {
    .name = "uniform", .next_time = grains_drive_periodic_next_time, .apply = grains_drive_heat_step,
    .changes_all = 1, .samples_at_events = 1, .new_velocities = uniform_new_velocities};

/* Measured (bench_heating, README): with a heating step every dt only contacts within one
 * step matter, and smaller cells (occupancy 0.3) make the rebuild about 2x faster. */
const grains_drive_desc grains_drive_uniform_desc = {
    .doc = "every dt every disk gets v += sqrt(h dt) f, then the centre-of-mass velocity is removed (eq. (2))",
    .boxes = GRAINS_BOXES_PERIODIC, .wall = GRAINS_WALL_ELASTIC, .uses_dt = 1, .samples_at_steps = 1,
    .cell_occupancy = 0.3, .kick_scratch = 1, .ops = &uniform_ops};
