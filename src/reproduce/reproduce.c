/* grains reproduce: load the presets, run what is missing, make the figures and
 * the report. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/rundir.h"
#include "grains/util.h"
#include "reproduce_internal.h"

int grains_reproduce_list(const char *presets_dir, char names[][64], int max, char *err, size_t errlen)
{
    char path[RP_PATH];
    snprintf(path, sizeof path, "%s/figures.list", presets_dir);
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "cannot read %s (use --presets DIR)", path);
        return -1;
    }
    char line[256];
    int n = 0, more = 0;
    while (fgets(line, sizeof line, f)) {
        char *s = line;
        while (*s == ' ' || *s == '\t') ++s;
        s[strcspn(s, " \t\r\n#")] = '\0';
        if (!*s) continue;
        if (n < max) snprintf(names[n++], 64, "%.63s", s);
        else more = 1;
    }
    int unread = ferror(f);
    fclose(f);
    /* nothing to reproduce, or names dropped silently, is a bad preset folder */
    if (unread) {
        snprintf(err, errlen, "cannot read %s", path);
        return -1;
    }
    if (!n) {
        snprintf(err, errlen, "%s names no figure (one figure folder name per line)", path);
        return -1;
    }
    if (more) {
        snprintf(err, errlen, "%s names more than %d figures", path, max);
        return -1;
    }
    return n;
}

/* Mark every plain group that a group of the same figure references ("@name{"). */
static void mark_referenced(rp_figure *fig)
{
    for (int k = 0; k < fig->ngroups; ++k) {
        const rp_group *g = &fig->groups[k];
        if (!g->has_references) continue;
        for (const char *p = strchr(g->spec_text, '@'); p; p = strchr(p + 1, '@')) {
            size_t len = strcspn(p + 1, "{");
            for (int j = 0; j < fig->ngroups; ++j) {
                rp_group *h = &fig->groups[j];
                if (strlen(h->name) == len && !strncmp(h->name, p + 1, len)) h->referenced = 1;
            }
        }
    }
}

/* Which groups a stage instantiates: 0 the plain groups that others reference, 1 every
 * other group (the referencing ones can be resolved once stage 0 has run). Stage 0 is
 * small (the fcompare simulations), so the referencing groups' runs share the one large
 * pool with all the rest instead of running alone after it, with a core idle at its end. */
static int in_stage(const rp_group *g, int stage)
{
    return stage == 0 ? !g->has_references && g->referenced : g->has_references || !g->referenced;
}

/* Instantiate every group (the referenced ones first: references need their runs done) and run. */
static int run_all(rp_context *ctx, char *err, size_t errlen)
{
    for (int i = 0; i < ctx->nfigures; ++i) mark_referenced(&ctx->figures[i]);
    for (int stage = 0; stage < 2; ++stage) {
        for (int i = 0; i < ctx->nfigures; ++i)
            for (int k = 0; k < ctx->figures[i].ngroups; ++k) {
                rp_group *g = &ctx->figures[i].groups[k];
                if (!in_stage(g, stage)) continue;
                char why[512];
                if (rp_instantiate_group(ctx, &ctx->figures[i], g, why, sizeof why)) {
                    if (!g->has_references) {
                        snprintf(err, errlen, "%s", why);
                        return 2;
                    }
                    /* the runs it depends on failed: the figure says so */
                    snprintf(ctx->figures[i].problem, sizeof ctx->figures[i].problem, "group %s not run: %.400s",
                             g->name, why);
                    g->nruns = 0;
                }
            }
        int rc = rp_execute_runs(ctx, err, errlen);
        if (rc) return rc;
    }
    return 0;
}

/* the body of grains_reproduce_execute, with a buffer for the figure names */
static int reproduce_figures(const grains_reproduce_options *opt, char (*names)[64], char *err, size_t errlen);

