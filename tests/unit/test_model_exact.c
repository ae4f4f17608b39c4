/* The exact steady moments of the maxwell-kernel model (grains_model_moments_exact,
 * derivation in docs/model.md "Exact moments of the maxwell kernel") against
 *   - a case computed by hand (N = 2, eta = 0, H = C = 1), to the last digits;
 *   - two controlled limits: white noise at N, q -> infinity (closed form) and the
 *     elastic limit eta -> 1 (kurtosis 3, energy variance of 2(N - 1) quadratic
 *     degrees of freedom);
 *   - the model itself at several (eta, q) and N, with the error from independent
 *     replicas (each replica's kurtosis is one independent estimate; samples within
 *     a replica are correlated and are never counted as independent).
 * Also the stretched-exponential kurtosis and its inverse (analysis.h). */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analysis.h"
#include "grains/model.h"

static grains_model_params params(int64_t n, double eta, int64_t heatings, int64_t collisions)
{
    grains_model_params p;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err), 0);
    p.n = n;
    p.eta = eta;
    p.heatings = heatings;
    p.collisions = collisions;
    if (grains_model_resolve(&p, err, sizeof err) != 0) fail_msg("%s", err);
    return p;
}

/* N = 2, eta = 0, H = C = 1, h dt = 1, by hand. With two particles z_2 = -z_1
 * (z = v_x + i v_y) and the pair is always (1, 2). The collision: u = z_1 - z_2 =
 * 2 z_1, V = 0, so z_1' = beta z_1 with beta = (1 - eta)/2 - (1 + eta)/2 e^(2 i phi),
 * sin(phi) = s uniform on (-1, 1). At eta = 0, beta = -i e^(i phi) sin(phi), so
 *   |beta|^2 = s^2:  <|beta|^2> = 1/3, <|beta|^4> = <s^4> = 1/5,
 *   beta^4 = e^(4 i phi) s^4:  <beta^4> = <(1 - 8 s^2 + 8 s^4) s^4> = 1/5 - 8/7 + 8/9 = -17/315.
 * The heating: particle 1 or 2 gets kappa, then the CM velocity kappa/2 is removed:
 * z_1 -> z_1 + kappa/2 or z_1 - kappa/2; w = +-kappa/2 has, with f uniform on
 * [-1/2, 1/2]^2 (<f^2> = 1/12, <f^4> = 1/80):
 *   <|w|^2> = (2/12)/4 = 1/24,  <|w|^4> = (2/80 + 2/144)/16 = 7/2880,
 *   <w^2> = 0,  <w^4> = (2/80 - 6/144)/16 = -1/960.
 * A step is z -> beta z + w; at the sampling times (after the heating) the
 * steady moments m2 = <|z|^2>, m4 = <|z|^4>, r4 = <Re z^4> satisfy
 *   m2 = <|beta|^2> m2 + <|w|^2>                    -> m2 = (1/24)/(2/3) = 1/16,
 *   m4 = <|beta|^4> m4 + 4 <|beta|^2> m2 <|w|^2> + <|w|^4>
 *                                                   -> m4 = (1/288 + 7/2880)/(4/5) = 17/2304,
 *   r4 = <beta^4> r4 + <w^4>                        -> r4 = (-1/960)/(332/315) = -21/21248.
 * Then <v_x^2> = m2/2 = 1/32, <v_x^4> = (3 m4 + r4)/8, <v_x^2 v_y^2> = (m4 - r4)/8, and
 *   kurtosis_x = (3 m4 + r4)/(2 m2^2) = 128 (51/2304 - 21/21248) = 674/249 = 2.706827309236948. */
static void test_hand_computed_two_particles(void **state)
{
    (void)state;
    grains_model_params p = params(2, 0.0, 1, 1);
    grains_model_moments m;
    assert_int_equal(grains_model_moments_exact(&p, &m), 0);
    const double m2 = 1.0 / 16, m4 = 17.0 / 2304, r4 = -21.0 / 21248;
    print_message("N = 2, eta = 0: kurtosis %.16g (by hand 674/249 = %.16g)\n", m.kurtosis_x, 674.0 / 249.0);
    assert_true(fabs(m.kurtosis_x - 674.0 / 249.0) < 1e-13);
    assert_true(fabs(m.vx2 - m2 / 2) < 1e-15);
    assert_true(fabs(m.vx4 - (3 * m4 + r4) / 8) < 1e-15);
    assert_true(fabs(m.vx2vy2 - (m4 - r4) / 8) < 1e-15);
    /* S2 = 2|z_1|^2 is fixed by |z_1|^2: Var(S2)/<S2>^2 = m4/m2^2 - 1 = 17 * 256/2304 - 1 = 8/9 */
    assert_true(fabs(m.energy_rel_var - 8.0 / 9.0) < 1e-13);
    assert_true(grains_model_kurtosis_exact(&p) == m.kurtosis_x);
}

