/* The primitive kinematics, against exact results.
 * Collision rule: the paper's eq. (1), v_i' = v_i - (1+eta)/2 [(v_i - v_j).n] n. */
#include "test_support.h"

#include <math.h>

#include "grains/kinematics.h"
#include "grains/rng.h"

static void collision_conserves_momentum_and_loses_the_right_energy(void **state)
{
    (void)state;
    grains_rng rng;
    grains_rng_init(&rng, 3, "test-kinematics");
    for (int k = 0; k < 100000; ++k) {
        double eta = grains_rng_uniform(&rng);
        if (k % 10 == 0) eta = 1.0;
        if (k % 10 == 1) eta = 0.0;
        grains_vec2 vi = vec2(grains_rng_gaussian(&rng), grains_rng_gaussian(&rng));
        grains_vec2 vj = vec2(grains_rng_gaussian(&rng), grains_rng_gaussian(&rng));
        double a = 2.0 * GRAINS_PI * grains_rng_uniform(&rng);
        grains_vec2 n = vec2(cos(a), sin(a));
        grains_vec2 pi = vi, pj = vj;
        double e0 = 0.5 * (vec2_norm2(vi) + vec2_norm2(vj));
        double vn = vec2_dot(vec2_sub(vi, vj), n);
        double impulse;
        double lost = collision_rule(&pi, &pj, n, eta, &impulse);
        double e1 = 0.5 * (vec2_norm2(pi) + vec2_norm2(pj));
        /* momentum: exact up to round-off of the two additions */
        assert_true(fabs(pi.x + pj.x - vi.x - vj.x) < 1e-14 * (1 + fabs(vi.x) + fabs(vj.x)));
        assert_true(fabs(pi.y + pj.y - vi.y - vj.y) < 1e-14 * (1 + fabs(vi.y) + fabs(vj.y)));
        /* energy lost: (1 - eta^2)/4 [(v_i - v_j).n]^2 */
        assert_true(fabs(lost - 0.25 * (1 - eta * eta) * vn * vn) <= 1e-15 * (1 + vn * vn));
        assert_true(fabs((e0 - e1) - lost) < 1e-12 * (1 + e0));
        /* the normal relative velocity is reversed and scaled by eta; the tangential one kept */
        double vn1 = vec2_dot(vec2_sub(pi, pj), n);
        assert_true(fabs(vn1 + eta * vn) < 1e-12 * (1 + fabs(vn)));
        grains_vec2 t = vec2(-n.y, n.x);
        assert_true(fabs(vec2_dot(vec2_sub(pi, pj), t) - vec2_dot(vec2_sub(vi, vj), t)) < 1e-12 * (1 + fabs(vn)));
        assert_true(fabs(impulse + 0.5 * (1 + eta) * vn) < 1e-14 * (1 + fabs(vn)));
    }
}

static void pair_contact_time_head_on_and_grazing(void **state)
{
    (void)state;
    /* head on: centres 3 apart closing at speed 2, diameter 1: contact after (3-1)/2 = 1 */
    assert_true(fabs(pair_contact_time(vec2(3, 0), vec2(-2, 0), 1.0) - 1.0) < 1e-15);
    /* receding or parallel: never */
    assert_true(isinf(pair_contact_time(vec2(3, 0), vec2(2, 0), 1.0)));
    assert_true(isinf(pair_contact_time(vec2(3, 0), vec2(0, 1), 1.0)));
    /* offset b = 0.6 < 1: contact when x^2 + 0.36 = 1, x = 0.8: t = (3 - 0.8)/1 */
    assert_true(fabs(pair_contact_time(vec2(3, 0.6), vec2(-1, 0), 1.0) - 2.2) < 1e-14);
    /* offset 1.2 > 1: a miss */
    assert_true(isinf(pair_contact_time(vec2(3, 1.2), vec2(-1, 0), 1.0)));
    /* already overlapping by round-off and approaching: at once */
    assert_true(pair_contact_time(vec2(1.0 - 1e-15, 0), vec2(-1, 0), 1.0) == 0.0);
}

