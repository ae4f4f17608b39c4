/* The vector form of grains_rng_centered_fill's block loop (rng_avx512.c). */
#ifndef GRAINS_RNG_INTERNAL_H
#define GRAINS_RNG_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

/* 1 if this machine runs grains_rng_philox_centered_avx512 (AVX-512 F and DQ). */
int grains_rng_avx512_available(void);

/* Blocks counter, counter + 1, ... of Philox2x64-10 with key {key} and high counter word
 * ctr_hi, each as two centred values (r >> 11) 2^-53 - 1/2 into out[2 b], out[2 b + 1]:
 * the first multiple of 8 of `blocks` (the rest is the caller's); returns how many. */
size_t grains_rng_philox_centered_avx512(uint64_t key, uint64_t ctr_hi, uint64_t counter, size_t blocks, double *out);

/* The same blocks as raw words: block b's two words into out[2 b], out[2 b + 1]. */
size_t grains_rng_philox_u64_avx512(uint64_t key, uint64_t ctr_hi, uint64_t counter, size_t blocks, uint64_t *out);

#endif
