/* DIR/report/index.html: every figure with its parameters and statistics, and the
 * paper's quantitative statements (presets/paper_values.tsv) beside our values read
 * from the run outputs, with a verdict. Also DIR/report/values.tsv (the same table). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reproduce_internal.h"

static void html_text(FILE *f, const char *s)
{
    for (; *s; ++s) {
        if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '&') fputs("&amp;", f);
        else fputc(*s, f);
    }
}

static rp_figure *find_figure(rp_context *ctx, const char *name)
{
    for (int i = 0; i < ctx->nfigures; ++i)
        if (!strcmp(ctx->figures[i].name, name)) return &ctx->figures[i];
    return NULL;
}

/* "group{k=v}@analysis:path" */
typedef struct source_ref {
    char group[64], selector[256], file[16], path[128];
} source_ref;

static int parse_source(const char *s, source_ref *ref)
{
    memset(ref, 0, sizeof *ref);
    const char *at = strchr(s, '@');
    if (!at) return -1;
    const char *brace = strchr(s, '{');
    const char *group_end = brace && brace < at ? brace : at;
    snprintf(ref->group, sizeof ref->group, "%.*s", (int)(group_end - s), s);
    if (brace && brace < at) {
        const char *close = strchr(brace, '}');
        if (!close || close > at) return -1;
        snprintf(ref->selector, sizeof ref->selector, "%.*s", (int)(close - brace - 1), brace + 1);
    }
    const char *colon = strchr(at, ':');
    if (!colon) return -1;
    snprintf(ref->file, sizeof ref->file, "%.*s", (int)(colon - at - 1), at + 1);
    snprintf(ref->path, sizeof ref->path, "%s", colon + 1);
    return 0;
}

static const cJSON *run_file(const rp_run *r, const char *file)
{
    return !strcmp(file, "summary") ? r->summary : r->analysis;
}

static double run_value(const rp_run *r, const source_ref *ref, double *err)
{
    if (!strcmp(ref->file, "summary") && !strcmp(ref->path, "q")) return rp_run_q(r, err);
    char err_path[160];
    snprintf(err_path, sizeof err_path, "%s_err", ref->path);
    *err = rp_json_number(run_file(r, ref->file), err_path);
    return rp_json_number(run_file(r, ref->file), ref->path);
}

typedef struct statement_result {
    char ours[256], verdict[640];
    int agrees; /* 1 agrees, 0 differs, -1 not evaluated */
} statement_result;

