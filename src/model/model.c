/* The Ulam-type mean-field model (include/grains/model.h). */
#include "grains/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/kinematics.h"
#include "grains/util.h"
#include "model_internal.h"

static const char *const kernel_names[] = {"maxwell", "hard-disk", NULL};
static const char *const restitution_law_names[] = {"constant", "viscoelastic", NULL};

#define OFF(field) offsetof(grains_model_params, field)
const grains_param_spec grains_model_param_table[] = {
    {"n", GRAINS_PARAM_INT, OFF(n), "500", 2, 1e8, NULL, "",
     "number of particles", 0, NULL},
    {"eta", GRAINS_PARAM_DOUBLE, OFF(eta), "0.4", 0, 1, NULL, "",
     "coefficient of restitution (1 = elastic)", 0, NULL},
    {"H", GRAINS_PARAM_INT, OFF(heatings), "auto", 0, 1e9, NULL, "per step",
     "heatings per step (auto: from q, or 1 when q is auto too)", 1, NULL},
    {"C", GRAINS_PARAM_INT, OFF(collisions), "auto", 1, 1e9, NULL, "per step",
     "pair collisions per step (auto: from q, or 1 when q is auto too)", 1, NULL},
    {"q", GRAINS_PARAM_DOUBLE, OFF(q), "auto", 0, 1e9, NULL, "",
     "heatings per collision per particle, H/(2C); picks H and C (give q, or H and C)", 1, NULL},
    {"h", GRAINS_PARAM_DOUBLE, OFF(h), "1", 0, 1e12, NULL, "velocity^2/time",
     "heating rate of eq. (2): v += sqrt(h dt) f", 0, NULL},
    {"dt", GRAINS_PARAM_DOUBLE, OFF(dt), "1", 1e-12, 1e12, NULL, "time",
     "time step of eq. (2); one step of the model lasts dt", 0, NULL},
    {"kernel", GRAINS_PARAM_CHOICE, OFF(kernel), "maxwell", 0, 0, kernel_names, "",
     "maxwell: pairs regardless of relative speed (the paper); hard-disk: rate ~ relative speed (DSMC)", 0, NULL},
    {"seed", GRAINS_PARAM_INT, OFF(seed), "1", 0, 9007199254740992.0, NULL, "",
     "seed of all random streams", 0, NULL},
    {"equilibrate", GRAINS_PARAM_DOUBLE, OFF(equilibrate), "100", 0, 1e12, NULL,
     "collisions per particle", "relaxation before measuring", 0, NULL},
    {"measure", GRAINS_PARAM_DOUBLE, OFF(measure), "1000", 1e-9, 1e12, NULL,
     "collisions per particle", "length of the measurement (rounded to whole samples)", 0, NULL},
    {"sample_every", GRAINS_PARAM_DOUBLE, OFF(sample_every), "5", 1e-9, 1e12, NULL,
     "collisions per particle", "interval between samples of all velocities", 0, NULL},
    {"beta", GRAINS_PARAM_DOUBLE, OFF(beta), "-1", -1, 1, NULL, "",
     "tangential restitution of the contact velocity: -1 smooth (the paper), 1 perfectly rough", 0, NULL},
    {"inertia", GRAINS_PARAM_DOUBLE, OFF(inertia), "0.5", 1e-6, 1, NULL, "",
     "moment of inertia I / (m r^2) of every particle (0.5: a uniform disk); used when beta > -1", 0, NULL},
    {"restitution_law", GRAINS_PARAM_CHOICE, OFF(restitution_law), "constant", 0, 0, restitution_law_names, "",
     "constant: eta; viscoelastic: e(g) = 1 - delta g^(1/5) + (3/5) delta^2 g^(2/5) of the normal impact speed g "
     "in units of sqrt(T0) (T0 = 1/12, the initial <v_x^2>), eta unused (docs/theory.md)", 0, NULL},
    {"viscoelastic_delta", GRAINS_PARAM_DOUBLE, OFF(viscoelastic_delta), "0.05", 0, 10, NULL, "",
     "delta of the viscoelastic restitution law", 0, NULL},
    {"n2", GRAINS_PARAM_INT, OFF(n2), "0", 0, 1e8, NULL, "",
     "how many of the n particles are of the second species (0: one species)", 0, NULL},
    {"mass2", GRAINS_PARAM_DOUBLE, OFF(mass2), "1", 1e-6, 1e6, NULL, "",
     "mass of the second species relative to the first", 0, NULL},
    {"size2", GRAINS_PARAM_DOUBLE, OFF(size2), "1", 1e-6, 1e6, NULL, "",
     "diameter of the second species relative to the first (sets its collision rate)", 0, NULL},
    {NULL, 0, 0, NULL, 0, 0, NULL, NULL, NULL, 0, NULL},
};
#undef OFF

