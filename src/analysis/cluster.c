/* Clusters of near neighbours (union-find), the N_6r tail of a homogeneous gas, and
 * the three-way classification uniform gas / gas beside a cluster / mostly cluster
 * (docs/analysis.md, "Clustering"). */
#include "grains/analysis.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_cdf.h>

#include "grains/vec2.h"

/* ---- union-find (by size, with path halving) -------------------------------- */

void grains_union_find_init(int32_t *parent, int32_t *size, int32_t n)
{
    for (int32_t i = 0; i < n; ++i) {
        parent[i] = i;
        size[i] = 1;
    }
}

int32_t grains_union_find_root(int32_t *parent, int32_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

int32_t grains_union_find_unite(int32_t *parent, int32_t *size, int32_t a, int32_t b)
{
    a = grains_union_find_root(parent, a);
    b = grains_union_find_root(parent, b);
    if (a == b) return size[a];
    if (size[a] < size[b]) {
        int32_t t = a;
        a = b;
        b = t;
    }
    parent[b] = a;
    size[a] += size[b];
    return size[a];
}

int32_t grains_largest_cluster_positions(const double *x, const double *y, int32_t n, double link,
                                         double periodic_side, int32_t *parent, int32_t *size)
{
    if (n <= 0) return 0;
    grains_union_find_init(parent, size, n);
    double L = periodic_side, l2 = link * link;
    int32_t largest = 1;
    for (int32_t i = 0; i < n; ++i)
        for (int32_t j = i + 1; j < n; ++j) {
            double dx = x[i] - x[j], dy = y[i] - y[j];
            if (L > 0) { /* minimum image */
                dx -= L * nearbyint(dx / L);
                dy -= L * nearbyint(dy / L);
            }
            if (dx * dx + dy * dy <= l2) {
                int32_t s = grains_union_find_unite(parent, size, i, j);
                if (s > largest) largest = s;
            }
        }
    return largest;
}

/* ---- the homogeneous reference for N_6r ------------------------------------- */

/* Area of the intersection of discs of radii a and b whose centres are d apart. */
static double lens_area(double a, double b, double d)
{
    if (d >= a + b) return 0.0;
    double m = fmin(a, b);
    if (d <= fabs(a - b)) return GRAINS_PI * m * m;
    double ca = (d * d + a * a - b * b) / (2.0 * d * a), cb = (d * d + b * b - a * a) / (2.0 * d * b);
    double k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
    return a * a * acos(fmax(-1.0, fmin(1.0, ca))) + b * b * acos(fmax(-1.0, fmin(1.0, cb))) -
           0.5 * sqrt(fmax(0.0, k));
}

/* P(X >= threshold) for X ~ Binomial(trials, p). */
static double binomial_tail(double threshold, double p, int32_t trials)
{
    double k = ceil(threshold);
    if (k <= 0) return 1.0;
    if (k > trials) return 0.0;
    return gsl_cdf_binomial_Q((unsigned)(k - 1.0), p, (unsigned)trials);
}

int grains_n6r_uniform_reference(int32_t n, double radius, int periodic, double size, double threshold,
                                 double *mean, double *tail)
{
    *mean = *tail = NAN;
    if (n < 2 || !(radius > 0) || !(size > 0)) return -1;
    double range = 6.0 * radius, contact = 2.0 * radius;
    if (periodic) {
        /* every position alike: the annulus 2r..6r of area 32 pi r^2 out of the L^2 - 4 pi r^2
         * a second centre can take (exact for a pair; the disc fits while 6r <= L/2) */
        double p = fmin(1.0, GRAINS_PI * (range * range - contact * contact) /
                                 (size * size - GRAINS_PI * contact * contact));
        *mean = (double)(n - 1) * p;
        *tail = binomial_tail(threshold, p, n - 1);
        return 0;
    }
    /* circle: centres uniform in the disc of radius Ra = R - r they can reach; a centre at
     * distance d from the middle sees another within 6r with probability
     *   p(d) = [lens(Ra, 6r, d) - lens(Ra, 2r, d)] / [pi Ra^2 - lens(Ra, 2r, d)]
     * (the annulus beyond contact, cut by the wall). Average over d with weight 2 d / Ra^2
     * (midpoint rule, 2000 rings). */
    double Ra = size - radius;
    if (!(Ra > contact)) return -1;
    enum { RINGS = 2000 };
    double m = 0.0, t = 0.0;
    for (int k = 0; k < RINGS; ++k) {
        double d = Ra * (k + 0.5) / RINGS;
        double w = 2.0 * d / (Ra * Ra) * (Ra / RINGS);
        double inner = lens_area(Ra, contact, d);
        double p = fmin(1.0, (lens_area(Ra, range, d) - inner) / (GRAINS_PI * Ra * Ra - inner));
        m += w * (double)(n - 1) * p;
        t += w * binomial_tail(threshold, p, n - 1);
    }
    *mean = m;
    *tail = t;
    return 0;
}

/* ---- the verdict ---------------------------------------------------------------- */

const char *grains_cluster_class_name(grains_cluster_class c)
{
    switch (c) {
    case GRAINS_CLUSTER_UNIFORM: return "uniform gas";
    case GRAINS_CLUSTER_MIXED: return "gas beside a cluster";
    case GRAINS_CLUSTER_MOSTLY: return "mostly cluster";
    default: return "undetermined";
    }
}

void grains_cluster_classify(grains_cluster_stats *s)
{
    s->largest_says = isfinite(s->largest_fraction) && s->largest_fraction >= GRAINS_CLUSTER_LARGEST_MIN;
    s->dense_says = isfinite(s->dense_excess) && s->dense_excess >= GRAINS_CLUSTER_DENSE_EXCESS_MIN;
    if (!isfinite(s->largest_fraction) || !isfinite(s->dense_excess)) {
        s->cls = GRAINS_CLUSTER_UNDETERMINED;
        return;
    }
    /* a cluster: a connected dense body (largest) whose disks also sit in a dense local
     * environment (dense); either alone is read as a fluctuation of the gas */
    if (!(s->largest_says && s->dense_says)) {
        s->cls = GRAINS_CLUSTER_UNIFORM;
        return;
    }
    /* mostly cluster: the largest cluster, or the dense environment, holds at least 0.4 of the disks */
    int most = s->largest_fraction >= GRAINS_CLUSTER_MOSTLY_MIN || s->dense_fraction >= GRAINS_CLUSTER_MOSTLY_MIN;
    s->cls = most ? GRAINS_CLUSTER_MOSTLY : GRAINS_CLUSTER_MIXED;
}
