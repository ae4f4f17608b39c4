/* grains movie DIR [--out FILE] [--fps N] [--size N|WxH] [--png-only] [--quiet] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "grains/config.h"
#include "grains/movie.h"
#include "grains/util.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: grains movie DIR [--out FILE] [--fps N] [--size N|WxH] [--png-only] [--quiet]\n"
               "From the snapshots of a finished run (DIR/data.h5; run with snapshot_every > 0), an MP4\n"
               "(H.264, yuv420p, made by the ffmpeg program) and a PNG of the last frame: disks to scale,\n"
               "a line from each centre along its velocity (a disk at the rms speed over all frames gets\n"
               "0.05 box widths: 0.1 R in the circle), the wall or the periodic box, the time.\n"
               "  --out FILE   the movie (.mp4; the last frame beside it as .png), or with --png-only the\n"
               "               PNG (default DIR/movie.mp4 and DIR/last_frame.png)\n"
               "  --fps N      frames (snapshots) a second, 1 to %d (default %d)\n"
               "  --size N     N x N pixels, or WxH; even, %d to %d (default %d)\n"
               "  --png-only   only the PNG of the last frame (needs no snapshots besides the final state)\n"
               "  --quiet      no progress line\n"
               "The ffmpeg program is looked up in PATH; GRAINS_FFMPEG names another. Exit 2: bad input,\n"
               "nothing written; 1: ffmpeg or a write failed, or SIGINT/SIGTERM came while encoding (no\n"
               "partial movie or temporary file is left; the PNG, made first, stays).\n",
            GRAINS_MOVIE_MAX_FPS, GRAINS_MOVIE_DEFAULT_FPS, GRAINS_RENDER_MIN_SIDE, GRAINS_MOVIE_MAX_SIDE,
            GRAINS_MOVIE_DEFAULT_SIDE);
}

/* a whole number in [lo, hi] taking all of s (the library checks the ranges again) */
static int parse_int(const char *s, long lo, long hi, int *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (end == s || *end || v < lo || v > hi || !grains_is_decimal_number(s)) return -1;
    *out = (int)v;
    return 0;
}

int grains_cmd_movie(int argc, char **argv)
{
    grains_movie_options opt = {0};
    opt.ffmpeg = getenv("GRAINS_FFMPEG");
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *v = NULL; /* the value of an option that takes one */
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--png-only")) {
            opt.png_only = 1;
        } else if (!strcmp(a, "--quiet")) {
            opt.quiet = 1;
        } else if ((!strcmp(a, "--out") || !strcmp(a, "--fps") || !strcmp(a, "--size")) &&
                   !(v = grains_cli_value("movie", argc, argv, &i))) {
            return 2;
        } else if (!strcmp(a, "--out")) {
            opt.out = v;
        } else if (!strcmp(a, "--fps")) {
            if (parse_int(v, 1, GRAINS_MOVIE_MAX_FPS, &opt.fps)) {
                grains_print_line(stderr, "grains movie: --fps wants a whole number from 1 to %d, got '%s'",
                        GRAINS_MOVIE_MAX_FPS, v);
                return 2;
            }
        } else if (!strcmp(a, "--size")) {
            char w[32], h[32];
            const char *x = strchr(v, 'x');
            int ok;
            if (x) {
                snprintf(w, sizeof w, "%.*s", (int)(x - v < 31 ? x - v : 31), v);
                snprintf(h, sizeof h, "%.31s", x + 1);
                ok = !parse_int(w, 1, GRAINS_MOVIE_MAX_SIDE, &opt.width) &&
                     !parse_int(h, 1, GRAINS_MOVIE_MAX_SIDE, &opt.height);
            } else {
                ok = !parse_int(v, 1, GRAINS_MOVIE_MAX_SIDE, &opt.width);
                opt.height = opt.width;
            }
            if (!ok || opt.width < GRAINS_RENDER_MIN_SIDE || opt.height < GRAINS_RENDER_MIN_SIDE || opt.width % 2 ||
                opt.height % 2) {
                grains_print_line(stderr, "grains movie: --size wants N or WxH, even, from %d to %d pixels, got '%s'",
                        GRAINS_RENDER_MIN_SIDE, GRAINS_MOVIE_MAX_SIDE, v);
                return 2;
            }
        } else if (a[0] == '-' || opt.run_dir) {
            grains_print_line(stderr, "grains movie: unknown option or second DIR '%s' (grains movie --help)", a);
            return 2;
        } else {
            opt.run_dir = a;
        }
    }
    if (!opt.run_dir) {
        grains_print_line(stderr, "grains movie: missing DIR (usage: grains movie DIR [options])");
        return 2;
    }
    char err[8192];
    int rc = grains_movie_make(&opt, err, sizeof err);
    if (rc) grains_print_line(stderr, "grains movie: %s", err);
    return rc;
}