/* Smallest C <= cmax with H = round(2 q C) >= 1 reproducing q to 1e-12
 * relative; otherwise the best approximation found. */
static void pick_h_and_c(double q, int64_t *h_out, int64_t *c_out)
{
    const int64_t cmax = 100000;
    double best_err = INFINITY;
    int64_t best_h = 1, best_c = 1;
    for (int64_t c = 1; c <= cmax; ++c) {
        double h = nearbyint(2.0 * q * (double)c);
        if (h < 1.0) continue;
        if (h > 1e9) break;
        double err = fabs(h / (2.0 * (double)c) - q) / q;
        if (err < best_err) { best_err = err; best_h = (int64_t)h; best_c = c; }
        if (err < 1e-12) break;
    }
    *h_out = best_h;
    *c_out = best_c;
}

int grains_model_resolve(grains_model_params *p, char *err, size_t errlen)
{
    int q_given = !isnan(p->q);
    int hc_given = p->heatings >= 0 || p->collisions >= 0;
    if (q_given && hc_given) {
        snprintf(err, errlen, "parameter 'q': give either q or H and C, not both");
        return -1;
    }
    if (q_given) {
        if (!(p->q > 0.0)) {
            snprintf(err, errlen, "parameter 'q': must be > 0 (set H = 0 for no heating)");
            return -1;
        }
        pick_h_and_c(p->q, &p->heatings, &p->collisions);
    } else {
        if (p->heatings < 0) p->heatings = 1;
        if (p->collisions < 0) p->collisions = 1;
    }
    p->q = (double)p->heatings / (2.0 * (double)p->collisions);
    /* step counts are 64-bit integers: m N / (2 C) must fit, with room to add them */
    const char *lengths[] = {"equilibrate", "measure", "sample_every"};
    const double values[] = {p->equilibrate, p->measure, p->sample_every};
    for (int k = 0; k < 3; ++k)
        if (values[k] * (double)p->n / (2.0 * (double)p->collisions) > 0x1p62) {
            snprintf(err, errlen, "parameter '%s': %g collisions per particle of %lld particles is more than "
                     "2^62 steps", lengths[k], values[k], (long long)p->n);
            return -1;
        }
    /* the time series keeps every sample: bound its size (32 bytes a sample) */
    if ((double)grains_model_sample_count(p) > 1e8) {
        snprintf(err, errlen, "parameter 'sample_every': %g gives more than 1e8 samples over measure = %g;"
                 " sample less often", p->sample_every, p->measure);
        return -1;
    }
    if (p->n2 >= p->n) {
        snprintf(err, errlen, "parameter 'n2': %lld is not below n = %lld (n2 of the n particles are of the "
                 "second species)", (long long)p->n2, (long long)p->n);
        return -1;
    }
    if (p->sample_every > p->measure) {
        snprintf(err, errlen, "parameter 'sample_every': %g is longer than measure = %g",
                 p->sample_every, p->measure);
        return -1;
    }
    return 0;
}

/* ---- random numbers ------------------------------------------------------ */

/* Uniform integer on [0, n) from the 32-bit word x (Lemire's multiply-shift);
 * redraws from rng in the rare biased zone so the result is exactly uniform. */
static inline uint32_t below32(grains_rng *rng, uint32_t x, uint32_t n)
{
    uint64_t m = (uint64_t)x * n;
    if ((uint32_t)m < n) {
        uint32_t threshold = (uint32_t)(-n) % n;
        while ((uint32_t)m < threshold) {
            m = (uint64_t)(uint32_t)grains_rng_u64(rng) * n;
        }
    }
    return (uint32_t)(m >> 32);
}

/* Uniform on (-1/2, 1/2) from 32 bits (midpoints of 2^32 cells). */
static inline double centred32(uint32_t x)
{
    return ((double)x + 0.5) * 0x1.0p-32 - 0.5;
}