static void evaluate(rp_context *ctx, const char *figure, const char *paper, double paper_unc, const char *kind,
                     const char *source, const char *note, statement_result *res)
{
    res->agrees = -1;
    snprintf(res->ours, sizeof res->ours, "—");
    if (!strcmp(kind, "none")) {
        snprintf(res->verdict, sizeof res->verdict, "not evaluated: %s", note);
        return;
    }
    rp_figure *fig = find_figure(ctx, figure);
    if (!fig) {
        snprintf(res->verdict, sizeof res->verdict, "not run (figure %s not selected)", figure);
        return;
    }
    if (!strcmp(kind, "qlaw")) {
        int runs[RP_MAX_RUNS], n = 0;
        char groups[256];
        snprintf(groups, sizeof groups, "%s", source);
        for (char *save = NULL, *g = strtok_r(groups, ",", &save); g; g = strtok_r(NULL, ",", &save)) {
            rp_group *grp = rp_find_group(fig, g);
            for (int i = 0; grp && i < grp->nruns && n < RP_MAX_RUNS; ++i) runs[n++] = grp->runs[i];
        }
        double b, b_err, a;
        int used = rp_fit_q_law(ctx, runs, n, &b, &b_err, &a);
        if (used < 3) {
            snprintf(res->verdict, sizeof res->verdict, "not enough finished runs (%d)", used);
            return;
        }
        double want = strtod(paper, NULL);
        snprintf(res->ours, sizeof res->ours, "%.3f ± %.3f (%d runs)", b, b_err, used);
        double comb = sqrt(b_err * b_err + paper_unc * paper_unc), diff = b - want;
        res->agrees = fabs(diff) <= 2 * comb;
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
        else snprintf(res->verdict, sizeof res->verdict, "differs by %+.3g (%.1f σ)", diff, fabs(diff) / comb);
        return;
    }
    source_ref ref;
    rp_group *g;
    if (parse_source(source, &ref) || !(g = rp_find_group(fig, ref.group))) {
        snprintf(res->verdict, sizeof res->verdict, "bad source '%s' in paper_values.tsv", source);
        return;
    }
    int runs[RP_MAX_GROUP_RUNS];
    int n = rp_select(ctx, g, ref.selector, runs, RP_MAX_GROUP_RUNS);
    if (!n) {
        snprintf(res->verdict, sizeof res->verdict, "no run matches %s", source);
        return;
    }
    for (int i = 0; i < n; ++i)
        if (ctx->runs[runs[i]].state != RP_DONE) {
            snprintf(res->verdict, sizeof res->verdict, "run failed: %s", ctx->runs[runs[i]].error);
            return;
        }
    if (!strcmp(kind, "verdict")) {
        const cJSON *v = rp_json_path(run_file(&ctx->runs[runs[0]], ref.file), ref.path);
        const char *s = cJSON_IsString(v) ? v->valuestring : cJSON_IsBool(v) ? (cJSON_IsTrue(v) ? "true" : "false") : "null";
        snprintf(res->ours, sizeof res->ours, "%s", s);
        res->agrees = !strcmp(s, paper);
        snprintf(res->verdict, sizeof res->verdict, res->agrees ? "agrees" : "differs (ours: %s)", s);
        return;
    }
    if (!strcmp(kind, "transition")) {
        /* highest eta whose source flag (cluster.clustered, n6r.bimodal) is true and the lowest eta above it where it is not */
        double lo = -1, hi = 2;
        for (int i = 0; i < n; ++i) {
            rp_run *r = &ctx->runs[runs[i]];
            double eta = strtod(rp_param_get(r->params, r->nparams, "eta"), NULL);
            if (cJSON_IsTrue(rp_json_path(r->analysis, ref.path)) && eta > lo) lo = eta;
        }
        for (int i = 0; i < n; ++i) {
            rp_run *r = &ctx->runs[runs[i]];
            double eta = strtod(rp_param_get(r->params, r->nparams, "eta"), NULL);
            if (!cJSON_IsTrue(rp_json_path(r->analysis, ref.path)) && eta > lo && eta < hi) hi = eta;
        }
        double plo = 0, phi_ = 0;
        sscanf(paper, "%lf-%lf", &plo, &phi_);
        if (lo < 0) {
            snprintf(res->ours, sizeof res->ours, "no clustered run (all uniform gas)");
            res->agrees = 0;
            snprintf(res->verdict, sizeof res->verdict, "differs: no cluster down to the lowest eta");
            return;
        }
        if (hi > 1.5) {
            snprintf(res->ours, sizeof res->ours, "clustered at every eta (up to %.2f)", lo);
            res->agrees = 0;
            snprintf(res->verdict, sizeof res->verdict, "differs: clustered at every eta");
            return;
        }
        snprintf(res->ours, sizeof res->ours, "between eta = %.2f (clustered) and %.2f (uniform)", lo, hi);
        res->agrees = lo < phi_ && hi > plo; /* the two intervals overlap */
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
        else snprintf(res->verdict, sizeof res->verdict, "differs: transition %s the paper's range",
                      lo >= phi_ ? "above" : "below");
        return;
    }
    double value, err;
    if (!strcmp(kind, "spread")) {
        double vmin = INFINITY, vmax = -INFINITY, emin = NAN, emax = NAN;
        for (int i = 0; i < n; ++i) {
            double e, v = run_value(&ctx->runs[runs[i]], &ref, &e);
            if (!isfinite(v)) continue;
            if (v < vmin) { vmin = v; emin = e; }
            if (v > vmax) { vmax = v; emax = e; }
        }
        value = vmax - vmin;
        err = sqrt(emin * emin + emax * emax);
    } else {
        value = run_value(&ctx->runs[runs[0]], &ref, &err);
    }
    if (!isfinite(value)) {
        snprintf(res->verdict, sizeof res->verdict, "our run gives no %s (e.g. too few points for the fit)", ref.path);
        return;
    }
    double want = strtod(paper, NULL);
    if (isfinite(err)) snprintf(res->ours, sizeof res->ours, "%.3g ± %.2g", value, err);
    else snprintf(res->ours, sizeof res->ours, "%.3g", value);
    if (!strcmp(kind, "below")) { /* the paper gives a bound: agrees unless 2 sigma above it */
        double e = isfinite(err) ? err : 0.0;
        res->agrees = value - 2.0 * e <= want;
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees (below %g)", want);
        else snprintf(res->verdict, sizeof res->verdict, "differs: %.3g is above %g (%.1f σ)", value, want,
                      e > 0 ? (value - want) / e : INFINITY);
        return;
    }
    double comb = sqrt((isfinite(err) ? err * err : 0) + paper_unc * paper_unc), diff = value - want;
    res->agrees = comb > 0 ? fabs(diff) <= 2 * comb : diff == 0;
    if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
    else if (want != 0)
        snprintf(res->verdict, sizeof res->verdict, "differs by %+.3g (%+.0f%%, %.1f σ)", diff, 100 * diff / want,
                 comb > 0 ? fabs(diff) / comb : INFINITY);
    else snprintf(res->verdict, sizeof res->verdict, "differs by %+.3g (%.1f σ)", diff, fabs(diff) / comb);
}

