/* Fast number formatting for the tables grains writes, character for character the
 * same as printf: grains_fmt_g(buf, x, prec) writes what snprintf(buf, .., "%.*g",
 * prec, x) writes (C locale, round-to-nearest), and the reference
 * grains_fmt_g_reference calls snprintf itself (tests/unit/test_numfmt.c compares
 * them on hard and random doubles). An analysis prints about a million numbers;
 * glibc's printf is exact for every double through multi-precision arithmetic,
 * the fast path is exact with two double-precision products: it handles the
 * values whose scaled digits it can prove correctly rounded and hands every other
 * value (near-ties, very large or small exponents, inf, nan) to snprintf. */
#ifndef GRAINS_NUMFMT_H
#define GRAINS_NUMFMT_H

#include <stddef.h>

/* Longest output of grains_fmt_g with prec <= GRAINS_FMT_G_MAX_PREC, with the NUL. */
#define GRAINS_FMT_G_LEN 32
#define GRAINS_FMT_G_MAX_PREC 15

/* "%.<prec>g" of x into buf (GRAINS_FMT_G_LEN bytes), 1 <= prec <= 15; returns the
 * length written (without the NUL). */
size_t grains_fmt_g(char *buf, double x, int prec);

/* The fast path alone: the length written, or 0 (buf undefined) for a value it
 * leaves to snprintf. */
size_t grains_fmt_g_fast(char *buf, double x, int prec);

/* The reference: snprintf(buf, GRAINS_FMT_G_LEN, "%.*g", prec, x). */
size_t grains_fmt_g_reference(char *buf, double x, int prec);

/* Unsigned and signed decimal integers ("%llu", "%d") into buf (>= 21 bytes); the
 * length written. */
size_t grains_fmt_u64(char *buf, unsigned long long v);
size_t grains_fmt_int(char *buf, int v);

#endif
