/* The runs of `grains reproduce` go through the sweep runner (grains_sweep_run_tasks):
 * DIR/workspace/<id>/ holds a finished run (statepoint.json, summary.json, data.h5,
 * analysis.json and the tables); finished runs are skipped, so a repeated command
 * reuses them. Also small file helpers. */
#include "grains/analyze.h"
#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <dirent.h>

#include "grains/analyze.h"
#include "grains/keyvalue.h"
#include "grains/sweep.h"
#include "grains/tables.h"
#include "grains/util.h"
#include "reproduce_internal.h"

int rp_mkdirs(const char *path)
{
    char buf[RP_PATH];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; *p; ++p)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buf, 0777) && errno != EEXIST) return -1;
            *p = '/';
        }
    if (mkdir(buf, 0777) && errno != EEXIST) return -1;
    return 0;
}

char *rp_read_text(const char *path)
{
    char *text, why[GRAINS_ERR_LEN];
    size_t len;
    /* a regular file only (a FIFO would block): grains_kv_read_bytes refuses the rest */
    return grains_kv_read_bytes(path, &text, &len, why, sizeof why) == 0 ? text : NULL;
}

FILE *rp_out_open(grains_out *o, const char *path)
{
    char err[GRAINS_ERR_LEN];
    if (grains_out_open_path(o, path, err, sizeof err) == 0) return o->f;
    grains_print_line(stderr, "grains reproduce: %s", err);
    return NULL;
}

int rp_out_close(grains_out *o)
{
    char err[GRAINS_ERR_LEN];
    if (grains_out_commit(o, err, sizeof err) == 0) return 0;
    grains_print_line(stderr, "grains reproduce: %s", err);
    return -1;
}

int rp_copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb");
    if (!in) return -1;
    grains_out o;
    FILE *out = rp_out_open(&o, to);
    if (!out) { fclose(in); return -1; }
    char buf[1 << 15];
    size_t n;
    int rc = 0;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, n, out) != n) rc = -1;
    if (ferror(in)) rc = -1;
    fclose(in);
    if (rc) grains_out_discard(&o);
    else rc = rp_out_close(&o);
    return rc;
}

static int exists(const char *dir, const char *name)
{
    char path[RP_PATH + 64];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return access(path, F_OK) == 0;
}

static int finished(const rp_run *r)
{
    return exists(r->dir, "statepoint.json") && exists(r->dir, "summary.json") && exists(r->dir, "analysis.json");
}

/* Whether a loaded run's analysis.json is of this grains' analysis version
 * (grains/analyze.h); a run of another version is analysed again from its data.h5, so
 * the report uses this grains' fits only. */
static int analysis_is_current(const rp_run *r)
{
    const cJSON *v = r->analysis ? cJSON_GetObjectItemCaseSensitive(r->analysis, "analysis_version") : NULL;
    return cJSON_IsNumber(v) && v->valuedouble == GRAINS_ANALYSIS_VERSION;
}

void rp_load_results(rp_context *ctx, rp_run *r)
{
    (void)ctx;
    char path[RP_PATH + 64];
    char *text;
    cJSON_Delete(r->summary);
    cJSON_Delete(r->analysis);
    r->summary = r->analysis = NULL;
    snprintf(path, sizeof path, "%s/summary.json", r->dir);
    if ((text = rp_read_text(path))) { r->summary = cJSON_Parse(text); free(text); }
    snprintf(path, sizeof path, "%s/analysis.json", r->dir);
    if ((text = rp_read_text(path))) { r->analysis = cJSON_Parse(text); free(text); }
    if (!r->summary || !r->analysis) {
        r->state = RP_FAILED;
        snprintf(r->error, sizeof r->error, "summary.json or analysis.json unreadable");
    }
}

/* The last line of the log of a failed run (the sweep keeps it in .sweep/tmp/<id>.<pid>/). */
static void failure_reason(const rp_context *ctx, const rp_run *r, char *out, size_t len)
{
    snprintf(out, len, "run failed (no log found)");
    char tmp[RP_PATH];
    snprintf(tmp, sizeof tmp, "%s/.sweep/tmp", ctx->opt->out_dir);
    DIR *d = opendir(tmp);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, r->hash, strlen(r->hash))) continue;
        char path[2 * RP_PATH];
        snprintf(path, sizeof path, "%s/%s/sweep.log", tmp, e->d_name);
        char *text = rp_read_text(path);
        if (!text) continue;
        char *end = text + strlen(text);
        while (end > text && (end[-1] == '\n' || end[-1] == '\r')) *--end = '\0';
        size_t last = (size_t)(end - text); /* start of the last line */
        while (last > 0 && text[last - 1] != '\n') --last;
        snprintf(out, len, "%s", text + last);
        free(text);
    }
    closedir(d);
}

