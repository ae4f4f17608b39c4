/* Parameter sweeps: many runs of `grains run` or `grains model` from one SPEC
 * file, run by a local pool of worker processes or by MPI ranks, resumable,
 * with every run in its own folder and tables aggregating all of them
 * (docs/sweep.md describes the SPEC syntax and the layout on disk).
 *
 * Typical use (what `grains sweep` and `grains reproduce` do):
 *
 *     grains_sweep_spec *spec;
 *     if (grains_sweep_spec_parse_file(path, &spec, err, sizeof err) != 0) -> bad input
 *     grains_sweep_options opt = {0};        (zero = defaults)
 *     int rc = grains_sweep_run(spec, dir, &opt, err, sizeof err);
 *     grains_sweep_spec_free(spec);
 *
 * Parsing validates every run's parameters through the command's own
 * parameter table and cross-parameter checks, so a spec that parses runs.
 */
#ifndef GRAINS_SWEEP_H
#define GRAINS_SWEEP_H

#include <stddef.h>
#include <stdint.h>

#include "grains/keyvalue.h"

/* One run of a sweep: a parameter point and a replica. */
typedef struct grains_sweep_job {
    size_t point;          /* index of the parameter point (spec order) */
    long replica;          /* 0 .. replicas-1 */
    int64_t seed;          /* the run's seed, derived from the sweep seed and the statepoint */
    char id[33];           /* folder name: MD5 (hex) of statepoint, as signac computes job ids */
    char *statepoint;      /* canonical JSON of every resolved parameter, "command", "replica", "seed" */
    size_t nsets;
    char **sets;           /* "name=value" handed to the command (as given, plus seed) */
} grains_sweep_job;

typedef struct grains_sweep_spec grains_sweep_spec;

/* Parse a SPEC from a file or from text (name is used in messages, e.g.
 * "preset fig3"). Returns 0, or -1 with a one-line message naming the
 * line and parameter (bad input: the caller exits 2). */
/* The SPEC syntax as options of the shared reader (sections [sweep] and
 * [points], the latter kept line by line); presets read their specs with it. */
extern const grains_kv_options grains_sweep_spec_syntax;

int grains_sweep_spec_parse_file(const char *path, grains_sweep_spec **spec, char *err, size_t errlen);
int grains_sweep_spec_parse_string(const char *text, const char *name, grains_sweep_spec **spec,
                                   char *err, size_t errlen);
/* The same, refusing (before any run is built) a SPEC of more than max_runs runs (at
 * most the sweep's own limit): for callers with a smaller limit, e.g. reproduce's presets. */
int grains_sweep_spec_parse_string_max(const char *text, const char *name, size_t max_runs, grains_sweep_spec **spec,
                                       char *err, size_t errlen);
void grains_sweep_spec_free(grains_sweep_spec *spec);

/* "run" or "model". */
const char *grains_sweep_spec_command(const grains_sweep_spec *spec);
size_t grains_sweep_spec_points(const grains_sweep_spec *spec);
long grains_sweep_spec_replicas(const grains_sweep_spec *spec);
/* 1 if each finished run is analysed (`grains analyze`) before it counts as done. */
int grains_sweep_spec_analyze(const grains_sweep_spec *spec);
/* The tables its analyses leave out (grains_analyze_options.skip_tables, grains/analyze.h;
 * 0, every table, unless set: `grains reproduce` keeps only those its figures read). */
unsigned grains_sweep_spec_analyze_skip_tables(const grains_sweep_spec *spec);
void grains_sweep_spec_set_analyze_skip_tables(grains_sweep_spec *spec, unsigned skip);
/* Runs in spec order (point-major, replica-minor): count and the k-th. */
size_t grains_sweep_spec_size(const grains_sweep_spec *spec);
const grains_sweep_job *grains_sweep_spec_job(const grains_sweep_spec *spec, size_t k);

/* 1 if the finished run of job in run_dir is whole: summary.json is one complete
 * JSON object of the spec's command recording its parameters, seed and temperature,
 * data.h5 is there, and (when the sweep analyzes) analysis.json is a complete
 * analysis. 0 with the reason in why otherwise. A sweep runs a damaged run again. */
int grains_sweep_run_intact(const grains_sweep_spec *spec, const grains_sweep_job *job, const char *run_dir,
                            char *why, size_t whylen);

/* How a job runs: by default through the library, in the process that runs it
 * (grains_run_execute or grains_model_execute, then grains_analyze_dir), its
 * stdout and stderr going to its folder's sweep.log. The local pool's workers
 * are forked processes, one per job, so there every job is isolated anyway;
 * under MPI a rank runs its jobs in itself unless isolate asks for a forked
 * child per job (a crash or leak in a job cannot take the rank down). */
typedef struct grains_sweep_options {
    int jobs;               /* local worker processes; <= 0: all online cores */
    int quiet;              /* no progress on stderr (failures are still reported) */
    int isolate;            /* every job in a forked child of the process that runs it */
    const char *grains_exe; /* NULL: library calls; else this grains binary is executed per
                               job (`grains run|model ...`, `grains analyze ...`) */
} grains_sweep_options;

/* Run every unfinished run of spec into DIR/workspace/<id>/ and write
 * DIR/results.tsv and DIR/summary.tsv. Under mpirun (OMPI_COMM_WORLD_SIZE > 1
 * in the environment, and a build with MPI) rank 0 schedules and the other
 * ranks run jobs; otherwise a local pool of opt->jobs processes. Every rank
 * must call it. Returns 0 when every run finished, 1 if any failed (the others
 * are completed first) or the sweep could not run (message in err). */
int grains_sweep_run(const grains_sweep_spec *spec, const char *dir, const grains_sweep_options *opt,
                     char *err, size_t errlen);

/* Runs of one or more SPECs sharing DIR in one pool: each task is a job of its spec. The
 * unfinished ones are started in the order given (e.g. the longest first, so that no
 * worker idles at the end of one spec while another's runs wait), by the same workers
 * as grains_sweep_run (local pool or MPI ranks); no table is written: the caller
 * aggregates each spec (grains_sweep_aggregate). Returns 0 when every task finished, 1
 * if any failed (err says how many; the others are completed first) or the sweep could
 * not run, 2 when DIR cannot be used. */
typedef struct grains_sweep_task {
    const grains_sweep_spec *spec;
    size_t job; /* index of the job in spec (grains_sweep_spec_job) */
} grains_sweep_task;
int grains_sweep_run_tasks(const grains_sweep_task *tasks, size_t ntasks, const char *dir,
                           const grains_sweep_options *opt, char *err, size_t errlen);

/* Write DIR/results.tsv and DIR/summary.tsv from the finished runs of spec
 * (grains_sweep_run does this at the end). Returns 0 or -1 with a message. */
int grains_sweep_aggregate(const grains_sweep_spec *spec, const char *dir, char *err, size_t errlen);

/* 1 if this build can run sweeps under MPI. */
int grains_sweep_have_mpi(void);

/* The id of a statepoint's canonical JSON text: 32 hex digits of its MD5. */
void grains_sweep_id(const char *text, char id[33]);

#endif