/* ---- state ----------------------------------------------------------------- */

static inline void add_compensated(double *sum, double *comp, double x)
{
    /* Neumaier's variant of Kahan summation: sum + comp is the exact total
     * to O(eps) even over 1e10 terms. */
    double t = *sum + x;
    if (fabs(*sum) >= fabs(x)) *comp += (*sum - t) + x;
    else *comp += (x - t) + *sum;
    *sum = t;
}

/* A strict bound of every relative speed: |v_i - v_j| <= |v_i| + |v_j| <=
 * the sum of the two largest speeds. O(N), used when the frame is recentred. */
static double relative_speed_bound(const grains_model *m)
{
    double ux = m->momentum.x / m->total_mass, uy = m->momentum.y / m->total_mass;
    double first = 0.0, second = 0.0; /* squared speeds */
    for (int64_t i = 0; i < m->n; ++i) {
        double vx = m->w[i].x - ux, vy = m->w[i].y - uy;
        double v2 = vx * vx + vy * vy;
        if (v2 > second) {
            if (v2 > first) { second = first; first = v2; }
            else second = v2;
        }
    }
    /* one ulp-scale margin so round-off never puts a pair above the bound */
    return (sqrt(first) + sqrt(second)) * (1.0 + 1e-12);
}

int grains_model_init(grains_model *m, const grains_model_params *p, uint64_t seed)
{
    memset(m, 0, sizeof *m);
    if (p->n < 2 || p->collisions < 1 || p->heatings < 0 || p->n > UINT32_MAX) return -1;
    m->n = p->n;
    m->w = malloc((size_t)p->n * sizeof *m->w);
    if (!m->w) return -1;
    m->eta = p->eta;
    m->kick = sqrt(p->h * p->dt);
    m->heatings_per_step = p->heatings;
    m->collisions_per_step = p->collisions;
    m->kernel = p->kernel;
    grains_rng_init(&m->pairs, seed, "model-pairs");
    grains_rng_init(&m->impact, seed, "model-impact");
    grains_rng_init(&m->heat, seed, "model-heat");
    grains_rng_init(&m->accept, seed, "model-accept");
    grains_rng init;
    grains_rng_init(&init, seed, "model-init");
    for (int64_t i = 0; i < m->n; ++i) {
        m->w[i].x = grains_rng_centered(&init);
        m->w[i].y = grains_rng_centered(&init);
    }
    m->momentum = vec2(0.0, 0.0);
    for (int64_t i = 0; i < m->n; ++i) m->momentum = vec2_add(m->momentum, m->w[i]);
    m->total_mass = (double)m->n;
    m->mass[0] = m->mass[1] = 1.0;
    if (grains_model_params_extended(p) && model_extended_setup(m, p) != 0) {
        grains_model_free(m);
        return -1;
    }
    grains_model_recentre(m);
    m->g_max = relative_speed_bound(m);
    return 0;
}

void grains_model_free(grains_model *m)
{
    free(m->w);
    free(m->spin);
    m->w = NULL;
    m->spin = NULL;
}

void grains_model_recentre(grains_model *m)
{
    if (m->extended) {
        model_extended_recentre(m);
        return;
    }
    double ux = m->momentum.x / (double)m->n, uy = m->momentum.y / (double)m->n;
    double px = 0.0, py = 0.0;
    for (int64_t i = 0; i < m->n; ++i) {
        m->w[i].x -= ux;
        m->w[i].y -= uy;
        px += m->w[i].x;
        py += m->w[i].y;
    }
    m->momentum = vec2(px, py);
}

double grains_model_energy(const grains_model *m)
{
    if (m->extended) return model_extended_energy(m);
    /* sum |w - U|^2 / 2 with U = P/N, summed directly (no cancellation). */
    double ux = m->momentum.x / (double)m->n, uy = m->momentum.y / (double)m->n;
    double e = 0.0;
    for (int64_t i = 0; i < m->n; ++i) {
        double vx = m->w[i].x - ux, vy = m->w[i].y - uy;
        e += vx * vx + vy * vy;
    }
    return 0.5 * e;
}

