/* Self-diffusion of the white-noise heated gas at low density against Enskog's
 * (include/grains/theory.h: D = D_E 2 / (1 + eta), D_E = T / omega in 2D, Gass 1971;
 * Garzo & Montanero, Physica A 313, 336 (2002) for the heated state) at the measured
 * temperature: N = 1000, phi = 0.02, 400 collisions per disk, eta = 0.9 and 0.5. D from
 * the long-time slope of the MSD (msd.h) with its error from the segments; agreement
 * within 4% (the first Sonine approximation leaves out a2 corrections of order a2/16
 * and the velocity correlations of a finite density) plus 3 errors. Measured on the
 * day: D / D_E = 1.007 +- 0.010 (eta = 0.9), 1.028 +- 0.009 (eta = 0.5). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>

static void against_enskog(const char *eta)
{
    char set_eta[64];
    snprintf(set_eta, sizeof set_eta, "eta=%s", eta);
    const char *sets[] = {"drive=uniform", "n=1000", "phi=0.02", "measure=400", set_eta, NULL};
    const char *dir;
    cJSON *s = ts_run_engine(sets, "validation_self_diffusion", &dir);
    double d = ts_json_number(s, "self_diffusion"), err = ts_json_number(s, "self_diffusion_err");
    double de = ts_json_number(s, "self_diffusion_enskog");
    printf("eta = %s: D = %.5f +- %.5f, Enskog %.5f, ratio %.4f +- %.4f (%g segments)\n", eta, d, err, de, d / de,
           err / de, ts_json_number(s, "self_diffusion_segments"));
    if (!(fabs(d / de - 1.0) < 0.04 + 3.0 * err / de)) fail_msg("D / D_E = %g +- %g", d / de, err / de);
    cJSON_Delete(s);
    ts_rmtree(dir);
}

static void eta_09(void **state)
{
    (void)state;
    against_enskog("0.9");
}

static void eta_05(void **state)
{
    (void)state;
    against_enskog("0.5");
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(eta_09), cmocka_unit_test(eta_05)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
