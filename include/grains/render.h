/* Drawing one frame of a run: the disks to scale, a line from each centre along its
 * velocity (as in the paper's cluster snapshot, fig:cluster), the circular wall or the
 * periodic box outline, and the time in the top-left corner; into an RGB buffer (the
 * frames of `grains movie`) or a PNG.
 *
 * Drawn with cairo (Debian libcairo2): a maintained 2D library with antialiased circles
 * and lines, text through fontconfig, PNG output of its own and a plain pixel buffer we
 * can hand to ffmpeg, so nothing of the rasterising or the PNG encoding is ours. */
#ifndef GRAINS_RENDER_H
#define GRAINS_RENDER_H

#include <stddef.h>
#include <stdint.h>

/* Colours (0xRRGGBB). Disks are filled with DISK and edged with a 1-pixel DISK_EDGE line
 * (touching disks of a cluster stay apart); interior pixels are exactly DISK. */
#define GRAINS_RENDER_BACKGROUND 0xffffffu
#define GRAINS_RENDER_DISK 0x9ec5e8u
#define GRAINS_RENDER_DISK_EDGE 0x1f4e79u
#define GRAINS_RENDER_VELOCITY 0xd62728u
#define GRAINS_RENDER_WALL 0x404040u
#define GRAINS_RENDER_TEXT 0x000000u

/* The smallest and largest image side, in pixels. */
#define GRAINS_RENDER_MIN_SIDE 64
#define GRAINS_RENDER_MAX_SIDE 8192

/* One frame in simulation units. Periodic box: centres in [0, L)^2 (wrapped when drawn;
 * a disk or line across an edge is also drawn at its periodic image); circle: centres
 * within the wall of radius R about the origin. */
typedef struct grains_render_frame {
    int circle;            /* 0: periodic square of side `size`; 1: circle of radius `size` */
    double size;           /* L or R */
    double radius;         /* of every disk */
    int32_t n;
    const double *x, *y, *vx, *vy;
    double time;           /* printed as "t = ..." */
    /* The velocity line of a disk is line_scale * v long (a length per speed);
     * grains_render_line_scale gives the convention of `grains movie`. 0: no lines. */
    double line_scale;
} grains_render_frame;

/* The convention: a disk moving at the rms speed (over every frame given: state holds
 * `frames` blocks x, y, vx, vy of n doubles, as data.h5's snapshots/state) gets a line
 * 0.05 box widths long, i.e. 0.1 R in the circle (the caption of fig:cluster's gnuplot
 * version) and 0.05 L in the periodic box. 0 when every disk is at rest. */
double grains_render_line_scale(const double *state, size_t frames, int32_t n, int circle, double size);

/* Where things land in the image (pixels, x right, y down, a pixel's centre at
 * (i + 0.5, j + 0.5)): simulation point (x, y) is at
 * (cx + scale (x - xc), cy - scale (y - yc)), (xc, yc) the box centre ((L/2, L/2) or
 * the origin). The box fills the largest square below the label strip, centred. */
typedef struct grains_render_view {
    int width, height;
    double scale, cx, cy, xc, yc;
    double label_height;   /* the strip at the top holding the time; the box is below it */
    double edge_width, line_width, wall_width; /* strokes, pixels */
} grains_render_view;
grains_render_view grains_render_view_of(const grains_render_frame *f, int width, int height);

/* A renderer owns one image of width x height pixels, reused from frame to frame
 * (no allocation per frame). NULL if the sizes are outside [MIN_SIDE, MAX_SIDE] or
 * memory is short. */
typedef struct grains_renderer grains_renderer;
grains_renderer *grains_renderer_new(int width, int height);
void grains_renderer_free(grains_renderer *r);
/* Draw f over the whole image. 0, or -1 if cairo failed (message in err). */
int grains_renderer_draw(grains_renderer *r, const grains_render_frame *f, char *err, size_t errlen);
/* The image as packed RGB, 3 bytes a pixel, rows top to bottom (width * height * 3 bytes):
 * ffmpeg's rawvideo rgb24. */
void grains_renderer_rgb(const grains_renderer *r, unsigned char *rgb);
/* The image as a PNG at path, through the atomic writer (output.h). 0 or -1 with
 * a message naming the file. */
int grains_renderer_png(const grains_renderer *r, const char *path, char *err, size_t errlen);

/* One frame straight to a PNG. 0, or -1 with a message. */
int grains_render_png(const grains_render_frame *f, int width, int height, const char *path, char *err,
                      size_t errlen);

#endif