/* N -> infinity, q -> infinity (many small kicks between collisions, white noise):
 * per particle m2 = <|v|^2>, m4 = <|v|^4> obey (docs/model.md, "Limits")
 *   m2 = q / (2 (1 - eta^2))   (h dt = 1),
 *   (20 + 4 eta - 14 eta^2 - 2 eta^4) m4 = [4 (1 + eta)^2 (eta^2 - 2 eta + 2) + 40 (1 - eta^2)] m2^2,
 * and kurtosis_x = (3/2) m4/m2^2 (isotropic: the anisotropy of the kicks is
 * O(1/q)). At eta = 0.4: (3/2) 44.2624/19.3088 = 3.43851508... Finite N, q give
 * O(1/N + 1/q) corrections: N = 1e6, q = 1e4 agree to 1e-4. */
static void test_white_noise_limit(void **state)
{
    (void)state;
    const double etas[] = {0.0, 0.4, 0.8, 0.95};
    for (int k = 0; k < 4; ++k) {
        double e = etas[k];
        double limit = 1.5 * (4 * (1 + e) * (1 + e) * (e * e - 2 * e + 2) + 40 * (1 - e * e)) /
                       (20 + 4 * e - 14 * e * e - 2 * e * e * e * e);
        grains_model_params p = params(1000000, e, 20000, 1);
        grains_model_moments m;
        assert_int_equal(grains_model_moments_exact(&p, &m), 0);
        print_message("eta %.2f: white-noise kurtosis %.8f, N = 1e6, q = 1e4: %.8f\n", e, limit, m.kurtosis_x);
        assert_true(fabs(m.kurtosis_x - limit) < 1e-4 * limit);
        assert_true(fabs(m.vx2 - p.q / (2.0 * (1.0 - e * e)) / 2.0) < 1e-4 * m.vx2);
    }
    assert_true(fabs(1.5 * 44.2624 / 19.3088 - 3.4385150812064964) < 1e-12);
}

/* eta -> 1: the temperature diverges as 1/(1 - eta^2), the kicks become small
 * against the thermal speed, and the steady state becomes the Gaussian of the
 * elastic gas with the energy of 2(N - 1) quadratic degrees of freedom: the
 * kurtosis -> 3 exactly (a linear combination of Gaussians, CM removed, stays
 * Gaussian), Var(E)/<E>^2 -> 1/(N - 1), both with O(1 - eta) corrections. At
 * eta = 1 there is no steady state: the function says so (-1, NaN). So do the
 * hard-disk kernel (no closure) and H = 0 (the gas cools to rest). */
static void test_elastic_limit_and_no_steady_state(void **state)
{
    (void)state;
    const int64_t ns[] = {3, 10, 500};
    for (int k = 0; k < 3; ++k) {
        grains_model_params p = params(ns[k], 1.0 - 1e-6, 3, 2);
        grains_model_moments m;
        assert_int_equal(grains_model_moments_exact(&p, &m), 0);
        double rel_var = 1.0 / (double)(ns[k] - 1);
        print_message("N %lld, eta = 1 - 1e-6: kurtosis %.9f, Var E/E^2 %.9f (limit %.9f)\n", (long long)ns[k],
                      m.kurtosis_x, m.energy_rel_var, rel_var);
        assert_true(fabs(m.kurtosis_x - 3.0) < 1e-5);
        assert_true(fabs(m.energy_rel_var - rel_var) < 1e-5 * rel_var + 1e-9);
    }
    /* the approach is linear in 1 - eta: halving it halves the deviation (to O((1 - eta)^2)) */
    grains_model_params a = params(10, 0.999, 1, 1), b = params(10, 0.9995, 1, 1);
    double da = grains_model_kurtosis_exact(&a) - 3.0, db = grains_model_kurtosis_exact(&b) - 3.0;
    print_message("kurtosis - 3 at eta = 0.999: %.6g, at 0.9995: %.6g\n", da, db);
    assert_true(da > 0.0 && fabs(da / db - 2.0) < 0.05);

    grains_model_moments m;
    grains_model_params p = params(500, 1.0, 1, 1);
    assert_int_equal(grains_model_moments_exact(&p, &m), -1);
    assert_true(isnan(m.kurtosis_x) && isnan(m.vx2) && isnan(m.temperature));
    p = params(500, 0.4, 0, 1);
    assert_int_equal(grains_model_moments_exact(&p, &m), -1);
    assert_true(isnan(grains_model_kurtosis_exact(&p)));
    p = params(500, 0.4, 1, 1);
    p.kernel = GRAINS_MODEL_KERNEL_HARD_DISK;
    assert_int_equal(grains_model_moments_exact(&p, &m), -1);
    assert_true(isnan(m.kurtosis_x));
}

