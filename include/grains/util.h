/* Small helpers shared by every layer. */
#ifndef GRAINS_UTIL_H
#define GRAINS_UTIL_H

#include <stddef.h>
#include <stdio.h>

/* Seconds on the monotonic clock (CLOCK_MONOTONIC): for durations only
 * (wall_seconds, rates, progress), never recorded as a time of day. */
double grains_now_seconds(void);

/* 1 if errno value e says that the machine ran short (file descriptors, memory, I/O,
 * space), not that the input is bad: such a failure exits 1, never 2 (bad input). */
int grains_errno_is_resource(int e);

/* Messages echo what the user gave (paths, values, names), which may hold a newline
 * or a terminal escape: shown raw, one error would print as several lines (or rewrite
 * the terminal). Every control character (below 0x20, and DEL) is written as an escape
 * instead: \n \r \t, else \xHH; a backslash stays as it is. */

/* src escaped into dst (always NUL-terminated, cut at dstlen - 1 bytes, never inside an
 * escape); returns the length of the whole escaped text. */
size_t grains_escape_controls(char *dst, size_t dstlen, const char *src);
/* printf into a buffer, escaped as above, then written to `to` with one newline: one
 * line whatever the arguments hold (the CLI's error and warning lines). */
void grains_print_line(FILE *to, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif
