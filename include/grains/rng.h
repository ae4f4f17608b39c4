/* Named, counter-based random streams.
 *
 * Every stochastic process of a run (initial positions, initial velocities,
 * each driver, the mean-field model's pair choice, ...) draws from its own
 * stream. A stream is the pair (key, counter): the key is derived from the
 * run seed and the stream's name, and the n-th draw is Philox2x64-10(key, n)
 * (Salmon et al., SC'11), taken from Random123. Because a stream's whole
 * state is one counter, a checkpoint stores it exactly and a restart
 * continues the same sequence, and adding a new stream never perturbs the
 * existing ones.
 */
#ifndef GRAINS_RNG_H
#define GRAINS_RNG_H

#include <stddef.h>
#include <stdint.h>

typedef struct grains_rng {
    uint64_t key[2];     /* from (seed, name) */
    uint64_t counter;    /* number of Philox blocks consumed */
    uint64_t spare;      /* second word of the last block */
    int has_spare;       /* 1 if spare is unused */
} grains_rng;

/* Derive a stream from a run seed and a name ("init-positions", "drive", ...). */
void grains_rng_init(grains_rng *rng, uint64_t seed, const char *name);

/* Next 64 random bits. */
uint64_t grains_rng_u64(grains_rng *rng);

/* Uniform on [0, 1), 53 bits of resolution. */
static inline double grains_rng_uniform(grains_rng *rng)
{
    return (double)(grains_rng_u64(rng) >> 11) * 0x1.0p-53;
}

/* Uniform on [-1/2, 1/2): the kick vector components f of the paper. */
static inline double grains_rng_centered(grains_rng *rng)
{
    return grains_rng_uniform(rng) - 0.5;
}

/* out[0 .. count-1] = the next count values of grains_rng_centered, the same values in
 * the same order (the stream is the same), drawn in whole blocks at a time. */
void grains_rng_centered_fill(grains_rng *rng, double *out, size_t count);

/* The reference for grains_rng_centered_fill: the same values, block by block through
 * Random123's scalar philox2x64 (grains_rng_centered_fill takes eight blocks at a time
 * through an AVX-512 form of the same rounds where the machine has it: the same bits,
 * tests/unit/test_kinematics.c). */
void grains_rng_centered_fill_scalar(grains_rng *rng, double *out, size_t count);

/* out[0 .. count-1] = the next count words of grains_rng_u64, and the stream left as count
 * calls would leave it (the same words in the same order), drawn in whole blocks: eight at
 * a time through the AVX-512 form of the rounds where the machine has it. */
void grains_rng_u64_fill(grains_rng *rng, uint64_t *out, size_t count);

/* The reference for grains_rng_u64_fill: the same words, block by block through Random123's
 * scalar philox2x64 (tests/unit/test_model_streams.c compares the three forms). */
void grains_rng_u64_fill_scalar(grains_rng *rng, uint64_t *out, size_t count);

/* Give back the last count words drawn (count <= all words drawn since grains_rng_init):
 * the stream is left as grains_rng_u64 calls would have left it count words earlier, so
 * the next draw returns the first of them again. For callers that draw ahead (a buffer
 * filled by grains_rng_u64_fill) and stop before using it all. */
void grains_rng_unread(grains_rng *rng, uint64_t count);

/* Uniform integer on [0, n), n > 0 (Lemire's multiply-shift, unbiased by rejection). */
uint64_t grains_rng_below(grains_rng *rng, uint64_t n);

/* Standard normal deviate (Box-Muller on two uniforms; no cached state
 * so that the stream state stays one counter plus the spare word). */
double grains_rng_gaussian(grains_rng *rng);

/* 64-bit string hash (FNV-1a followed by a SplitMix64 finaliser). */
uint64_t grains_hash_string(const char *s, uint64_t h);
uint64_t grains_mix64(uint64_t z);

#endif
