/* The neighbour lists' four-lane passes (AVX2, chosen at start-up where the machine has
 * it; neighbour.h): the same IEEE operations per lane as the scalar forms in
 * neighbour.c, so the same bits (test_neighbour_lists, test_event_log). */
#include <math.h>
#include <string.h>

#include "engine_internal.h"
#include "neighbour.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

/* (x, y, vx, vy) of four disks <-> one vector per field (a 4 x 4 transpose) */
#define NBR_TRANSPOSE4(r0, r1, r2, r3, f0, f1, f2, f3)                                                 \
    do {                                                                                              \
        __m256d lo01_ = _mm256_unpacklo_pd(r0, r1), hi01_ = _mm256_unpackhi_pd(r0, r1);               \
        __m256d lo23_ = _mm256_unpacklo_pd(r2, r3), hi23_ = _mm256_unpackhi_pd(r2, r3);               \
        f0 = _mm256_permute2f128_pd(lo01_, lo23_, 0x20);                                              \
        f1 = _mm256_permute2f128_pd(hi01_, hi23_, 0x20);                                              \
        f2 = _mm256_permute2f128_pd(lo01_, lo23_, 0x31);                                              \
        f3 = _mm256_permute2f128_pd(hi01_, hi23_, 0x31);                                              \
    } while (0)

/* set_lanes[m]: the lanes of the bits of m, in increasing order (the rest padding) */
static const int32_t set_lanes[16][4] __attribute__((aligned(16))) = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}, {1, 2, 0, 0}, {0, 1, 2, 0},
    {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0}, {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};

/* min_image on four lanes, the scalar's selections as blends (d - L, d + L or d itself) */
static inline __attribute__((target("avx2"), always_inline)) __m256d min_image4(__m256d d, __m256d L, __m256d half_L)
{
    const __m256d above = _mm256_cmp_pd(d, half_L, _CMP_GT_OQ);
    const __m256d below = _mm256_cmp_pd(d, _mm256_xor_pd(half_L, _mm256_set1_pd(-0.0)), _CMP_LT_OQ);
    d = _mm256_blendv_pd(d, _mm256_sub_pd(d, L), above);
    return _mm256_blendv_pd(d, _mm256_add_pd(d, L), below);
}

/* bins_query_scalar four slots at a time: the same operations per lane (min_image4 is
 * grains_minimum_image's selections), the hits in lane order. */
__attribute__((target("avx2"))) int32_t grains_nbr_bins_query_avx2(const grains_neighbours *nb, const int32_t around[9],
                                                               int wrap, int32_t i, double xi, double yi, double Ls,
                                                               double reach2, int32_t *out)
{
    _Static_assert(NBR_BIN_SLOTS == 4, "one vector per bin");
    const __m256d X = _mm256_set1_pd(xi), Y = _mm256_set1_pd(yi), R2 = _mm256_set1_pd(reach2);
    const __m256d L = _mm256_set1_pd(Ls), half_L = _mm256_set1_pd(0.5 * Ls);
    /* the nine bins' hits as one mask (bit 4 c + l: bin c, slot l), then the hits in
     * its bit order (one loop over ~2 hits instead of a branch per bin) */
    uint64_t hits = 0;
#pragma GCC unroll 9
    for (int c = 0; c < 9; ++c) {
        const size_t k = (size_t)around[c] * NBR_BIN_SLOTS;
        __m256d dx = _mm256_sub_pd(X, _mm256_loadu_pd(nb->bin_x + k));
        __m256d dy = _mm256_sub_pd(Y, _mm256_loadu_pd(nb->bin_y + k));
        if (wrap) dx = min_image4(dx, L, half_L), dy = min_image4(dy, L, half_L);
        const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
        hits |= (uint64_t)_mm256_movemask_pd(_mm256_cmp_pd(d2, R2, _CMP_LT_OQ)) << (4 * c);
    }
    int32_t found = 0;
    for (; hits; hits &= hits - 1) {
        const int bit = __builtin_ctzll(hits);
        const int32_t j = nb->bin_id[(size_t)around[bit >> 2] * NBR_BIN_SLOTS + (size_t)(bit & 3)];
        out[found] = j;
        found += j != i;
    }
    return found;
}

