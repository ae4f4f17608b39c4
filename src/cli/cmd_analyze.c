/* grains analyze DIR [options]: argument parsing around grains_analyze_dir
 * (grains/analyze.h; docs/analysis.md describes every file and field). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "grains/config.h"
#include "grains/analyze.h"
#include "grains/util.h"
#include "grains/output.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: grains analyze DIR [--fit-min X] [--fit-max X] [--min-count N]\n"
            "                          [--cluster-threshold N] [--tables LIST] [--quiet]\n"
            "Reads DIR/data.h5; writes DIR/analysis.json and tables DIR/*.tsv.\n"
            "  --fit-min X, --fit-max X  fit range in v_x/sigma_x (default: the whole measured range)\n"
            "  --min-count N             least count of a bin used in the transform (default 10)\n"
            "  --cluster-threshold N     N_6r at or above which a particle counts as in a cluster (default 16)\n"
            "  --tables LIST             the tables to write: all (default), none, or names joined by commas of\n"
            "                            pdf, transform_positive, transform_folded, local_exponent, fit, profiles,\n"
            "                            n6r, free_flight, collision_loss, scaled (the scaled_* tables)\n"
            "  --quiet                   print nothing on success\n");
}

static int parse_double(const char *opt, const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end != '\0' || !isfinite(v) || !grains_is_decimal_number(text)) {
        grains_print_line(stderr, "grains analyze: %s: '%s' is not a number", opt, text);
        return -1;
    }
    *out = v;
    return 0;
}

/* Returns 0 to continue, 1 for --help (exit 0), 2 for bad input. */
static int parse_args(int argc, char **argv, const char **dir, grains_analyze_options *o, int *quiet)
{
    *o = grains_analyze_defaults();
    *dir = NULL;
    *quiet = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 1;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            *quiet = 1;
        } else if (!strcmp(a, "--tables")) {
            const char *value = grains_cli_value("analyze", argc, argv, &i);
            char err[256];
            if (!value) return 2;
            if (grains_analyze_tables_parse(value, &o->skip_tables, err, sizeof err) != 0) {
                fprintf(stderr, "grains analyze: --%s\n", err);
                return 2;
            }
        } else if (!strcmp(a, "--fit-min") || !strcmp(a, "--fit-max") || !strcmp(a, "--min-count") ||
                   !strcmp(a, "--cluster-threshold")) {
            const char *value = grains_cli_value("analyze", argc, argv, &i);
            double v;
            if (!value || parse_double(a, value, &v) != 0) return 2;
            if (!strcmp(a, "--fit-min")) o->fit_min = v;
            else if (!strcmp(a, "--fit-max")) o->fit_max = v;
            else if (!strcmp(a, "--min-count")) {
                if (v < 1.0 || v != floor(v) || v > 1e15) {
                    grains_print_line(stderr, "grains analyze: --min-count must be a positive integer");
                    return 2;
                }
                o->min_count = (uint64_t)v;
            } else {
                if (!(v > 0.0 && v <= GRAINS_ANALYZE_MAX_CLUSTER_THRESHOLD)) {
                    grains_print_line(stderr, "grains analyze: --cluster-threshold must be a number in (0, %g]",
                            (double)GRAINS_ANALYZE_MAX_CLUSTER_THRESHOLD);
                    return 2;
                }
                o->cluster_threshold = v;
            }
        } else if (a[0] == '-' && a[1] != '\0') {
            grains_print_line(stderr, "grains analyze: unknown option '%s'", a);
            return 2;
        } else if (*dir) {
            grains_print_line(stderr, "grains analyze: one DIR expected, got '%s' and '%s'", *dir, a);
            return 2;
        } else {
            *dir = a;
        }
    }
    if (!*dir) {
        grains_print_line(stderr, "grains analyze: missing DIR (usage: grains analyze DIR [options])");
        return 2;
    }
    if (o->fit_min < 0.0 || !(o->fit_max > o->fit_min)) {
        grains_print_line(stderr, "grains analyze: need 0 <= --fit-min < --fit-max");
        return 2;
    }
    return 0;
}

int grains_cmd_analyze(int argc, char **argv)
{
    const char *dir;
    grains_analyze_options o;
    int quiet;
    int prc = parse_args(argc, argv, &dir, &o, &quiet);
    if (prc == 1) return 0;
    if (prc != 0) return 2;

    char err[GRAINS_ERR_LEN] = "";
    grains_analyze_summary s;
    int rc = grains_analyze_dir(dir, &o, &s, err, sizeof err);
    if (rc != 0) {
        grains_print_line(stderr, "grains analyze: %s", err);
        return rc == 2 ? 2 : 1;
    }
    if (s.energy_ratio > GRAINS_ANALYZE_MIXING_RATIO)
        grains_print_line(stderr, "grains analyze: warning: the energy changed by a factor %.3g in the measurement: the velocity "
                "histogram mixes temperatures (a cooling gas); analysis.json's \"scaled\" is the distribution of "
                "v / sqrt(T(t))", s.energy_ratio);
    if (quiet) return 0;
    printf("grains analyze: %s/analysis.json\n", dir);
    if (s.have_fit)
        printf("  sigma_x = %.6g, kurtosis_x = %.4g, alpha = %.3f +- %.3f (%s)\n", s.sigma_x, s.kurtosis_x, s.alpha,
               s.alpha_err, s.one_exponent_enough ? "one exponent is enough" : "two regimes");
    if (s.have_two && !s.one_exponent_enough)
        printf("  alpha_1 = %.3f +- %.3f, alpha_2 = %.3f +- %.3f, v_c/sigma_x = %.3f +- %.3f\n", s.alpha_1,
               s.alpha_1_err, s.alpha_2, s.alpha_2_err, s.v_c, s.v_c_err);
    if (s.second_crossover)
        printf("  second crossover at v/sigma_x = %.3f: alpha_3 = %.3f +- %.3f\n", s.v_c2, s.alpha_3,
               s.alpha_3_err);
    if (s.have_cluster)
        printf("  cluster: %s (largest cluster %.3f of the disks, N_6r >= %g: %.3f)\n", s.cluster_class,
               s.largest_fraction, o.cluster_threshold, s.dense_fraction);
    return 0;
}