/* "n=350, phi=0.02, eta ∈ {0.8, 0.6}" over the runs of a group */
static void describe_group(rp_context *ctx, const rp_group *g, char *out, size_t len)
{
    size_t used = 0;
    out[0] = '\0';
    if (!g->nruns) return;
    const rp_run *first = &ctx->runs[g->runs[0]];
    used += (size_t)snprintf(out + used, len - used, "%s: ", first->command);
    for (int p = 0; p < first->nparams && used < len; ++p) {
        const char *name = first->params[p].name;
        char values[512] = "";
        size_t vu = 0;
        int varied = 0;
        for (int i = 0; i < g->nruns; ++i) {
            const char *v = rp_param_get(ctx->runs[g->runs[i]].params, ctx->runs[g->runs[i]].nparams, name);
            if (!v) v = "default";
            if (strcmp(v, first->params[p].value)) varied = 1;
            if (!strstr(values, v) && vu < sizeof values)
                vu += (size_t)snprintf(values + vu, sizeof values - vu, "%s%s", vu ? ", " : "", v);
        }
        if (varied) used += (size_t)snprintf(out + used, len - used, "%s%s ∈ {%s}", p ? "; " : "", name, values);
        else used += (size_t)snprintf(out + used, len - used, "%s%s = %s", p ? "; " : "", name, first->params[p].value);
    }
}

static void figure_statistics(rp_context *ctx, const rp_figure *fig, FILE *f)
{
    for (int k = 0; k < fig->ngroups; ++k) {
        const rp_group *g = &fig->groups[k];
        char desc[4096];
        describe_group(ctx, g, desc, sizeof desc);
        double samples = 0, values = 0, seconds = 0;
        int done = 0, failed = 0, reused = 0;
        for (int i = 0; i < g->nruns; ++i) {
            const rp_run *r = &ctx->runs[g->runs[i]];
            if (r->state != RP_DONE) { ++failed; continue; }
            ++done;
            reused += r->reused;
            samples += rp_json_number(r->summary, "samples");
            double nv = rp_json_number(r->analysis, "n_values");
            if (isfinite(nv)) values += nv;
            double ws = rp_json_number(r->summary, "wall_seconds");
            if (isfinite(ws)) seconds += ws;
        }
        fprintf(f, "<li><b>%s</b> (%d run%s", g->name, g->nruns, g->nruns == 1 ? "" : "s");
        if (failed) fprintf(f, ", <span class=bad>%d failed</span>", failed);
        if (reused) fprintf(f, ", %d reused", reused);
        fprintf(f, "): ");
        html_text(f, desc);
        fprintf(f, ". Statistics: %.0f samples, %.3g velocity components in the histograms, %.0f s of simulation.",
                samples, values, seconds);
        for (int i = 0; i < g->nruns; ++i) {
            const rp_run *r = &ctx->runs[g->runs[i]];
            if (r->state == RP_DONE) continue;
            fprintf(f, " <span class=bad>Failed run %s: ", r->hash);
            html_text(f, r->error);
            fprintf(f, "</span>");
        }
        fprintf(f, "</li>\n");
    }
}

