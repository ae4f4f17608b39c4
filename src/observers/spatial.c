#include <math.h>
#include <stdlib.h>

#include "grains/analysis.h"
#include "grains/observers.h"

int grains_spatial_obs_init(grains_spatial_obs *o, const grains_sim *sim, double sigma, double range_sigma,
                            double bin_sigma, int64_t profile_bins)
{
    o->periodic = sim->box == GRAINS_BOX_PERIODIC;
    o->L = sim->size;
    o->cx = o->periodic ? 0.5 * sim->size : 0.0;
    o->cy = o->cx;
    o->r_max = o->periodic ? 0.5 * sim->size : sim->size;
    o->samples = 0;
    int64_t nbins = (int64_t)llround(2.0 * range_sigma / bin_sigma);
    int rc = 0;
    for (int k = 0; k < GRAINS_RINGS; ++k) {
        rc |= grains_histogram_init(&o->ring_hist[k], -range_sigma * sigma, range_sigma * sigma, nbins);
        o->ring_collisions[k] = o->ring_wall_heatings[k] = 0;
    }
    o->profile_bins = profile_bins;
    o->profile_count = calloc((size_t)profile_bins, sizeof *o->profile_count);
    o->profile_v2 = calloc((size_t)profile_bins, sizeof *o->profile_v2);
    if (rc || !o->profile_count || !o->profile_v2) {
        grains_spatial_obs_free(o);
        return -1;
    }
    return 0;
}

void grains_spatial_obs_free(grains_spatial_obs *o)
{
    for (int k = 0; k < GRAINS_RINGS; ++k) grains_histogram_free(&o->ring_hist[k]);
    free(o->profile_count);
    free(o->profile_v2);
    o->profile_count = o->profile_v2 = NULL;
}

static double radius_of(const grains_spatial_obs *o, grains_vec2 x)
{
    double dx = x.x - o->cx, dy = x.y - o->cy;
    if (o->periodic) { /* positions are in [0, L) up to round-off; the centre is L/2 */
        if (dx > 0.5 * o->L) dx -= o->L; else if (dx < -0.5 * o->L) dx += o->L;
        if (dy > 0.5 * o->L) dy -= o->L; else if (dy < -0.5 * o->L) dy += o->L;
    }
    return sqrt(dx * dx + dy * dy);
}

int grains_spatial_ring_of(const grains_spatial_obs *o, grains_vec2 x)
{
    double r = radius_of(o, x);
    if (r >= o->r_max) return r > o->r_max * (1.0 + 1e-12) ? -1 : GRAINS_RINGS - 1;
    return (int)(r / o->r_max * GRAINS_RINGS);
}

static void spatial_on_sample(void *self, const grains_sim *sim)
{
    grains_spatial_obs *o = self;
    o->samples++;
    grains_vec2 cm = grains_sim_cm_velocity(sim);
    for (int32_t i = 0; i < sim->n; ++i) {
        grains_vec2 x = grains_sim_position(sim, i);
        double r = radius_of(o, x);
        if (r > o->r_max) continue;
        double vx = sim->p[i].vx - cm.x, vy = sim->p[i].vy - cm.y;
        int ring = r >= o->r_max ? GRAINS_RINGS - 1 : (int)(r / o->r_max * GRAINS_RINGS);
        grains_histogram_add(&o->ring_hist[ring], vx);
        grains_histogram_add(&o->ring_hist[ring], vy);
        int64_t b = r >= o->r_max ? o->profile_bins - 1 : (int64_t)(r / o->r_max * (double)o->profile_bins);
        o->profile_count[b] += 1.0;
        o->profile_v2[b] += vx * vx + vy * vy;
    }
}

static void spatial_on_collision(void *self, const grains_sim *sim, int32_t i, int32_t j, double lost)
{
    (void)lost;
    grains_spatial_obs *o = self;
    /* the contact point: halfway along the minimum-image separation */
    grains_vec2 xi = grains_sim_position(sim, i);
    grains_vec2 d = grains_sim_separation(sim, j, i);
    int ring = grains_spatial_ring_of(o, vec2(xi.x + 0.5 * d.x, xi.y + 0.5 * d.y));
    if (ring >= 0) o->ring_collisions[ring]++;
}

static void spatial_on_wall(void *self, const grains_sim *sim, int32_t i, double gained)
{
    grains_spatial_obs *o = self;
    if (gained <= 0.0) return; /* an elastic reflection is not a heating */
    int ring = grains_spatial_ring_of(o, grains_sim_position(sim, i));
    if (ring >= 0) o->ring_wall_heatings[ring]++;
}

grains_observer grains_spatial_observer(grains_spatial_obs *o)
{
    static const grains_observer_ops ops = {
        .on_sample = spatial_on_sample, .on_collision = spatial_on_collision, .on_wall = spatial_on_wall};
    grains_observer obs = {&ops, o};
    return obs;
}

/* ---- N_6r ---- */