grains_vec2 grains_model_cm_momentum(const grains_model *m)
{
    if (m->extended) return model_extended_cm_momentum(m);
    double ux = m->momentum.x / (double)m->n, uy = m->momentum.y / (double)m->n;
    double px = 0.0, py = 0.0;
    for (int64_t i = 0; i < m->n; ++i) {
        px += m->w[i].x - ux;
        py += m->w[i].y - uy;
    }
    return vec2(px, py);
}

double grains_model_energy_in(const grains_model *m) { return m->energy_in + m->energy_in_c; }
double grains_model_energy_lost(const grains_model *m) { return m->energy_lost + m->energy_lost_c; }

/* The contact normal for relative velocity g = v_j - v_i and s = b/2R:
 * n = cos(phi) g/|g| + sin(phi) g_perp/|g| with sin(phi) = s, i.e. the angle
 * arcsin(b/2R) to g, without any trigonometric call. (v_j - v_i).n =
 * |g| sqrt(1 - s^2): the geometry is receding (discarded, as in the paper)
 * only when this is not positive (g = 0 or |s| = 1). */
static inline int contact_normal(grains_vec2 g, double g2, double s, grains_vec2 *n)
{
    double c = sqrt(1.0 - s * s);
    if (!(g2 > 0.0) || !(c > 0.0)) return 0;
    double inv = 1.0 / sqrt(g2);
    n->x = (c * g.x - s * g.y) * inv;
    n->y = (c * g.y + s * g.x) * inv;
    return 1;
}

double grains_model_collide(grains_model *m, int64_t i, int64_t j, double s)
{
    grains_vec2 g = vec2_sub(m->w[j], m->w[i]);
    grains_vec2 n;
    if (!contact_normal(g, vec2_norm2(g), s, &n)) return -1.0;
    /* Galilean invariance: the rule only sees w_i - w_j, so it can act on the
     * stored frame directly. */
    if (m->extended) return model_extended_collide(m, (uint32_t)i, (uint32_t)j, n);
    return collision_rule(&m->w[i], &m->w[j], n, m->eta, NULL);
}

/* Draw a distinct pair (i, j) uniformly from one 64-bit word. */
static inline void draw_pair(grains_model *m, uint32_t n, uint32_t *i, uint32_t *j)
{
    uint64_t x = grains_rng_u64(&m->pairs);
    *i = below32(&m->pairs, (uint32_t)(x >> 32), n);
    uint32_t k = below32(&m->pairs, (uint32_t)x, n - 1);
    *j = k + (k >= *i);
}

/* s = b/2R uniform on [-1, 1). */
static inline double draw_impact(grains_model *m)
{
    return 2.0 * grains_rng_uniform(&m->impact) - 1.0;
}

double model_draw_impact(grains_model *m) { return draw_impact(m); }
int model_contact_normal(grains_vec2 g, double g2, double s, grains_vec2 *n) { return contact_normal(g, g2, s, n); }
void model_draw_pair(grains_model *m, uint32_t n, uint32_t *i, uint32_t *j) { draw_pair(m, n, i, j); }

/* A gas whose velocities are all equal (frozen) has no collision to offer;
 * after this many failed candidates in a row the step gives up. */
#define STALL_LIMIT 10000000

static void collide_maxwell(grains_model *m, int64_t count)
{
    const uint32_t n = (uint32_t)m->n;
    grains_vec2 *w = m->w;
    int64_t done = 0, failed = 0;
    while (done < count && failed < STALL_LIMIT) {
        uint32_t i, j;
        draw_pair(m, n, &i, &j);
        double s = draw_impact(m);
        grains_vec2 g = vec2_sub(w[j], w[i]);
        grains_vec2 nrm;
        if (!contact_normal(g, vec2_norm2(g), s, &nrm)) { m->discarded++; ++failed; continue; }
        double lost = collision_rule(&w[i], &w[j], nrm, m->eta, NULL);
        add_compensated(&m->energy_lost, &m->energy_lost_c, lost);
        ++done;
        failed = 0;
    }
    m->collisions += (uint64_t)done;
}

/* Bird's DSMC acceptance: a candidate pair collides with probability
 * g / g_max. g_max is a running bound: reset at every recentring to the
 * strict bound v_(1) + v_(2) (the two largest speeds), raised to g when a
 * pair exceeds it after heatings (that pair is then accepted). */
