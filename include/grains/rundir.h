/* The output directory of one run (grains run, grains model): which run owns
 * it, and never two runs mixed in it.
 *
 * A run records its identity (the command and every resolved parameter,
 * integers exactly and doubles with 17 digits, the seed among them) in
 * DIR/run_identity.json before anything else; its checkpoints carry the same
 * identity, and `grains resume DIR` uses only checkpoints of the run that owns
 * DIR. A new run into a directory that holds the outputs of a run is refused
 * (exit 2) unless forced; forced, the old outputs are removed first (summary.json
 * first of all), so that DIR never shows one run's summary beside another's data. */
#ifndef GRAINS_RUNDIR_H
#define GRAINS_RUNDIR_H

#include <stddef.h>

#include "grains/config.h"

#define GRAINS_RUN_IDENTITY_FILE "run_identity.json"

/* "command=NAME\nname=value\n..." for every parameter of the table, as the values
 * would be written back (grains_param_format). malloc'ed; NULL if out of memory. */
char *grains_run_identity(const char *command, const grains_param_spec *table, const void *params);

/* 0 if dir does not exist or holds no output of a run (or force is set; an
 * identity file alone, a run killed before its first checkpoint, is no output);
 * 2 if it does, with a one-line message in err naming the file and suggesting --force
 * (or `grains resume` when it holds checkpoints). Writes nothing. */
int grains_rundir_check(const char *dir, int force, char *err, size_t errlen);

/* Create dir if needed, remove the outputs of a previous run (summary.json and
 * analysis.json first, then data, snapshots, checkpoints, the analysis tables
 * *.tsv and stale temporary files), then write run_identity.json atomically.
 * Returns 0, or 1 with a message. */
int grains_rundir_claim(const char *dir, const char *command, const char *identity, char *err, size_t errlen);

/* The identity recorded in dir/run_identity.json (malloc'ed), or NULL with a
 * one-line message. */
char *grains_rundir_identity(const char *dir, char *err, size_t errlen);

#endif
