/* DIR/report/index.html: every figure with its parameters and statistics, and the
 * paper's quantitative statements (presets/paper_values.tsv) beside our values read
 * from the run outputs, with a verdict. Also DIR/report/values.tsv (the same table). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/run.h"
#include "grains/theory.h"
#include "reproduce_internal.h"

void rp_html_text(FILE *f, const char *s)
{
    for (; *s; ++s) {
        if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '&') fputs("&amp;", f);
        else fputc(*s, f);
    }
}

int rp_write_report(rp_context *ctx, char *err, size_t errlen)
{
    char dir[RP_PATH], path[RP_PATH + 64], tmp[RP_PATH + 64];
    snprintf(dir, sizeof dir, "%s/report", ctx->opt->out_dir);
    if (grains_output_make_subdir(ctx->opt->out_dir, "report", err, errlen)) return 1; /* never a planted link */
    /* read and checked before anything ran (rp_read_paper_values) */
    char *table = ctx->paper_values ? strdup(ctx->paper_values) : NULL;
    if (!table) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    snprintf(tmp, sizeof tmp, "%s/index.html", dir);
    grains_out html, values;
    FILE *f = rp_out_open(&html, tmp);
    snprintf(path, sizeof path, "%s/values.tsv", dir);
    FILE *tsv = f ? rp_out_open(&values, path) : NULL;
    if (!f || !tsv) {
        if (f) grains_out_discard(&html);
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
               ".ok{color:#176117}.expl{color:#7a5200}.bad{color:#a40000}.na{color:#777}figure{margin:2em 0}img{max-width:100%%}"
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

    /* the statements: evaluate every one first, so the counts can head the report */
    rp_statement *st = calloc(RP_MAX_STATEMENTS, sizeof *st);
    if (!st) {
        grains_out_discard(&html);
        grains_out_discard(&values);
        free(table);
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    int nst = 0, counts[RP_NCLASSES] = {0}, nmarginal = 0;
    char reading[256];
    const int reading_ok = rp_wall_reading(ctx, reading, sizeof reading) == 1;
    char *save = NULL;
    for (char *line = strtok_r(table, "\n", &save); line && nst < RP_MAX_STATEMENTS;
         line = strtok_r(NULL, "\n", &save)) {
        if (line[0] == '#' || !line[0]) continue;
        rp_statement *x = &st[nst];
        if (rp_parse_statement(line, x)) continue;
        rp_statement_result res;
        rp_evaluate_statement(ctx, x->figure, x->paper, x->paper_unc, x->kind, x->source, x->note, &res);
        x->cls = rp_classify(res.agrees, x->cause);
        /* within one sigma of the 2 sigma threshold, on either side */
        x->marginal = isfinite(res.z) && fabs(res.z - 2.0) <= 1.0;
        char detail[sizeof res.verdict + 96], why[640] = "";
        snprintf(detail, sizeof detail, "%s", res.verdict);
        if (x->marginal)
            snprintf(detail + strlen(detail), sizeof detail - strlen(detail), " [marginal: %.1f σ, threshold 2 σ]",
                     res.z);
        const char *other = x->cls == RP_EXPLAINED && reading_ok ? rp_names_other_reading(x->reason, reading) : NULL;
        if (other)
            snprintf(why, sizeof why, "its explanation rests on another wall reading (%s), not the presets' %s", other,
                     reading);
        else if (x->cls == RP_EXPLAINED && !strcmp(x->cause, "clustered")) {
            char found[320];
            int holds = rp_clustered_check(ctx, x, found, sizeof found);
            if (!holds) snprintf(why, sizeof why, "cause 'clustered', but %s", found);
            else snprintf(detail + strlen(detail), sizeof detail - strlen(detail), "; %s", found);
        } else if (x->cls == RP_EXPLAINED && x->check[0]) {
            char found[320];
            int holds = rp_local_exponent_check(ctx, x, found, sizeof found);
            if (!holds) snprintf(why, sizeof why, "cause '%s', but %s", x->cause, found);
            else snprintf(detail + strlen(detail), sizeof detail - strlen(detail), "; %s", found);
        }
        if (why[0]) {
            x->cls = RP_UNEXPLAINED;
            /* a verdict longer than its cell is cut: the cause comes first */
            if (snprintf(x->verdict, sizeof x->verdict, "differs, unexplained: %s — %s", why, detail) < 0)
                x->verdict[0] = '\0';
        } else
            rp_compose_verdict(x, detail, x->verdict, sizeof x->verdict);
        snprintf(x->ours, sizeof x->ours, "%s", res.ours);
        snprintf(x->method, sizeof x->method, "%s", res.method);
        ++counts[x->cls];
        nmarginal += x->marginal;
        ++nst;
    }
    fprintf(f, "<p class=counts id=counts><b>Summary of the paper's %d statements:</b> %d agree, %d differ (explained), "
               "%d differ (unexplained), %d not evaluated; %d of the verdicts are marginal (within one σ of the 2 σ "
               "threshold).</p>\n",
            nst, counts[RP_AGREES], counts[RP_EXPLAINED], counts[RP_UNEXPLAINED], counts[RP_NOT_EVALUATED], nmarginal);
    rp_beyond_counts(ctx, f);
    rp_reading_header(ctx, f);
    fprintf(f, "<h2 id=statements>The paper's numbers beside ours</h2>\n<p>Paper values and the uncertainty we "
               "attribute to them are data in <code>presets/paper_values.tsv</code>; the rule: an exponent read off a "
               "plotted slope of -ln(-ln P) over about one unit of ln v is known to ± 0.1, a q quoted with one or two "
               "significant digits to ± 10%%, other numbers to half a unit of their last digit; a \"one exponent\" read "
               "off a figure is two slopes each to ± 0.1, so α₁ - α₂ to ± 0.14; verdicts, bounds and intervals are "
               "compared exactly (docs/reproduce.md). "
               "Ours are read from the run outputs (analysis.json, summary.json): every point is run as independent "
               "replicas and the value is their mean ± the standard error over them (the method column says so; a "
               "point with one replica gives the fit or counting error of that run, a lower bound; no number uses "
               "block averaging (Flyvbjerg &amp; Petersen), since every point of the presets is replicated), then ± the "
               "fit-range systematic where the analysis gives one (<code>_sys</code>: the largest change of the "
               "value when either end of the fitted range moves by ± 15%%). Verdict: <i>agrees</i> when the "
               "difference is within twice the combined uncertainty (statistics, fit range and paper in "
               "quadrature); otherwise <i>differs, explained</i> (the cause class and reason of paper_values.tsv, "
               "with its evidence) or <i>differs, unexplained</i> (with what was tried).</p>\n"
               "<table><tr><th>figure</th><th>statement</th><th>paper</th><th>ours</th><th>method</th>"
               "<th>verdict</th></tr>\n");
    fprintf(tsv, "# id\tfigure\tstatement\tpaper\tours\tverdict\tclass\tcause\tmethod\tmarginal\n");
    for (int i = 0; i < nst; ++i) {
        const rp_statement *x = &st[i];
        fprintf(f, "<tr id=\"%s\"><td>%s</td><td>", x->id, x->figure);
        rp_html_text(f, x->statement);
        fprintf(f, "</td><td>");
        rp_html_text(f, x->paper);
        if (x->paper_unc > 0 && strcmp(x->kind, "verdict") && strcmp(x->kind, "transition"))
            fprintf(f, " ± %g", x->paper_unc);
        fprintf(f, "</td><td>");
        rp_html_text(f, x->ours);
        fprintf(f, "</td><td><small>");
        rp_html_text(f, x->method);
        fprintf(f, "</small></td><td class=%s>", x->cls == RP_AGREES ? "ok" : x->cls == RP_EXPLAINED ? "expl"
                                                 : x->cls == RP_UNEXPLAINED ? "bad" : "na");
        rp_html_text(f, x->verdict);
        if (x->cls == RP_EXPLAINED && x->evidence[0]) {
            fprintf(f, " <a href=\"");
            rp_html_text(f, x->evidence);
            fprintf(f, "\">evidence</a>");
        }
        if (x->cls == RP_EXPLAINED && x->command[0]) { /* the evidence, reproducible */
            fprintf(f, "<br><small>reproduce the evidence: <code>");
            rp_html_text(f, x->command);
            fprintf(f, "</code></small>");
        }
        if (x->note[0] && strcmp(x->kind, "none")) {
            fprintf(f, "<br><small>");
            rp_html_text(f, x->note);
            fprintf(f, "</small>");
        }
        fprintf(f, "</td></tr>\n");
        fprintf(tsv, "%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", x->id, x->figure, x->statement, x->paper, x->ours,
                x->verdict, rp_verdict_class_name(x->cls), x->cause, x->method, x->marginal ? "marginal" : "");
    }
    fprintf(f, "</table>\n<p>%d agree, %d differ (explained), %d differ (unexplained), %d not evaluated.</p>\n",
            counts[RP_AGREES], counts[RP_EXPLAINED], counts[RP_UNEXPLAINED], counts[RP_NOT_EVALUATED]);
    free(st);
    free(table);
    rp_estimators_section(f);
    rp_collapse_section(ctx, f);
    rp_n6r_section(ctx, f);
    rp_readings_section(ctx, f);
    rp_sensitivity_section(ctx, f);
    snprintf(path, sizeof path, "%s/beyond.tsv", dir);
    int lost_beyond = rp_beyond_section(ctx, f, path) != 0;

    fprintf(f, "<h2>Figures</h2>\n");
    for (int i = 0; i < ctx->nfigures; ++i) {
        const rp_figure *fig = &ctx->figures[i];
        fprintf(f, "<figure id=\"%s\"><h3>%s", fig->name, fig->name);
        if (fig->paper_label[0]) fprintf(f, " (paper: %s)", fig->paper_label);
        else if (rp_is_beyond_figure(ctx, fig->name)) fprintf(f, " (beyond the paper: <a href=\"#beyond\">section</a>)");
        else fprintf(f, " (described in the paper, no figure)");
        fprintf(f, "</h3>\n");
        if (fig->made)
            fprintf(f, "<a href=\"../figures/%s/%s.pdf\"><img src=\"../figures/%s/%s.png\" alt=\"%s\"></a>\n", fig->name,
                    fig->name, fig->name, fig->name, fig->name);
        else
            fprintf(f, "<p class=bad>Figure not made.</p>\n");
        if (fig->rendered_png[0]) /* the disks to scale, drawn as `grains movie` draws a frame */
            fprintf(f, "<a href=\"../figures/%s/%s\"><img src=\"../figures/%s/%s\" width=440 alt=\"%s: the disks "
                       "to scale\"></a>\n", fig->name, fig->rendered_png, fig->name, fig->rendered_png, fig->name);
        fprintf(f, "<figcaption><p><b>");
        rp_html_text(f, fig->title);
        fprintf(f, ".</b> ");
        rp_html_text(f, fig->caption);
        if (fig->replica_note[0]) { /* how the curves and error bars use the replicas (plot.c) */
            fprintf(f, " <i>");
            rp_html_text(f, fig->replica_note);
            fprintf(f, "</i>");
        }
        fprintf(f, "</p>\n");
        if (fig->choices[0]) {
            fprintf(f, "<p><i>Choices where the paper is silent:</i> ");
            rp_html_text(f, fig->choices);
            fprintf(f, "</p>\n");
        }
        fprintf(f, "<ul>\n");
        rp_figure_statistics(ctx, fig, f);
        fprintf(f, "</ul>\n");
        if (fig->problem[0]) {
            fprintf(f, "<p class=bad>Problems: ");
            rp_html_text(f, fig->problem);
            fprintf(f, "</p>\n");
        }
        fprintf(f, "<p><small>Script, data and PDF: <code>figures/%s/</code> (%s.gp, %s_plot.gp, data/*.tsv)"
                   "</small></p></figcaption></figure>\n",
                fig->name, fig->name, fig->name);
    }
    fprintf(f, "</body></html>\n");
    int lost = rp_out_close(&values) != 0 || lost_beyond;
    lost |= rp_out_close(&html) != 0;
    if (lost) {
        snprintf(err, errlen, "cannot write the report in %s", dir);
        return 1;
    }
    return 0;
}
