/* Two species against kinetic theory (ctest -L validation; docs/engine.md, "Mixtures").
 * - Free cooling, phi = 0.05, N = 2000, eta = 0.9, mass2 = 4, size2 = 1, equal numbers:
 *   T1/T2 (the mean over samples of the species' ratio) within 3% of the Boltzmann
 *   equation's own value, a DSMC of the same collisions (`grains model`, hard-disk
 *   kernel, docs/model.md), and within 8% of Garzo & Dufty's Maxwellian theory (Phys.
 *   Rev. E 60, 5706 (1999); theory.h). The homogeneous cooling state of a periodic box of
 *   16 mean free paths is unstable to shear (Goldhirsch & Zanetti, PRL 70, 1619 (1993)):
 *   a shear flow adds m_s u^2 to each species' temperature and lowers T1/T2 (0.83 after
 *   50 collisions per disk), so the measurement is the window 10 ... 30 collisions per
 *   disk, 8 independent replicas, the error from their spread.
 * - Uniform white-noise heating with kicks equal in velocity and in momentum (Barrat &
 *   Trizac, Granular Matter 4, 57 (2002)): T1/T2 within 8% of their Maxwellian theory.
 * - An elastic mixture (mass2 = 4, size2 = 2) ends with T1 = T2 (equipartition). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>

#include "grains/run.h"

static cJSON *run(const char *const *sets)
{
    const char *dir;
    cJSON *s = ts_run_engine(sets, "validation-mixture", &dir);
    ts_rmtree(dir);
    return s;
}

static void free_cooling_ratio(void **state)
{
    (void)state;
    enum { REPLICAS = 8 };
    double sum = 0.0, sum2 = 0.0, theory = NAN;
    for (int k = 0; k < REPLICAS; ++k) {
        char seed[32];
        snprintf(seed, sizeof seed, "seed=%d", k + 1);
        const char *sets[] = {"n=2000", "n2=1000", "mass2=4", "size2=1", "phi=0.05", "eta=0.9", "equilibrate=10",
                              "measure=20", "outputs=h5", seed, NULL};
        cJSON *s = run(sets);
        double r = ts_json_number(s, "temperature_ratio");
        theory = ts_json_number(s, "temperature_ratio_theory");
        sum += r;
        sum2 += r * r;
        cJSON_Delete(s);
    }
    double mean = sum / REPLICAS, err = sqrt((sum2 / REPLICAS - mean * mean) / (REPLICAS - 1));
    /* the DSMC of the same collision rule (the Boltzmann equation's value) */
    const char *dir = ts_tmpdir("validation-mixture-dsmc");
    char cmd[1024], msg[1024];
    snprintf(cmd, sizeof cmd, "model --quiet --set n=2000 --set eta=0.9 --set H=0 --set kernel=hard-disk "
             "--set n2=1000 --set mass2=4 --set equilibrate=30 --set measure=60 --set sample_every=1 "
             "--replicas 4 --force --out '%s'", dir);
    assert_int_equal(ts_run_cli(cmd, msg, sizeof msg), 0);
    cJSON *m = ts_read_json(dir, "summary.json");
    assert_non_null(m);
    double dsmc = ts_json_number(m, "temperature_ratio"), dsmc_err = ts_json_number(m, "temperature_ratio_err");
    cJSON_Delete(m);
    ts_rmtree(dir);
    printf("mixture free cooling T1/T2: EDMD %.4f +- %.4f (%d replicas), DSMC %.4f +- %.4f (%+.1f%%), "
           "Garzo-Dufty %.4f (%+.1f%%)\n", mean, err, REPLICAS, dsmc, dsmc_err, 100.0 * (mean / dsmc - 1.0), theory,
           100.0 * (mean / theory - 1.0));
    assert_true(fabs(mean / dsmc - 1.0) < 0.03);
    assert_true(fabs(mean / theory - 1.0) < 0.08);
    assert_true(mean < 0.95); /* unequal temperatures: the heavy species is the hotter */
}

static void driven_ratio(void **state)
{
    (void)state;
    const char *kicks[] = {"kicks=velocity", "kicks=momentum"};
    double r[2];
    for (int k = 0; k < 2; ++k) {
        const char *sets[] = {"n=2000", "n2=1000", "mass2=4", "phi=0.05", "eta=0.9", "drive=uniform", kicks[k],
                              "equilibrate=20", "measure=50", "outputs=h5", NULL};
        cJSON *s = run(sets);
        r[k] = ts_json_number(s, "temperature_ratio");
        double err = ts_json_number(s, "temperature_ratio_err"), theory = ts_json_number(s, "temperature_ratio_theory");
        printf("mixture uniform drive, %s: T1/T2 = %.4f +- %.4f, Barrat-Trizac %.4f (%+.1f%%)\n", kicks[k], r[k], err,
               theory, 100.0 * (r[k] / theory - 1.0));
        assert_true(fabs(r[k] / theory - 1.0) < 0.08);
        cJSON_Delete(s);
    }
    assert_true(r[1] - r[0] > 0.15); /* the two heatings give different ratios (0.76 and 1.02) */
}

static void elastic_equipartition(void **state)
{
    (void)state;
    const char *sets[] = {"n=2000", "n2=1000", "mass2=4", "size2=2", "phi=0.1", "eta=1", "equilibrate=20",
                          "measure=100", "outputs=h5", NULL};
    cJSON *s = run(sets);
    double r = ts_json_number(s, "temperature_ratio"), err = ts_json_number(s, "temperature_ratio_err");
    printf("elastic mixture (mass2 = 4, size2 = 2): T1/T2 = %.4f +- %.4f, theory %.4f\n", r, err,
           ts_json_number(s, "temperature_ratio_theory"));
    assert_true(fabs(r - 1.0) < fmax(4.0 * err, 0.005));
    assert_true(fabs(ts_json_number(s, "temperature_ratio_theory") - 1.0) < 1e-9);
    cJSON_Delete(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(free_cooling_ratio),
        cmocka_unit_test(driven_ratio),
        cmocka_unit_test(elastic_equipartition),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
