/* grains run [FILE] [--set name=value ...] --out DIR [--quiet] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "grains/config.h"
#include "grains/drivers.h"
#include "grains/util.h"
#include "grains/output.h"
#include "grains/run.h"

static void run_usage(FILE *f)
{
    fprintf(f, "usage: grains run [FILE] [--set name=value ...] --out DIR [--force] [--quiet] [--checkpoint-every T]\n"
               "FILE holds 'name = value' lines ('#' comments, [section] headers ignored);\n"
               "--set overrides. Writes DIR/summary.json and DIR/data.h5.\n"
               "--checkpoint-every T: a checkpoint every T wall-clock seconds (DIR/checkpoint-0.h5 and -1.h5\n"
               "in turn); SIGINT or SIGTERM always writes one and exits with status 3. Continue with\n"
               "'grains resume DIR'.\n"
               "--force: replace the run DIR holds (without it, such a DIR is refused with status 2).\n"
               "parameters:\n");
    grains_params_print_help(grains_run_param_table, f);
    fprintf(f, "drives (f: components uniform on [-1/2, 1/2]):\n");
    grains_drives_print_help(f);
}

static int parse_option_number(const char *name, const char *value, grains_run_options *opt)
{
    char *end;
    double x = strtod(value, &end);
    if (*value == '\0' || *end != '\0' || !(x >= 0.0) || x > 1e18 || !grains_is_decimal_number(value)) {
        grains_print_line(stderr, "grains: %s: '%s' is not a non-negative number", name, value);
        return -1;
    }
    if (!strcmp(name, "--checkpoint-every")) opt->checkpoint_every = x;
    else opt->stop_after_events = (uint64_t)x;
    return 0;
}

int grains_cmd_run(int argc, char **argv)
{
    grains_run_params p;
    grains_run_params_defaults(&p);
    grains_run_options opt = {0};
    const char *out = NULL, *file = NULL;
    char err[GRAINS_ERR_LEN];
    /* the file first, so that --set overrides it wherever it stands */
    for (int k = 1; k < argc; ++k) {
        if (!strcmp(argv[k], "--set") || !strcmp(argv[k], "--out") || !strcmp(argv[k], "--checkpoint-every") ||
            !strcmp(argv[k], "--stop-after-events")) {
            if (!grains_cli_value("run", argc, argv, &k)) return 2;
            continue;
        }
        if (!strcmp(argv[k], "--help") || !strcmp(argv[k], "-h")) { run_usage(stdout); return 0; }
        if (!strcmp(argv[k], "--quiet") || !strcmp(argv[k], "--force")) continue;
        if (argv[k][0] == '-') {
            grains_print_line(stderr, "grains run: unknown option '%s'", argv[k]);
            return 2;
        }
        if (file) {
            grains_print_line(stderr, "grains run: more than one parameter file ('%s', '%s')", file, argv[k]);
            return 2;
        }
        file = argv[k];
    }
    if (file && grains_params_load_file(grains_run_param_table, &p, file, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains run: %s", err);
        return 2;
    }
    for (int k = 1; k < argc; ++k) {
        if (!strcmp(argv[k], "--quiet")) { opt.quiet = 1; continue; }
        if (!strcmp(argv[k], "--force")) { opt.force = 1; continue; }
        if (!strcmp(argv[k], "--set") || !strcmp(argv[k], "--out") || !strcmp(argv[k], "--checkpoint-every") ||
            !strcmp(argv[k], "--stop-after-events")) {
            const char *name = argv[k], *value = grains_cli_value("run", argc, argv, &k);
            if (!value) return 2;
            if (!strcmp(name, "--out")) out = value;
            else if (!strcmp(name, "--checkpoint-every") || !strcmp(name, "--stop-after-events")) {
                if (parse_option_number(name, value, &opt) != 0) return 2;
            }
            else if (grains_params_set(grains_run_param_table, &p, value, err, sizeof err) != 0) {
                grains_print_line(stderr, "grains run: %s", err);
                return 2;
            }
        }
    }
    if (!out) {
        grains_print_line(stderr, "grains run: --out DIR is required");
        return 2;
    }
    if (grains_output_check_dir(out, 0, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains run: --out %s", err);
        return 2;
    }
    if (grains_run_params_resolve(&p, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains run: %s", err);
        return 2;
    }
    int rc = grains_run_execute(&p, out, &opt, err, sizeof err);
    if (rc != 0) grains_print_line(stderr, "grains run: %s", err);
    return rc;
}

/* grains resume DIR [--quiet] [--checkpoint-every T] */
int grains_cmd_resume(int argc, char **argv)
{
    grains_run_options opt = {0};
    const char *dir = NULL;
    for (int k = 1; k < argc; ++k) {
        if (!strcmp(argv[k], "--help") || !strcmp(argv[k], "-h")) {
            printf("usage: grains resume DIR [--quiet] [--checkpoint-every T]\n"
                   "Continues the run in DIR from its newest checkpoint; the result is bit-identical\n"
                   "to an uninterrupted run (wall-clock fields aside). Only checkpoints of the run that\n"
                   "owns DIR (DIR/run_identity.json) whose CRC-32 matches are used.\n");
            return 0;
        }
        if (!strcmp(argv[k], "--quiet")) { opt.quiet = 1; continue; }
        if (!strcmp(argv[k], "--checkpoint-every") || !strcmp(argv[k], "--stop-after-events")) {
            const char *name = argv[k], *value = grains_cli_value("resume", argc, argv, &k);
            if (!value || parse_option_number(name, value, &opt) != 0) return 2;
            continue;
        }
        if (argv[k][0] == '-' || dir) {
            grains_print_line(stderr, "grains resume: unexpected argument '%s'", argv[k]);
            return 2;
        }
        dir = argv[k];
    }
    if (!dir) {
        grains_print_line(stderr, "grains resume: the run directory is required");
        return 2;
    }
    char err[GRAINS_ERR_LEN];
    if (grains_output_check_dir(dir, 1, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains resume: %s", err);
        return 2;
    }
    int rc = grains_run_resume(dir, &opt, err, sizeof err);
    if (rc != 0) grains_print_line(stderr, "grains resume: %s", err);
    return rc;
}