/* The branch-free form used by the neighbour scan gives the same bits as
 * pair_contact_time for every kind of pair: approaching hits, misses, receding,
 * touching or overlapping by round-off, and the degenerate dv = 0 and dr = 0. */
static void pair_contact_time_branchless_same_bits(void **state)
{
    (void)state;
    grains_rng rng;
    grains_rng_init(&rng, 3, "test-contact-time");
    int hits = 0, touching = 0;
    for (int k = 0; k < 200000; ++k) {
        double s = 1.0;
        /* separations from inside contact (round-off overlaps) to a few diameters */
        double r = k % 7 == 0 ? s * (1.0 - 1e-12 * grains_rng_uniform(&rng)) : s * (0.999 + 3.0 * grains_rng_uniform(&rng));
        double a = 2.0 * GRAINS_PI * grains_rng_uniform(&rng), b = 2.0 * GRAINS_PI * grains_rng_uniform(&rng);
        double speed = k % 11 == 0 ? 0.0 : 2.0 * grains_rng_uniform(&rng);
        grains_vec2 dr = vec2(r * cos(a), r * sin(a)), dv = vec2(speed * cos(b), speed * sin(b));
        double t = pair_contact_time(dr, dv, s), u = pair_contact_time_branchless(dr, dv, s);
        if (!(t == u || (isinf(t) && isinf(u)))) fail_msg("pair %d: %.17g vs %.17g", k, t, u);
        hits += isfinite(t) && t > 0.0;
        touching += t == 0.0;
    }
    assert_true(hits > 10000 && touching > 1000);
    assert_true(pair_contact_time_branchless(vec2(0, 0), vec2(0, 0), 1.0) == pair_contact_time(vec2(0, 0), vec2(0, 0), 1.0));
}

static void circle_wall_contact_time_exact(void **state)
{
    (void)state;
    /* from the centre at speed 2 to rw = 0.9: t = 0.45 */
    assert_true(fabs(circle_wall_contact_time(vec2(0, 0), vec2(2, 0), 0.9) - 0.45) < 1e-15);
    /* moving inward from the wall: across the chord, x from 0.9 to -0.9 at speed 1: 1.8 */
    assert_true(fabs(circle_wall_contact_time(vec2(0.9, 0), vec2(-1, 0), 0.9) - 1.8) < 1e-14);
    /* a chord at height 0.5: |x| goes from -sqrt(0.81-0.25) to +sqrt(...) */
    double half = sqrt(0.81 - 0.25);
    assert_true(fabs(circle_wall_contact_time(vec2(0, 0.5), vec2(1, 0), 0.9) - half) < 1e-14);
    /* outside by round-off moving out: at once */
    assert_true(circle_wall_contact_time(vec2(0.9 + 1e-16, 0), vec2(1, 0), 0.9) == 0.0);
    /* reflection reverses the normal component only */
    grains_vec2 r = reflect_velocity(vec2(1, 2), vec2(1, 0));
    assert_true(r.x == -1 && r.y == 2);
}

static void rng_streams_are_reproducible_and_distinct(void **state)
{
    (void)state;
    grains_rng a, b, c;
    grains_rng_init(&a, 42, "drive");
    grains_rng_init(&b, 42, "drive");
    grains_rng_init(&c, 42, "init");
    int same_c = 0;
    double sum = 0, sum2 = 0;
    for (int k = 0; k < 100000; ++k) {
        uint64_t x = grains_rng_u64(&a);
        assert_true(x == grains_rng_u64(&b));
        if (x == grains_rng_u64(&c)) ++same_c;
        double u = grains_rng_uniform(&a);
        (void)grains_rng_uniform(&b);
        sum += u;
        sum2 += u * u;
    }
    assert_int_equal(same_c, 0);
    /* uniform on [0,1): mean 1/2, variance 1/12, errors ~ 1e-3 */
    assert_true(fabs(sum / 1e5 - 0.5) < 5e-3);
    assert_true(fabs(sum2 / 1e5 - sum * sum / 1e10 - 1.0 / 12.0) < 3e-3);
}

