/* One frame of a run drawn with cairo (why cairo: include/grains/render.h). */
#include "grains/render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cairo.h>

#include "grains/output.h"

struct grains_renderer {
    int width, height;
    cairo_surface_t *surface; /* CAIRO_FORMAT_RGB24: one uint32 0x00RRGGBB a pixel */
    cairo_t *cr;
};

double grains_render_line_scale(const double *state, size_t frames, int32_t n, int circle, double size)
{
    double sum_v2 = 0.0, count = 0.0;
    for (size_t k = 0; k < frames; ++k) {
        const double *vx = state + k * 4 * (size_t)n + 2 * (size_t)n, *vy = vx + n;
        for (int32_t i = 0; i < n; ++i) sum_v2 += vx[i] * vx[i] + vy[i] * vy[i];
        count += (double)n;
    }
    if (!(count > 0.0 && sum_v2 > 0.0) || !isfinite(sum_v2)) return 0.0;
    double box_width = circle ? 2.0 * size : size;
    return 0.05 * box_width / sqrt(sum_v2 / count);
}

grains_render_view grains_render_view_of(const grains_render_frame *f, int width, int height)
{
    grains_render_view v;
    v.width = width;
    v.height = height;
    double side = width < height ? width : height;
    v.label_height = fmax(16.0, round(0.05 * side));
    double margin = fmax(2.0, round(0.02 * side));
    double avail_w = width - 2.0 * margin, avail_h = height - v.label_height - 2.0 * margin;
    double box_px = avail_w < avail_h ? avail_w : avail_h;
    double box_width = f->circle ? 2.0 * f->size : f->size;
    v.scale = box_px / box_width;
    v.cx = 0.5 * width;
    v.cy = v.label_height + margin + 0.5 * avail_h;
    v.xc = v.yc = f->circle ? 0.0 : 0.5 * f->size;
    double r_px = f->radius * v.scale;
    v.edge_width = 1.0;
    v.line_width = fmin(3.0, fmax(1.0, 0.25 * r_px));
    v.wall_width = fmax(1.5, round(0.004 * side));
    return v;
}

grains_renderer *grains_renderer_new(int width, int height)
{
    if (width < GRAINS_RENDER_MIN_SIDE || height < GRAINS_RENDER_MIN_SIDE || width > GRAINS_RENDER_MAX_SIDE ||
        height > GRAINS_RENDER_MAX_SIDE)
        return NULL;
    grains_renderer *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->width = width;
    r->height = height;
    r->surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
    if (cairo_surface_status(r->surface) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(r->surface);
        free(r);
        return NULL;
    }
    r->cr = cairo_create(r->surface);
    if (cairo_status(r->cr) != CAIRO_STATUS_SUCCESS) {
        grains_renderer_free(r);
        return NULL;
    }
    return r;
}

void grains_renderer_free(grains_renderer *r)
{
    if (!r) return;
    if (r->cr) cairo_destroy(r->cr);
    if (r->surface) cairo_surface_destroy(r->surface);
    free(r);
}

static void set_colour(cairo_t *cr, unsigned rgb)
{
    cairo_set_source_rgb(cr, ((rgb >> 16) & 0xff) / 255.0, ((rgb >> 8) & 0xff) / 255.0, (rgb & 0xff) / 255.0);
}

/* Which periodic images of a disk (with its line) reach into the box: offsets in
 * {-L, 0, L}, the image's extent (centre +- reach) overlapping [0, L]. */
static int image_range(double x, double reach, double L, int *lo, int *hi)
{
    int first = 2, last = -2;
    for (int k = -1; k <= 1; ++k) {
        double c = x + k * L;
        if (c + reach > 0.0 && c - reach < L) {
            if (k < first) first = k;
            if (k > last) last = k;
        }
    }
    *lo = first;
    *hi = last;
    return first <= last;
}

/* Append the disks (pass 0) or their velocity lines (pass 1) to the current path. */
static void add_shapes(cairo_t *cr, const grains_render_frame *f, const grains_render_view *v, int pass)
{
    double r_px = f->radius * v->scale;
    for (int32_t i = 0; i < f->n; ++i) {
        double x = f->x[i], y = f->y[i];
        double lx = f->line_scale * f->vx[i], ly = f->line_scale * f->vy[i];
        int klo = 0, khi = 0, llo = 0, lhi = 0;
        if (!f->circle) {
            /* wrap into [0, L) (a centre may sit a rounding error outside) */
            double L = f->size;
            x -= L * floor(x / L);
            y -= L * floor(y / L);
            double reach = f->radius + sqrt(lx * lx + ly * ly);
            if (!image_range(x, reach, L, &klo, &khi) || !image_range(y, reach, L, &llo, &lhi)) continue;
        }
        for (int kx = klo; kx <= khi; ++kx)
            for (int ky = llo; ky <= lhi; ++ky) {
                double px = v->cx + v->scale * (x + kx * f->size - v->xc);
                double py = v->cy - v->scale * (y + ky * f->size - v->yc);
                if (pass == 0) {
                    cairo_new_sub_path(cr);
                    cairo_arc(cr, px, py, r_px, 0.0, 2.0 * M_PI);
                } else {
                    cairo_move_to(cr, px, py);
                    cairo_line_to(cr, px + v->scale * lx, py - v->scale * ly);
                }
            }
    }
}