/* fused_disk on disks 0 .. 4 floor(n / 4) - 1, four at a time (AVX2): the same operations
 * in every lane (IEEE add, sub, mul: the same bits in any lane; no fused multiply-add),
 * the energy terms added one lane after the other (index order), the two largest speeds
 * and drifts kept per lane and merged (the two largest of a set do not depend on the
 * order); the cell's row and column from (c + 1/2) fl(1 / m), exact while m^2 < 2^51
 * (its distance to an integer, 1 / (2 m), exceeds the product's error, m 2^-52). The
 * disks whose path may leave the cell are predicted one by one, in index order, after
 * the four are stored. Returns the disks done; the caller does the rest with fused_disk. */
__attribute__((target("avx2"))) int32_t grains_nbr_fused_pass_avx2(grains_sim *sim, fused_step *f, int32_t n,
                                                               int with_drift)
{
    grains_particle *P = f->P;
    grains_particle_local *loc = f->loc;
    const __m256d now = _mm256_set1_pd(f->now), mx = _mm256_set1_pd(f->mx), my = _mm256_set1_pd(f->my);
    const __m256d dt = _mm256_set1_pd(f->dt), dt_far = _mm256_set1_pd(f->dt_far), half = _mm256_set1_pd(0.5);
    const __m256d L = _mm256_set1_pd(f->L), half_L = _mm256_set1_pd(0.5 * f->L);
    const __m256d origin = _mm256_set1_pd(f->origin), cw = _mm256_set1_pd(f->cw);
    const __m256d lo_margin = _mm256_set1_pd(f->lo_margin), hi_margin = _mm256_set1_pd(f->hi_margin);
    const __m256d m = _mm256_set1_pd((double)f->m), inv_m = _mm256_set1_pd(1.0 / (double)f->m);
    const __m256d zero = _mm256_setzero_pd(), relist2 = _mm256_set1_pd(f->relist2);
    __m256d v1 = zero, v2 = zero, a1 = zero, a2 = zero;
    double ke = f->ke, ein = f->ein;
    int32_t *relist_to = f->relist, n_relist = f->n_relist; /* (locals: not reloaded after each int store) */
    int32_t i = 0;
    for (; i + 4 <= n; i += 4) {
        grains_particle *p = &P[i];
        __m256d X, Y, VX, VY;
        NBR_TRANSPOSE4(_mm256_load_pd(&p[0].x), _mm256_load_pd(&p[1].x), _mm256_load_pd(&p[2].x),
                       _mm256_load_pd(&p[3].x), X, Y, VX, VY);
        const __m256d dtp = _mm256_sub_pd(now, _mm256_set_pd(p[3].t, p[2].t, p[1].t, p[0].t));
        const __m256d x = _mm256_add_pd(X, _mm256_mul_pd(VX, dtp)), y = _mm256_add_pd(Y, _mm256_mul_pd(VY, dtp));
        const __m256d old_v2 = _mm256_add_pd(_mm256_mul_pd(VX, VX), _mm256_mul_pd(VY, VY));
        /* w = (w0x w0y w1x w1y)(w2x w2y w3x w3y) -> (w0x w1x w2x w3x), (w0y ...) */
        const __m256d w01 = _mm256_loadu_pd(f->w + 2 * i), w23 = _mm256_loadu_pd(f->w + 2 * i + 4);
        const __m256d vx = _mm256_sub_pd(_mm256_permute4x64_pd(_mm256_unpacklo_pd(w01, w23), 0xd8), mx);
        const __m256d vy = _mm256_sub_pd(_mm256_permute4x64_pd(_mm256_unpackhi_pd(w01, w23), 0xd8), my);
        __m256d r0, r1, r2, r3;
        NBR_TRANSPOSE4(x, y, vx, vy, r0, r1, r2, r3);
        _mm256_store_pd(&p[0].x, r0);
        _mm256_store_pd(&p[1].x, r1);
        _mm256_store_pd(&p[2].x, r2);
        _mm256_store_pd(&p[3].x, r3);
#pragma GCC unroll 4
        for (int l = 0; l < 4; ++l) {
            p[l].t = f->now;
            p[l].count++;
            p[l].pair_time = INFINITY;
            p[l].partner = -1;
        }
        const __m256d new_v2 = _mm256_add_pd(_mm256_mul_pd(vx, vx), _mm256_mul_pd(vy, vy));
        double e[4];
        _mm256_storeu_pd(e, _mm256_mul_pd(half, _mm256_sub_pd(new_v2, old_v2)));
#pragma GCC unroll 4
        for (int l = 0; l < 4; ++l) {
            ke += e[l];
            ein += e[l];
        }
        /* keep_two_largest: lo = min(v, a1), a1 = max(v, a1), a2 = max(lo, a2) (minpd and
         * maxpd select as the scalar's v < a1 ? v : a1 and v > a1 ? v : a1) */
        v2 = _mm256_max_pd(_mm256_min_pd(new_v2, v1), v2);
        v1 = _mm256_max_pd(new_v2, v1);
        if (with_drift) {
            __m256d ex = min_image4(_mm256_sub_pd(x, _mm256_loadu_pd(f->bx + i)), L, half_L);
            __m256d ey = min_image4(_mm256_sub_pd(y, _mm256_loadu_pd(f->by + i)), L, half_L);
            const __m256d s0 = _mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey));
            ex = _mm256_add_pd(ex, _mm256_mul_pd(vx, dt));
            ey = _mm256_add_pd(ey, _mm256_mul_pd(vy, dt));
            const __m256d s1 = _mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey));
            __m256d s = _mm256_max_pd(s0, s1); /* s0 > s1 ? s0 : s1 */
            if (with_drift == 2) {
                /* fused_disk's re-listing test: drift >= relist2 (the disks put on the
                 * list in index order), no drift kept for those */
                const __m256d again = _mm256_cmp_pd(s, relist2, _CMP_GE_OQ);
                const int mask = _mm256_movemask_pd(again);
                s = _mm256_andnot_pd(again, s);
                /* the set lanes in order, four at once from a table (no branch; the
                 * list has room for four beyond n) */
                _mm_storeu_si128((__m128i *)(relist_to + n_relist),
                                 _mm_add_epi32(_mm_set1_epi32(i), _mm_loadu_si128((const __m128i *)set_lanes[mask])));
                n_relist += __builtin_popcount((unsigned)mask);
            }
            a2 = _mm256_max_pd(_mm256_min_pd(s, a1), a2);
            a1 = _mm256_max_pd(s, a1);
        }
        const __m256d c = _mm256_cvtepi32_pd(_mm_set_epi32(loc[i + 3].cell, loc[i + 2].cell, loc[i + 1].cell, loc[i].cell));
        const __m256d cy = _mm256_floor_pd(_mm256_mul_pd(_mm256_add_pd(c, half), inv_m));
        const __m256d cx = _mm256_sub_pd(c, _mm256_mul_pd(cy, m));
        const __m256d lo_x = _mm256_add_pd(origin, _mm256_mul_pd(cx, cw)), lo_y = _mm256_add_pd(origin, _mm256_mul_pd(cy, cw));
        const __m256d x1 = _mm256_add_pd(x, _mm256_mul_pd(vx, dt_far)), y1 = _mm256_add_pd(y, _mm256_mul_pd(vy, dt_far));
        const __m256d xl = _mm256_add_pd(lo_x, lo_margin), xh = _mm256_add_pd(lo_x, hi_margin);
        const __m256d yl = _mm256_add_pd(lo_y, lo_margin), yh = _mm256_add_pd(lo_y, hi_margin);
        __m256d in = _mm256_and_pd(_mm256_cmp_pd(x, xl, _CMP_GT_OQ), _mm256_cmp_pd(x1, xl, _CMP_GT_OQ));
        in = _mm256_and_pd(in, _mm256_and_pd(_mm256_cmp_pd(x, xh, _CMP_LT_OQ), _mm256_cmp_pd(x1, xh, _CMP_LT_OQ)));
        in = _mm256_and_pd(in, _mm256_and_pd(_mm256_cmp_pd(y, yl, _CMP_GT_OQ), _mm256_cmp_pd(y1, yl, _CMP_GT_OQ)));
        in = _mm256_and_pd(in, _mm256_and_pd(_mm256_cmp_pd(y, yh, _CMP_LT_OQ), _mm256_cmp_pd(y1, yh, _CMP_LT_OQ)));
        const int inside = _mm256_movemask_pd(in);
        if (inside == 0xf) { /* the common case: none of the four can leave its cell */
#pragma GCC unroll 4
            for (int l = 0; l < 4; ++l) {
                loc[i + l].local_time = INFINITY;
                loc[i + l].local_kind = GRAINS_LOCAL_NONE;
            }
            continue;
        }
        for (int l = 0; l < 4; ++l) {
            grains_particle_local *q = &loc[i + l];
            if (inside >> l & 1) {
                q->local_time = INFINITY;
                q->local_kind = GRAINS_LOCAL_NONE;
            } else {
                int32_t cell = q->cell, row = cell / f->m;
                grains_engine_predict_local(sim, i + l, cell - row * f->m, row);
            }
        }
    }
    double lanes[4][4];
    _mm256_storeu_pd(lanes[0], v1);
    _mm256_storeu_pd(lanes[1], v2);
    _mm256_storeu_pd(lanes[2], a1);
    _mm256_storeu_pd(lanes[3], a2);
    for (int l = 0; l < 4; ++l) {
        keep_two_largest(lanes[0][l], &f->v1, &f->v2);
        keep_two_largest(lanes[1][l], &f->v1, &f->v2);
        keep_two_largest(lanes[2][l], &f->a1, &f->a2);
        keep_two_largest(lanes[3][l], &f->a1, &f->a2);
    }
    f->ke = ke;
    f->ein = ein;
    f->n_relist = n_relist;
    return i;
}