static void collide_hard_disk(grains_model *m, int64_t count)
{
    const uint32_t n = (uint32_t)m->n;
    grains_vec2 *w = m->w;
    int64_t done = 0, failed = 0;
    while (done < count && failed < STALL_LIMIT) {
        uint32_t i, j;
        draw_pair(m, n, &i, &j);
        grains_vec2 g = vec2_sub(w[j], w[i]);
        double g2 = vec2_norm2(g);
        double gabs = sqrt(g2);
        if (gabs > m->g_max) m->g_max = gabs;
        else if (grains_rng_uniform(&m->accept) * m->g_max >= gabs) { m->rejected++; ++failed; continue; }
        double s = draw_impact(m);
        grains_vec2 nrm;
        if (!contact_normal(g, g2, s, &nrm)) { m->discarded++; ++failed; continue; }
        double lost = collision_rule(&w[i], &w[j], nrm, m->eta, NULL);
        add_compensated(&m->energy_lost, &m->energy_lost_c, lost);
        ++done;
        failed = 0;
    }
    m->collisions += (uint64_t)done;
}

/* H kicks k = sqrt(h dt) f. With U = P/N the CM velocity before the kick,
 * the exact change of the CM-frame energy sum |w - U|^2/2 is
 *   dE = (w_i - U).k + |k|^2 (1 - 1/N) / 2,
 * and P grows by k (the CM removal is implicit in v = w - P/N). */
static void heat(grains_model *m, int64_t count)
{
    const uint32_t n = (uint32_t)m->n;
    const double inv_n = 1.0 / (double)m->n;
    const double half_keep = 0.5 * (1.0 - inv_n);
    grains_vec2 *w = m->w;
    double px = m->momentum.x, py = m->momentum.y;
    for (int64_t c = 0; c < count; ++c) {
        uint64_t a = grains_rng_u64(&m->heat);
        uint64_t b = grains_rng_u64(&m->heat);
        uint32_t i = below32(&m->heat, (uint32_t)(a >> 32), n);
        double kx = m->kick * centred32((uint32_t)(b >> 32));
        double ky = m->kick * centred32((uint32_t)b);
        double de = (w[i].x - px * inv_n) * kx + (w[i].y - py * inv_n) * ky
                    + half_keep * (kx * kx + ky * ky);
        add_compensated(&m->energy_in, &m->energy_in_c, de);
        w[i].x += kx;
        w[i].y += ky;
        px += kx;
        py += ky;
    }
    m->momentum = vec2(px, py);
    m->heatings += (uint64_t)count;
}

void grains_model_advance_reference(grains_model *m, uint64_t steps)
{
    if (m->extended) {
        model_extended_advance(m, steps);
        return;
    }
    for (uint64_t s = 0; s < steps; ++s) {
        if (m->kernel == GRAINS_MODEL_KERNEL_HARD_DISK) collide_hard_disk(m, m->collisions_per_step);
        else collide_maxwell(m, m->collisions_per_step);
        if (m->heatings_per_step > 0) heat(m, m->heatings_per_step);
        /* CM removal: implicit (v = w - P/N). */
    }
    m->steps += steps;
}

/* ---- the fast form of the steps ---------------------------------------------
 * grains_model_advance_reference draws every word with its own grains_rng_u64 call: one
 * Philox block (ten dependent 64 x 64 multiplies) at a time, and keeps the energy sums
 * and the momentum in *m, which the stores to w[i] may alias, so every step of the
 * compensated sums went through memory. The fast form (the maxwell kernel; hard-disk
 * runs keep the reference) takes the same words from buffers filled a few hundred at a
 * time (grains_rng_u64_fill: independent blocks, eight at once), does the same
 * arithmetic in the same order on local copies and stores them at the end: the same
 * bits (tests/unit/test_model_streams.c). */

#define READER_WORDS 512

/* A stream's next words, drawn ahead into word[] (the same words, in the same order, as
 * one grains_rng_u64 call each). bound is a lower bound of the words the caller takes in
 * all, and the buffer is never filled beyond it: when the caller has taken them all,
 * every word drawn has been used. (Where the bound can fail, a step that gives up,
 * reader_close gives the unused words back to the stream.) Only the position moves per
 * word. */
typedef struct word_reader {
    grains_rng *rng;
    uint64_t bound;   /* words the caller will take at least, from the open */
    uint64_t before;  /* words taken before word[0] */
    size_t pos, len;  /* word[pos .. len) are drawn, not yet taken */
    uint64_t word[READER_WORDS];
} word_reader;