/* grains_rng_centered_fill: the same values as grains_rng_centered one by one, from
 * either parity of the spare word, and the stream continues the same after it. */
static void rng_fill_same_stream(void **state)
{
    (void)state;
    for (int odd = 0; odd <= 1; ++odd)
        for (size_t count = 0; count < 9; ++count) {
            grains_rng a, b;
            grains_rng_init(&a, 7, "drive");
            grains_rng_init(&b, 7, "drive");
            if (odd) { (void)grains_rng_u64(&a); (void)grains_rng_u64(&b); }
            double out[9];
            grains_rng_centered_fill(&a, out, count);
            for (size_t k = 0; k < count; ++k) assert_true(out[k] == grains_rng_centered(&b));
            for (int k = 0; k < 5; ++k) assert_true(grains_rng_u64(&a) == grains_rng_u64(&b));
        }
}

/* The vector fill against the scalar reference (Random123's philox2x64 block by block):
 * every value the same bits, over several seeds, stream names and counters (one near
 * 2^64, where the counter wraps), lengths around the vector's eight blocks and the
 * uniform driver's 2 N (odd N, so a block's tail and the spare word are exercised), and
 * many fills in a row as the heating steps draw them; then the streams continue alike.
 * On a machine without AVX-512 both are the scalar form and the test still checks the
 * counter and the spare word. */
static void rng_fill_vector_same_bits(void **state)
{
    (void)state;
    const uint64_t seeds[] = {1, 7, 0x123456789abcdefULL, UINT64_MAX};
    const char *names[] = {"drive", "init-velocities"};
    const uint64_t counters[] = {0, 5, UINT64_MAX - 20};
    const size_t counts[] = {15, 16, 17, 31, 33, 48, 65, 699, 700, 702};
    double a_out[702], b_out[702];
    size_t values = 0;
    for (size_t s = 0; s < sizeof seeds / sizeof *seeds; ++s)
        for (size_t nm = 0; nm < 2; ++nm)
            for (size_t c = 0; c < sizeof counters / sizeof *counters; ++c)
                for (size_t q = 0; q < sizeof counts / sizeof *counts; ++q) {
                    grains_rng a, b;
                    grains_rng_init(&a, seeds[s], names[nm]);
                    a.counter = counters[c];
                    b = a;
                    for (int fill = 0; fill < 40; ++fill) {
                        size_t count = counts[q] - (size_t)(fill % 3); /* odd and even: the spare word */
                        grains_rng_centered_fill(&a, a_out, count);
                        grains_rng_centered_fill_scalar(&b, b_out, count);
                        assert_memory_equal(a_out, b_out, count * sizeof *a_out);
                        assert_true(a.counter == b.counter && a.has_spare == b.has_spare && a.spare == b.spare);
                        values += count;
                    }
                    for (int k = 0; k < 3; ++k) assert_true(grains_rng_u64(&a) == grains_rng_u64(&b));
                }
    /* the scalar reference against one draw at a time (Random123 itself) */
    grains_rng a, b;
    grains_rng_init(&a, 3, "drive");
    b = a;
    grains_rng_centered_fill_scalar(&a, a_out, 701);
    for (size_t k = 0; k < 701; ++k) assert_true(a_out[k] == grains_rng_centered(&b));
    assert_true(values > 1000000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(collision_conserves_momentum_and_loses_the_right_energy),
        cmocka_unit_test(pair_contact_time_head_on_and_grazing),
        cmocka_unit_test(pair_contact_time_branchless_same_bits),
        cmocka_unit_test(circle_wall_contact_time_exact),
        cmocka_unit_test(rng_streams_are_reproducible_and_distinct),
        cmocka_unit_test(rng_fill_same_stream),
        cmocka_unit_test(rng_fill_vector_same_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
