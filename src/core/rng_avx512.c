/* Philox2x64-10 blocks eight at a time (AVX-512), the same bits as Random123's philox2x64
 * (rng.c, the reference): the low word of each round's product is vpmullq's, the high
 * word is assembled from the four 32 x 32 -> 64 products of the halves (exact integer
 * arithmetic mod 2^64), and the centred value (r >> 11) 2^-53 - 1/2 takes the same
 * steps as the scalar form (an exact conversion of a 53-bit integer, a multiply by a
 * power of two, a subtraction: each exact). Compiled with a target attribute and chosen
 * at run time (rng.c). Measured (docs/performance.md, session 6): an AVX2 form of the
 * same rounds (four blocks, the low word assembled too) was slower than the scalar form
 * on this machine; this one is 1.3-2x faster. */
#include "rng_internal.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

int grains_rng_avx512_available(void)
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
}

#define PHILOX_M 0xD2B74407B1CE6E93ULL /* PHILOX_M2x64_0 */
#define PHILOX_W 0x9E3779B97F4A7C15ULL /* PHILOX_W64_0, the key bump */
#define AVX512 __attribute__((target("avx512f,avx512dq")))

/* One Philox2x64 round on eight blocks: (x0, x1) <- (hi(M x0) ^ key ^ x1, lo(M x0)).
 * With x0 = a1 2^32 + a0 and M = m1 2^32 + m0: mid = (a0 m0 >> 32) + lo32(a0 m1) +
 * lo32(a1 m0) < 3 2^32, hi = a1 m1 + (a0 m1 >> 32) + (a1 m0 >> 32) + (mid >> 32). */
static inline AVX512 __attribute__((always_inline)) void philox_round8(__m512i *x0, __m512i *x1, __m512i key)
{
    const __m512i M = _mm512_set1_epi64((long long)PHILOX_M);
    const __m512i m0 = _mm512_set1_epi64((long long)(PHILOX_M & 0xffffffffULL));
    const __m512i m1 = _mm512_set1_epi64((long long)(PHILOX_M >> 32));
    const __m512i low_half = _mm512_set1_epi64(0xffffffffLL);
    const __m512i a = *x0, a1 = _mm512_srli_epi64(a, 32);
    const __m512i p00 = _mm512_mul_epu32(a, m0), p01 = _mm512_mul_epu32(a, m1);
    const __m512i p10 = _mm512_mul_epu32(a1, m0), p11 = _mm512_mul_epu32(a1, m1);
    const __m512i mid = _mm512_add_epi64(_mm512_srli_epi64(p00, 32), _mm512_add_epi64(_mm512_and_si512(p01, low_half),
                                                                                      _mm512_and_si512(p10, low_half)));
    const __m512i hi = _mm512_add_epi64(_mm512_add_epi64(p11, _mm512_srli_epi64(p01, 32)),
                                        _mm512_add_epi64(_mm512_srli_epi64(p10, 32), _mm512_srli_epi64(mid, 32)));
    const __m512i lo = _mm512_mullo_epi64(a, M);
    *x0 = _mm512_ternarylogic_epi64(hi, key, *x1, 0x96); /* hi ^ key ^ x1 */
    *x1 = lo;
}

/* (double)(r >> 11) 2^-53 - 0.5 per lane, as the scalar form (vcvtuqq2pd is exact below 2^53) */
static inline AVX512 __attribute__((always_inline)) __m512d centred8(__m512i r)
{
    return _mm512_sub_pd(_mm512_mul_pd(_mm512_cvtepu64_pd(_mm512_srli_epi64(r, 11)), _mm512_set1_pd(0x1.0p-53)),
                         _mm512_set1_pd(0.5));
}

/* out = block 0 word 0, block 0 word 1, block 1 word 0, ... from the words of eight blocks */
static inline AVX512 __attribute__((always_inline)) void store_interleaved(double *out, __m512i w0, __m512i w1)
{
    const __m512i first = _mm512_set_epi64(11, 3, 10, 2, 9, 1, 8, 0), second = _mm512_set_epi64(15, 7, 14, 6, 13, 5, 12, 4);
    const __m512d f0 = centred8(w0), f1 = centred8(w1);
    _mm512_storeu_pd(out, _mm512_permutex2var_pd(f0, first, f1));
    _mm512_storeu_pd(out + 8, _mm512_permutex2var_pd(f0, second, f1));
}

