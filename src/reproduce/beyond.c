/* The report's section "Beyond the paper" (docs/reproduce.md, "Beyond the paper"): the
 * statements of presets/beyond_values.tsv, each a simulation's value against a theory's
 * (a number, or a field of another group's runs, e.g. a DSMC of the Boltzmann equation),
 * both as the mean and standard error over their replicas, judged against the theory's
 * stated accuracy (the tolerance column). Also DIR/report/beyond.tsv (the same table). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reproduce_internal.h"

/* Split a tab-separated line in place into at most max fields; returns their number. */
static int split_tabs(char *line, char **field, int max)
{
    int n = 0;
    for (char *p = line; n < max;) {
        field[n++] = p;
        char *tab = strchr(p, '\t');
        if (!tab) break;
        *tab = '\0';
        p = tab + 1;
    }
    return n;
}

/* "3%" (relative to the theory's value) or "0.05" (absolute); -1 if neither */
static int parse_tolerance(const char *s, double *tol, int *relative)
{
    char *end;
    double t = strtod(s, &end);
    if (end == s || !(t >= 0) || !isfinite(t)) return -1;
    *relative = *end == '%';
    if (*relative) ++end;
    if (*end) return -1;
    *tol = *relative ? t / 100.0 : t;
    return 0;
}

/* "group{k=v,...}@summary:path" or "group@analysis:path" */
static int parse_ref(const char *s, char *group, size_t glen, char *selector, size_t slen, char *file, size_t flen,
                     char *path, size_t plen)
{
    const char *at = strchr(s, '@');
    if (!at || at == s) return -1;
    const char *brace = strchr(s, '{');
    const char *gend = brace && brace < at ? brace : at;
    snprintf(group, glen, "%.*s", (int)(gend - s), s);
    selector[0] = '\0';
    if (brace && brace < at) {
        const char *close = strchr(brace, '}');
        if (!close || close > at) return -1;
        snprintf(selector, slen, "%.*s", (int)(close - brace - 1), brace + 1);
    }
    const char *colon = strchr(at, ':');
    if (!colon || !colon[1]) return -1;
    snprintf(file, flen, "%.*s", (int)(colon - at - 1), at + 1);
    if (strcmp(file, "summary") && strcmp(file, "analysis")) return -1;
    snprintf(path, plen, "%s", colon + 1);
    return 0;
}

/* a number, or a reference */
static int is_number(const char *s, double *x)
{
    char *end;
    *x = strtod(s, &end);
    return end != s && !*end;
}

int rp_parse_beyond_row(char *line, rp_beyond_row *row)
{
    memset(row, 0, sizeof *row);
    char *f[11];
    int n = split_tabs(line, f, 11);
    if (n < 8) return -1;
    snprintf(row->id, sizeof row->id, "%s", f[0]);
    snprintf(row->figure, sizeof row->figure, "%s", f[1]);
    snprintf(row->statement, sizeof row->statement, "%s", f[2]);
    snprintf(row->source, sizeof row->source, "%s", f[3]);
    snprintf(row->ours, sizeof row->ours, "%s", f[4]);
    snprintf(row->theory, sizeof row->theory, "%s", f[5]);
    snprintf(row->theory_kind, sizeof row->theory_kind, "%s", f[6]);
    if (parse_tolerance(f[7], &row->tol, &row->tol_relative)) return -2;
    if (n > 8) snprintf(row->note, sizeof row->note, "%s", f[8]);
    if (n > 9) snprintf(row->cause, sizeof row->cause, "%s", f[9]);
    if (n > 10) snprintf(row->reason, sizeof row->reason, "%s", f[10]);
    char g[64], s[256], fl[16], p[128];
    double x;
    if (parse_ref(row->ours, g, sizeof g, s, sizeof s, fl, sizeof fl, p, sizeof p)) return -3;
    if (!is_number(row->theory, &x) && parse_ref(row->theory, g, sizeof g, s, sizeof s, fl, sizeof fl, p, sizeof p))
        return -3;
    if (row->cause[0] && strcmp(row->cause, "unexplained") && !rp_cause_is_known(row->cause)) return -4;
    return 0;
}