int grains_reproduce_execute(const grains_reproduce_options *opt, char *err, size_t errlen)
{
    char (*names)[64] = calloc(GRAINS_REPRODUCE_MAX_FIGURES, sizeof *names);
    if (!names) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    int rc = reproduce_figures(opt, names, err, errlen);
    free(names);
    return rc;
}

static int reproduce_figures(const grains_reproduce_options *opt, char (*names)[64], char *err, size_t errlen)
{
    int nnames = grains_reproduce_list(opt->presets_dir, names, GRAINS_REPRODUCE_MAX_FIGURES, err, errlen);
    if (nnames < 0) return 2;
    for (int i = 0; i < opt->nfigures; ++i) {
        int known = 0;
        for (int k = 0; k < nnames; ++k) known |= !strcmp(names[k], opt->figures[i]);
        if (!known) {
            snprintf(err, errlen, "unknown figure '%s' (grains reproduce --list shows the names)", opt->figures[i]);
            return 2;
        }
    }
    rp_context ctx = {.opt = opt};
    ctx.figures = calloc(GRAINS_REPRODUCE_MAX_FIGURES, sizeof *ctx.figures);
    ctx.runs = calloc(RP_MAX_RUNS, sizeof *ctx.runs);
    if (!ctx.figures || !ctx.runs) {
        free(ctx.figures);
        free(ctx.runs);
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    int rc = 0;
    /* figures in the paper's order, whatever the order on the command line */
    for (int k = 0; k < nnames && !rc; ++k) {
        int wanted = !opt->nfigures;
        for (int i = 0; i < opt->nfigures; ++i) wanted |= !strcmp(names[k], opt->figures[i]);
        if (!wanted) continue;
        if (rp_load_figure(opt->presets_dir, names[k], opt->quick, opt->scale, &ctx.figures[ctx.nfigures], err,
                           errlen)) {
            rp_free_figure(&ctx.figures[ctx.nfigures]);
            rc = 2;
        }
        else
            ++ctx.nfigures;
    }
    if (!rc && rp_read_paper_values(&ctx, err, errlen)) rc = 2;
    if (!rc && rp_read_beyond_values(&ctx, err, errlen)) rc = 2;
    double start = grains_now_seconds();
    if (!rc && rp_mkdirs(opt->out_dir)) {
        snprintf(err, errlen, "--out '%s': cannot create it (%s)", opt->out_dir, strerror(errno));
        rc = 2;
    }
    /* one writer of DIR (grains/rundir.h): a second reproduce into it is refused at once
     * (exit 2, naming the holder), instead of failing every run on the sweep's lock and
     * writing a report of missing figures over the first one's */
    grains_run_lock lock = {.fd = -1};
    if (!rc) rc = grains_rundir_lock(opt->out_dir, &lock, err, errlen);
    if (!rc) rc = run_all(&ctx, err, errlen);
    if (!rc) rp_make_figures(&ctx);
    for (int i = 0; i < ctx.nfigures && !rc; ++i) {
        if (!opt->quiet)
            grains_print_line(stderr, "reproduce: figure %s %s%s%s", ctx.figures[i].name,
                    ctx.figures[i].made ? "made" : "NOT made", ctx.figures[i].problem[0] ? ": " : "",
                    ctx.figures[i].problem);
    }
    ctx.wall_seconds = grains_now_seconds() - start;
    if (!rc) rc = rp_write_report(&ctx, err, errlen);
    if (!rc && !opt->quiet) grains_print_line(stderr, "reproduce: report %s/report/index.html (%.0f s)", opt->out_dir, ctx.wall_seconds);
    grains_rundir_unlock(&lock);
    for (int i = 0; i < ctx.nruns; ++i) {
        cJSON_Delete(ctx.runs[i].summary);
        cJSON_Delete(ctx.runs[i].analysis);
    }
    for (int i = 0; i < ctx.nfigures; ++i) rp_free_figure(&ctx.figures[i]);
    free(ctx.paper_values);
    free(ctx.beyond_values);
    free(ctx.figures);
    free(ctx.runs);
    return rc;
}
