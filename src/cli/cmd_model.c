/* grains model: the Ulam-type mean-field model without space (docs/model.md).
 *
 *   grains model [FILE] [--set name=value ...] --out DIR [--quiet]
 *                [--replicas K] [--jobs J]
 *
 * Independent replicas (seeds derived from `seed`, replica 0 = the seed
 * itself) run in J forked processes; their histograms are summed. All
 * replicas share one histogram range, fixed by replica 0's state after
 * equilibration (computed once in the parent when K > 1), so --replicas 1
 * reproduces a plain run and the result does not depend on J. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "grains/analysis.h"
#include "grains/model.h"
#include "grains/output.h"
#include "grains/rundir.h"

#define BAD_INPUT 2
#define FAILURE 1

static void usage(FILE *f)
{
    fprintf(f,
            "usage: grains model [FILE] [--set name=value ...] --out DIR [--force] [--quiet]\n"
            "                    [--replicas K] [--jobs J]\n"
            "The mean-field model of van Zon & MacKintosh: C random collisions and H random\n"
            "heatings per step, centre-of-mass velocity removed (q = H/2C).\n"
            "  FILE          'name = value' lines\n"
            "  --set n=v     override one parameter (repeatable)\n"
            "  --out DIR     write DIR/summary.json and DIR/data.h5\n"
            "  --force       replace the run DIR holds (without it, such a DIR is refused, status 2)\n"
            "  --replicas K  independent replicas, histograms summed (default 1)\n"
            "  --jobs J      processes running replicas at once (default: online cores)\n"
            "  --quiet       no progress line\n"
            "parameters:\n");
    grains_params_print_help(grains_model_param_table, f);
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int parse_count(const char *opt, const char *text, long max, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end != '\0' || v < 1 || v > max) {
        fprintf(stderr, "grains model: %s: '%s' is not an integer in [1, %ld]\n", opt, text, max);
        return -1;
    }
    *out = v;
    return 0;
}

typedef struct progress_ctx {
    int enabled;
    int last_percent;
} progress_ctx;

static void show_progress(double fraction, void *ctx_)
{
    progress_ctx *ctx = ctx_;
    int percent = (int)(100.0 * fraction);
    if (!ctx->enabled || percent == ctx->last_percent) return;
    ctx->last_percent = percent;
    fprintf(stderr, "\rgrains model: measuring %3d%%", percent);
    fflush(stderr);
}

/* ---- replicas in forked processes ---------------------------------------- */

typedef struct replica_slot {
    int done;                /* 1 when the child finished successfully */
    grains_model_result res; /* pointers are not valid in the parent */
} replica_slot;

typedef struct shared_block {
    void *base;
    size_t size;
    replica_slot *slots;
    uint64_t *counts;       /* K * nbins */
    uint64_t *series_u64;   /* replica 0: step, collisions, heatings (3 * cap) */
    double *series_energy;  /* replica 0: cap */
} shared_block;

static size_t align8(size_t x) { return (x + 7) & ~(size_t)7; }