static void reader_open(word_reader *r, grains_rng *rng, uint64_t bound)
{
    r->rng = rng;
    r->bound = bound;
    r->before = 0;
    r->pos = r->len = 0;
}

/* (out of line and cold: the loops that take words keep their sums in registers) */
static __attribute__((noinline, cold)) uint64_t refill_and_take(word_reader *r)
{
    uint64_t taken = r->before + r->len;
    uint64_t due = r->bound > taken ? r->bound - taken : 0;
    size_t k = due < READER_WORDS ? (size_t)due : READER_WORDS;
    r->before = taken;
    r->pos = r->len = 0;
    if (k == 0) { /* beyond the bound (a redraw): straight from the stream */
        r->before++;
        return grains_rng_u64(r->rng);
    }
    grains_rng_u64_fill(r->rng, r->word, k);
    r->pos = 1;
    r->len = k;
    return r->word[0];
}

/* The next word, with the reader's position in the caller's local *pos (r->pos is only
 * brought up to date around a refill and by reader_sync: kept in r->pos itself, each word
 * would wait for the store of the last one). */
static inline uint64_t next_word(word_reader *r, size_t *pos)
{
    if (__builtin_expect(*pos == r->len, 0)) {
        r->pos = *pos;
        uint64_t x = refill_and_take(r);
        *pos = r->pos;
        return x;
    }
    return r->word[(*pos)++];
}

/* Give the words drawn but not taken back to the stream. */
static void reader_close(word_reader *r)
{
    if (r->pos < r->len) grains_rng_unread(r->rng, r->len - r->pos);
    r->pos = r->len = 0;
}

/* below32 with its redraws from the reader */
static inline uint32_t below32_words(word_reader *r, size_t *pos, uint32_t x, uint32_t n)
{
    uint64_t m = (uint64_t)x * n;
    if ((uint32_t)m < n) {
        uint32_t threshold = (uint32_t)(-n) % n;
        while ((uint32_t)m < threshold) m = (uint64_t)(uint32_t)next_word(r, pos) * n;
    }
    return (uint32_t)(m >> 32);
}

/* The sums and the momentum the steps carry (copied out of *m for the loops). */
typedef struct step_sums {
    double lost, lost_c, in, in_c, px, py;
    uint64_t discarded;
} step_sums;

/* collide_maxwell with the words from the readers; returns the collisions done. */
static int64_t collide_maxwell_words(word_reader *pairs, word_reader *impact, grains_vec2 *w, uint32_t n, double eta,
                                     int64_t count, step_sums *sums)
{
    double lost = sums->lost, lost_c = sums->lost_c;
    uint64_t discarded = sums->discarded;
    size_t pp = pairs->pos, ip = impact->pos;
    int64_t done = 0, failed = 0;
    while (done < count && failed < STALL_LIMIT) {
        /* draw_pair, then draw_impact */
        uint64_t x = next_word(pairs, &pp);
        uint32_t i = below32_words(pairs, &pp, (uint32_t)(x >> 32), n);
        uint32_t k = below32_words(pairs, &pp, (uint32_t)x, n - 1);
        uint32_t j = k + (k >= i);
        double s = 2.0 * ((double)(next_word(impact, &ip) >> 11) * 0x1.0p-53) - 1.0;
        grains_vec2 g = vec2_sub(w[j], w[i]);
        grains_vec2 nrm;
        if (!contact_normal(g, vec2_norm2(g), s, &nrm)) { discarded++; ++failed; continue; }
        add_compensated(&lost, &lost_c, collision_rule(&w[i], &w[j], nrm, eta, NULL));
        ++done;
        failed = 0;
    }
    pairs->pos = pp;
    impact->pos = ip;
    sums->lost = lost;
    sums->lost_c = lost_c;
    sums->discarded = discarded;
    return done;
}

