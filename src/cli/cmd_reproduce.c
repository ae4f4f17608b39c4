/* grains reproduce [--figure NAME ...] [--quick] [--list] --out DIR */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "grains/config.h"
#include "grains/output.h"
#include "grains/util.h"
#include "grains/reproduce.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: grains reproduce [--figure NAME ...] [--quick] [--jobs J] [--presets DIR] [--quiet] --out DIR\n"
               "       grains reproduce --list\n"
               "Regenerates the figures of van Zon & MacKintosh from the presets (presets/<figure>/),\n"
               "running what is missing (finished runs in DIR/workspace are reused), and writes\n"
               "DIR/figures/<figure>/ (PNG, PDF, gnuplot scripts, data tables) and DIR/report/index.html\n"
               "(the paper's numbers beside ours).\n"
               "  --figure NAME  only this figure (repeatable; --list shows the names)\n"
               "  --quick        reduced statistics, said so in the report (198 runs: 43 s from nothing on 2 idle\n"
               "                 cores, 81 s of CPU; 4-5 min on a loaded 2-core machine)\n"
               "  (without --quick: 548 runs, 5.5 min from nothing on 2 idle cores, 11 min of CPU)\n"
               "  --jobs J       runs at once (default: online cores)\n"
               "  --presets DIR  preset folder (default: $GRAINS_PRESETS, presets/ next to the build folder, or\n"
               "                 PREFIX/share/grains/presets when installed)\n"
               "  --quiet        no progress lines\n");
}

/* presets/ of the source tree: the executable lives in <source>/<build>/grains */
static void default_presets(char *out, size_t len)
{
    const char *env = getenv("GRAINS_PRESETS");
    if (env && *env) {
        snprintf(out, len, "%s", env);
        return;
    }
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) {
        snprintf(out, len, "presets");
        return;
    }
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash) *slash = '\0';
    snprintf(out, len, "%s/../presets", exe); /* the build tree: <source>/<build>/grains */
    if (access(out, R_OK)) snprintf(out, len, "%s/../share/grains/presets", exe); /* installed: P/bin/grains */
    if (access(out, R_OK)) snprintf(out, len, "presets");
}

static int is_value_option(const char *a)
{
    return !strcmp(a, "--figure") || !strcmp(a, "--out") || !strcmp(a, "--presets") || !strcmp(a, "--jobs") ||
           !strcmp(a, "--scale");
}

int grains_cmd_reproduce(int argc, char **argv)
{
    grains_reproduce_options opt = {.scale = 1.0};
    static char presets[PATH_MAX + 32];
    int list = 0;
    presets[0] = '\0';
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = NULL; /* the value of an option that takes one */
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--list")) {
            list = 1;
        } else if (!strcmp(a, "--quick")) {
            opt.quick = 1;
        } else if (!strcmp(a, "--quiet")) {
            opt.quiet = 1;
        } else if (is_value_option(a) && !(v = grains_cli_value("reproduce", argc, argv, &i))) {
            return 2;
        } else if (!strcmp(a, "--figure")) {
            if (opt.nfigures >= GRAINS_REPRODUCE_MAX_FIGURES) {
                grains_print_line(stderr, "grains reproduce: too many --figure options");
                return 2;
            }
            opt.figures[opt.nfigures++] = v;
        } else if (!strcmp(a, "--out")) {
            opt.out_dir = v;
        } else if (!strcmp(a, "--presets")) {
            snprintf(presets, sizeof presets, "%s", v);
        } else if (!strcmp(a, "--jobs")) {
            char *end;
            long j = strtol(v, &end, 10);
            if (end == v || *end || j < 1 || j > 256 || !grains_is_decimal_number(v)) {
                grains_print_line(stderr, "grains reproduce: --jobs wants an integer in [1, 256], got '%s'", v);
                return 2;
            }
            opt.jobs = (int)j;
        } else if (!strcmp(a, "--scale")) {
            /* hidden: multiplies every measure (the tests run at tiny statistics) */
            char *end;
            double s = strtod(v, &end);
            if (end == v || *end || !(s > 0) || s > 1e3 || !grains_is_decimal_number(v)) {
                grains_print_line(stderr, "grains reproduce: --scale wants a number in (0, 1000], got '%s'", v);
                return 2;
            }
            opt.scale = s;
        } else {
            grains_print_line(stderr, "grains reproduce: unknown option or argument '%s' (grains reproduce --help)", a);
            return 2;
        }
    }
    if (!presets[0]) default_presets(presets, sizeof presets);
    opt.presets_dir = presets;
    char err[1024];
    if (list) {
        char names[GRAINS_REPRODUCE_MAX_FIGURES][64];
        int n = grains_reproduce_list(presets, names, GRAINS_REPRODUCE_MAX_FIGURES, err, sizeof err);
        if (n < 0) {
            grains_print_line(stderr, "grains reproduce: %s", err);
            return 2;
        }
        for (int k = 0; k < n; ++k) printf("%s\n", names[k]);
        return 0;
    }
    if (!opt.out_dir) {
        grains_print_line(stderr, "grains reproduce: --out DIR is required");
        return 2;
    }
    if (grains_output_check_runs_dir(opt.out_dir, err, sizeof err) != 0) {
        grains_print_line(stderr, "grains reproduce: --out %s", err);
        return 2;
    }
    int rc = grains_reproduce_execute(&opt, err, sizeof err);
    if (rc) grains_print_line(stderr, "grains reproduce: %s", err);
    return rc;
}