static int shared_alloc(shared_block *b, long replicas, int64_t nbins, size_t cap)
{
    size_t s_slots = align8((size_t)replicas * sizeof(replica_slot));
    size_t s_counts = (size_t)replicas * (size_t)nbins * sizeof(uint64_t);
    size_t s_series = cap * (3 * sizeof(uint64_t) + sizeof(double));
    b->size = s_slots + s_counts + s_series;
    b->base = mmap(NULL, b->size, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (b->base == MAP_FAILED) return -1;
    char *p = b->base;
    b->slots = (replica_slot *)p;
    b->counts = (uint64_t *)(p + s_slots);
    b->series_u64 = (uint64_t *)(p + s_slots + s_counts);
    b->series_energy = (double *)(b->series_u64 + 3 * cap);
    return 0;
}

static void attach_series(grains_model_result *r, uint64_t *u64, double *energy, size_t cap)
{
    r->series_cap = cap;
    r->series_step = u64;
    r->series_collisions = u64 + cap;
    r->series_heatings = u64 + 2 * cap;
    r->series_energy = energy;
}

static void run_child(const grains_model_params *p, long k, double sigma_ref, shared_block *b,
                      size_t cap)
{
    grains_model_result r;
    memset(&r, 0, sizeof r);
    if (k == 0) attach_series(&r, b->series_u64, b->series_energy, cap);
    uint64_t seed = grains_model_replica_seed((uint64_t)p->seed, k);
    if (grains_model_run(p, seed, sigma_ref, &r, NULL, NULL) != 0) _exit(FAILURE);
    memcpy(b->counts + (size_t)k * (size_t)r.hist.nbins, r.hist.counts,
           (size_t)r.hist.nbins * sizeof(uint64_t));
    grains_histogram_free(&r.hist);
    b->slots[k].res = r;
    b->slots[k].done = 1;
    _exit(0);
}

/* Run K replicas with at most J at a time; merge into *out (histogram and
 * sums in replica order, so the result does not depend on J). */
static int run_replicas(const grains_model_params *p, long replicas, long jobs, int show,
                        grains_model_result *out, uint64_t **series_u64, double **series_energy,
                        double *pilot_collisions, double *kurtosis_err)
{
    double sigma_ref = grains_model_reference_sigma(p, grains_model_replica_seed((uint64_t)p->seed, 0));
    *pilot_collisions = (double)grains_model_steps_for(p, p->equilibrate) * (double)p->collisions;
    if (sigma_ref < 0.0) return -1;
    if (!(sigma_ref > 0.0)) sigma_ref = 1.0; /* as grains_model_run does for a frozen gas */
    int64_t nbins = (int64_t)(2.0 * GRAINS_MODEL_HIST_HALF_WIDTH * GRAINS_MODEL_HIST_BINS_PER_SIGMA);
    size_t cap = (size_t)grains_model_sample_count(p);
    shared_block b;
    if (shared_alloc(&b, replicas, nbins, cap) != 0) {
        fprintf(stderr, "grains model: cannot map shared memory for %ld replicas\n", replicas);
        return -1;
    }
    fflush(NULL);
    long started = 0, finished = 0, running = 0;
    int failed = 0;
    while (finished < replicas) {
        while (!failed && running < jobs && started < replicas) {
            pid_t pid = fork();
            if (pid < 0) { failed = 1; break; }
            if (pid == 0) run_child(p, started, sigma_ref, &b, cap);
            ++started;
            ++running;
        }
        if (running == 0) break;
        int status;
        pid_t pid = wait(&status);
        if (pid < 0) { failed = 1; break; }
        --running;
        ++finished;
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) failed = 1;
        if (show) {
            fprintf(stderr, "\rgrains model: replicas done %ld/%ld", finished, replicas);
            fflush(stderr);
        }
    }
    while (running > 0 && wait(NULL) > 0) --running;
    if (show) fputc('\n', stderr);
    for (long k = 0; !failed && k < replicas; ++k)
        if (!b.slots[k].done) failed = 1;
    if (failed) {
        munmap(b.base, b.size);
        fprintf(stderr, "grains model: a replica failed\n");
        return -1;
    }

    *out = b.slots[0].res;
    /* the replicas are independent: the standard error of the kurtosis from their spread */
    double sk = 0.0, skk = 0.0;
    for (long k = 0; k < replicas; ++k) {
        const grains_histogram *h = &b.slots[k].res.hist; /* n and the sums are valid here */
        double m2 = h->n ? h->sum2 / (double)h->n : 0.0;
        double kurt = m2 > 0.0 ? h->sum4 / (double)h->n / (m2 * m2) : 0.0;
        sk += kurt;
        skk += kurt * kurt;
    }
    double mean = sk / (double)replicas, var = (skk / (double)replicas - mean * mean) * (double)replicas /
                                              (double)(replicas - 1);
    *kurtosis_err = sqrt(fmax(var, 0.0) / (double)replicas);
    if (grains_histogram_init(&out->hist, -GRAINS_MODEL_HIST_HALF_WIDTH * sigma_ref,
                              GRAINS_MODEL_HIST_HALF_WIDTH * sigma_ref, nbins) != 0) {
        munmap(b.base, b.size);
        return -1;
    }
    for (long k = 0; k < replicas; ++k) {
        const grains_model_result *r = &b.slots[k].res;
        grains_histogram src = r->hist;
        src.counts = b.counts + (size_t)k * (size_t)nbins;
        if (grains_histogram_merge(&out->hist, &src) != 0) {
            munmap(b.base, b.size);
            grains_histogram_free(&out->hist);
            return -1;
        }
        if (k == 0) continue;
        out->energy_start += r->energy_start;
        out->energy_end += r->energy_end;
        out->energy_in += r->energy_in;
        out->energy_lost += r->energy_lost;
        out->temperature_sum += r->temperature_sum;
        out->samples += r->samples;
        out->collisions += r->collisions;
        out->heatings += r->heatings;
        out->discarded += r->discarded;
        out->rejected += r->rejected;
        out->collisions_all += r->collisions_all;
        /* steps are the same in every replica */
    }
    /* replica 0's time series, copied out of the shared block */
    size_t len = out->series_len;
    *series_u64 = malloc((3 * cap + 1) * sizeof(uint64_t));
    *series_energy = malloc((cap + 1) * sizeof(double));
    if (!*series_u64 || !*series_energy) {
        munmap(b.base, b.size);
        grains_histogram_free(&out->hist);
        return -1;
    }
    memcpy(*series_u64, b.series_u64, 3 * cap * sizeof(uint64_t));
    memcpy(*series_energy, b.series_energy, cap * sizeof(double));
    attach_series(out, *series_u64, *series_energy, cap);
    out->series_len = len;
    munmap(b.base, b.size);
    return 0;
}

