/* grains sweep SPEC --out DIR [--jobs N] [--quiet] [--list]
 * Many runs of `grains run` or `grains model` from one SPEC (docs/sweep.md),
 * locally or, under mpirun, across the ranks. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "grains/config.h"
#include "grains/util.h"
#include "grains/output.h"
#include "grains/sweep.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: grains sweep SPEC --out DIR [--jobs N] [--quiet] [--isolate] [--list]\n"
            "       mpirun -n K grains sweep SPEC --out DIR [--quiet] [--isolate]\n"
            "Runs every point x replica of SPEC into DIR/workspace/<id>/ (id: MD5 of the\n"
            "run's statepoint) and writes DIR/results.tsv and DIR/summary.tsv. Rerunning\n"
            "skips finished runs and redoes unfinished ones. SPEC syntax: docs/sweep.md.\n"
            "  --out DIR   the sweep folder (a signac-compatible project)\n"
            "  --jobs N    local worker processes (default: online cores)\n"
            "  --quiet     no progress on stderr (failures are still reported)\n"
            "  --isolate   every run in a process of its own also under mpirun (locally it always is)\n"
            "  --list      print the runs (id, point, replica, parameters) and exit\n"
            "Under mpirun rank 0 schedules and the other ranks run jobs (%s).\n",
            grains_sweep_have_mpi() ? "MPI: available in this build" : "MPI: not available in this build");
}

static void list_runs(const grains_sweep_spec *spec)
{
    printf("# %zu runs: %zu points x %ld replicas of grains %s\n", grains_sweep_spec_size(spec),
           grains_sweep_spec_points(spec), grains_sweep_spec_replicas(spec), grains_sweep_spec_command(spec));
    for (size_t k = 0; k < grains_sweep_spec_size(spec); ++k) {
        const grains_sweep_job *j = grains_sweep_spec_job(spec, k);
        printf("%s\t%zu\t%ld", j->id, j->point, j->replica);
        for (size_t s = 0; s < j->nsets; ++s) printf("%s%s", s ? " " : "\t", j->sets[s]);
        putchar('\n');
    }
}

int grains_cmd_sweep(int argc, char **argv)
{
    const char *spec_path = NULL, *out = NULL;
    grains_sweep_options opt = {0};
    int list = 0;
    for (int k = 1; k < argc; ++k) {
        if (!strcmp(argv[k], "--help") || !strcmp(argv[k], "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[k], "--quiet")) {
            opt.quiet = 1;
        } else if (!strcmp(argv[k], "--isolate")) {
            opt.isolate = 1;
        } else if (!strcmp(argv[k], "--list")) {
            list = 1;
        } else if (!strcmp(argv[k], "--out") || !strcmp(argv[k], "--jobs")) {
            const char *name = argv[k], *value = grains_cli_value("sweep", argc, argv, &k);
            if (!value) return 2;
            if (!strcmp(name, "--out")) {
                out = value;
            } else {
                char *end = NULL;
                errno = 0;
                long jobs = strtol(value, &end, 10);
                if (errno || end == value || *end != '\0' || jobs < 1 || jobs > 4096 || !grains_is_decimal_number(value)) {
                    grains_print_line(stderr, "grains sweep: --jobs: '%s' is not an integer in [1, 4096]", argv[k]);
                    return 2;
                }
                opt.jobs = (int)jobs;
            }
        } else if (argv[k][0] == '-') {
            grains_print_line(stderr, "grains sweep: unknown option '%s'", argv[k]);
            return 2;
        } else if (spec_path) {
            grains_print_line(stderr, "grains sweep: more than one SPEC ('%s', '%s')", spec_path, argv[k]);
            return 2;
        } else {
            spec_path = argv[k];
        }
    }
    if (!spec_path) {
        grains_print_line(stderr, "grains sweep: a SPEC file is required");
        usage(stderr);
        return 2;
    }
    char err[GRAINS_ERR_LEN];
    grains_sweep_spec *spec = NULL;
    if (grains_sweep_spec_parse_file(spec_path, &spec, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains sweep: %s", err);
        return 2;
    }
    if (list) {
        list_runs(spec);
        grains_sweep_spec_free(spec);
        return 0;
    }
    if (!out) {
        grains_print_line(stderr, "grains sweep: --out DIR is required");
        grains_sweep_spec_free(spec);
        return 2;
    }
    if (grains_output_check_runs_dir(out, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains sweep: --out %s", err);
        grains_sweep_spec_free(spec);
        return 2;
    }
    int rc = grains_sweep_run(spec, out, &opt, err, sizeof err);
    if (rc != 0 && *err) grains_print_line(stderr, "grains sweep: %s", err);
    grains_sweep_spec_free(spec);
    return rc;
}
