#include "grains/rng.h"

#include <math.h>
#include <Random123/philox.h>

#include "rng_internal.h"

uint64_t grains_mix64(uint64_t z)
{
    /* SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective avalanche. */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint64_t grains_hash_string(const char *s, uint64_t h)
{
    h ^= 0xcbf29ce484222325ULL;
    for (; *s; ++s) {
        h ^= (unsigned char)*s;
        h *= 0x100000001b3ULL;
    }
    return grains_mix64(h);
}

void grains_rng_init(grains_rng *rng, uint64_t seed, const char *name)
{
    rng->key[0] = grains_mix64(seed ^ 0x6a09e667f3bcc908ULL);
    rng->key[1] = grains_hash_string(name, seed);
    rng->counter = 0;
    rng->spare = 0;
    rng->has_spare = 0;
}

/* Block `block` of the stream: Philox2x64-10 with a one-word key. The seed word is the
 * key, the name word the high counter word, so (seed, name) pairs give disjoint streams. */
static inline philox2x64_ctr_t stream_block(const grains_rng *rng, uint64_t block)
{
    philox2x64_ctr_t ctr = {{block, rng->key[1]}};
    philox2x64_key_t key = {{rng->key[0]}};
    return philox2x64(ctr, key);
}

uint64_t grains_rng_u64(grains_rng *rng)
{
    if (rng->has_spare) {
        rng->has_spare = 0;
        return rng->spare;
    }
    philox2x64_ctr_t out = stream_block(rng, rng->counter);
    rng->counter++;
    rng->spare = out.v[1];
    rng->has_spare = 1;
    return out.v[0];
}

/* vector = 1: whole blocks eight at a time through the AVX-512 form where the machine has it */
static void centered_fill(grains_rng *rng, double *out, size_t count, int vector)
{
    size_t k = 0;
    if (count > 0 && rng->has_spare) out[k++] = grains_rng_centered(rng);
    uint64_t counter = rng->counter;
    if (vector && count - k >= 16 && grains_rng_avx512_available()) {
        size_t done = grains_rng_philox_centered_avx512(rng->key[0], rng->key[1], counter, (count - k) / 2, out + k);
        counter += done;
        k += 2 * done;
    }
    /* whole blocks: the loop's iterations are independent, so the multiplies of
     * successive blocks overlap (one call per draw serialises them) */
    for (; k + 1 < count; k += 2) {
        philox2x64_ctr_t r = stream_block(rng, counter++);
        out[k] = (double)(r.v[0] >> 11) * 0x1.0p-53 - 0.5;
        out[k + 1] = (double)(r.v[1] >> 11) * 0x1.0p-53 - 0.5;
    }
    rng->counter = counter;
    if (k < count) out[k] = grains_rng_centered(rng); /* leaves the spare word, as one by one */
}

void grains_rng_centered_fill(grains_rng *rng, double *out, size_t count) { centered_fill(rng, out, count, 1); }

void grains_rng_centered_fill_scalar(grains_rng *rng, double *out, size_t count)
{
    centered_fill(rng, out, count, 0);
}

/* vector = 1: whole blocks eight at a time through the AVX-512 form where the machine has it */
static void u64_fill(grains_rng *rng, uint64_t *out, size_t count, int vector)
{
    size_t k = 0;
    if (count > 0 && rng->has_spare) out[k++] = grains_rng_u64(rng);
    uint64_t counter = rng->counter;
    if (vector && count - k >= 16 && grains_rng_avx512_available()) {
        size_t done = grains_rng_philox_u64_avx512(rng->key[0], rng->key[1], counter, (count - k) / 2, out + k);
        counter += done;
        k += 2 * done;
    }
    for (; k + 1 < count; k += 2) {
        philox2x64_ctr_t r = stream_block(rng, counter++);
        out[k] = r.v[0];
        out[k + 1] = r.v[1];
    }
    /* as after calls: the last whole block's second word stays in spare (unused) */
    if (counter != rng->counter) rng->spare = out[k - 1];
    rng->counter = counter;
    if (k < count) out[k] = grains_rng_u64(rng); /* leaves the spare word, as one by one */
}

void grains_rng_u64_fill(grains_rng *rng, uint64_t *out, size_t count) { u64_fill(rng, out, count, 1); }

void grains_rng_u64_fill_scalar(grains_rng *rng, uint64_t *out, size_t count) { u64_fill(rng, out, count, 0); }

void grains_rng_unread(grains_rng *rng, uint64_t count)
{
    /* word w of the stream is word w % 2 of block w / 2; the next word to draw is number
     * 2 counter - has_spare. Going back to word pos: counter = ceil(pos / 2), and the
     * spare field holds block counter - 1's second word (pending when pos is odd, already
     * used when it is even), as calls leave it. */
    uint64_t pos = 2 * rng->counter - (rng->has_spare ? 1u : 0u) - count;
    rng->counter = (pos + 1) / 2;
    rng->has_spare = (int)(pos & 1u);
    rng->spare = rng->counter > 0 ? stream_block(rng, rng->counter - 1).v[1] : 0;
}

uint64_t grains_rng_below(grains_rng *rng, uint64_t n)
{
    /* Lemire (2019), "Fast random integer generation in an interval". */
    __uint128_t m = (__uint128_t)grains_rng_u64(rng) * n;
    uint64_t low = (uint64_t)m;
    if (low < n) {
        uint64_t threshold = -n % n;
        while (low < threshold) {
            m = (__uint128_t)grains_rng_u64(rng) * n;
            low = (uint64_t)m;
        }
    }
    return (uint64_t)(m >> 64);
}

double grains_rng_gaussian(grains_rng *rng)
{
    double u1 = 1.0 - grains_rng_uniform(rng); /* (0, 1] */
    double u2 = grains_rng_uniform(rng);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586476925 * u2);
}
