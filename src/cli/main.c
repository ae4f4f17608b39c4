/* grains: event-driven simulation of driven granular gases.
 * Dispatches to the subcommands (src/cli/cmd_*.c). */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include <hdf5.h>

#include "cli.h"
#include "grains/output.h"
#include "grains/util.h"

typedef struct command {
    const char *name;
    int (*main)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"run", grains_cmd_run, "event-driven simulation of inelastic hard disks"},
    {"resume", grains_cmd_resume, "continue an interrupted run from its checkpoint"},
    {"model", grains_cmd_model, "mean-field model without space"},
    {"analyze", grains_cmd_analyze, "velocity distributions, exponents, profiles"},
    {"sweep", grains_cmd_sweep, "many runs from a SPEC, locally or under mpirun, resumable"},
    {"reproduce", grains_cmd_reproduce, "regenerate the paper's figures and numbers"},
    {"movie", grains_cmd_movie, "an MP4 and a PNG of a finished run's snapshots"},
    {NULL, NULL, NULL},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: grains COMMAND [ARGS]   (grains COMMAND --help for details)\ncommands:\n");
    for (const command *c = commands; c->name; ++c) fprintf(f, "  %-10s %s\n", c->name, c->summary);
    fprintf(f, "  %-10s %s\n", "version", "print the version and git revision (also --version, -V)");
}

int main(int argc, char **argv)
{
    /* Every file is closed explicitly before exit. HDF5 1.10's own shutdown at exit
     * can loop after it has read a damaged file (seen with a flipped bit in a
     * checkpoint's metadata) and then prints a screen of internal state: skip it. */
    H5dont_atexit();
    /* beyond `ulimit -f` a write fails with EFBIG ("File too large"), reported and
     * cleaned up like a full disk, instead of SIGXFSZ killing the process mid-file */
    signal(SIGXFSZ, SIG_IGN);
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "version") || !strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
        if (argc > 2 && (!strcmp(argv[2], "--help") || !strcmp(argv[2], "-h"))) {
            printf("usage: grains version | --version | -V   (prints the version and git revision)\n");
            return 0;
        }
        if (argc > 2) {
            grains_print_line(stderr, "grains version: unexpected argument '%s' (it takes none)", argv[2]);
            return 2;
        }
        printf("grains %s (%s)\n", grains_version(), grains_git_revision());
        return 0;
    }
    grains_h5_quiet(); /* every failure is reported in one line of ours */
    for (const command *c = commands; c->name; ++c)
        if (!strcmp(argv[1], c->name)) return c->main(argc - 1, argv + 1);
    grains_print_line(stderr, "grains: unknown command '%s'", argv[1]);
    usage(stderr);
    return 2;
}