/* out = block 0 word 0, block 0 word 1, block 1 word 0, ... as raw words */
static inline AVX512 __attribute__((always_inline)) void store_words(uint64_t *out, __m512i w0, __m512i w1)
{
    const __m512i first = _mm512_set_epi64(11, 3, 10, 2, 9, 1, 8, 0), second = _mm512_set_epi64(15, 7, 14, 6, 13, 5, 12, 4);
    _mm512_storeu_si512((void *)out, _mm512_permutex2var_epi64(w0, first, w1));
    _mm512_storeu_si512((void *)(out + 8), _mm512_permutex2var_epi64(w0, second, w1));
}

/* Philox2x64-10 for `blocks` counters from `counter` (whole groups of eight; returns how
 * many), each block's two words stored raw (as_doubles = 0) or as centred doubles. One
 * body for both, specialised by the constant argument (always inlined). */
static inline AVX512 __attribute__((always_inline)) size_t philox_blocks8(uint64_t key, uint64_t ctr_hi,
                                                                          uint64_t counter, size_t blocks,
                                                                          void *out, int as_doubles)
{
    __m512i keys[10];
    for (int r = 0; r < 10; ++r) keys[r] = _mm512_set1_epi64((long long)(key + (uint64_t)r * PHILOX_W));
    const __m512i hi_word = _mm512_set1_epi64((long long)ctr_hi), eight = _mm512_set1_epi64(8);
    /* counters mod 2^64, as the scalar counter++ */
    __m512i ca = _mm512_add_epi64(_mm512_set1_epi64((long long)counter), _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0));
    size_t b = 0;
    /* two independent groups of eight blocks per iteration: their rounds overlap */
    for (; b + 16 <= blocks; b += 16) {
        const __m512i cb = _mm512_add_epi64(ca, eight);
        __m512i a0 = ca, a1 = hi_word, b0 = cb, b1 = hi_word;
        for (int r = 0; r < 10; ++r) {
            philox_round8(&a0, &a1, keys[r]);
            philox_round8(&b0, &b1, keys[r]);
        }
        if (as_doubles) {
            store_interleaved((double *)out + 2 * b, a0, a1);
            store_interleaved((double *)out + 2 * b + 16, b0, b1);
        } else {
            store_words((uint64_t *)out + 2 * b, a0, a1);
            store_words((uint64_t *)out + 2 * b + 16, b0, b1);
        }
        ca = _mm512_add_epi64(cb, eight);
    }
    for (; b + 8 <= blocks; b += 8) {
        __m512i a0 = ca, a1 = hi_word;
        for (int r = 0; r < 10; ++r) philox_round8(&a0, &a1, keys[r]);
        if (as_doubles) store_interleaved((double *)out + 2 * b, a0, a1);
        else store_words((uint64_t *)out + 2 * b, a0, a1);
        ca = _mm512_add_epi64(ca, eight);
    }
    return b;
}

AVX512 size_t grains_rng_philox_u64_avx512(uint64_t key, uint64_t ctr_hi, uint64_t counter, size_t blocks,
                                           uint64_t *out)
{
    return philox_blocks8(key, ctr_hi, counter, blocks, out, 0);
}

AVX512 size_t grains_rng_philox_centered_avx512(uint64_t key, uint64_t ctr_hi, uint64_t counter, size_t blocks,
                                                double *out)
{
    return philox_blocks8(key, ctr_hi, counter, blocks, out, 1);
}

#else

int grains_rng_avx512_available(void) { return 0; }

size_t grains_rng_philox_centered_avx512(uint64_t key, uint64_t ctr_hi, uint64_t counter, size_t blocks, double *out)
{
    (void)key, (void)ctr_hi, (void)counter, (void)blocks, (void)out;
    return 0;
}

size_t grains_rng_philox_u64_avx512(uint64_t key, uint64_t ctr_hi, uint64_t counter, size_t blocks, uint64_t *out)
{
    (void)key, (void)ctr_hi, (void)counter, (void)blocks, (void)out;
    return 0;
}

#endif