/* ---- outputs -------------------------------------------------------------- */

static int write_data(const char *dir, const grains_model_params *p, long replicas,
                      const grains_model_result *r, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    hid_t file = grains_h5_create(path);
    if (file < 0) {
        snprintf(err, errlen, "cannot write '%.400s': HDF5 cannot create it", path);
        return -1;
    }
    hid_t root = H5Gopen2(file, "/", H5P_DEFAULT);
    int rc = 0;
    rc |= grains_h5_write_params(root, "model", grains_model_param_table, p, (uint64_t)p->seed);
    rc |= grains_h5_set_attr_double(root, "replicas", (double)replicas);
    rc |= grains_h5_set_attr_double(root, "sigma_ref", r->sigma_ref);
    H5Gclose(root);
    rc |= grains_h5_write_histogram(file, "velocity/histogram", &r->hist);
    rc |= grains_h5_write_u64s(file, "timeseries/step", r->series_step, r->series_len);
    rc |= grains_h5_write_doubles(file, "timeseries/energy", r->series_energy, r->series_len);
    rc |= grains_h5_write_u64s(file, "timeseries/collisions", r->series_collisions, r->series_len);
    rc |= grains_h5_write_u64s(file, "timeseries/heatings", r->series_heatings, r->series_len);
    return grains_h5_commit(file, rc == 0, path, err, errlen);
}

