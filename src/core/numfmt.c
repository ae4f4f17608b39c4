/* "%.<prec>g" without printf's multi-precision path (grains/numfmt.h).
 *
 * For finite x != 0 with a = |x|, printf picks the decimal exponent X of a rounded
 * to prec significant digits, D = round(a * 10^(prec-1-X)) with 10^(prec-1) <= D <
 * 10^prec, then writes D's digits in %f style if -4 <= X < prec, else %e style,
 * trailing zeros removed (C11 7.21.6.1, the g conversion without '#').
 *
 * a * 10^s is formed exactly as a sum hi + lo of two doubles: for 0 <= s <= 22,
 * 10^s is a double and hi = a*p, lo = fma(a, p, -hi) (the product's exact error);
 * for -22 <= s < 0, hi = a/p and the remainder fma(-hi, p, a) is exact, so
 * a/p = hi + rem/p with rem/p in error by under 2^-53 of itself. With r the
 * nearest integer to hi, f = (hi - r) + lo is the fraction to within 2^-52; the
 * rounding of r + f is decided unless |f| is within 2^-40 of a half (a tie or
 * near-tie: those, and exponents outside +-22, go to snprintf, which is exact). */
#include "grains/numfmt.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                       1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

size_t grains_fmt_g_reference(char *buf, double x, int prec)
{
    int n = snprintf(buf, GRAINS_FMT_G_LEN, "%.*g", prec, x);
    return n < 0 ? 0 : (size_t)n;
}

/* D = round(a * 10^s) into *digits; 0, or -1 if undecided here (|s| > 22 or a near-tie). */
static int scaled_round(double a, int s, uint64_t *digits)
{
    double hi, lo;
    if (s >= 0) {
        if (s > 22) return -1;
        double p = pow10_exact[s];
        hi = a * p;
        lo = fma(a, p, -hi);
    } else {
        if (s < -22) return -1;
        double p = pow10_exact[-s];
        hi = a / p;
        lo = fma(-hi, p, a) / p;
    }
    if (!(hi < 0x1p52)) return -1;
    double r = nearbyint(hi);
    double f = (hi - r) + lo; /* hi - r is exact: |hi - r| <= 1/2 and both are multiples of ulp(hi) */
    double d = fabs(f) - 0.5;
    if (fabs(d) < 0x1p-40) return -1;
    if (d > 0.0) r += f > 0.0 ? 1.0 : -1.0;
    *digits = (uint64_t)r;
    return 0;
}

size_t grains_fmt_u64(char *buf, unsigned long long v)
{
    char tmp[24];
    size_t n = 0;
    do {
        tmp[n++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v);
    for (size_t k = 0; k < n; ++k) buf[k] = tmp[n - 1 - k];
    buf[n] = '\0';
    return n;
}

size_t grains_fmt_int(char *buf, int v)
{
    if (v >= 0) return grains_fmt_u64(buf, (unsigned long long)v);
    buf[0] = '-';
    return 1 + grains_fmt_u64(buf + 1, (unsigned long long)(-(long long)v));
}

size_t grains_fmt_g(char *buf, double x, int prec)
{
    size_t n = grains_fmt_g_fast(buf, x, prec);
    return n ? n : grains_fmt_g_reference(buf, x, prec);
}

size_t grains_fmt_g_fast(char *buf, double x, int prec)
{
    if (prec < 1 || prec > GRAINS_FMT_G_MAX_PREC || !isfinite(x)) return 0;
    char *out = buf;
    if (signbit(x)) *out++ = '-';
    double a = fabs(x);
    if (a == 0.0) {
        *out++ = '0';
        *out = '\0';
        return (size_t)(out - buf);
    }
    /* X from the binary exponent: a in [2^(k-1), 2^k), log10(2) = 0.30103..; corrected below */
    int k;
    frexp(a, &k);
    int e = (int)floor((k - 1) * 0.30102999566398120);
    uint64_t lo_bound = (uint64_t)pow10_exact[prec - 1], hi_bound = (uint64_t)pow10_exact[prec];
    uint64_t d = 0;
    int tries = 0;
    for (;; ++tries) {
        if (tries > 3 || scaled_round(a, prec - 1 - e, &d) != 0) return 0;
        if (d >= hi_bound)
            ++e; /* estimate too low, or the rounding carried into a new digit */
        else if (d < lo_bound)
            --e;
        else
            break;
    }
    char dig[GRAINS_FMT_G_MAX_PREC];
    for (int i = prec - 1; i >= 0; --i) {
        dig[i] = (char)('0' + d % 10u);
        d /= 10u;
    }
    int nd = prec; /* significant digits left after removing trailing zeros */
    while (nd > 1 && dig[nd - 1] == '0') --nd;
    if (e >= -4 && e < prec) {
        if (e >= 0) {
            for (int i = 0; i <= e; ++i) *out++ = dig[i];
            if (nd > e + 1) {
                *out++ = '.';
                for (int i = e + 1; i < nd; ++i) *out++ = dig[i];
            }
        } else {
            *out++ = '0';
            *out++ = '.';
            for (int i = 0; i < -e - 1; ++i) *out++ = '0';
            for (int i = 0; i < nd; ++i) *out++ = dig[i];
        }
    } else {
        *out++ = dig[0];
        if (nd > 1) {
            *out++ = '.';
            for (int i = 1; i < nd; ++i) *out++ = dig[i];
        }
        *out++ = 'e';
        *out++ = e < 0 ? '-' : '+';
        int ae = e < 0 ? -e : e;
        if (ae >= 100) *out++ = (char)('0' + ae / 100);
        *out++ = (char)('0' + ae / 10 % 10);
        *out++ = (char)('0' + ae % 10);
    }
    *out = '\0';
    return (size_t)(out - buf);
}

/* room for a field, its tab and the final newline */
static char *row_field(grains_row *row)
{
    if (row->n + GRAINS_FMT_G_LEN + 2 > GRAINS_ROW_LEN) return NULL;
    if (row->n) row->text[row->n++] = '\t';
    return row->text + row->n;
}

void grains_row_g(grains_row *row, double x, int prec)
{
    char *at = row_field(row);
    if (at) row->n += grains_fmt_g(at, x, prec);
}

void grains_row_u64(grains_row *row, unsigned long long v)
{
    char *at = row_field(row);
    if (at) row->n += grains_fmt_u64(at, v);
}

void grains_row_int(grains_row *row, int v)
{
    char *at = row_field(row);
    if (at) row->n += grains_fmt_int(at, v);
}

void grains_row_write(grains_row *row, FILE *f)
{
    row->text[row->n++] = '\n';
    fwrite(row->text, 1, row->n, f);
    row->n = 0;
}
