/* `grains reproduce`: regenerate the figures of van Zon & MacKintosh from the
 * presets in presets/ (one folder per figure: figure.conf describes the plot,
 * *.spec files the runs), and set the paper's numbers (presets/paper_values.tsv)
 * beside ours in DIR/report/index.html. No physics here: every run goes through
 * `grains run` / `grains model` and `grains analyze`. */
#ifndef GRAINS_REPRODUCE_H
#define GRAINS_REPRODUCE_H

#include <stddef.h>

#define GRAINS_REPRODUCE_MAX_FIGURES 32

typedef struct grains_reproduce_options {
    const char *out_dir;
    const char *presets_dir;   /* folder holding figures.list */
    const char *grains_exe;    /* NULL: runs and analyses are library calls; else this grains
                                  executable runs them (grains_sweep_options.grains_exe) */
    const char *figures[GRAINS_REPRODUCE_MAX_FIGURES]; /* empty = all */
    int nfigures;
    int quick;                 /* reduced statistics (the specs' quick.* values) */
    double scale;              /* extra factor on every measure (tests); 1 = none */
    int jobs;                  /* processes at once; <= 0: online cores */
    int quiet;
} grains_reproduce_options;

/* Names of the figures in presets/figures.list, in the paper's order.
 * Returns the count (<= max) or -1 with a message. */
int grains_reproduce_list(const char *presets_dir, char names[][64], int max, char *err, size_t errlen);

/* Run everything needed, make the figures and the report. Returns 0, 2 for bad
 * input (message in err, nothing written), 1 for a failure while running. Runs
 * that fail (e.g. inelastic collapse) do not stop the rest; the report names them. */
int grains_reproduce_execute(const grains_reproduce_options *opt, char *err, size_t errlen);

#endif