/* Scaling: a degree-k moment goes as (h dt)^(k/2), so the kurtosis does not
 * depend on h dt and <v_x^2> is proportional to it. The documented mean balance
 * T = q h dt (N-1)^2 / (4 N^2 (1 - eta^2)) holds when a step is short against the
 * relaxation (H = 1, C = 1 at N = 500: relative difference O(C (1-eta^2)/N)). */
static void test_scaling_and_mean_balance(void **state)
{
    (void)state;
    grains_model_params p = params(500, 0.4, 1, 1);
    grains_model_moments m1, m2;
    assert_int_equal(grains_model_moments_exact(&p, &m1), 0);
    p.h = 3.0;
    p.dt = 0.25;
    assert_int_equal(grains_model_moments_exact(&p, &m2), 0);
    assert_true(fabs(m2.kurtosis_x - m1.kurtosis_x) < 1e-12 * m1.kurtosis_x);
    assert_true(fabs(m2.vx2 - 0.75 * m1.vx2) < 1e-12 * m1.vx2);
    assert_true(fabs(m2.vx4 - 0.5625 * m1.vx4) < 1e-12 * m1.vx4);
    double n = 500, balance = p.q * 0.75 * (n - 1) * (n - 1) / (4 * n * n * (1 - 0.16));
    print_message("T exact %.8f, mean balance %.8f\n", m2.temperature, balance);
    assert_true(fabs(m2.temperature - balance) < 2e-3 * balance);
}

/* Round-off: the same maps (docs/model.md, steps 5-7) evaluated independently
 * in 40-digit arithmetic (sympy, from the symbolic derivation) give these
 * kurtoses; double precision must keep 13 digits up to N = 1e8, where the
 * per-event changes are 1e-8 of the moments (the code works with L - I, not L,
 * for that reason). */
static void test_precision_against_40_digits(void **state)
{
    (void)state;
    const struct { int64_t n, h, c; double kurtosis; } ref[] = {
        {500, 100, 1, 3.4430823245502575043},
        {1000000, 20000, 1, 3.4385381543789979544},
        {100000000, 1, 1, 3.9002479238814971969},
        {500, 1, 1000, 447.00737281143323545},
    };
    for (size_t k = 0; k < sizeof ref / sizeof *ref; ++k) {
        grains_model_params p = params(ref[k].n, 0.4, ref[k].h, ref[k].c);
        double got = grains_model_kurtosis_exact(&p);
        print_message("N %lld H %lld C %lld: %.17g (40 digits: %.17g)\n", (long long)ref[k].n, (long long)ref[k].h,
                      (long long)ref[k].c, got, ref[k].kurtosis);
        assert_true(fabs(got - ref[k].kurtosis) < 1e-13 * ref[k].kurtosis);
    }
}

/* One replica run; its kurtosis_x and temperature (sum2, sum4 of the pooled histogram). */
static void run_replica(const grains_model_params *p, uint64_t seed, double *kurtosis, double *temperature)
{
    grains_model_result res;
    memset(&res, 0, sizeof res);
    assert_int_equal(grains_model_run(p, seed, NAN, &res, NULL, NULL), 0);
    *kurtosis = grains_histogram_kurtosis(&res.hist);
    *temperature = res.temperature_sum / (double)res.samples;
    grains_histogram_free(&res.hist);
}

/* The model against the closure: K independent replicas at each point, the mean
 * of their kurtosis within 4 standard errors (the spread of the replicas over
 * sqrt(K)) of the exact value, and that error small enough that the test can
 * tell the finite-N value from the N -> infinity one where they differ. */