static int write_summary(const char *dir, const grains_model_params *p, long replicas,
                         const grains_model_result *r, double kurtosis_err, double wall,
                         double all_collisions, char *err, size_t errlen)
{
    cJSON *s = grains_summary_new("model", grains_model_param_table, p, (uint64_t)p->seed);
    if (!s) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    /* time of the measuring phase of one replica: steps * dt */
    double t_measure = (double)r->steps * p->dt;
    double ms = grains_histogram_mean_square(&r->hist);
    double kurt = grains_histogram_kurtosis(&r->hist);
    cJSON_AddNumberToObject(s, "replicas", (double)replicas);
    cJSON_AddNumberToObject(s, "q", r->collisions ? (double)r->heatings / (2.0 * (double)r->collisions) : 0.0);
    cJSON_AddNumberToObject(s, "temperature", r->samples ? r->temperature_sum / (double)r->samples : 0.0);
    cJSON_AddNumberToObject(s, "sigma_x", sqrt(ms));
    cJSON_AddNumberToObject(s, "kurtosis_x", kurt);
    if (replicas > 1) cJSON_AddNumberToObject(s, "kurtosis_x_err", kurtosis_err);
    cJSON_AddNumberToObject(s, "a2", kurt / 3.0 - 1.0);
    cJSON_AddNumberToObject(s, "alpha_equivalent", grains_stretched_alpha_of_kurtosis(kurt));
    /* the exact steady values (maxwell kernel, H > 0, eta < 1; docs/model.md), only where exact */
    grains_model_moments exact;
    if (grains_model_moments_exact(p, &exact) == 0) {
        cJSON_AddNumberToObject(s, "kurtosis_x_exact", exact.kurtosis_x);
        cJSON_AddNumberToObject(s, "a2_exact", exact.kurtosis_x / 3.0 - 1.0);
        cJSON_AddNumberToObject(s, "alpha_equivalent_exact", grains_stretched_alpha_of_kurtosis(exact.kurtosis_x));
        cJSON_AddNumberToObject(s, "temperature_exact", exact.temperature);
        cJSON_AddNumberToObject(s, "energy_rel_var_exact", exact.energy_rel_var);
    }
    cJSON_AddNumberToObject(s, "collisions", (double)r->collisions);
    cJSON_AddNumberToObject(s, "heatings", (double)r->heatings);
    cJSON_AddNumberToObject(s, "discarded", (double)r->discarded);
    cJSON_AddNumberToObject(s, "rejected", (double)r->rejected);
    cJSON_AddNumberToObject(s, "samples", (double)r->samples);
    cJSON_AddNumberToObject(s, "measure_time", t_measure);
    cJSON_AddNumberToObject(s, "power_in", t_measure > 0 ? r->energy_in / (double)replicas / t_measure : 0.0);
    cJSON_AddNumberToObject(s, "power_lost", t_measure > 0 ? r->energy_lost / (double)replicas / t_measure : 0.0);
    cJSON_AddNumberToObject(s, "energy_in", r->energy_in);
    cJSON_AddNumberToObject(s, "energy_lost", r->energy_lost);
    cJSON_AddNumberToObject(s, "energy_start", r->energy_start);
    cJSON_AddNumberToObject(s, "energy_end", r->energy_end);
    cJSON_AddNumberToObject(s, "sigma_ref", r->sigma_ref);
    cJSON_AddNumberToObject(s, "histogram_underflow", (double)r->hist.underflow);
    cJSON_AddNumberToObject(s, "histogram_overflow", (double)r->hist.overflow);
    cJSON_AddNumberToObject(s, "wall_seconds", wall);
    cJSON_AddNumberToObject(s, "collisions_per_second", wall > 0 ? all_collisions / wall : 0.0);
    int rc = grains_summary_write(s, dir, err, errlen);
    cJSON_Delete(s);
    return rc;
}

