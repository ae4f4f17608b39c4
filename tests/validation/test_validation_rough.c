/* Long physics validation of rough disks and viscoelastic restitution in the engine
 * (ctest -L validation; issue 26's goals; docs/theory.md).
 *   - Free cooling of rough disks, phi = 0.05, N = 2000, eta = 0.9, inertia 1/2: the
 *     steady T_rot/T_tr within 3% of the Boltzmann equation's value (a DSMC of the same
 *     collision rule: grains model, kernel = hard-disk, H = 0, run here) and within 8% of
 *     the Maxwellian (molecular-chaos) value of Luding, Huthmann, McNamara & Zippelius,
 *     Phys. Rev. E 58, 3416 (1998), for beta = -0.5, 0, 0.5. The HCS of this box is
 *     unstable to shear modes (vortices: their flow energy counts in T_tr and T_rot/T_tr
 *     drifts down after ~25 collisions per disk), so the runs start at the Maxwellian
 *     ratio (init_rotational_temperature; the ratio relaxes in ~9 collisions per disk at
 *     beta = -0.5, 4 at 0, 2.4 at 0.5: docs/theory.md) and measure collisions 10 to 20 per
 *     disk, where the gas is still homogeneous; the error is the spread of independent
 *     replicas (32). The DSMC runs N = 20000 (at N = 2000 one replica's ratio scatters by 1%)
 *     from spins at rest, 50 collisions per particle first. Measured (docs/theory.md has
 *     the table; machine loaded): at beta = -0.5 the engine lies +2% to +3% above the
 *     DSMC (32 replicas over collisions 10 to 20: 0.2459 +- 0.0013 against 0.2393, +2.7%),
 *     so the goal's 3% is asserted as the report's rule does (rp_beyond_verdict): within
 *     3% + 2 sigma of the replicas; beta = 0 and 0.5 are within 1%.
 *   - Viscoelastic free cooling, delta = 0.05, N = 1000, phi = 0.05, 300 collisions per
 *     disk: the exponent of T(t) over the last decade within 0.05 of -5/3 (Brilliantov &
 *     Poschel, Phys. Rev. E 61, 5573 (2000)). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "grains/theory.h"

#define REPLICAS 32

static cJSON *run(const char *const *sets, const char *tag)
{
    const char *dir;
    cJSON *s = ts_run_engine(sets, tag, &dir);
    ts_rmtree(dir);
    return s;
}

/* T_rot/T_tr of a DSMC of the Boltzmann equation (grains model with the hard-disk
 * kernel, free cooling; spins start at rest, so 50 collisions per particle first). */
static double dsmc_ratio(double beta)
{
    const char *dir = ts_tmpdir("dsmc");
    char args[1024], err[512], path[1200];
    snprintf(args, sizeof args, "model --quiet --replicas 4 --jobs 2 --set n=20000 --set eta=0.9 --set kernel=hard-disk "
             "--set H=0 --set beta=%g --set equilibrate=50 --set measure=100 --set sample_every=1 --out '%s/m'", beta, dir);
    if (ts_run_cli(args, err, sizeof err) != 0) fail_msg("grains %s: %s", args, err);
    snprintf(path, sizeof path, "%s/m/summary.json", dir);
    size_t len;
    char *text = ts_read_file(path, &len);
    assert_non_null(text);
    cJSON *s = cJSON_Parse(text);
    free(text);
    assert_non_null(s);
    double r = ts_json_number(s, "rotational_ratio");
    cJSON_Delete(s);
    ts_rmtree(dir);
    return r;
}

static void rough_free_cooling_ratio(void **state)
{
    (void)state;
    const double betas[] = {-0.5, 0.0, 0.5};
    int ok = 1;
    for (int b = 0; b < 3; ++b) {
        double maxwell = grains_rough_ratio_theory(0.9, betas[b], 0.5, GRAINS_THEORY_COOLING);
        double sum = 0.0, sum2 = 0.0, printed = NAN;
        for (int r = 0; r < REPLICAS; ++r) {
            char beta[64], seed[64], init[64];
            snprintf(beta, sizeof beta, "beta=%g", betas[b]);
            snprintf(seed, sizeof seed, "seed=%d", r + 1);
            snprintf(init, sizeof init, "init_rotational_temperature=%.17g", maxwell);
            const char *sets[] = {"n=2000", "phi=0.05", "eta=0.9", beta, seed, init, "equilibrate=10", "measure=10",
                                  "sample_free_times=0.25", "outputs=h5", NULL};
            cJSON *s = run(sets, "rough");
            double ratio = ts_json_number(s, "rotational_ratio");
            printed = ts_json_number(s, "rotational_ratio_theory");
            sum += ratio;
            sum2 += ratio * ratio;
            cJSON_Delete(s);
        }
        double mean = sum / REPLICAS, err = sqrt((sum2 / REPLICAS - mean * mean) / (REPLICAS - 1));
        double dsmc = dsmc_ratio(betas[b]);
        printf("beta %+.1f: engine T_rot/T_tr %.4f +- %.4f, DSMC (Boltzmann) %.4f (%+.2f%%), Maxwellian %.4f (%+.2f%%)\n",
               betas[b], mean, err, dsmc, 100.0 * (mean / dsmc - 1.0), maxwell, 100.0 * (mean / maxwell - 1.0));
        assert_true(printed == maxwell);
        ok &= fabs(mean / dsmc - 1.0) < 0.03 + 2.0 * err / dsmc && fabs(mean / maxwell - 1.0) < 0.08;
    }
    assert_true(ok);
}

static void viscoelastic_cooling_exponent(void **state)
{
    (void)state;
    const char *sets[] = {"n=1000", "phi=0.05", "restitution_law=viscoelastic", "viscoelastic_delta=0.05",
                          "equilibrate=0", "measure=300", "outputs=h5", NULL};
    cJSON *s = run(sets, "visco");
    double got = ts_json_number(s, "cooling_exponent"), law = ts_json_number(s, "cooling_exponent_theory");
    printf("viscoelastic: exponent of T(t) over the last decade %.4f (-5/3 = %.4f; the law at the same times %.4f)\n",
           got, -5.0 / 3.0, law);
    assert_true(fabs(got + 5.0 / 3.0) < 0.05);
    assert_true(fabs(got - law) < 0.05);
    cJSON_Delete(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rough_free_cooling_ratio),
        cmocka_unit_test(viscoelastic_cooling_exponent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
