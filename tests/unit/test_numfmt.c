/* grains_fmt_g (grains/numfmt.h) against its reference, glibc's snprintf "%.*g"
 * (correctly rounded for every double): every precision the tables use and all of
 * 1..15 on hard cases (zeros, subnormals, powers of ten and their neighbours, the
 * %f/%e switch at 1e-4 and 10^prec, exact and near halfway cases, carries like
 * 9.9999999995) and a few million random bit patterns and random values of the
 * tables' magnitudes. Plus the integer formatters against "%llu" / "%d". */
#include "test_support.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "grains/numfmt.h"

static unsigned long long mismatches;

static void check(double x, int prec)
{
    char fast[GRAINS_FMT_G_LEN], ref[GRAINS_FMT_G_LEN];
    size_t nf = grains_fmt_g(fast, x, prec), nr = grains_fmt_g_reference(ref, x, prec);
    if (nf != nr || strcmp(fast, ref) != 0) {
        if (mismatches++ < 10) print_message("%%.%dg of %a: '%s', printf '%s'\n", prec, x, fast, ref);
    }
}

static void check_around(double x, int prec)
{
    double lo = x, hi = x;
    check(x, prec);
    check(-x, prec);
    for (int k = 0; k < 4; ++k) {
        lo = nextafter(lo, -INFINITY);
        hi = nextafter(hi, INFINITY);
        check(lo, prec);
        check(hi, prec);
    }
}

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double from_bits(uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

static void hard_cases_match_printf(void **state)
{
    (void)state;
    mismatches = 0;
    const double special[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, DBL_MIN, DBL_MAX, DBL_TRUE_MIN, 2 * DBL_TRUE_MIN,
                              DBL_MIN / 3, 1.0, 0.5, 0.1, 0.2, 0.3, 1.0 / 3, 2.0 / 3, M_PI, M_E, 1e-300, 1e300,
                              9.9999999995, 9.999999999, 99999.95, 0.00010000000005, 123456789012345.0, 0.125,
                              0.0001, 0.00009999999999, 1e15, 1e16, 1e22, 1e23, 1e-22, 1e-23, 4503599627370496.5,
                              4503599627370497.0, 9007199254740993.0};
    for (int prec = 1; prec <= GRAINS_FMT_G_MAX_PREC; ++prec) {
        for (size_t i = 0; i < sizeof special / sizeof *special; ++i) check_around(special[i], prec);
        /* powers of ten and the values that round to them */
        for (int e = -40; e <= 40; ++e) {
            double p = pow(10.0, e);
            check_around(p, prec);
            check_around(p * (1.0 - 0.5 * pow(10.0, -prec)), prec);
            check_around(p * (1.0 - 0.4 * pow(10.0, -prec)), prec);
        }
        /* exact halfway cases: integers d5 and binary fractions n + 1/2^j, and their neighbours */
        for (uint64_t d = 1; d < 3000; d += 37) {
            check_around((double)(d * 10 + 5), prec);
            for (int j = 1; j <= 12; ++j) {
                double x = ldexp((double)(2 * d + 1), -j);
                for (int s = -4; s <= 4; ++s) check_around(x * pow(10.0, s), prec);
            }
        }
        for (int j = -1074; j <= 1023; ++j) check_around(ldexp(1.0, j), prec);
        /* subnormals */
        for (uint64_t m = 1; m < 1u << 20; m = m * 3 + 1) check(from_bits(m), prec);
    }
    if (mismatches) fail_msg("%llu mismatches", mismatches);
}

static void random_values_match_printf(void **state)
{
    (void)state;
    mismatches = 0;
    uint64_t s = 20261215u;
    const int precs[] = {6, 10};
    for (int i = 0; i < 400000; ++i) {
        uint64_t r = splitmix(&s);
        double bits = from_bits(r);
        /* the tables' magnitudes: 1e-20 .. 1e20, with few digits or many */
        double mag = ldexp((double)(r >> 11) * 0x1p-53, (int)(splitmix(&s) % 130) - 65);
        double few = round(mag * 1e6) / 1e6;
        for (size_t k = 0; k < 2; ++k) {
            check(bits, precs[k]);
            check(mag, precs[k]);
            check(few, precs[k]);
        }
        if (i % 16 == 0) check(mag, 1 + (int)(r % GRAINS_FMT_G_MAX_PREC));
    }
    if (mismatches) fail_msg("%llu mismatches", mismatches);
}

/* the fast path decides the tables' usual values itself (a fast path that always
 * handed over to snprintf would pass the tests above and save nothing) */
static void usual_values_take_the_fast_path(void **state)
{
    (void)state;
    char buf[GRAINS_FMT_G_LEN];
    assert_int_equal(grains_fmt_g_fast(buf, 0.1, 10), 3);
    assert_string_equal(buf, "0.1");
    assert_int_equal(grains_fmt_g_fast(buf, 1234567.891234, 10), 11);
    assert_string_equal(buf, "1234567.891");
    assert_int_equal(grains_fmt_g_fast(buf, -2.5e-7, 6), 8);
    assert_string_equal(buf, "-2.5e-07");
    assert_int_equal(grains_fmt_g_fast(buf, 12345678901.0, 10), 14);
    assert_string_equal(buf, "1.23456789e+10");
    uint64_t s = 1u;
    int handled = 0;
    for (int i = 0; i < 10000; ++i) {
        double x = ldexp((double)(splitmix(&s) >> 11) * 0x1p-53, (int)(splitmix(&s) % 70) - 35);
        handled += grains_fmt_g_fast(buf, x, 10) > 0;
    }
    assert_true(handled > 9990);
}

static void integers_match_printf(void **state)
{
    (void)state;
    char fast[32], ref[32];
    uint64_t s = 7u;
    const unsigned long long edge[] = {0, 1, 9, 10, 99, 100, ULLONG_MAX, ULLONG_MAX - 1, 1ull << 63};
    for (size_t i = 0; i < sizeof edge / sizeof *edge; ++i) {
        grains_fmt_u64(fast, edge[i]);
        snprintf(ref, sizeof ref, "%llu", edge[i]);
        assert_string_equal(fast, ref);
    }
    const int iedge[] = {0, 1, -1, 9, -10, INT_MAX, INT_MIN, INT_MIN + 1};
    for (size_t i = 0; i < sizeof iedge / sizeof *iedge; ++i) {
        grains_fmt_int(fast, iedge[i]);
        snprintf(ref, sizeof ref, "%d", iedge[i]);
        assert_string_equal(fast, ref);
    }
    for (int i = 0; i < 100000; ++i) {
        uint64_t r = splitmix(&s) >> (splitmix(&s) % 64);
        assert_int_equal(grains_fmt_u64(fast, r), (size_t)snprintf(ref, sizeof ref, "%llu", (unsigned long long)r));
        assert_string_equal(fast, ref);
        grains_fmt_int(fast, (int)(uint32_t)r);
        snprintf(ref, sizeof ref, "%d", (int)(uint32_t)r);
        assert_string_equal(fast, ref);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hard_cases_match_printf),
        cmocka_unit_test(random_values_match_printf),
        cmocka_unit_test(usual_values_take_the_fast_path),
        cmocka_unit_test(integers_match_printf),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
