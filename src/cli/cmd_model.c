/* grains model [FILE] [--set name=value ...] --out DIR [--quiet] [--replicas K] [--jobs J]:
 * argument parsing around grains_model_execute (grains/model.h; docs/model.md). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "grains/config.h"
#include "grains/model.h"
#include "grains/util.h"
#include "grains/output.h"

#define BAD_INPUT 2
#define FAILURE 1

static void usage(FILE *f)
{
    fprintf(f,
            "usage: grains model [FILE] [--set name=value ...] --out DIR [--force] [--quiet]\n"
            "                    [--replicas K] [--jobs J]\n"
            "The mean-field model of van Zon & MacKintosh: C random collisions and H random\n"
            "heatings per step, centre-of-mass velocity removed (q = H/2C).\n"
            "  FILE          'name = value' lines\n"
            "  --set n=v     override one parameter (repeatable)\n"
            "  --out DIR     write DIR/summary.json and DIR/data.h5\n"
            "  --force       replace the run DIR holds (without it, such a DIR is refused, status 2)\n"
            "  --replicas K  independent replicas, histograms summed (default 1)\n"
            "  --jobs J      processes running replicas at once (default: online cores)\n"
            "  --quiet       no progress line\n"
            "parameters:\n");
    grains_params_print_help(grains_model_param_table, f);
}

static int parse_count(const char *opt, const char *text, long max, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end != '\0' || v < 1 || v > max || !grains_is_decimal_number(text)) {
        grains_print_line(stderr, "grains model: %s: '%s' is not an integer in [1, %ld]", opt, text, max);
        return -1;
    }
    *out = v;
    return 0;
}

int grains_cmd_model(int argc, char **argv)
{
    grains_model_params p;
    char err[GRAINS_ERR_LEN];
    if (grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains model: %s", err);
        return FAILURE;
    }
    const char *file = NULL, *out = NULL;
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    if (!sets) return FAILURE;
    size_t nsets = 0;
    int quiet = 0, force = 0;
    long replicas = 1, jobs = sysconf(_SC_NPROCESSORS_ONLN);
    if (jobs < 1) jobs = 1;
    int rc = BAD_INPUT;
    for (int a = 1; a < argc; ++a) {
        const char *arg = argv[a];
        const char *value = NULL;
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
            usage(stdout);
            free(sets);
            return 0;
        } else if (!strcmp(arg, "--quiet") || !strcmp(arg, "-q")) {
            quiet = 1;
        } else if (!strcmp(arg, "--force")) {
            force = 1;
        } else if (!strncmp(arg, "--set", 5) || !strncmp(arg, "--out", 5) ||
                   !strncmp(arg, "--replicas", 10) || !strncmp(arg, "--jobs", 6)) {
            const char *eq = strchr(arg, '=');
            size_t namelen = eq ? (size_t)(eq - arg) : strlen(arg);
            if (eq) value = eq + 1;
            else if (!(value = grains_cli_value("model", argc, argv, &a))) goto done;
            if (namelen == 5 && !strncmp(arg, "--set", 5)) sets[nsets++] = value;
            else if (namelen == 5 && !strncmp(arg, "--out", 5)) out = value;
            else if (namelen == 10 && !strncmp(arg, "--replicas", 10)) {
                if (parse_count("--replicas", value, 1000000, &replicas) != 0) goto done;
            } else if (namelen == 6 && !strncmp(arg, "--jobs", 6)) {
                if (parse_count("--jobs", value, 4096, &jobs) != 0) goto done;
            } else {
                grains_print_line(stderr, "grains model: unknown option '%s'", arg);
                goto done;
            }
        } else if (arg[0] == '-' && arg[1] != '\0') {
            grains_print_line(stderr, "grains model: unknown option '%s' (see grains model --help)", arg);
            goto done;
        } else if (!file) {
            file = arg;
        } else {
            grains_print_line(stderr, "grains model: more than one parameter file ('%s', '%s')", file, arg);
            goto done;
        }
    }
    if (file && grains_params_load_file(grains_model_param_table, &p, file, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains model: %s", err);
        goto done;
    }
    for (size_t k = 0; k < nsets; ++k) {
        if (grains_params_set(grains_model_param_table, &p, sets[k], err, sizeof err) != 0) {
            grains_print_line(stderr, "grains model: %s", err);
            goto done;
        }
    }
    if (grains_model_resolve(&p, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains model: %s", err);
        goto done;
    }
    if (!out) {
        grains_print_line(stderr, "grains model: --out DIR is required");
        goto done;
    }
    if (grains_output_check_dir(out, 0, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains model: --out %s", err);
        goto done;
    }
    grains_model_exec_options exec = {.replicas = replicas, .jobs = jobs, .force = force,
                                      .progress = !quiet && isatty(STDERR_FILENO)};
    rc = grains_model_execute(&p, out, &exec, err, sizeof err);
    if (rc != 0) {
        grains_print_line(stderr, "grains model: %s", err);
        rc = rc == BAD_INPUT ? BAD_INPUT : FAILURE;
    }
done:
    free(sets);
    return rc;
}
