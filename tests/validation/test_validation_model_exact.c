/* Long validation of the exact model moments (ctest -L validation; not in the
 * default suite): the paper's model figures, N = 500 (fig. diff_f: eta = 0.4 at
 * the seven q = 50 ... 5e-4, H and C as in the paper; fig. diffeta: q = 0.025,
 * H = 1, C = 20, eta = 0.9 ... 0.1), each point as 8 independent replicas. The
 * mean kurtosis_x of the replicas must lie within 4 standard errors (spread of
 * the replicas / sqrt(8); the samples within a replica are correlated and never
 * counted as independent) of grains_model_kurtosis_exact (docs/model.md), and
 * likewise the temperature at the sampling times. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "grains/model.h"

#define REPLICAS 8

static void check_point(double eta, int64_t heatings, int64_t collisions, double measure)
{
    grains_model_params p;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err), 0);
    p.n = 500;
    p.eta = eta;
    p.heatings = heatings;
    p.collisions = collisions;
    p.equilibrate = 200;
    p.measure = measure;
    p.sample_every = 1;
    if (grains_model_resolve(&p, err, sizeof err) != 0) fail_msg("%s", err);
    grains_model_moments exact;
    assert_int_equal(grains_model_moments_exact(&p, &exact), 0);
    double sk = 0, skk = 0, st = 0, stt = 0;
    for (int r = 0; r < REPLICAS; ++r) {
        grains_model_result res;
        memset(&res, 0, sizeof res);
        assert_int_equal(grains_model_run(&p, grains_model_replica_seed(77, r), NAN, &res, NULL, NULL), 0);
        double k = grains_histogram_kurtosis(&res.hist), t = res.temperature_sum / (double)res.samples;
        grains_histogram_free(&res.hist);
        sk += k;
        skk += k * k;
        st += t;
        stt += t * t;
    }
    double mk = sk / REPLICAS, ek = sqrt((skk / REPLICAS - mk * mk) / (REPLICAS - 1));
    double mt = st / REPLICAS, et = sqrt((stt / REPLICAS - mt * mt) / (REPLICAS - 1));
    print_message("eta %.1f q %-7g: kurtosis %.4f +- %.4f exact %.4f (%+.1f sigma); T %.6g +- %.2g exact %.6g\n", eta,
                  p.q, mk, ek, exact.kurtosis_x, (mk - exact.kurtosis_x) / ek, mt, et, exact.temperature);
    assert_true(fabs(mk - exact.kurtosis_x) < 4.0 * ek);
    assert_true(ek < 0.03 * exact.kurtosis_x);
    assert_true(fabs(mt - exact.temperature) < 4.0 * et);
}

static void diff_f(void **state)
{
    (void)state;
    check_point(0.4, 100, 1, 2000);
    check_point(0.4, 10, 1, 5000);
    check_point(0.4, 2, 1, 20000);
    check_point(0.4, 1, 1, 20000);
    check_point(0.4, 1, 10, 20000);
    check_point(0.4, 1, 100, 20000);
    check_point(0.4, 1, 1000, 20000);
}

static void diffeta(void **state)
{
    (void)state;
    const double etas[] = {0.9, 0.7, 0.5, 0.3, 0.1};
    for (int k = 0; k < 5; ++k) check_point(etas[k], 1, 20, 20000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(diff_f),
        cmocka_unit_test(diffeta),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