/* The sweep writes DIR/results.tsv and DIR/summary.tsv over the runs of the group it
 * was given, and the next group's sweep would overwrite them: each group's pair is
 * moved to DIR/figures/<figure>/runs/<group>.results.tsv and .summary.tsv. */
static void keep_group_tables(const rp_context *ctx, const rp_figure *fig, const rp_group *g)
{
    char dir[RP_PATH];
    char sub[RP_PATH], why[1024];
    snprintf(dir, sizeof dir, "%s/figures/%s/runs", ctx->opt->out_dir, fig->name);
    snprintf(sub, sizeof sub, "figures/%s/runs", fig->name);
    if (grains_output_make_subdir(ctx->opt->out_dir, sub, why, sizeof why)) return;
    const char *tables[] = {GRAINS_TABLE_RESULTS, GRAINS_TABLE_SWEEP_SUMMARY};
    for (int k = 0; k < 2; ++k) {
        char from[RP_PATH], to[2 * RP_PATH];
        snprintf(from, sizeof from, "%s/%s", ctx->opt->out_dir, tables[k]);
        snprintf(to, sizeof to, "%s/%s.%s", dir, g->name, tables[k]);
        if (rename(from, to) != 0 && errno != ENOENT && !ctx->opt->quiet)
            grains_print_line(stderr, "reproduce: cannot move %s to %s: %s", from, to, strerror(errno));
    }
}

/* Analyse runs[0 .. n) again from their data.h5 (grains_analyze_dir), up to jobs at once,
 * each in a forked child (HDF5 is not thread-safe; the analysis has no other shared
 * state). A child sends its one-line error through a pipe; rc[k] is its status and
 * why[k] the message. Every result is collected before anything is reported, so the
 * messages and the reloaded results are those of the serial loop, in run order. */
static void analyse_again(rp_run *const *runs, int n, int jobs, int *rc, char (*why)[1024])
{
    if (jobs < 1) jobs = (int)sysconf(_SC_NPROCESSORS_ONLN);
    if (jobs < 1) jobs = 1;
    pid_t *pid = calloc((size_t)n + 1, sizeof *pid);
    int *pipe_of = calloc((size_t)n + 1, sizeof *pipe_of);
    int next = 0, running = 0;
    grains_analyze_options ao = grains_analyze_defaults();
    ao.skip_tables = RP_ANALYZE_SKIP_TABLES;
    while (next < n || running > 0) {
        while (next < n && running < jobs) {
            int k = next++, fds[2] = {-1, -1};
            why[k][0] = '\0';
            ao.skip_tables = runs[k]->keep_scaled ? RP_ANALYZE_SKIP_TABLES & ~GRAINS_ANALYZE_TABLE_SCALED
                                                  : RP_ANALYZE_SKIP_TABLES;
            fflush(NULL); /* the child must not write the parent's buffers again */
            pid_t child = pid && pipe_of && pipe(fds) == 0 ? fork() : -1;
            if (child == 0) {
                close(fds[0]);
                char msg[1024] = "";
                int status = grains_analyze_dir(runs[k]->dir, &ao, NULL, msg, sizeof msg);
                ssize_t unused = write(fds[1], msg, strlen(msg) + 1); /* < PIPE_BUF: never blocks */
                (void)unused;
                _exit(status < 0 || status > 125 ? 1 : status);
            }
            if (child < 0) { /* no pipe or no fork: here, in this process */
                if (fds[0] >= 0) close(fds[0]);
                if (fds[1] >= 0) close(fds[1]);
                rc[k] = grains_analyze_dir(runs[k]->dir, &ao, NULL, why[k], sizeof why[k]);
                continue;
            }
            close(fds[1]);
            pid[k] = child;
            pipe_of[k] = fds[0];
            ++running;
        }
        if (!running) break;
        int status;
        pid_t done = waitpid(-1, &status, 0);
        if (done < 0) {
            if (errno == EINTR) continue;
            break; /* no child left to wait for (cannot happen with running > 0) */
        }
        for (int k = 0; k < n; ++k) {
            if (!pid || pid[k] != done) continue;
            ssize_t got = read(pipe_of[k], why[k], sizeof why[k] - 1);
            why[k][got > 0 ? got : 0] = '\0';
            close(pipe_of[k]);
            pid[k] = 0;
            --running;
            if (WIFEXITED(status)) rc[k] = WEXITSTATUS(status);
            else {
                rc[k] = 1;
                snprintf(why[k], sizeof why[k], "grains analyze killed by signal %d", WTERMSIG(status));
            }
        }
    }
    free(pid);
    free(pipe_of);
}

