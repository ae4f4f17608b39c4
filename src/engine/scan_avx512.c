/* The neighbour-scan kernel eight candidates at a time (AVX-512), in two passes:
 *  1. the pair quantities of scan_pair_time (dr, dv, b, c, d) for eight candidates at a
 *     time, with one bit per candidate that meets (b < 0 and (c <= 0 or d > 0));
 *  2. the few that meet, one by one in candidate order, with the scalar form's
 *     expressions for the time, its horizon and scan_pair_apply.
 * Only 5-9% of the pairs of a 3x3 block meet (docs/performance.md, session 7), and the
 * square root and the division, whose throughput bounds the four-lane kernel, are
 * computed for those only. The same IEEE operations in the same order as
 * scan_pair_time for every pair (mul, add, sub, div and sqrt give the same bits in any
 * lane), the same updates in the same order, symmetric or not: the same bits as
 * scan_candidates_scalar (tests/unit/test_engine_scan.c). AVX-512F brings FMA with it:
 * this file is compiled with -ffp-contract=off (CMakeLists.txt) so that no multiply and
 * add are fused (GCC's ISO C mode does not fuse either, but its GNU modes would: 12
 * fused operations here with -std=gnu11). A count that is not a multiple of 8 runs its
 * last group with the lanes past the end masked off. Compiled with a target attribute
 * and chosen at run time (sim->scan_avx512). */
#include <stddef.h>

#include "scan.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

int grains_scan_avx512_available(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl");
}

#define AVX512 __attribute__((target("avx512f,avx512dq,avx512vl")))
#define INLINE static inline __attribute__((always_inline))

_Static_assert(sizeof(grains_particle) == 8 * sizeof(double), "a disk is one line of 8 doubles");
_Static_assert(offsetof(grains_particle, vy) == 3 * sizeof(double), "x, y, vx, vy lead the line");
_Static_assert(offsetof(grains_particle, t) == 4 * sizeof(double), "t starts the second half of the line");

/* The constants of one scan, broadcast */
typedef struct scan8_setup {
    __m512d now, ax, ay, avx, avy, s2;
    __m256i self, excl;
} scan8_setup;

/* (x, y, vx, vy) and t of eight disks, one vector per field, from 32-byte loads of each
 * line's halves: rows [p0 | p2], [p1 | p3], [p4 | p6], [p5 | p7]; unpacking pairs of
 * rows gives [x0 x1 vx0 vx1 | x2 x3 vx2 vx3] (and y, vy), and one 128-bit lane shuffle
 * puts the x (vx, ...) of all eight in order. (Eight-lane gathers of the five fields
 * instead: 0.86-0.92 of the time; session 7.) */
INLINE AVX512 void load_fields(const grains_particle *P, const int32_t *j, __m512d *bx, __m512d *by, __m512d *bvx,
                               __m512d *bvy, __m512d *bt)
{
#define ROW(a, b, f) _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(&P[j[a]].f)), _mm256_load_pd(&P[j[b]].f), 1)
    const __m512d r02 = ROW(0, 2, x), r13 = ROW(1, 3, x), r46 = ROW(4, 6, x), r57 = ROW(5, 7, x);
    const __m512d s02 = ROW(0, 2, t), s13 = ROW(1, 3, t), s46 = ROW(4, 6, t), s57 = ROW(5, 7, t);
#undef ROW
    const __m512d lo03 = _mm512_unpacklo_pd(r02, r13), hi03 = _mm512_unpackhi_pd(r02, r13);
    const __m512d lo47 = _mm512_unpacklo_pd(r46, r57), hi47 = _mm512_unpackhi_pd(r46, r57);
    *bx = _mm512_shuffle_f64x2(lo03, lo47, _MM_SHUFFLE(2, 0, 2, 0));
    *bvx = _mm512_shuffle_f64x2(lo03, lo47, _MM_SHUFFLE(3, 1, 3, 1));
    *by = _mm512_shuffle_f64x2(hi03, hi47, _MM_SHUFFLE(2, 0, 2, 0));
    *bvy = _mm512_shuffle_f64x2(hi03, hi47, _MM_SHUFFLE(3, 1, 3, 1));
    *bt = _mm512_shuffle_f64x2(_mm512_unpacklo_pd(s02, s13), _mm512_unpacklo_pd(s46, s57), _MM_SHUFFLE(2, 0, 2, 0));
}

