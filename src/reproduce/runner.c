/* The runs of `grains reproduce` go through the sweep runner (grains_sweep_run):
 * DIR/workspace/<id>/ holds a finished run (statepoint.json, summary.json, data.h5,
 * analysis.json and the tables); finished runs are skipped, so a repeated command
 * reuses them. Also small file helpers. */
#include "grains/analyze.h"
#include <errno.h>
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
    fprintf(stderr, "grains reproduce: %s\n", err);
    return NULL;
}

int rp_out_close(grains_out *o)
{
    char err[GRAINS_ERR_LEN];
    if (grains_out_commit(o, err, sizeof err) == 0) return 0;
    fprintf(stderr, "grains reproduce: %s\n", err);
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
        char *start = strrchr(text, '\n');
        snprintf(out, len, "%s", start ? start + 1 : text);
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
    snprintf(dir, sizeof dir, "%s/figures/%s/runs", ctx->opt->out_dir, fig->name);
    if (rp_mkdirs(dir)) return;
    const char *tables[] = {GRAINS_TABLE_RESULTS, GRAINS_TABLE_SWEEP_SUMMARY};
    for (int k = 0; k < 2; ++k) {
        char from[RP_PATH], to[2 * RP_PATH];
        snprintf(from, sizeof from, "%s/%s", ctx->opt->out_dir, tables[k]);
        snprintf(to, sizeof to, "%s/%s.%s", dir, g->name, tables[k]);
        if (rename(from, to) != 0 && errno != ENOENT && !ctx->opt->quiet)
            fprintf(stderr, "reproduce: cannot move %s to %s: %s\n", from, to, strerror(errno));
    }
}

int rp_execute_runs(rp_context *ctx, char *err, size_t errlen)
{
    grains_sweep_options sopt = {.jobs = ctx->opt->jobs, .quiet = ctx->opt->quiet, .grains_exe = ctx->opt->grains_exe};
    for (int i = 0; i < ctx->nfigures; ++i)
        for (int k = 0; k < ctx->figures[i].ngroups; ++k) {
            rp_group *g = &ctx->figures[i].groups[k];
            int pending = 0;
            for (int j = 0; j < g->nruns; ++j) pending |= ctx->runs[g->runs[j]].state == RP_PENDING;
            if (!g->spec || !pending) continue;
            int already = 0;
            for (int j = 0; j < g->nruns; ++j) already += finished(&ctx->runs[g->runs[j]]);
            char why[1024];
            if (!ctx->opt->quiet)
                fprintf(stderr, "reproduce: %s/%s: %d runs (%d finished before)\n", ctx->figures[i].name, g->name,
                        g->nruns, already);
            double t0 = grains_now_seconds();
            /* a failed run does not stop the others; its figure says so */
            if (grains_sweep_run(g->spec, ctx->opt->out_dir, &sopt, why, sizeof why) && !ctx->opt->quiet)
                fprintf(stderr, "reproduce: %s/%s: %s\n", ctx->figures[i].name, g->name, why);
            keep_group_tables(ctx, &ctx->figures[i], g);
            double seconds = grains_now_seconds() - t0;
            int reanalysed = 0;
            for (int j = 0; j < g->nruns; ++j) {
                rp_run *r = &ctx->runs[g->runs[j]];
                if (r->state != RP_PENDING) continue;
                if (finished(r)) {
                    r->reused = already == g->nruns;
                    r->state = RP_DONE;
                    r->seconds = seconds;
                    rp_load_results(ctx, r);
                    if (r->state == RP_DONE && !analysis_is_current(r)) {
                        char why[1024];
                        if (grains_analyze_dir(r->dir, NULL, NULL, why, sizeof why) != 0) {
                            r->state = RP_FAILED;
                            snprintf(r->error, sizeof r->error, "analysing again (older analysis version): %.150s",
                                     why);
                        } else {
                            ++reanalysed;
                            rp_load_results(ctx, r);
                        }
                    }
                } else {
                    r->state = RP_FAILED;
                    failure_reason(ctx, r, r->error, sizeof r->error);
                }
            }
            if (reanalysed && !ctx->opt->quiet)
                fprintf(stderr, "reproduce: %s/%s: %d finished runs analysed again (their analysis.json was of an "
                        "older analysis version)\n", ctx->figures[i].name, g->name, reanalysed);
        }
    (void)err;
    (void)errlen;
    return 0;
}