/* heat() with the words from the reader */
static void heat_words(word_reader *words, grains_vec2 *w, uint32_t n, double kick, int64_t count, step_sums *sums)
{
    const double inv_n = 1.0 / (double)n;
    const double half_keep = 0.5 * (1.0 - inv_n);
    double in = sums->in, in_c = sums->in_c, px = sums->px, py = sums->py;
    size_t pos = words->pos;
    for (int64_t c = 0; c < count; ++c) {
        uint64_t a = next_word(words, &pos);
        uint64_t b = next_word(words, &pos);
        uint32_t i = below32_words(words, &pos, (uint32_t)(a >> 32), n);
        double kx = kick * centred32((uint32_t)(b >> 32));
        double ky = kick * centred32((uint32_t)b);
        double de = (w[i].x - px * inv_n) * kx + (w[i].y - py * inv_n) * ky + half_keep * (kx * kx + ky * ky);
        add_compensated(&in, &in_c, de);
        w[i].x += kx;
        w[i].y += ky;
        px += kx;
        py += ky;
    }
    words->pos = pos;
    sums->in = in;
    sums->in_c = in_c;
    sums->px = px;
    sums->py = py;
}

static void advance_maxwell(grains_model *m, uint64_t steps)
{
    const uint32_t n = (uint32_t)m->n;
    const int64_t per_step = m->collisions_per_step, heatings = m->heatings_per_step;
    /* collisions: at least one pair word and exactly one impact word per candidate, at
     * least per_step candidates a step; heatings: at least two words each */
    word_reader pairs, impact, heat_stream;
    reader_open(&pairs, &m->pairs, steps * (uint64_t)per_step);
    reader_open(&impact, &m->impact, steps * (uint64_t)per_step);
    reader_open(&heat_stream, &m->heat, steps * 2u * (uint64_t)heatings);
    step_sums sums = {m->energy_lost, m->energy_lost_c, m->energy_in, m->energy_in_c, m->momentum.x, m->momentum.y,
                      m->discarded};
    for (uint64_t s = 0; s < steps; ++s) {
        int64_t done = collide_maxwell_words(&pairs, &impact, m->w, n, m->eta, per_step, &sums);
        m->collisions += (uint64_t)done;
        if (heatings > 0) heat_words(&heat_stream, m->w, n, m->kick, heatings, &sums);
    }
    /* a step that gave up (a frozen gas) took STALL_LIMIT candidates or more: fewer than
     * promised only if C > STALL_LIMIT; the words drawn ahead for it go back */
    reader_close(&pairs);
    reader_close(&impact);
    reader_close(&heat_stream);
    m->energy_lost = sums.lost;
    m->energy_lost_c = sums.lost_c;
    m->energy_in = sums.in;
    m->energy_in_c = sums.in_c;
    m->momentum = vec2(sums.px, sums.py);
    m->discarded = sums.discarded;
    m->heatings += steps * (uint64_t)heatings;
    m->steps += steps;
}

void grains_model_advance(grains_model *m, uint64_t steps)
{
    if (m->extended) model_extended_advance(m, steps);
    else if (m->kernel == GRAINS_MODEL_KERNEL_HARD_DISK) grains_model_advance_reference(m, steps);
    else advance_maxwell(m, steps);
}

/* ---- runs ------------------------------------------------------------------ */

uint64_t grains_model_steps_for(const grains_model_params *p, double collisions_per_particle)
{
    /* m collisions per particle = m N / 2 pair collisions = m N / (2 C) steps. */
    double steps = collisions_per_particle * (double)p->n / (2.0 * (double)p->collisions);
    return (uint64_t)ceil(steps - 1e-9);
}

static uint64_t sample_interval(const grains_model_params *p)
{
    uint64_t s = grains_model_steps_for(p, p->sample_every);
    return s ? s : 1;
}

uint64_t grains_model_sample_count(const grains_model_params *p)
{
    double k = nearbyint((double)grains_model_steps_for(p, p->measure) / (double)sample_interval(p));
    return k >= 1.0 ? (uint64_t)k : 1;
}

uint64_t grains_model_replica_seed(uint64_t seed, int64_t replica)
{
    if (replica == 0) return seed;
    return grains_mix64(seed ^ grains_mix64(0x9e3779b97f4a7c15ULL * (uint64_t)replica));
}

static double sigma_x_of(const grains_model *m)
{
    double ux = m->momentum.x / m->total_mass;
    double s = 0.0;
    for (int64_t i = 0; i < m->n; ++i) {
        double vx = m->w[i].x - ux;
        s += vx * vx;
    }
    return sqrt(s / (double)m->n);
}