/* A guess of a run's cost, only to start the longest runs first (the order changes no
 * result: every run is its own seed's). Disk-collisions D = n (equilibrate + measure)
 * times the seconds per disk-collision of its kind, fitted to the summary.json
 * wall_seconds of a quick reproduction (2026-12-25, sample clocks of issue 29, a loaded
 * machine: only the ratios count): wall heating 1.3e-6 + 2e-9/phi (1.7e-5 at phi =
 * 1.25e-4, where long free flights cross many cells; 1.5e-6 at 0.02-0.05), two-point
 * 1.8e-6, uniform 2.5e-7/phi up to 8e-6 (7-8e-6 at phi <= 0.02, 1.6e-6 at 0.1),
 * central-disc 5e-6, the model 3e-8 + 1.3e-8 (2q) (2q kicks per pair collision at q
 * heatings per collision per particle); plus 0.2 s for the analysis. */
static double run_param(const rp_run *r, const char *name, double fallback)
{
    const char *v = rp_param_get(r->params, r->nparams, name);
    return v ? strtod(v, NULL) : fallback;
}

static double run_cost(const rp_run *r)
{
#define PARAM(name, fallback) run_param(r, name, fallback)
    double n = PARAM("n", 100.0), eq = PARAM("equilibrate", 0.0), measure = PARAM("measure", 1000.0);
    double phi = fmax(PARAM("phi", 0.05), 1e-9);
    double per_disk_collision = 1.3e-6 + 2e-9 / phi; /* wall heating and the rest */
    const char *drive = rp_param_get(r->params, r->nparams, "drive");
    if (!strcmp(r->command, "model")) {
        double q = PARAM("q", PARAM("H", 1.0) / (2.0 * PARAM("C", 1.0)));
        per_disk_collision = 3e-8 + 1.3e-8 * 2.0 * fmax(q, 0.0);
    } else if (drive && !strcmp(drive, "uniform")) {
        per_disk_collision = fmin(8e-6, 2.5e-7 / phi);
    } else if (drive && !strcmp(drive, "central-disc")) {
        per_disk_collision = 5e-6;
    } else if (drive && !strcmp(drive, "two-point")) {
        per_disk_collision = 1.8e-6;
    }
#undef PARAM
    double cost = n * (eq + measure) * per_disk_collision + 0.2;
    return isfinite(cost) ? cost : 0.0;
}

typedef struct pool_task {
    grains_sweep_task task;
    double cost;
    int order; /* first appearance: ties keep the presets' order */
} pool_task;

static int by_cost_descending(const void *a, const void *b)
{
    const pool_task *x = a, *y = b;
    if (x->cost != y->cost) return x->cost > y->cost ? -1 : 1;
    return (x->order > y->order) - (x->order < y->order);
}

/* Every group of this pass with runs to load: their unfinished runs go to one pool of
 * --jobs workers, the longest (run_cost) first, so that no core idles at the end of a
 * group while the next group's runs wait, and the longest run does not start last.
 * Then, per group in the presets' order: its runs loaded, finished runs of an older
 * analysis version analysed again (all of the pass together, --jobs at once), and its
 * sweep tables written. Messages and results do not depend on the order runs finish in. */