int rp_write_report(rp_context *ctx, char *err, size_t errlen)
{
    char dir[RP_PATH], path[RP_PATH + 64], tmp[RP_PATH + 64];
    snprintf(dir, sizeof dir, "%s/report", ctx->opt->out_dir);
    if (rp_mkdirs(dir)) {
        snprintf(err, errlen, "cannot create %s", dir);
        return 1;
    }
    snprintf(path, sizeof path, "%s/paper_values.tsv", ctx->opt->presets_dir);
    char *table = rp_read_text(path);
    if (!table) {
        snprintf(err, errlen, "cannot read %s", path);
        return 1;
    }
    snprintf(tmp, sizeof tmp, "%s/index.html.tmp", dir);
    FILE *f = fopen(tmp, "w");
    snprintf(path, sizeof path, "%s/values.tsv", dir);
    FILE *tsv = fopen(path, "w");
    if (!f || !tsv) {
        if (f) fclose(f);
        if (tsv) fclose(tsv);
        free(table);
        snprintf(err, errlen, "cannot write the report in %s", dir);
        return 1;
    }
    int nruns_done = 0, nruns_failed = 0, nreused = 0;
    for (int i = 0; i < ctx->nruns; ++i) {
        nruns_done += ctx->runs[i].state == RP_DONE;
        nruns_failed += ctx->runs[i].state == RP_FAILED;
        nreused += ctx->runs[i].reused;
    }
    const int quick = ctx->opt->quick;
    fprintf(f, "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>grains reproduce: van Zon &amp; MacKintosh</title>\n"
               "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
               "table{border-collapse:collapse;font-size:90%%}td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top}"
               ".ok{color:#176117}.bad{color:#a40000}.na{color:#777}figure{margin:2em 0}img{max-width:100%%}"
               ".banner{background:#fff3cd;border:1px solid #e0c36c;padding:0.6em}</style></head><body>\n");
    fprintf(f, "<h1>Velocity distributions in dilute granular systems: reproduction</h1>\n");
    if (quick || ctx->opt->scale != 1.0)
        fprintf(f, "<p class=banner><b>This is a %s run</b> (reduced statistics%s): curves are noisy and the tails end "
                   "earlier than the paper's; the numbers below are for checking the pipeline, the full run "
                   "(<code>grains reproduce --out DIR</code>, no <code>--quick</code>) is the comparison.</p>\n",
                quick ? "quick" : "reduced", ctx->opt->scale != 1.0 ? ", measure scaled further for a test" : "");
    else
        fprintf(f, "<p>Full statistics.</p>\n");
    fprintf(f, "<p>%d runs finished (%d reused from an earlier invocation), %d failed; %.0f s wall time for this "
               "invocation. Every run is <code>grains run</code> or <code>grains model</code> followed by "
               "<code>grains analyze</code>, in <code>workspace/&lt;hash&gt;/</code> (parameters in statepoint.json); "
               "the presets are in <code>presets/</code> of the repository.</p>\n",
            nruns_done, nreused, nruns_failed, ctx->wall_seconds);

    /* the table of statements */
    fprintf(f, "<h2>The paper's numbers beside ours</h2>\n<p>Paper values and the uncertainty we attribute to them "
               "(half a unit of the last quoted digit unless stated) are data in <code>presets/paper_values.tsv</code>; "
               "ours are read from the run outputs (analysis.json, summary.json) with the errors the analysis gives "
               "(fit errors; the q errors count collisions and wall heatings as Poisson numbers, a lower bound). "
               "Verdict: <i>agrees</i> when the difference is within twice the combined uncertainty.</p>\n"
               "<table><tr><th>figure</th><th>statement</th><th>paper</th><th>ours</th><th>verdict</th></tr>\n");
    fprintf(tsv, "# id\tfigure\tstatement\tpaper\tours\tverdict\n");
    int agree = 0, differ = 0, na = 0;
    char *save = NULL;
    for (char *line = strtok_r(table, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        if (line[0] == '#' || !line[0]) continue;
        char *fields[8] = {0};
        int nf = 0;
        for (char *p = line; nf < 8;) {
            fields[nf++] = p;
            char *tab = strchr(p, '\t');
            if (!tab) break;
            *tab = '\0';
            p = tab + 1;
        }
        if (nf < 7) continue;
        const char *id = fields[0], *figure = fields[1], *statement = fields[2], *paper = fields[3];
        double paper_unc = strtod(fields[4], NULL);
        const char *kind = fields[5], *source = fields[6], *note = nf > 7 ? fields[7] : "";
        statement_result res;
        evaluate(ctx, figure, paper, paper_unc, kind, source, note, &res);
        agree += res.agrees == 1;
        differ += res.agrees == 0;
        na += res.agrees < 0;
        fprintf(f, "<tr><td>%s</td><td>", figure);
        html_text(f, statement);
        fprintf(f, "</td><td>");
        html_text(f, paper);
        if (paper_unc > 0 && strcmp(kind, "verdict") && strcmp(kind, "transition")) fprintf(f, " ± %g", paper_unc);
        fprintf(f, "</td><td>");
        html_text(f, res.ours);
        fprintf(f, "</td><td class=%s>", res.agrees == 1 ? "ok" : res.agrees == 0 ? "bad" : "na");
        html_text(f, res.verdict);
        if (note[0] && strcmp(kind, "none")) {
            fprintf(f, "<br><small>");
            html_text(f, note);
            fprintf(f, "</small>");
        }
        fprintf(f, "</td></tr>\n");
        fprintf(tsv, "%s\t%s\t%s\t%s\t%s\t%s\n", id, figure, statement, paper, res.ours, res.verdict);
    }
    fprintf(f, "</table>\n<p>%d agree, %d differ, %d not evaluated.</p>\n", agree, differ, na);
    free(table);

    fprintf(f, "<h2>Figures</h2>\n");
    for (int i = 0; i < ctx->nfigures; ++i) {
        const rp_figure *fig = &ctx->figures[i];
        fprintf(f, "<figure id=\"%s\"><h3>%s", fig->name, fig->name);
        if (fig->paper_label[0]) fprintf(f, " (paper: %s)", fig->paper_label);
        else fprintf(f, " (described in the paper, no figure)");
        fprintf(f, "</h3>\n");
        if (fig->made)
            fprintf(f, "<a href=\"../figures/%s/%s.pdf\"><img src=\"../figures/%s/%s.png\" alt=\"%s\"></a>\n", fig->name,
                    fig->name, fig->name, fig->name, fig->name);
        else
            fprintf(f, "<p class=bad>Figure not made.</p>\n");
        fprintf(f, "<figcaption><p><b>");
        html_text(f, fig->title);
        fprintf(f, ".</b> ");
        html_text(f, fig->caption);
        fprintf(f, "</p>\n");
        if (fig->choices[0]) {
            fprintf(f, "<p><i>Choices where the paper is silent:</i> ");
            html_text(f, fig->choices);
            fprintf(f, "</p>\n");
        }
        fprintf(f, "<ul>\n");
        figure_statistics(ctx, fig, f);
        fprintf(f, "</ul>\n");
        if (fig->problem[0]) {
            fprintf(f, "<p class=bad>Problems: ");
            html_text(f, fig->problem);
            fprintf(f, "</p>\n");
        }
        fprintf(f, "<p><small>Script, data and PDF: <code>figures/%s/</code> (%s.gp, %s_plot.gp, data/*.tsv)"
                   "</small></p></figcaption></figure>\n",
                fig->name, fig->name, fig->name);
    }
    fprintf(f, "</body></html>\n");
    fclose(tsv);
    if (fclose(f)) {
        snprintf(err, errlen, "cannot write the report");
        return 1;
    }
    snprintf(path, sizeof path, "%s/index.html", dir);
    if (rename(tmp, path)) {
        snprintf(err, errlen, "cannot write %s", path);
        return 1;
    }
    return 0;
}