int grains_neighbour_obs_init(grains_neighbour_obs *o, uint64_t every)
{
    o->every = every ? every : 1;
    o->seen = 0;
    return grains_histogram_init(&o->hist, -0.5, 200.5, 201);
}

void grains_neighbour_obs_free(grains_neighbour_obs *o) { grains_histogram_free(&o->hist); }

/* Calls visit(ctx, j) for every disk j > after, j != i, whose centre is within range
 * of disk i's. Cells are at least a diameter wide: those centres lie within
 * k = ceil(range / w) cells each way. When that block would wrap onto itself in the
 * periodic box, every disk is checked instead. */
static inline void for_each_within(const grains_sim *sim, int32_t i, double range, int32_t after,
                                   void (*visit)(void *ctx, int32_t j), void *ctx)
{
    int32_t m = sim->cells_per_side;
    int32_t k = (int32_t)ceil(range / sim->cell_width);
    double r2 = range * range;
    if (2 * k + 1 >= m) {
        for (int32_t j = after + 1; j < sim->n; ++j)
            if (j != i && vec2_norm2(grains_sim_separation(sim, i, j)) <= r2) visit(ctx, j);
        return;
    }
    int periodic = sim->box == GRAINS_BOX_PERIODIC;
    int32_t cx = sim->loc[i].cell % m, cy = sim->loc[i].cell / m;
    for (int32_t dy = -k; dy <= k; ++dy)
        for (int32_t dx = -k; dx <= k; ++dx) {
            int32_t x = cx + dx, y = cy + dy;
            if (periodic) { x = (x + m) % m; y = (y + m) % m; }
            else if (x < 0 || y < 0 || x >= m || y >= m) continue;
            int32_t cur, c = x + y * m;
            for (int32_t j = grains_cell_first(sim, c, &cur); j >= 0; j = grains_cell_next(sim, c, j, &cur))
                if (j > after && j != i && vec2_norm2(grains_sim_separation(sim, i, j)) <= r2) visit(ctx, j);
        }
}

static void count_one(void *ctx, int32_t j)
{
    (void)j;
    ++*(int32_t *)ctx;
}

int32_t grains_neighbour_count(const grains_sim *sim, int32_t i, double range)
{
    int32_t count = 0;
    for_each_within(sim, i, range, -1, count_one, &count);
    return count;
}

static void neighbour_on_sample(void *self, const grains_sim *sim)
{
    grains_neighbour_obs *o = self;
    if (o->seen++ % o->every) return;
    for (int32_t i = 0; i < sim->n; ++i) grains_histogram_add(&o->hist, (double)grains_neighbour_count(sim, i, 6.0 * sim->radius));
}

grains_observer grains_neighbour_observer(grains_neighbour_obs *o)
{
    static const grains_observer_ops ops = {.on_sample = neighbour_on_sample};
    grains_observer obs = {&ops, o};
    return obs;
}

/* ---- clusters of near neighbours ---- */

int grains_cluster_obs_init(grains_cluster_obs *o, const grains_sim *sim, double link_radii, uint64_t every)
{
    o->link_radii = link_radii;
    o->n = sim->n;
    o->every = every ? every : 1;
    o->seen = 0;
    o->parent = malloc((size_t)sim->n * sizeof *o->parent);
    o->size = malloc((size_t)sim->n * sizeof *o->size);
    if (!o->parent || !o->size || grains_histogram_init(&o->hist, -0.5, (double)sim->n + 0.5, sim->n + 1) != 0) {
        grains_cluster_obs_free(o);
        return -1;
    }
    return 0;
}

void grains_cluster_obs_free(grains_cluster_obs *o)
{
    grains_histogram_free(&o->hist);
    free(o->parent);
    free(o->size);
    o->parent = o->size = NULL;
}

struct cluster_walk {
    int32_t *parent, *size, i, largest;
};

static void unite_one(void *ctx, int32_t j)
{
    struct cluster_walk *w = ctx;
    int32_t s = grains_union_find_unite(w->parent, w->size, w->i, j);
    if (s > w->largest) w->largest = s;
}

int32_t grains_largest_cluster(const grains_sim *sim, double link, int32_t *parent, int32_t *size)
{
    /* Each pair once: disk i against the disks j > i within `link` */
    int32_t n = sim->n;
    if (n <= 0) return 0;
    grains_union_find_init(parent, size, n);
    struct cluster_walk w = {parent, size, 0, 1};
    for (w.i = 0; w.i < n; ++w.i) for_each_within(sim, w.i, link, w.i, unite_one, &w);
    return w.largest;
}

static void cluster_on_sample(void *self, const grains_sim *sim)
{
    grains_cluster_obs *o = self;
    if (o->seen++ % o->every) return;
    grains_histogram_add(&o->hist, (double)grains_largest_cluster(sim, o->link_radii * sim->radius, o->parent, o->size));
}

grains_observer grains_cluster_observer(grains_cluster_obs *o)
{
    static const grains_observer_ops ops = {.on_sample = cluster_on_sample};
    grains_observer obs = {&ops, o};
    return obs;
}