int rp_execute_runs(rp_context *ctx, char *err, size_t errlen)
{
    (void)err;
    (void)errlen;
    grains_sweep_options sopt = {.jobs = ctx->opt->jobs, .quiet = ctx->opt->quiet, .grains_exe = ctx->opt->grains_exe};
    int ngroups = 0;
    for (int i = 0; i < ctx->nfigures; ++i) ngroups += ctx->figures[i].ngroups;
    rp_group **groups = calloc((size_t)ngroups + 1, sizeof *groups);
    rp_figure **figure_of = calloc((size_t)ngroups + 1, sizeof *figure_of);
    int *already = calloc((size_t)ngroups + 1, sizeof *already);
    pool_task *tasks = calloc(RP_MAX_RUNS + 1, sizeof *tasks);
    rp_run **stale = calloc(RP_MAX_RUNS + 1, sizeof *stale);
    int *stale_rc = calloc(RP_MAX_RUNS + 1, sizeof *stale_rc);
    char (*stale_why)[1024] = calloc(RP_MAX_RUNS + 1, sizeof *stale_why);
    if (!groups || !figure_of || !already || !tasks || !stale || !stale_rc || !stale_why) {
        free(groups); free(figure_of); free(already); free(tasks); free(stale); free(stale_rc); free(stale_why);
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    int nused = 0, ntasks = 0;
    for (int i = 0; i < ctx->nfigures; ++i)
        for (int k = 0; k < ctx->figures[i].ngroups; ++k) {
            rp_group *g = &ctx->figures[i].groups[k];
            int pending = 0;
            for (int j = 0; j < g->nruns; ++j) pending |= ctx->runs[g->runs[j]].state == RP_PENDING;
            if (!g->spec || !pending) continue;
            int done = 0;
            for (int j = 0; j < g->nruns; ++j) done += finished(&ctx->runs[g->runs[j]]);
            if (!ctx->opt->quiet)
                grains_print_line(stderr, "reproduce: %s/%s: %d runs (%d finished before)", ctx->figures[i].name, g->name,
                        g->nruns, done);
            /* the group's jobs, each run once (figures share runs: the same id in two groups) */
            size_t njobs = grains_sweep_spec_size(g->spec);
            for (size_t q = 0; q < njobs && q < RP_MAX_GROUP_RUNS; ++q) {
                const grains_sweep_job *job = grains_sweep_spec_job(g->spec, q);
                int seen = 0;
                for (int t = 0; t < ntasks && !seen; ++t)
                    seen = !strcmp(grains_sweep_spec_job(tasks[t].task.spec, tasks[t].task.job)->id, job->id);
                if (seen || ntasks >= RP_MAX_RUNS) continue;
                tasks[ntasks] = (pool_task){.task = {.spec = g->spec, .job = q}, .cost = run_cost(&ctx->runs[g->runs[q]]),
                                            .order = ntasks};
                ++ntasks;
            }
            groups[nused] = g;
            figure_of[nused] = &ctx->figures[i];
            already[nused++] = done;
        }
    if (!nused) goto out;
    qsort(tasks, (size_t)ntasks, sizeof *tasks, by_cost_descending);
    grains_sweep_task *order = calloc((size_t)ntasks + 1, sizeof *order);
    if (!order) {
        snprintf(err, errlen, "out of memory");
        goto out;
    }
    for (int t = 0; t < ntasks; ++t) order[t] = tasks[t].task;
    double t0 = grains_now_seconds();
    char why[1024];
    /* a failed run does not stop the others; its figure says so */
    if (grains_sweep_run_tasks(order, (size_t)ntasks, ctx->opt->out_dir, &sopt, why, sizeof why) && !ctx->opt->quiet)
        grains_print_line(stderr, "reproduce: %s", why);
    free(order);
    double seconds = grains_now_seconds() - t0;
    int nstale = 0;
    for (int u = 0; u < nused; ++u) {
        rp_group *g = groups[u];
        int failed = 0;
        for (int j = 0; j < g->nruns; ++j) {
            rp_run *r = &ctx->runs[g->runs[j]];
            if (r->state != RP_PENDING) continue;
            if (finished(r)) {
                r->reused = already[u] == g->nruns;
                r->state = RP_DONE;
                r->seconds = seconds;
                rp_load_results(ctx, r);
                if (r->state == RP_DONE && !analysis_is_current(r)) stale[nstale++] = r;
            } else {
                r->state = RP_FAILED;
                ++failed;
                failure_reason(ctx, r, r->error, sizeof r->error);
            }
        }
        if (failed && !ctx->opt->quiet)
            grains_print_line(stderr, "reproduce: %s/%s: %d of %d runs failed (rerun to retry them)", figure_of[u]->name,
                    g->name, failed, g->nruns);
    }
    /* finished runs of an older analysis version: analysed again, --jobs at once */
    if (nstale) analyse_again(stale, nstale, ctx->opt->jobs, stale_rc, stale_why);
    for (int k = 0; k < nstale; ++k) {
        rp_run *r = stale[k];
        if (stale_rc[k] != 0) {
            r->state = RP_FAILED;
            snprintf(r->error, sizeof r->error, "analysing again (older analysis version): %.150s", stale_why[k]);
        } else {
            rp_load_results(ctx, r);
            r->reanalysed = 1;
        }
    }
    for (int u = 0; u < nused; ++u) {
        rp_group *g = groups[u];
        int reanalysed = 0;
        for (int j = 0; j < g->nruns; ++j) reanalysed += ctx->runs[g->runs[j]].reanalysed;
        /* the group's sweep tables, from the runs as analysed now */
        char agg_err[1024];
        if (grains_sweep_aggregate(g->spec, ctx->opt->out_dir, agg_err, sizeof agg_err) != 0 && !ctx->opt->quiet)
            grains_print_line(stderr, "reproduce: %s/%s: %s", figure_of[u]->name, g->name, agg_err);
        keep_group_tables(ctx, figure_of[u], g);
        if (reanalysed && !ctx->opt->quiet)
            grains_print_line(stderr, "reproduce: %s/%s: %d finished runs analysed again (their analysis.json was of an "
                    "older analysis version)", figure_of[u]->name, g->name, reanalysed);
    }
out:
    free(groups); free(figure_of); free(already); free(tasks); free(stale); free(stale_rc); free(stale_why);
    return 0;
}