/* Pass 1 for cand[q .. q+7] (lanes past nc read disk 0, a valid address, and are
 * masked off): b, c and d of scan_pair_time stored at out_b + q, ..., and the lanes that
 * meet, other than a itself and the excluded partner, returned. */
INLINE AVX512 __mmask8 group_quantities(const grains_particle *P, const scan8_setup *k, const int32_t *cand,
                                        const double *csx, const double *csy, int q, int nc, double *out_b,
                                        double *out_c, double *out_d)
{
    const __m512d zero = _mm512_setzero_pd();
    const __mmask8 live = nc - q >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (nc - q)) - 1u);
    const __m256i idx = _mm256_maskz_loadu_epi32(live, cand + q);
    int32_t j[8];
    _mm256_storeu_si256((__m256i *)j, idx);
    __m512d bx, by, bvx, bvy, bt;
    load_fields(P, j, &bx, &by, &bvx, &bvy, &bt);
    const __m512d dtb = _mm512_sub_pd(k->now, bt);
    const __m512d drx = _mm512_add_pd(_mm512_sub_pd(k->ax, _mm512_add_pd(bx, _mm512_mul_pd(bvx, dtb))),
                                      _mm512_maskz_loadu_pd(live, csx + q));
    const __m512d dry = _mm512_add_pd(_mm512_sub_pd(k->ay, _mm512_add_pd(by, _mm512_mul_pd(bvy, dtb))),
                                      _mm512_maskz_loadu_pd(live, csy + q));
    const __m512d dvx = _mm512_sub_pd(k->avx, bvx), dvy = _mm512_sub_pd(k->avy, bvy);
    /* pair_contact_time_branchless up to the square root */
    const __m512d b = _mm512_add_pd(_mm512_mul_pd(drx, dvx), _mm512_mul_pd(dry, dvy));
    const __m512d rr = _mm512_add_pd(_mm512_mul_pd(drx, drx), _mm512_mul_pd(dry, dry));
    const __m512d c = _mm512_sub_pd(rr, k->s2);
    const __m512d v2 = _mm512_add_pd(_mm512_mul_pd(dvx, dvx), _mm512_mul_pd(dvy, dvy));
    const __m512d d = _mm512_sub_pd(_mm512_mul_pd(b, b), _mm512_mul_pd(v2, c));
    _mm512_storeu_pd(out_b + q, b);
    _mm512_storeu_pd(out_c + q, c);
    _mm512_storeu_pd(out_d + q, d);
    const __mmask8 same = _mm256_cmpeq_epi32_mask(idx, k->self) | _mm256_cmpeq_epi32_mask(idx, k->excl);
    return _mm512_mask_cmp_pd_mask(live & (__mmask8)~same, b, zero, _CMP_LT_OQ) &
           (_mm512_cmp_pd_mask(c, zero, _CMP_LE_OQ) | _mm512_cmp_pd_mask(d, zero, _CMP_GT_OQ));
}

AVX512 void scan_candidates_avx512(grains_sim *sim, pair_scan *ps, const int32_t *cand, const double *csx,
                                   const double *csy, int nc)
{
    const grains_particle *P = sim->p;
    const scan8_setup k = {.now = _mm512_set1_pd(ps->now), .ax = _mm512_set1_pd(ps->ax), .ay = _mm512_set1_pd(ps->ay),
                           .avx = _mm512_set1_pd(ps->avx), .avy = _mm512_set1_pd(ps->avy),
                           .s2 = _mm512_set1_pd(ps->s * ps->s), .self = _mm256_set1_epi32(ps->i),
                           .excl = _mm256_set1_epi32(ps->exclude)};
    double qb[64], qc[64], qd[64];
    /* blocks of up to 64 candidates: one bit each */
    for (int first = 0; first < nc; first += 64) {
        const int n = nc - first < 64 ? nc - first : 64;
        uint64_t meets = 0;
        for (int q = 0; q < n; q += 8)
            meets |= (uint64_t)group_quantities(P, &k, cand + first, csx + first, csy + first, q, n, qb, qc, qd) << q;
        scan_apply_meeting(sim, ps, cand + first, meets, qb, qc, qd);
    }
}

#else

int grains_scan_avx512_available(void) { return 0; }

void scan_candidates_avx512(grains_sim *sim, pair_scan *ps, const int32_t *cand, const double *csx,
                            const double *csy, int nc)
{
    scan_candidates_scalar(sim, ps, cand, csx, csy, nc);
}

#endif
