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
#include <stdio.h>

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

/* A table row built field by field, tab-separated, then written with its newline:
 * the same bytes as one fprintf of "%.10g\t%llu\t...\n" (the fields through the
 * formatters above). Fields beyond the buffer's room are not written (a row holds
 * 16 fields of any kind). */
#define GRAINS_ROW_LEN 560
typedef struct {
    char text[GRAINS_ROW_LEN];
    size_t n;
} grains_row;

static inline void grains_row_start(grains_row *row) { row->n = 0; }
void grains_row_g(grains_row *row, double x, int prec);
void grains_row_u64(grains_row *row, unsigned long long v);
void grains_row_int(grains_row *row, int v);
/* the row and "\n" to f; what fwrite returns is left to the table's ferror check */
void grains_row_write(grains_row *row, FILE *f);

#endif