int grains_cmd_model(int argc, char **argv)
{
    grains_model_params p;
    char err[GRAINS_ERR_LEN];
    if (grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: %s\n", err);
        return FAILURE;
    }
    const char *file = NULL, *out = NULL;
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    if (!sets) return FAILURE;
    size_t nsets = 0;
    int quiet = 0, force = 0;
    long replicas = 1, jobs = sysconf(_SC_NPROCESSORS_ONLN);
    if (jobs < 1) jobs = 1;
    int rc = BAD_INPUT;
    for (int a = 1; a < argc; ++a) {
        const char *arg = argv[a];
        const char *value = NULL;
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
            usage(stdout);
            free(sets);
            return 0;
        } else if (!strcmp(arg, "--quiet") || !strcmp(arg, "-q")) {
            quiet = 1;
        } else if (!strcmp(arg, "--force")) {
            force = 1;
        } else if (!strncmp(arg, "--set", 5) || !strncmp(arg, "--out", 5) ||
                   !strncmp(arg, "--replicas", 10) || !strncmp(arg, "--jobs", 6)) {
            const char *eq = strchr(arg, '=');
            size_t namelen = eq ? (size_t)(eq - arg) : strlen(arg);
            if (eq) value = eq + 1;
            else if (a + 1 < argc) value = argv[++a];
            else {
                fprintf(stderr, "grains model: %s needs a value\n", arg);
                goto done;
            }
            if (namelen == 5 && !strncmp(arg, "--set", 5)) sets[nsets++] = value;
            else if (namelen == 5 && !strncmp(arg, "--out", 5)) out = value;
            else if (namelen == 10 && !strncmp(arg, "--replicas", 10)) {
                if (parse_count("--replicas", value, 1000000, &replicas) != 0) goto done;
            } else if (namelen == 6 && !strncmp(arg, "--jobs", 6)) {
                if (parse_count("--jobs", value, 4096, &jobs) != 0) goto done;
            } else {
                fprintf(stderr, "grains model: unknown option '%s'\n", arg);
                goto done;
            }
        } else if (arg[0] == '-' && arg[1] != '\0') {
            fprintf(stderr, "grains model: unknown option '%s' (see grains model --help)\n", arg);
            goto done;
        } else if (!file) {
            file = arg;
        } else {
            fprintf(stderr, "grains model: more than one parameter file ('%s', '%s')\n", file, arg);
            goto done;
        }
    }
    if (file && grains_params_load_file(grains_model_param_table, &p, file, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: %s\n", err);
        goto done;
    }
    for (size_t k = 0; k < nsets; ++k) {
        if (grains_params_set(grains_model_param_table, &p, sets[k], err, sizeof err) != 0) {
            fprintf(stderr, "grains model: %s\n", err);
            goto done;
        }
    }
    if (grains_model_resolve(&p, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: %s\n", err);
        goto done;
    }
    if (!out) {
        fprintf(stderr, "grains model: --out DIR is required\n");
        goto done;
    }
    if (grains_output_check_dir(out, 0, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: --out %s\n", err);
        goto done;
    }
    if (jobs > replicas) jobs = replicas;
    /* a directory holding another run is bad input unless --force (grains/rundir.h) */
    if (grains_rundir_check(out, force, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: %s\n", err);
        goto done;
    }
    if (grains_output_make_dir(out, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: --out: %s\n", err);
        goto done;
    }

    rc = FAILURE;
    char *identity = grains_run_identity("model", grains_model_param_table, &p);
    if (!identity || grains_rundir_claim(out, "model", identity, err, sizeof err) != 0) {
        fprintf(stderr, "grains model: %s\n", identity ? err : "out of memory");
        free(identity);
        goto done;
    }
    free(identity);
    int show = !quiet && isatty(STDERR_FILENO);
    double t0 = now_seconds();
    grains_model_result res;
    memset(&res, 0, sizeof res);
    uint64_t *series_u64 = NULL;
    double *series_energy = NULL;
    double extra_collisions = 0.0;
    double kurtosis_err = NAN;
    if (replicas == 1) {
        size_t cap = (size_t)grains_model_sample_count(&p);
        series_u64 = malloc((3 * cap + 1) * sizeof(uint64_t));
        series_energy = malloc((cap + 1) * sizeof(double));
        if (!series_u64 || !series_energy) {
            fprintf(stderr, "grains model: out of memory\n");
            free(series_u64);
            free(series_energy);
            goto done;
        }
        attach_series(&res, series_u64, series_energy, cap);
        progress_ctx ctx = {show, -1};
        int ok = grains_model_run(&p, (uint64_t)p.seed, NAN, &res, show_progress, &ctx) == 0;
        if (show) fputc('\n', stderr);
        if (!ok) {
            fprintf(stderr, "grains model: run failed (out of memory?)\n");
            free(series_u64);
            free(series_energy);
            goto done;
        }
    } else if (run_replicas(&p, replicas, jobs, show, &res, &series_u64, &series_energy,
                            &extra_collisions, &kurtosis_err) != 0) {
        free(series_u64);
        free(series_energy);
        goto done;
    }
    double wall = now_seconds() - t0;
    if (write_data(out, &p, replicas, &res, err, sizeof err) != 0 ||
        write_summary(out, &p, replicas, &res, kurtosis_err, wall, (double)res.collisions_all + extra_collisions,
                      err, sizeof err) != 0) {
        fprintf(stderr, "grains model: %s\n", err);
    } else {
        rc = 0;
    }
    grains_histogram_free(&res.hist);
    free(series_u64);
    free(series_energy);
done:
    free(sets);
    return rc;
}