/* a row of beyond_values.tsv the section can evaluate (arg: a scratch rp_beyond_row) */
static int beyond_row_ok(char *line, void *arg, char *why, size_t whylen)
{
    static const char *const reasons[] = {"",
                                          /* one element: (a, b) is one string split over two lines */
                                          ("fewer than 8 tab-separated fields (id, figure, statement, source, "
                                           "ours, theory, theory kind, tolerance)"),
                                          "the tolerance is not a number or a percentage (column 8)",
                                          "ours or theory is not group{k=v}@summary|analysis:path (or a number)",
                                          "unknown cause class (column 10)"};
    int bad = rp_parse_beyond_row(line, arg);
    if (bad) snprintf(why, whylen, "%s", reasons[-bad]);
    return bad;
}

int rp_read_beyond_values(rp_context *ctx, char *err, size_t errlen)
{
    char path[RP_PATH + 32];
    snprintf(path, sizeof path, "%s/beyond_values.tsv", ctx->opt->presets_dir);
    FILE *probe = fopen(path, "r");
    if (!probe) return 0; /* optional: a presets folder without the section */
    fclose(probe);
    char *text = rp_read_text(path);
    if (!text) {
        snprintf(err, errlen, "cannot read %s", path);
        return -1;
    }
    rp_beyond_row *row = malloc(sizeof *row);
    if (!row) {
        free(text);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    int rc = rp_check_table_rows(path, text, beyond_row_ok, row, err, errlen);
    free(row);
    if (rc) {
        free(text);
        return -1;
    }
    free(ctx->beyond_values);
    ctx->beyond_values = text;
    return 0;
}

rp_verdict_class rp_beyond_verdict(double ours, double ours_se, double theory, double theory_se, double tol,
                                   int relative, const char *cause, int *marginal, char *out, size_t len)
{
    *marginal = 0;
    if (!isfinite(ours) || !isfinite(theory)) {
        snprintf(out, len, "not evaluated: %s has no value", isfinite(ours) ? "the theory" : "the simulation");
        return RP_NOT_EVALUATED;
    }
    double d = ours - theory, t = relative ? tol * fabs(theory) : tol;
    double s = sqrt((isfinite(ours_se) ? ours_se * ours_se : 0.0) + (isfinite(theory_se) ? theory_se * theory_se : 0.0));
    char diff[160];
    if (relative && theory != 0)
        snprintf(diff, sizeof diff, "%+.2f%% ± %.2f%% against a tolerance of %g%%", 100.0 * d / fabs(theory),
                 100.0 * s / fabs(theory), 100.0 * tol);
    else snprintf(diff, sizeof diff, "%+.3g ± %.2g against a tolerance of %g", d, s, tol);
    int agrees;
    if (fabs(d) <= t) {
        agrees = 1;
        /* the tolerance is met at face value, but the statistics could not tell */
        *marginal = 2.0 * s > t;
        snprintf(out, len, "agrees: %s%s", diff, *marginal ? " (2 σ exceeds the tolerance: not resolved)" : "");
    } else if (fabs(d) <= t + 2.0 * s) {
        agrees = 1;
        *marginal = 1;
        snprintf(out, len, "agrees within 2 σ of the tolerance: %s", diff);
    } else {
        agrees = 0;
        snprintf(out, len, "by %s (%.1f σ beyond it)", diff, s > 0 ? (fabs(d) - t) / s : INFINITY);
    }
    return rp_classify(agrees, cause);
}

/* mean and s.e. over the finished replicas of the point a reference selects */
static rp_stat ref_stat(rp_context *ctx, const char *figure, const char *ref, const char **why)
{
    rp_stat st = {NAN, NAN, NAN, 0};
    double x;
    if (is_number(ref, &x)) {
        st.mean = x;
        st.sd = st.sem = 0.0;
        return st;
    }
    char g[64], sel[256], file[16], path[128];
    parse_ref(ref, g, sizeof g, sel, sizeof sel, file, sizeof file, path, sizeof path);
    rp_figure *fig = NULL;
    for (int i = 0; i < ctx->nfigures; ++i)
        if (!strcmp(ctx->figures[i].name, figure)) fig = &ctx->figures[i];
    rp_group *grp = fig ? rp_find_group(fig, g) : NULL;
    if (!grp) {
        *why = fig ? "no such group" : "figure not selected";
        return st;
    }
    int runs[RP_MAX_GROUP_RUNS];
    int n = rp_select(ctx, grp, sel, runs, RP_MAX_GROUP_RUNS);
    st = rp_field_stat(ctx, runs, n, file, path);
    if (!n) *why = "no run matches";
    else if (!st.n) *why = "no finished run has the field";
    return st;
}

typedef struct beyond_result {
    rp_beyond_row row;
    rp_stat ours, theory;
    rp_verdict_class cls;
    int marginal;
    char verdict[768];
} beyond_result;

static int evaluate_all(rp_context *ctx, beyond_result **out)
{
    *out = NULL;
    if (!ctx->beyond_values) return 0;
    char *table = strdup(ctx->beyond_values);
    beyond_result *res = calloc(RP_MAX_STATEMENTS, sizeof *res);
    if (!table || !res) {
        free(table);
        free(res);
        return 0;
    }
    int n = 0;
    char *save = NULL;
    for (char *line = strtok_r(table, "\n", &save); line && n < RP_MAX_STATEMENTS; line = strtok_r(NULL, "\n", &save)) {
        if (line[0] == '#' || !line[0]) continue;
        beyond_result *r = &res[n];
        if (rp_parse_beyond_row(line, &r->row)) continue;
        const char *why = NULL, *why_theory = NULL;
        r->ours = ref_stat(ctx, r->row.figure, r->row.ours, &why);
        r->theory = ref_stat(ctx, r->row.figure, r->row.theory, &why_theory);
        if (why || why_theory) {
            r->cls = RP_NOT_EVALUATED;
            snprintf(r->verdict, sizeof r->verdict, "not evaluated: %s", why ? why : why_theory);
        } else {
            char detail[512];
            r->cls = rp_beyond_verdict(r->ours.mean, r->ours.sem, r->theory.mean, r->theory.sem, r->row.tol,
                                       r->row.tol_relative, r->row.cause, &r->marginal, detail, sizeof detail);
            if (r->cls == RP_EXPLAINED)
                snprintf(r->verdict, sizeof r->verdict, "differs, explained (%s): %s", r->row.cause, detail);
            else if (r->cls == RP_UNEXPLAINED)
                snprintf(r->verdict, sizeof r->verdict, "differs, unexplained: %s", detail);
            else snprintf(r->verdict, sizeof r->verdict, "%s", detail);
        }
        ++n;
    }
    free(table);
    *out = res;
    return n;
}

int rp_is_beyond_figure(const rp_context *ctx, const char *figure)
{
    if (!ctx->beyond_values) return 0;
    size_t len = strlen(figure);
    for (const char *p = ctx->beyond_values; *p;) {
        const char *tab = strchr(p, '\t'), *nl = strchr(p, '\n');
        if (p[0] != '#' && tab && (!nl || tab < nl) && tab[1] && !strncmp(tab + 1, figure, len) && tab[1 + len] == '\t')
            return 1;
        if (!nl) break;
        p = nl + 1;
    }
    return 0;
}

static void format_stat(const rp_stat *s, char *out, size_t len)
{
    if (s->n == 0 && s->sem == 0.0) snprintf(out, len, "%.4g", s->mean); /* a number */
    else if (s->n > 1 && !(s->sem > 1e-12 * fabs(s->mean))) /* a theory every replica prints alike */
        snprintf(out, len, "%.4g (the same in %d replicas)", s->mean, s->n);
    else if (s->n > 1) snprintf(out, len, "%.4g ± %.2g (%d replicas)", s->mean, s->sem, s->n);
    else snprintf(out, len, "%.4g (ONE replica: no error)", s->mean);
}

void rp_beyond_counts(rp_context *ctx, FILE *f)
{
    beyond_result *res;
    int n = evaluate_all(ctx, &res);
    if (!n) {
        free(res);
        return;
    }
    int counts[RP_NCLASSES] = {0}, marginal = 0;
    for (int i = 0; i < n; ++i) {
        ++counts[res[i].cls];
        marginal += res[i].marginal;
    }
    fprintf(f, "<p class=counts id=beyond-counts><b>Beyond the paper (<a href=\"#beyond\">section</a>), %d statements "
               "against kinetic theory:</b> %d agree, %d differ (explained), %d differ (unexplained), %d not evaluated; "
               "%d marginal.</p>\n",
            n, counts[RP_AGREES], counts[RP_EXPLAINED], counts[RP_UNEXPLAINED], counts[RP_NOT_EVALUATED], marginal);
    free(res);
}

int rp_beyond_section(rp_context *ctx, FILE *f, const char *tsv_path)
{
    beyond_result *res;
    int n = evaluate_all(ctx, &res);
    if (!n) {
        free(res);
        return 0;
    }
    fprintf(f, "<h2 id=beyond>Beyond the paper: rough disks, mixtures, viscoelastic restitution</h2>\n<p>Issue 26's "
               "systems, each beside its kinetic theory (<code>presets/beyond_values.tsv</code>; the theory in "
               "docs/theory.md). Ours and a theory computed from runs (a DSMC of the Boltzmann equation, "
               "<code>grains model</code> with the hard-disk kernel, or the Maxwellian value each run prints) are the "
               "mean ± the standard error over independent replicas; σ below is the two errors in quadrature. The "
               "tolerance is the accuracy claimed for the theory in this regime (the Boltzmann equation at φ = 0.05: "
               "3%%, the issue's goal; the Maxwellian approximation: 8%%; an exponent: 0.05). Verdict: <i>agrees</i> "
               "when |ours - theory| is within the tolerance, or within the tolerance + 2 σ (marked marginal, as is "
               "agreement that 2 σ larger than the tolerance could not resolve); otherwise <i>differs</i>.</p>\n"
               "<table><tr><th>figure</th><th>statement</th><th>source</th><th>ours</th><th>theory</th>"
               "<th>verdict</th></tr>\n");
    grains_out o;
    FILE *tsv = tsv_path ? rp_out_open(&o, tsv_path) : NULL;
    if (tsv) fprintf(tsv, "# id\tfigure\tstatement\tsource\tours\tours_se\tours_replicas\ttheory\ttheory_se\ttheory_kind"
                          "\tverdict\tclass\tmarginal\n");
    for (int i = 0; i < n; ++i) {
        const beyond_result *r = &res[i];
        char ours[96], theory[96];
        format_stat(&r->ours, ours, sizeof ours);
        format_stat(&r->theory, theory, sizeof theory);
        fprintf(f, "<tr id=\"%s\"><td><a href=\"#%s\">%s</a></td><td>", r->row.id, r->row.figure, r->row.figure);
        rp_html_text(f, r->row.statement);
        fprintf(f, "</td><td><small>");
        rp_html_text(f, r->row.source);
        fprintf(f, "</small></td><td>");
        rp_html_text(f, ours);
        fprintf(f, "</td><td>");
        rp_html_text(f, theory);
        fprintf(f, "<br><small>");
        rp_html_text(f, r->row.theory_kind);
        fprintf(f, "</small></td><td class=%s>", r->cls == RP_AGREES      ? "ok"
                                                 : r->cls == RP_EXPLAINED  ? "expl"
                                                 : r->cls == RP_UNEXPLAINED ? "bad"
                                                                            : "na");
        rp_html_text(f, r->verdict);
        if (r->marginal) fprintf(f, " [marginal]");
        if (r->row.reason[0] && r->cls == RP_EXPLAINED) {
            fprintf(f, "<br><small>");
            rp_html_text(f, r->row.reason);
            fprintf(f, "</small>");
        }
        if (r->row.note[0]) {
            fprintf(f, "<br><small>");
            rp_html_text(f, r->row.note);
            fprintf(f, "</small>");
        }
        fprintf(f, "</td></tr>\n");
        if (tsv)
            fprintf(tsv, "%s\t%s\t%s\t%s\t%.6g\t%.3g\t%d\t%.6g\t%.3g\t%s\t%s\t%s\t%s\n", r->row.id, r->row.figure,
                    r->row.statement, r->row.source, r->ours.mean, r->ours.sem, r->ours.n, r->theory.mean, r->theory.sem,
                    r->row.theory_kind, r->verdict, rp_verdict_class_name(r->cls), r->marginal ? "marginal" : "");
    }
    fprintf(f, "</table>\n");
    free(res);
    return tsv ? rp_out_close(&o) : 0;
}
