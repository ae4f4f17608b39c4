/* Command-line arguments of the bench programs: an optional OUTPUT.tsv, flags and
 * --name=value numbers. Everything is checked before anything is written: --help or -h
 * prints the usage (exit 0); an unknown option, a second OUTPUT or a bad number prints
 * one line and the usage on stderr (exit 2). An OUTPUT starting with '-' is taken as an
 * option (`bench_workload --help` once wrote its table to a file named --help). */
#ifndef GRAINS_BENCH_ARGS_H
#define GRAINS_BENCH_ARGS_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct bench_args {
    const char *program, *usage; /* usage: the text after "usage: " */
    int status;                  /* -1 while parsing goes on; else the exit status */
} bench_args;

static inline void bench_usage(const bench_args *b, FILE *f) { fprintf(f, "usage: %s\n", b->usage); }

/* An argument that is not one of the program's options: the positional one (*out,
 * given at most once, never starting with '-'), else refused (exit 2, usage on
 * stderr); --help and -h print the usage (exit 0). */
static inline void bench_other(bench_args *b, const char *arg, const char **out)
{
    if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
        bench_usage(b, stdout);
        b->status = 0;
    } else if (arg[0] == '-' || *out) {
        fprintf(stderr, "%s: %s '%s'\n", b->program, arg[0] == '-' ? "unknown option" : "a second argument", arg);
        bench_usage(b, stderr);
        b->status = 2;
    } else {
        *out = arg;
    }
}

/* 1 if arg is --NAME=VALUE (name given with its "--" and "="); then *v is VALUE, which
 * must be a finite number in [lo, hi] (else exit 2). */
static inline int bench_number(bench_args *b, const char *arg, const char *name, double lo, double hi, double *v)
{
    size_t len = strlen(name);
    if (strncmp(arg, name, len)) return 0;
    char *end;
    double x = strtod(arg + len, &end);
    if (end == arg + len || *end || !isfinite(x) || x < lo || x > hi) {
        fprintf(stderr, "%s: %.*s wants a number in [%g, %g], got '%s'\n", b->program, (int)len - 1, name, lo, hi,
                arg + len);
        bench_usage(b, stderr);
        b->status = 2;
    } else {
        *v = x;
    }
    return 1;
}

#endif