static void check_point(int64_t n, double eta, int64_t heatings, int64_t collisions, double measure, int replicas,
                        double max_rel_err)
{
    grains_model_params p = params(n, eta, heatings, collisions);
    p.equilibrate = 50.0 / (1.0 - eta * eta); /* relaxation: ~ 3/(1 - eta^2) collisions per particle */
    p.measure = measure;
    p.sample_every = 1;
    grains_model_moments exact;
    assert_int_equal(grains_model_moments_exact(&p, &exact), 0);
    double sk = 0, skk = 0, st = 0, stt = 0;
    for (int r = 0; r < replicas; ++r) {
        double k, t;
        run_replica(&p, grains_model_replica_seed(1234, r), &k, &t);
        sk += k;
        skk += k * k;
        st += t;
        stt += t * t;
    }
    double mk = sk / replicas, ek = sqrt((skk / replicas - mk * mk) / (replicas - 1));
    double mt = st / replicas, et = sqrt((stt / replicas - mt * mt) / (replicas - 1));
    print_message("N %4lld eta %.2f q %-6g: kurtosis %.4f +- %.4f (exact %.4f, %+.1f sigma); T %.5g +- %.2g (exact "
                  "%.5g)\n",
                  (long long)n, eta, p.q, mk, ek, exact.kurtosis_x, (mk - exact.kurtosis_x) / ek, mt, et,
                  exact.temperature);
    assert_true(fabs(mk - exact.kurtosis_x) < 4.0 * ek);
    assert_true(ek < max_rel_err * exact.kurtosis_x);
    assert_true(fabs(mt - exact.temperature) < 4.0 * et);
}

static void test_model_against_closure(void **state)
{
    (void)state;
    /* N = 20: the finite-N terms matter (q = 0.05: 7.42 against 8.06 at N -> infinity) */
    check_point(20, 0.4, 1, 10, 40000, 8, 0.01);
    check_point(20, 0.8, 2, 1, 40000, 8, 0.005);
    check_point(20, 0.4, 100, 1, 8000, 8, 0.01); /* 100 heatings a collision: costly */
    /* N = 100, near elastic (kurtosis close to 3) and strongly inelastic */
    check_point(100, 0.95, 2, 1, 10000, 8, 0.005);
    check_point(100, 0.0, 1, 10, 10000, 8, 0.01);
    /* N = 5 (q = 1: 3.52 against 3.67 at N -> infinity) */
    check_point(5, 0.4, 2, 1, 100000, 8, 0.01);
}

/* Kurtosis of exp(-|x|^alpha): Gamma(5/a) Gamma(1/a)/Gamma(3/a)^2. By hand:
 * alpha = 2: Gamma(5/2) Gamma(1/2)/Gamma(3/2)^2 = (3/4 pi)/(pi/4) = 3;
 * alpha = 1: Gamma(5) Gamma(1)/Gamma(3)^2 = 24/4 = 6;
 * alpha = 1/2: Gamma(10) Gamma(2)/Gamma(6)^2 = 362880/14400 = 25.2. */
static void test_stretched_kurtosis(void **state)
{
    (void)state;
    assert_true(fabs(grains_stretched_kurtosis(2.0) - 3.0) < 1e-13);
    assert_true(fabs(grains_stretched_kurtosis(1.0) - 6.0) < 1e-13);
    assert_true(fabs(grains_stretched_kurtosis(0.5) - 25.2) < 1e-12);
    assert_true(fabs(grains_stretched_kurtosis(1e4) - 1.8) < 1e-3);
    assert_true(fabs(grains_stretched_alpha_of_kurtosis(3.0) - 2.0) < 1e-12);
    assert_true(fabs(grains_stretched_alpha_of_kurtosis(6.0) - 1.0) < 1e-12);
    assert_true(fabs(grains_stretched_alpha_of_kurtosis(25.2) - 0.5) < 1e-12);
    for (double a = 0.1; a < 20; a *= 1.7)
        assert_true(fabs(grains_stretched_alpha_of_kurtosis(grains_stretched_kurtosis(a)) - a) < 1e-9 * a);
    assert_true(isnan(grains_stretched_alpha_of_kurtosis(1.8)));
    assert_true(isnan(grains_stretched_alpha_of_kurtosis(1.0)));
    assert_true(isnan(grains_stretched_alpha_of_kurtosis(NAN)));
    assert_true(isnan(grains_stretched_kurtosis(0.0)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_computed_two_particles),
        cmocka_unit_test(test_white_noise_limit),
        cmocka_unit_test(test_elastic_limit_and_no_steady_state),
        cmocka_unit_test(test_scaling_and_mean_balance),
        cmocka_unit_test(test_precision_against_40_digits),
        cmocka_unit_test(test_model_against_closure),
        cmocka_unit_test(test_stretched_kurtosis),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