static void equilibrate(grains_model *m, const grains_model_params *p)
{
    /* in chunks of one sample interval so the frame stays near the CM frame */
    uint64_t total = grains_model_steps_for(p, p->equilibrate);
    uint64_t chunk = sample_interval(p);
    for (uint64_t done = 0; done < total;) {
        uint64_t k = total - done < chunk ? total - done : chunk;
        grains_model_advance(m, k);
        grains_model_recentre(m);
        if (m->kernel == GRAINS_MODEL_KERNEL_HARD_DISK) m->g_max = relative_speed_bound(m);
        done += k;
    }
}

double grains_model_reference_sigma(const grains_model_params *p, uint64_t seed)
{
    grains_model m;
    if (grains_model_init(&m, p, seed) != 0) return -1.0;
    equilibrate(&m, p);
    double s = sigma_x_of(&m);
    grains_model_free(&m);
    return s;
}

int grains_model_run(const grains_model_params *p, uint64_t seed, double sigma_ref,
                     grains_model_result *res, void (*progress)(double fraction, void *ctx),
                     void *ctx)
{
    double t0 = grains_now_seconds();
    grains_model m;
    if (grains_model_init(&m, p, seed) != 0) return -1;
    equilibrate(&m, p);
    if (isnan(sigma_ref)) sigma_ref = sigma_x_of(&m);
    if (!(sigma_ref > 0.0)) sigma_ref = 1.0; /* a frozen gas: any range will do */
    res->sigma_ref = sigma_ref;
    double half = GRAINS_MODEL_HIST_HALF_WIDTH * sigma_ref;
    int64_t nbins = (int64_t)(2.0 * GRAINS_MODEL_HIST_HALF_WIDTH * GRAINS_MODEL_HIST_BINS_PER_SIGMA);
    if (grains_histogram_init(&res->hist, -half, half, nbins) != 0) {
        grains_model_free(&m);
        return -1;
    }

    uint64_t interval = sample_interval(p);
    uint64_t samples = grains_model_sample_count(p);
    uint64_t c0 = m.collisions, h0 = m.heatings, d0 = m.discarded, r0 = m.rejected;
    /* the energy accounts of the measuring phase start from zero */
    m.energy_in = m.energy_in_c = m.energy_lost = m.energy_lost_c = 0.0;
    res->energy_start = grains_model_energy(&m);
    res->temperature_sum = 0.0;
    res->rot_temperature_sum = res->rot_ratio_sum = res->species_ratio_sum = 0.0;
    for (int s = 0; s < 2; ++s)
        res->species_temperature_sum[s] = res->species_rot_sum[s] = res->species_kurtosis_sum[s] = 0.0;
    res->series_len = 0;
    for (uint64_t k = 0; k < samples; ++k) {
        grains_model_advance(&m, interval);
        grains_model_recentre(&m);
        if (m.kernel == GRAINS_MODEL_KERNEL_HARD_DISK) m.g_max = relative_speed_bound(&m);
        double e = 0.0;
        for (int64_t i = 0; i < m.n; ++i) {
            double vx = m.w[i].x, vy = m.w[i].y; /* CM frame after recentring */
            grains_histogram_add(&res->hist, vx);
            grains_histogram_add(&res->hist, vy);
            e += vx * vx + vy * vy;
        }
        if (m.extended) e = model_extended_sample(&m, res); /* with the masses */
        e *= 0.5;
        res->temperature_sum += e / (double)m.n;
        if (res->series_len < res->series_cap) {
            size_t s = res->series_len++;
            res->series_step[s] = m.steps;
            res->series_energy[s] = e;
            res->series_collisions[s] = m.collisions;
            res->series_heatings[s] = m.heatings;
        }
        if (progress && (k % 64 == 63 || k + 1 == samples)) progress((double)(k + 1) / (double)samples, ctx);
    }
    res->samples = samples;
    res->energy_end = grains_model_energy(&m);
    res->energy_in = grains_model_energy_in(&m);
    res->energy_lost = grains_model_energy_lost(&m);
    res->steps = samples * interval;
    res->collisions = m.collisions - c0;
    res->collisions_all = m.collisions;
    res->heatings = m.heatings - h0;
    res->discarded = m.discarded - d0;
    res->rejected = m.rejected - r0;
    grains_model_free(&m);
    res->seconds = grains_now_seconds() - t0;
    return 0;
}