/* The fused step's pair pass four pairs at a time (AVX2): pair_time_at_step's
 * expressions in every lane (the image shift by blends, then the same adds), the
 * results applied as the scalar loop does, pair after pair (only lanes with a time
 * before the horizon can change a prediction: INFINITY < x is false). Returns the pairs
 * done (the first multiple of 4); the caller does the rest. */
__attribute__((target("avx2"))) size_t grains_nbr_pair_pass_avx2(grains_particle *P, const int32_t *pi, const int32_t *pj,
                                                             size_t np, double s, double Lsize, double now_s,
                                                             double horizon_s)
{
    const __m256d L = _mm256_set1_pd(Lsize), minus_L = _mm256_set1_pd(-Lsize), half_L = _mm256_set1_pd(0.5 * Lsize);
    const __m256d minus_half_L = _mm256_set1_pd(-0.5 * Lsize), zero = _mm256_setzero_pd();
    const __m256d s2 = _mm256_set1_pd(s * s), now = _mm256_set1_pd(now_s), horizon = _mm256_set1_pd(horizon_s);
    size_t q = 0;
    for (; q + 4 <= np; q += 4) {
        const grains_particle *a0 = &P[pi[q]], *a1 = &P[pi[q + 1]], *a2 = &P[pi[q + 2]], *a3 = &P[pi[q + 3]];
        const grains_particle *b0 = &P[pj[q]], *b1 = &P[pj[q + 1]], *b2 = &P[pj[q + 2]], *b3 = &P[pj[q + 3]];
        __m256d ax, ay, avx, avy, bx, by, bvx, bvy;
        NBR_TRANSPOSE4(_mm256_load_pd(&a0->x), _mm256_load_pd(&a1->x), _mm256_load_pd(&a2->x), _mm256_load_pd(&a3->x),
                       ax, ay, avx, avy);
        NBR_TRANSPOSE4(_mm256_load_pd(&b0->x), _mm256_load_pd(&b1->x), _mm256_load_pd(&b2->x), _mm256_load_pd(&b3->x),
                       bx, by, bvx, bvy);
        const __m256d rx = _mm256_sub_pd(ax, bx), ry = _mm256_sub_pd(ay, by);
        /* rx > L/2 ? -L : rx < -L/2 ? L : 0.0 */
        __m256d sx = _mm256_blendv_pd(zero, L, _mm256_cmp_pd(rx, minus_half_L, _CMP_LT_OQ));
        sx = _mm256_blendv_pd(sx, minus_L, _mm256_cmp_pd(rx, half_L, _CMP_GT_OQ));
        __m256d sy = _mm256_blendv_pd(zero, L, _mm256_cmp_pd(ry, minus_half_L, _CMP_LT_OQ));
        sy = _mm256_blendv_pd(sy, minus_L, _mm256_cmp_pd(ry, half_L, _CMP_GT_OQ));
        const __m256d drx = _mm256_add_pd(rx, sx), dry = _mm256_add_pd(ry, sy);
        const __m256d dvx = _mm256_sub_pd(avx, bvx), dvy = _mm256_sub_pd(avy, bvy);
        const __m256d bb = _mm256_add_pd(_mm256_mul_pd(drx, dvx), _mm256_mul_pd(dry, dvy));
        const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(drx, drx), _mm256_mul_pd(dry, dry));
        const __m256d c = _mm256_sub_pd(r2, s2);
        const __m256d v2 = _mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy));
        const __m256d d = _mm256_sub_pd(_mm256_mul_pd(bb, bb), _mm256_mul_pd(v2, c));
        const __m256d touching = _mm256_cmp_pd(c, zero, _CMP_LE_OQ);
        const __m256d t = _mm256_andnot_pd(touching, _mm256_div_pd(c, _mm256_sub_pd(_mm256_sqrt_pd(d), bb)));
        const __m256d hit = _mm256_and_pd(_mm256_cmp_pd(bb, zero, _CMP_LT_OQ),
                                          _mm256_or_pd(touching, _mm256_cmp_pd(d, zero, _CMP_GT_OQ)));
        const __m256d at = _mm256_add_pd(now, t);
        const int keep = _mm256_movemask_pd(_mm256_and_pd(hit, _mm256_cmp_pd(at, horizon, _CMP_LE_OQ)));
        if (keep) {
            double ts[4];
            _mm256_storeu_pd(ts, at);
            for (int l = 0; l < 4; ++l) {
                if (!(keep >> l & 1)) continue;
                int32_t i = pi[q + l], j = pj[q + l];
                double tl = ts[l];
                if (tl < P[i].pair_time) { P[i].pair_time = tl; P[i].partner = j; P[i].partner_count = P[j].count; }
                if (tl < P[j].pair_time) { P[j].pair_time = tl; P[j].partner = i; P[j].partner_count = P[i].count; }
            }
        }
    }
    return q;
}

#else
int32_t grains_nbr_bins_query_avx2(const grains_neighbours *nb, const int32_t around[9], int wrap, int32_t i, double xi,
                               double yi, double L, double reach2, int32_t *out)
{
    return grains_nbr_bins_query_scalar(nb, around, wrap, i, xi, yi, L, reach2, out);
}

size_t grains_nbr_pair_pass_avx2(grains_particle *P, const int32_t *pi, const int32_t *pj, size_t np, double s,
                             double Lsize, double now_s, double horizon_s)
{
    (void)P, (void)pi, (void)pj, (void)np, (void)s, (void)Lsize, (void)now_s, (void)horizon_s;
    return 0;
}

int32_t grains_nbr_fused_pass_avx2(grains_sim *sim, fused_step *f, int32_t n, int with_drift)
{
    (void)sim, (void)f, (void)n, (void)with_drift;
    return 0;
}
#endif