int grains_renderer_draw(grains_renderer *r, const grains_render_frame *f, char *err, size_t errlen)
{
    cairo_t *cr = r->cr;
    grains_render_view v = grains_render_view_of(f, r->width, r->height);
    cairo_save(cr);
    set_colour(cr, GRAINS_RENDER_BACKGROUND);
    cairo_paint(cr);
    double half = 0.5 * v.scale * (f->circle ? 2.0 * f->size : f->size);
    cairo_save(cr);
    if (f->circle) {
        cairo_arc(cr, v.cx, v.cy, half, 0.0, 2.0 * M_PI);
    } else {
        cairo_rectangle(cr, v.cx - half, v.cy - half, 2.0 * half, 2.0 * half);
    }
    cairo_clip(cr);
    /* disks: one path, filled, then edged */
    cairo_new_path(cr);
    add_shapes(cr, f, &v, 0);
    set_colour(cr, GRAINS_RENDER_DISK);
    cairo_fill_preserve(cr);
    set_colour(cr, GRAINS_RENDER_DISK_EDGE);
    cairo_set_line_width(cr, v.edge_width);
    cairo_stroke(cr);
    if (f->line_scale > 0.0) {
        add_shapes(cr, f, &v, 1);
        set_colour(cr, GRAINS_RENDER_VELOCITY);
        cairo_set_line_width(cr, v.line_width);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
        cairo_stroke(cr);
    }
    cairo_restore(cr);
    /* the wall, or the periodic box's outline */
    if (f->circle) cairo_arc(cr, v.cx, v.cy, half, 0.0, 2.0 * M_PI);
    else cairo_rectangle(cr, v.cx - half, v.cy - half, 2.0 * half, 2.0 * half);
    set_colour(cr, GRAINS_RENDER_WALL);
    cairo_set_line_width(cr, v.wall_width);
    cairo_stroke(cr);
    /* the time, top left, in the strip above the box */
    char label[64];
    snprintf(label, sizeof label, "t = %.6g", f->time);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 0.7 * v.label_height);
    set_colour(cr, GRAINS_RENDER_TEXT);
    cairo_move_to(cr, 0.02 * r->width + 2.0, 0.8 * v.label_height);
    cairo_show_text(cr, label);
    cairo_restore(cr);
    cairo_surface_flush(r->surface);
    cairo_status_t st = cairo_status(cr);
    if (st != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "cannot draw the frame: %s", cairo_status_to_string(st));
        return -1;
    }
    return 0;
}

void grains_renderer_rgb(const grains_renderer *r, unsigned char *rgb)
{
    const unsigned char *data = cairo_image_surface_get_data(r->surface);
    int stride = cairo_image_surface_get_stride(r->surface);
    for (int j = 0; j < r->height; ++j) {
        const unsigned char *row = data + (size_t)j * (size_t)stride;
        unsigned char *out = rgb + (size_t)j * (size_t)r->width * 3;
        for (int i = 0; i < r->width; ++i) {
            uint32_t p;
            memcpy(&p, row + 4 * (size_t)i, sizeof p);
            out[3 * i] = (unsigned char)(p >> 16);
            out[3 * i + 1] = (unsigned char)(p >> 8);
            out[3 * i + 2] = (unsigned char)p;
        }
    }
}

/* cairo's PNG writer into memory, so the file itself goes through the atomic writer */
typedef struct png_buffer {
    unsigned char *data;
    size_t len, cap;
} png_buffer;

static cairo_status_t png_append(void *closure, const unsigned char *data, unsigned int length)
{
    png_buffer *b = closure;
    if (b->len + length > b->cap) {
        size_t cap = b->cap ? b->cap : 65536;
        while (cap < b->len + length) cap *= 2;
        unsigned char *grown = realloc(b->data, cap);
        if (!grown) return CAIRO_STATUS_NO_MEMORY;
        b->data = grown;
        b->cap = cap;
    }
    memcpy(b->data + b->len, data, length);
    b->len += length;
    return CAIRO_STATUS_SUCCESS;
}

int grains_renderer_png(const grains_renderer *r, const char *path, char *err, size_t errlen)
{
    png_buffer b = {NULL, 0, 0};
    cairo_status_t st = cairo_surface_write_to_png_stream(r->surface, png_append, &b);
    int rc;
    if (st != CAIRO_STATUS_SUCCESS) {
        snprintf(err, errlen, "cannot write '%.3000s': cairo: %s", path, cairo_status_to_string(st));
        rc = -1;
    } else {
        rc = grains_write_file_atomic(path, b.data, b.len, err, errlen);
    }
    free(b.data);
    return rc;
}

int grains_render_png(const grains_render_frame *f, int width, int height, const char *path, char *err,
                      size_t errlen)
{
    grains_renderer *r = grains_renderer_new(width, height);
    if (!r) {
        snprintf(err, errlen, "cannot write '%.3000s': no image of %d x %d pixels (sides %d to %d)", path, width,
                 height, GRAINS_RENDER_MIN_SIDE, GRAINS_RENDER_MAX_SIDE);
        return -1;
    }
    int rc = grains_renderer_draw(r, f, err, errlen);
    if (rc == 0) rc = grains_renderer_png(r, path, err, errlen);
    grains_renderer_free(r);
    return rc;
}
