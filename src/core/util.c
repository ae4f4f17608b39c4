#include "grains/util.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <time.h>

double grains_now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int grains_errno_is_resource(int e)
{
    return e == EMFILE || e == ENFILE || e == ENOMEM || e == EIO || e == ENOSPC || e == EDQUOT || e == EFBIG ||
           e == EAGAIN || e == EINTR;
}

size_t grains_escape_controls(char *dst, size_t dstlen, const char *src)
{
    size_t used = 0;
    int full = dstlen == 0;
    for (const unsigned char *s = (const unsigned char *)src; *s; ++s) {
        char piece[5];
        size_t len;
        if (*s >= 0x20 && *s != 0x7f) {
            piece[0] = (char)*s;
            len = 1;
        } else if (*s == '\n' || *s == '\r' || *s == '\t') {
            piece[0] = '\\';
            piece[1] = *s == '\n' ? 'n' : *s == '\r' ? 'r' : 't';
            len = 2;
        } else {
            static const char hex[] = "0123456789abcdef";
            piece[0] = '\\';
            piece[1] = 'x';
            piece[2] = hex[*s >> 4];
            piece[3] = hex[*s & 15];
            len = 4;
        }
        if (!full && used + len < dstlen) {
            for (size_t k = 0; k < len; ++k) dst[used + k] = piece[k];
            dst[used + len] = '\0';
        } else if (!full) {
            dst[used < dstlen ? used : dstlen - 1] = '\0';
            full = 1;
        }
        used += len;
    }
    if (dstlen && !full) dst[used] = '\0';
    return used;
}

void grains_print_line(FILE *to, const char *fmt, ...)
{
    char stack[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(stack, sizeof stack, fmt, ap);
    va_end(ap);
    char *text = stack;
    if (n >= (int)sizeof stack) { /* a long message (paths near PATH_MAX): not cut */
        char *big = malloc((size_t)n + 1);
        if (big) {
            va_start(ap, fmt);
            vsnprintf(big, (size_t)n + 1, fmt, ap);
            va_end(ap);
            text = big;
        }
    }
    if (n < 0) text = (char *)"(message could not be formatted)";
    size_t need = grains_escape_controls(NULL, 0, text) + 1;
    char line_stack[2048];
    char *line = need <= sizeof line_stack ? line_stack : malloc(need);
    if (line) {
        grains_escape_controls(line, need, text);
        fprintf(to, "%s\n", line);
    } else {
        fprintf(to, "(out of memory)\n");
    }
    if (line && line != line_stack) free(line);
    if (text != stack && n >= 0) free(text);
    fflush(to);
}
