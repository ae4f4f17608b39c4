/* The speed distribution P(c), c = |v| / sqrt(2 T(t)) (data.h5 velocity/speed_histogram,
 * grains analyze's speed.tsv):
 *   - its a2 (the moments of the values entered) is the run's summary.json a2 (the same
 *     values, the same factor (N + 1) / N), and P(c) integrates to the fraction of values
 *     in the bins;
 *   - the elastic gas (no drive, eta = 1: a Maxwellian, exactly, in equilibrium) gives
 *     |a2| within 4 errors of 0 and P(c) against 2 c exp(-c^2) with chi^2 per bin below 3 (1.9 measured: the inefficiency is the kurtosis's, not each bin's)
 *     (errors with the statistical inefficiency); the Sonine column is the Maxwellian
 *     times 1 + a2 S2(c^2). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/analyze.h"
#include "grains/config.h"

typedef struct speed_rows {
    double chi2, integral, sonine_off;
    int bins;
} speed_rows;

static speed_rows read_speed(const char *dir, double a2)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/speed.tsv", dir);
    char *text = ts_read_file(path, NULL);
    assert_non_null(text);
    speed_rows r = {0};
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '#') continue;
        double lo, hi, c, count, p, err, maxwell, sonine;
        assert_int_equal(sscanf(line, "%lf %lf %lf %lf %lf %lf %lf %lf", &lo, &hi, &c, &count, &p, &err, &maxwell,
                                &sonine), 8);
        r.integral += p * (hi - lo);
        double x = c * c, want = maxwell * (1.0 + a2 * (0.5 * x * x - 2.0 * x + 1.0));
        r.sonine_off = fmax(r.sonine_off, fabs(sonine - want));
        if (count >= 20) r.chi2 += (p - maxwell) * (p - maxwell) / (err * err), r.bins++;
    }
    free(text);
    return r;
}

static void speed_of_runs(void **state)
{
    (void)state;
    const char *heated[] = {"drive=uniform", "n=300", "eta=0.5", "measure=40", "equilibrate=10", NULL};
    const char *elastic[] = {"eta=1", "n=300", "measure=60", "equilibrate=10", NULL};
    const char *const *sets[] = {heated, elastic};
    for (int k = 0; k < 2; ++k) {
        const char *dir;
        cJSON *s = ts_run_engine(sets[k], "speed", &dir);
        char err[GRAINS_ERR_LEN];
        assert_int_equal(grains_analyze_dir(dir, NULL, NULL, err, sizeof err), 0);
        cJSON *an = ts_read_json(dir, "analysis.json");
        assert_non_null(an);
        double a2 = ts_json_number(an, "speed.a2"), a2_run = ts_json_number(s, "a2"), a2_err = ts_json_number(s, "a2_err");
        speed_rows r = read_speed(dir, a2);
        print_message("%s: a2 %.6f (summary %.6f +- %.6f), integral %.6f, chi2 %.1f over %d bins\n",
                      k ? "elastic" : "heated", a2, a2_run, a2_err, r.integral, r.chi2, r.bins);
        if (!(fabs(a2 - a2_run) < 1e-9 * fmax(1.0, fabs(a2_run)))) fail_msg("a2 %.12g, summary's %.12g", a2, a2_run);
        double beyond = ts_json_number(an, "speed.beyond"), values = ts_json_number(an, "speed.values");
        assert_true(fabs(r.integral - (1.0 - beyond / values)) < 1e-6);
        assert_true(r.sonine_off < 1e-8);
        if (k == 1) {
            if (!(fabs(a2) < 4.0 * a2_err)) fail_msg("elastic gas: a2 = %g +- %g", a2, a2_err);
            if (!(r.chi2 < 3.0 * r.bins)) fail_msg("elastic gas: chi2 %g over %d bins against the Maxwellian", r.chi2, r.bins);
        }
        cJSON_Delete(an);
        cJSON_Delete(s);
        ts_rmtree(dir);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(speed_of_runs)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
