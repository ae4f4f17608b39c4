/* A finished run's snapshots as pictures: `grains movie DIR` makes an MP4 of every
 * snapshot in DIR/data.h5 and a PNG of the last one, each frame drawn by render.h.
 *
 * The MP4 is H.264 in yuv420p (what browsers play), encoded by the ffmpeg program:
 * the frames go to its stdin as raw RGB, it writes a temporary file next to the movie,
 * and only when it exits with status 0 is that renamed into place. */
#ifndef GRAINS_MOVIE_H
#define GRAINS_MOVIE_H

#include <stddef.h>
#include <stdint.h>

#include "grains/render.h"

/* The snapshots of a run, read from its data.h5 (snapshots/time, snapshots/state and
 * the root attributes box, size, n, snapshot_every; the radius from snapshot/x). */
typedef struct grains_snapshots {
    int circle;             /* box = circle */
    double size;            /* L or R */
    double radius;
    double snapshot_every;  /* the run's parameter: 0 when only the final state was kept */
    int32_t n;
    size_t frames;
    double *time;           /* [frames] */
    double *state;          /* [frames][4][n]: x, y, vx, vy */
} grains_snapshots;

/* Read DIR/data.h5. 0, or 2 (bad input: no such file, not a data.h5 of `grains run`,
 * or damaged; nothing allocated) with a one-line message naming the file. */
int grains_snapshots_load(const char *run_dir, grains_snapshots *s, char *err, size_t errlen);
void grains_snapshots_free(grains_snapshots *s);
/* Frame k (< frames) as render.h draws it. */
grains_render_frame grains_snapshots_frame(const grains_snapshots *s, size_t k, double line_scale);

#define GRAINS_MOVIE_DEFAULT_SIDE 720
#define GRAINS_MOVIE_DEFAULT_FPS 10
#define GRAINS_MOVIE_MAX_SIDE 4096
#define GRAINS_MOVIE_MAX_FPS 240

typedef struct grains_movie_options {
    const char *run_dir;
    /* NULL: DIR/movie.mp4 and DIR/last_frame.png. Otherwise the movie's path (ending in
     * .mp4), the last frame beside it with .png for .mp4; with png_only, the PNG's
     * path (ending in .png). */
    const char *out;
    int width, height;      /* pixels, even (yuv420p), 64 ... 4096; 0: 720 x 720 */
    int fps;                /* frames a second, 1 ... 240; 0: 10 */
    int png_only;           /* only the PNG of the last frame (a run without snapshots has one) */
    int quiet;              /* no progress line (it is shown only when stderr is a terminal) */
    const char *ffmpeg;     /* the program, looked up in PATH; NULL: "ffmpeg" */
} grains_movie_options;

/* Make the PNG of the last frame, then (unless png_only) the movie. Velocity lines
 * follow grains_render_line_scale over every frame, the same in each.
 * Returns 0; 2 for bad input (an option out of range, DIR without snapshots, an
 * unwritable output directory: one line, nothing written); 1 for a failure while
 * making them (ffmpeg missing or failing, a write failing: one line naming the file
 * and the cause; a PNG already made stays, no partial movie is left). SIGINT and
 * SIGTERM are caught while it works (the previous handlers restored on return): one
 * of them stops ffmpeg (SIGKILL), removes its temporary file and returns 1 with
 * "interrupted by SIGINT|SIGTERM". */
int grains_movie_make(const grains_movie_options *opt, char *err, size_t errlen);

#endif
