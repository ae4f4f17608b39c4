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

/* One point's value over its finished replicas reps[0..n-1]: the mean, its statistical
 * error (the s.e. over replicas; with a single replica the run's own error, a lower
 * bound) and the fit-range systematic (<path>_sys of analysis.json, mean over replicas;
 * 0 when the field has none). */
typedef struct point_value {
    double value, stat, sys;
    int replicas;
} point_value;

static point_value point_value_of(const rp_context *ctx, const int *reps, int n, const source_ref *ref)
{
    double v[RP_MAX_GROUP_RUNS], sys[RP_MAX_GROUP_RUNS], e = NAN;
    int m = 0;
    char sys_path[160];
    snprintf(sys_path, sizeof sys_path, "%s_sys", ref->path);
    for (int i = 0; i < n && m < RP_MAX_GROUP_RUNS; ++i) {
        const rp_run *r = &ctx->runs[reps[i]];
        v[m] = run_value(r, ref, &e);
        sys[m] = !strcmp(ref->file, "analysis") ? rp_json_number(r->analysis, sys_path) : NAN;
        ++m;
    }
    rp_stat st = rp_stat_of(v, m), ss = rp_stat_of(sys, m);
    point_value pv = {.value = st.mean, .stat = st.n > 1 ? st.sem : e, .sys = ss.n ? ss.mean : 0.0, .replicas = st.n};
    return pv;
}

static void describe_method(const point_value *pv, char *out, size_t len)
{
    if (pv->replicas > 1) snprintf(out, len, "mean ± s.e. over %d replicas", pv->replicas);
    else snprintf(out, len, "one run: its fit/counting error (a lower bound)");
    if (pv->sys > 0) snprintf(out + strlen(out), len - strlen(out), "; fit-range systematic ± %.2g", pv->sys);
}

static void format_value(const point_value *pv, char *out, size_t len)
{
    if (isfinite(pv->stat) && pv->sys > 0) snprintf(out, len, "%.3g ± %.2g ± %.2g", pv->value, pv->stat, pv->sys);
    else if (isfinite(pv->stat)) snprintf(out, len, "%.3g ± %.2g", pv->value, pv->stat);
    else snprintf(out, len, "%.3g", pv->value);
}

/* alpha_1 - alpha_2 over the finished replicas of a "verdict" source (path ...verdict):
 * the mean, its s.e. over replicas and the mean fit-range systematic
 * hypot(alpha_1_sys, alpha_2_sys). Returns the number of replicas with both exponents. */
static int regime_difference(const rp_context *ctx, const int *reps, int n, const source_ref *ref, double *mean,
                             double *se, double *sys)
{
    size_t len = strlen(ref->path), tail = strlen("verdict");
    *mean = *se = *sys = NAN;
    if (len < tail || strcmp(ref->path + len - tail, "verdict")) return 0;
    char prefix[128], path[160];
    snprintf(prefix, sizeof prefix, "%.*s", (int)(len - tail), ref->path);
    double d[RP_MAX_GROUP_RUNS], sy[RP_MAX_GROUP_RUNS];
    int m = 0;
    for (int i = 0; i < n && m < RP_MAX_GROUP_RUNS; ++i) {
        const cJSON *a = run_file(&ctx->runs[reps[i]], ref->file);
        snprintf(path, sizeof path, "%salpha_1", prefix);
        double a1 = rp_json_number(a, path);
        snprintf(path, sizeof path, "%salpha_2", prefix);
        double a2 = rp_json_number(a, path);
        snprintf(path, sizeof path, "%salpha_1_sys", prefix);
        double s1 = rp_json_number(a, path);
        snprintf(path, sizeof path, "%salpha_2_sys", prefix);
        double s2 = rp_json_number(a, path);
        if (!isfinite(a1) || !isfinite(a2)) continue;
        d[m] = a1 - a2;
        sy[m] = hypot(isfinite(s1) ? s1 : 0.0, isfinite(s2) ? s2 : 0.0);
        ++m;
    }
    rp_stat st = rp_stat_of(d, m), ss = rp_stat_of(sy, m);
    *mean = st.mean;
    *se = st.n > 1 ? st.sem : NAN;
    *sys = ss.n ? ss.mean : NAN;
    return st.n;
}

typedef struct statement_result {
    char ours[256], verdict[640], method[256];
    int agrees; /* 1 agrees, 0 differs, -1 not evaluated */
    double z;   /* the compared distance in sigma (its threshold is 2), NAN when none */
} statement_result;

static void evaluate(rp_context *ctx, const char *figure, const char *paper, double paper_unc, const char *kind,
                     const char *source, const char *note, statement_result *res)
{
    res->agrees = -1;
    res->z = NAN;
    res->method[0] = '\0';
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
            snprintf(res->verdict, sizeof res->verdict, "not enough finished points (%d)", used);
            return;
        }
        double want = strtod(paper, NULL);
        snprintf(res->ours, sizeof res->ours, "%.3f ± %.3f (%d points)", b, b_err, used);
        snprintf(res->method, sizeof res->method, "fit to the points' mean q; error from the scatter about the line");
        double comb = sqrt(b_err * b_err + paper_unc * paper_unc), diff = b - want;
        res->agrees = fabs(diff) <= 2 * comb;
        if (comb > 0) res->z = fabs(diff) / comb;
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
        else snprintf(res->verdict, sizeof res->verdict, "by %+.3g (%.1f σ)", diff, fabs(diff) / comb);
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
    if (!strcmp(kind, "transition")) {
        for (int i = 0; i < n; ++i)
            if (ctx->runs[runs[i]].state != RP_DONE) {
                snprintf(res->verdict, sizeof res->verdict, "run failed: %s", ctx->runs[runs[i]].error);
                return;
            }
        rp_transition tr = rp_find_transition(ctx, runs, n, ref.path);
        double lo = tr.lo, hi = tr.hi;
        double plo = 0, phi_ = 0;
        sscanf(paper, "%lf-%lf", &plo, &phi_);
        if (lo < 0) {
            snprintf(res->ours, sizeof res->ours, "no clustered run (all uniform gas)");
            res->agrees = 0;
            snprintf(res->verdict, sizeof res->verdict, "no cluster down to the lowest eta");
            return;
        }
        if (hi > 1.5) {
            snprintf(res->ours, sizeof res->ours, "clustered at every eta (up to %.2f)", lo);
            res->agrees = 0;
            snprintf(res->verdict, sizeof res->verdict, "clustered at every eta");
            return;
        }
        snprintf(res->ours, sizeof res->ours, "between eta = %.2f (clustered: %d of %d replicas) and %.2f (%d of %d)",
                 lo, tr.lo_true, tr.lo_replicas, hi, tr.hi_true, tr.hi_replicas);
        res->agrees = lo < phi_ && hi > plo; /* the two intervals overlap */
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
        else snprintf(res->verdict, sizeof res->verdict, "transition %s the paper's range",
                      lo >= phi_ ? "above" : "below");
        return;
    }
    if (!strcmp(kind, "trend")) {
        /* "increases with P" / "decreases with P": the field's point means in order of P
         * move that way at every step, and first to last by more than 2 sigma */
        char dir[16] = "", param[48] = "";
        if (sscanf(paper, "%15s with %47s", dir, param) != 2 || (strcmp(dir, "increases") && strcmp(dir, "decreases"))) {
            snprintf(res->verdict, sizeof res->verdict, "bad trend '%s' in paper_values.tsv", paper);
            return;
        }
        double at[RP_MAX_GROUP_RUNS];
        rp_stat st[RP_MAX_GROUP_RUNS];
        int np = rp_trend(ctx, runs, n, ref.file, ref.path, param, at, st, RP_MAX_GROUP_RUNS);
        if (np < 2) {
            snprintf(res->verdict, sizeof res->verdict, "fewer than 2 points with %s", ref.path);
            return;
        }
        int sign = strcmp(dir, "increases") ? -1 : 1, along = 0, nrep = st[0].n;
        size_t ou = 0;
        for (int k = 0; k < np; ++k) {
            if (k) along += sign * (st[k].mean - st[k - 1].mean) > 0;
            if (st[k].n < nrep) nrep = st[k].n;
            if (ou + 1 < sizeof res->ours)
                ou += (size_t)snprintf(res->ours + ou, sizeof res->ours - ou, "%s%.3g", k ? ", " : "", st[k].mean);
        }
        if (ou < sizeof res->ours)
            snprintf(res->ours + ou, sizeof res->ours - ou, " at %s = %g ... %g", param, at[0], at[np - 1]);
        double change = sign * (st[np - 1].mean - st[0].mean);
        double se = hypot(isfinite(st[0].sem) ? st[0].sem : 0.0, isfinite(st[np - 1].sem) ? st[np - 1].sem : 0.0);
        res->agrees = along == np - 1 && change > 2.0 * se;
        snprintf(res->method, sizeof res->method, "%s: each point the mean over %s%d replicas; %d of %d steps %s",
                 ref.path, nrep > 1 ? "at least " : "", nrep, along, np - 1, sign > 0 ? "rise" : "fall");
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
        else snprintf(res->verdict, sizeof res->verdict, "%d of %d steps %s with %s; first to last %+.3g (%.1f σ)",
                      along, np - 1, sign > 0 ? "rise" : "fall", param, change, se > 0 ? change / se : 0.0);
        return;
    }
    /* the finished replicas of the selected point (of every point, for a spread) */
    int done[RP_MAX_GROUP_RUNS], ndone = 0, nfailed = 0;
    const char *failure = "";
    for (int i = 0; i < n; ++i) {
        if (ctx->runs[runs[i]].state == RP_DONE) done[ndone++] = runs[i];
        else {
            ++nfailed;
            failure = ctx->runs[runs[i]].error;
        }
    }
    if (!ndone) {
        snprintf(res->verdict, sizeof res->verdict, "run failed: %s", failure);
        return;
    }
    if (strcmp(kind, "spread")) ndone = rp_replicas_of(ctx, done, ndone, 0, done, ndone);
    if (nfailed) snprintf(res->method, sizeof res->method, "%d run%s failed; ", nfailed, nfailed > 1 ? "s" : "");
    size_t mu = strlen(res->method);
    if (!strcmp(kind, "verdict")) {
        /* the majority of the replicas */
        int match = 0;
        char first[64] = "";
        for (int i = 0; i < ndone; ++i) {
            const cJSON *v = rp_json_path(run_file(&ctx->runs[done[i]], ref.file), ref.path);
            const char *s = cJSON_IsString(v) ? v->valuestring : cJSON_IsBool(v) ? (cJSON_IsTrue(v) ? "true" : "false") : "null";
            match += !strcmp(s, paper);
            if (!i || (!strcmp(first, paper) && strcmp(s, paper))) snprintf(first, sizeof first, "%s", s);
        }
        res->agrees = 2 * match > ndone;
        if (ndone == 1) snprintf(res->ours, sizeof res->ours, "%s", first);
        else if (res->agrees) snprintf(res->ours, sizeof res->ours, "%s (%d of %d replicas)", paper, match, ndone);
        else snprintf(res->ours, sizeof res->ours, "%s (%d of %d replicas)", first, ndone - match, ndone);
        snprintf(res->method + mu, sizeof res->method - mu, "the majority of %d replica%s", ndone, ndone > 1 ? "s" : "");
        snprintf(res->verdict, sizeof res->verdict, res->agrees ? "agrees" : "(ours: %s)", first);
        /* one exponent or two: the difference of the two regimes' exponents over the replicas */
        double dm, dse, dsys;
        int one = !strcmp(paper, "one exponent"), two = !strcmp(paper, "two regimes");
        if ((one || two) && regime_difference(ctx, done, ndone, &ref, &dm, &dse, &dsys) > 0) {
            double own = sqrt((isfinite(dse) ? dse * dse : 0.0) + (isfinite(dsys) ? dsys * dsys : 0.0));
            if (two && own > 0) res->z = fabs(dm) / own;
            size_t ou = strlen(res->ours);
            snprintf(res->ours + ou, sizeof res->ours - ou, "; α₁ - α₂ = %.3g ± %.2g ± %.2g", dm, dse, dsys);
            mu = strlen(res->method);
            snprintf(res->method + mu, sizeof res->method - mu,
                     "; α₁ - α₂: mean ± s.e. over replicas ± fit-range systematic");
            if (two && res->agrees && ndone > 1 && !(fabs(dm) > 2.0 * own)) {
                /* two regimes in the majority, but not a difference the replicas resolve */
                res->agrees = 0;
                snprintf(res->verdict, sizeof res->verdict, "(α₁ - α₂ = %.3g not resolved over the replicas, %.1f σ)",
                         dm, own > 0 ? fabs(dm) / own : 0.0);
            }
            if (one && !res->agrees && paper_unc > 0) {
                /* "one exponent" read off a figure: two slopes each read to the reading rule's
                 * uncertainty, so a difference within it is one exponent on the paper's plot */
                double comb = sqrt(own * own + paper_unc * paper_unc);
                if (comb > 0) res->z = fabs(dm) / comb;
                if (fabs(dm) <= 2.0 * comb) {
                    res->agrees = 1;
                    snprintf(res->verdict, sizeof res->verdict,
                             "agrees: our crossover (α₁ - α₂ = %.3g) is within what reading two slopes off the "
                             "figure resolves (± %.2g, 2σ = %.2g)",
                             dm, paper_unc, 2.0 * comb);
                } else
                    snprintf(res->verdict, sizeof res->verdict,
                             "(ours: two regimes, α₁ - α₂ = %.3g, beyond the figure's reading: %.1f σ)", dm,
                             fabs(dm) / comb);
            }
        }
        return;
    }
    point_value pv;
    if (!strcmp(kind, "spread")) {
        /* max - min of the points' means */
        int point_of[RP_MAX_GROUP_RUNS], firsts[RP_MAX_GROUP_RUNS];
        int np = rp_group_points(ctx, done, ndone, point_of, firsts);
        point_value lo = {.value = INFINITY}, hi = {.value = -INFINITY};
        int reps[RP_MAX_GROUP_RUNS];
        for (int k = 0; k < np; ++k) {
            int nr = rp_replicas_of(ctx, done, ndone, firsts[k], reps, RP_MAX_GROUP_RUNS);
            point_value p = point_value_of(ctx, reps, nr, &ref);
            if (!isfinite(p.value)) continue;
            if (p.value < lo.value) lo = p;
            if (p.value > hi.value) hi = p;
        }
        pv.value = hi.value - lo.value;
        pv.stat = hypot(lo.stat, hi.stat);
        pv.sys = hypot(lo.sys, hi.sys);
        pv.replicas = lo.replicas < hi.replicas ? lo.replicas : hi.replicas;
    } else {
        pv = point_value_of(ctx, done, ndone, &ref);
    }
    if (!isfinite(pv.value)) {
        snprintf(res->verdict, sizeof res->verdict, "our run gives no %s (e.g. too few points for the fit)", ref.path);
        return;
    }
    describe_method(&pv, res->method + mu, sizeof res->method - mu);
    format_value(&pv, res->ours, sizeof res->ours);
    double want = strtod(paper, NULL);
    double stat2 = isfinite(pv.stat) ? pv.stat * pv.stat : 0;
    if (!strcmp(kind, "below")) { /* the paper gives a bound: agrees unless 2 sigma above it */
        double e = sqrt(stat2 + pv.sys * pv.sys);
        res->agrees = pv.value - 2.0 * e <= want;
        if (e > 0) res->z = (pv.value - want) / e;
        if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees (below %g)", want);
        else snprintf(res->verdict, sizeof res->verdict, "%.3g is above %g (%.1f σ)", pv.value, want,
                      e > 0 ? (pv.value - want) / e : INFINITY);
        return;
    }
    /* the honest uncertainty: statistics (replicas), fit range, the paper's reading */
    double comb = sqrt(stat2 + pv.sys * pv.sys + paper_unc * paper_unc), diff = pv.value - want;
    res->agrees = comb > 0 ? fabs(diff) <= 2 * comb : diff == 0;
    if (comb > 0) res->z = fabs(diff) / comb;
    if (res->agrees) snprintf(res->verdict, sizeof res->verdict, "agrees");
    else if (want != 0)
        snprintf(res->verdict, sizeof res->verdict, "by %+.3g (%+.0f%%, %.1f σ)", diff, 100 * diff / want,
                 comb > 0 ? fabs(diff) / comb : INFINITY);
    else snprintf(res->verdict, sizeof res->verdict, "by %+.3g (%.1f σ)", diff, fabs(diff) / comb);
}

/* ---- verdict classes ----------------------------------------------------------- */

/* paper-inconsistent: the paper's own numbers contradict each other (the arithmetic in the
 * reason); clustered: our classifier finds the state inhomogeneous where the statement
 * assumes a homogeneous gas (checked on the row's runs when the report is written). */
static const char *const cause_classes[] = {"reading",    "unstated-parameter", "theory",    "statistics",
                                            "defect",     "paper-inconsistent", "clustered", NULL};

int rp_cause_is_known(const char *cause)
{
    for (int i = 0; cause && cause_classes[i]; ++i)
        if (!strcmp(cause, cause_classes[i])) return 1;
    return 0;
}

rp_verdict_class rp_classify(int agrees, const char *cause)
{
    if (agrees < 0) return RP_NOT_EVALUATED;
    if (agrees) return RP_AGREES;
    return rp_cause_is_known(cause) ? RP_EXPLAINED : RP_UNEXPLAINED;
}

const char *rp_verdict_class_name(rp_verdict_class c)
{
    static const char *const names[] = {"agrees", "differs, explained", "differs, unexplained", "not evaluated"};
    return names[c];
}

/* Column 13, a check of the cause on the row's runs: "local_exponent:LO-HI", 0 <= LO < HI. */
static int check_is_known(const char *check)
{
    double lo, hi;
    char rest;
    return sscanf(check, "local_exponent:%lf-%lf%c", &lo, &hi, &rest) == 2 && lo >= 0.0 && lo < hi;
}

int rp_read_paper_values(rp_context *ctx, char *err, size_t errlen)
{
    char path[RP_PATH + 32];
    snprintf(path, sizeof path, "%s/paper_values.tsv", ctx->opt->presets_dir);
    char *text = rp_read_text(path);
    if (!text) {
        snprintf(err, errlen, "cannot read %s (the paper's statements; --presets DIR)", path);
        return -1;
    }
    rp_statement *st = malloc(sizeof *st);
    if (!st) {
        free(text);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    /* every row the report will evaluate: a row it cannot parse would vanish from it */
    int rows = 0, lineno = 0, rc = 0;
    for (const char *p = text; *p && !rc;) {
        size_t len = strcspn(p, "\n");
        ++lineno;
        if (len && p[0] != '#') {
            char line[4096];
            if (len >= sizeof line) {
                snprintf(err, errlen, "%s:%d: line longer than %zu bytes", path, lineno, sizeof line - 1);
                rc = -1;
            } else {
                memcpy(line, p, len);
                line[len] = '\0';
                if (rp_parse_statement(line, st)) {
                    snprintf(err, errlen, "%s:%d: fewer than 7 tab-separated fields (id, figure, statement, paper, "
                             "uncertainty, kind, source)", path, lineno);
                    rc = -1;
                } else if (st->check[0] && !check_is_known(st->check)) {
                    snprintf(err, errlen, "%s:%d: unknown check '%s' (column 13: local_exponent:LO-HI)", path, lineno,
                             st->check);
                    rc = -1;
                } else if (++rows > RP_MAX_STATEMENTS) {
                    snprintf(err, errlen, "%s: more than %d statements", path, RP_MAX_STATEMENTS);
                    rc = -1;
                }
            }
        }
        p += len;
        if (*p == '\n') ++p;
    }
    free(st);
    if (rc) {
        free(text);
        return -1;
    }
    free(ctx->paper_values);
    ctx->paper_values = text;
    return 0;
}

int rp_parse_statement(char *line, rp_statement *st)
{
    memset(st, 0, sizeof *st);
    char *fields[13] = {0};
    int nf = 0;
    for (char *p = line; nf < 13;) {
        fields[nf++] = p;
        char *tab = strchr(p, '\t');
        if (!tab) break;
        *tab = '\0';
        p = tab + 1;
    }
    for (int i = 0; i < nf; ++i) fields[i][strcspn(fields[i], "\r")] = '\0';
    if (nf < 7) return -1;
    snprintf(st->id, sizeof st->id, "%s", fields[0]);
    snprintf(st->figure, sizeof st->figure, "%s", fields[1]);
    snprintf(st->statement, sizeof st->statement, "%s", fields[2]);
    snprintf(st->paper, sizeof st->paper, "%s", fields[3]);
    st->paper_unc = strtod(fields[4], NULL);
    snprintf(st->kind, sizeof st->kind, "%s", fields[5]);
    snprintf(st->source, sizeof st->source, "%s", fields[6]);
    if (nf > 7) snprintf(st->note, sizeof st->note, "%s", fields[7]);
    if (nf > 8) snprintf(st->cause, sizeof st->cause, "%s", fields[8]);
    if (nf > 9) snprintf(st->reason, sizeof st->reason, "%s", fields[9]);
    if (nf > 10) snprintf(st->evidence, sizeof st->evidence, "%s", fields[10]);
    if (nf > 11) snprintf(st->command, sizeof st->command, "%s", fields[11]);
    if (nf > 12) snprintf(st->check, sizeof st->check, "%s", fields[12]);
    return 0;
}

void rp_compose_verdict(const rp_statement *st, const char *detail, char *out, size_t len)
{
    switch (st->cls) {
    case RP_EXPLAINED:
        snprintf(out, len, "differs, explained (%s): %s — %s", st->cause, st->reason[0] ? st->reason : "no reason given",
                 detail);
        break;
    case RP_UNEXPLAINED:
        snprintf(out, len, "differs, unexplained: %s — %s",
                 st->reason[0] ? st->reason : "not yet investigated", detail);
        break;
    default:
        snprintf(out, len, "%s", detail);
    }
}

/* Panel (c) of the collapse figure: the paper puts N phi = 40 at phi = 0.4, 0.2, 0.1 and
 * quotes one q = 0.013 for all three. Its mean-field argument (q ~ l_coll/l_heat) with
 * the contact values: a disk collides at 2 n s g(s) sqrt(pi T) (Enskog) and meets the
 * wall at a rate proportional to the density at contact with the wall, n_w = n (1 +
 * 2 phi g(s)) in equilibrium (the contact theorem P = n_w T for a hard wall, with the
 * hard-disk pressure P = n T (1 + 2 phi g(s))), times v/R; so q ~ (1 + 2 phi g)/(n s R g)
 * = (pi/2) (1 + 2 phi g)/(sqrt(N phi) g). At equal N phi, the disk-disk factor alone
 * makes q fall as 1/g; with the wall factor it rises slowly, as (1 + 2 phi g)/g. */
static double wall_factor(double phi)
{
    double g = grains_henderson_contact_value(phi);
    return (1.0 + 2.0 * phi * g) / g;
}

static void collapse_section(rp_context *ctx, FILE *f)
{
    rp_figure *fig = find_figure(ctx, "collapse");
    if (!fig) return;
    fprintf(f, "<h2 id=collapse-q>Collapse at equal N φ: what sets q</h2>\n<p>The paper's mean-field argument "
               "q ~ l<sub>coll</sub>/l<sub>heat</sub> ~ (N φ)<sup>-1/2</sup> takes the mean free path as 1/φ and "
               "the wall as met at the mean density. With the contact values: a disk collides at the Enskog rate "
               "2 n σ g(σ) (π T)<sup>1/2</sup> (Henderson's g(σ) = (1 - 7φ/16)/(1 - φ)<sup>2</sup>, the one "
               "<code>grains run</code> uses), and meets the wall in proportion to the density at contact with "
               "it, n<sub>w</sub> = n (1 + 2 φ g(σ)) in equilibrium (contact theorem, P = n<sub>w</sub> T, with "
               "the hard-disk pressure P = n T (1 + 2 φ g(σ))). So q ~ (π/2) (1 + 2 φ g)/((N φ)<sup>1/2</sup> g): "
               "at equal N φ the disk-disk factor alone makes q <i>fall</i> as 1/g(σ), both together make it "
               "<i>rise</i> slowly as (1 + 2φg)/g. The panels' points, q as the mean ± s.e. over replicas, "
               "ratios to the panel's first point:</p>\n"
               "<table><tr><th>panel</th><th>N</th><th>φ</th><th>N φ</th><th>g(σ)</th><th>q (ours)</th>"
               "<th>q / q<sub>first</sub></th><th>1/g (disk contact)</th><th>(1+2φg)/g (disk and wall contact)"
               "</th></tr>\n");
    static const char *const groups[] = {"q1", "q2", "q3"};
    double ratio_q[3] = {NAN, NAN, NAN}, ratio_g[3] = {NAN, NAN, NAN}, ratio_w[3] = {NAN, NAN, NAN};
    for (int k = 0; k < 3; ++k) {
        rp_group *g = rp_find_group(fig, groups[k]);
        if (!g) continue;
        int point_of[RP_MAX_GROUP_RUNS], first[RP_MAX_GROUP_RUNS];
        int np = rp_group_points(ctx, g->runs, g->nruns, point_of, first);
        /* the ratios of the densest point to the most dilute one */
        double q_lo = NAN, q_hi = NAN, phi_lo = INFINITY, phi_hi = -INFINITY, q0 = NAN, phi0 = NAN;
        for (int p = 0; p < np; ++p) {
            int reps[RP_MAX_GROUP_RUNS];
            int nr = rp_replicas_of(ctx, g->runs, g->nruns, first[p], reps, RP_MAX_GROUP_RUNS);
            const rp_run *r = &ctx->runs[g->runs[first[p]]];
            double n = strtod(rp_param_get(r->params, r->nparams, "n"), NULL);
            double phi = strtod(rp_param_get(r->params, r->nparams, "phi"), NULL);
            double gs = grains_henderson_contact_value(phi), counting;
            rp_stat q = rp_q_stat(ctx, reps, nr, &counting);
            double qe = q.n > 1 ? q.sem : counting;
            if (!isfinite(q0) && isfinite(q.mean)) { q0 = q.mean; phi0 = phi; }
            fprintf(f, "<tr><td>(%c)</td><td>%g</td><td>%g</td><td>%g</td><td>%.3f</td><td>%.3g ± %.2g</td>"
                       "<td>%.2f</td><td>%.2f</td><td>%.2f</td></tr>\n",
                    'a' + k, n, phi, n * phi, gs, q.mean, qe, q.mean / q0,
                    grains_henderson_contact_value(phi0) / gs, wall_factor(phi) / wall_factor(phi0));
            if (!isfinite(q.mean)) continue;
            if (phi < phi_lo) { phi_lo = phi; q_lo = q.mean; }
            if (phi > phi_hi) { phi_hi = phi; q_hi = q.mean; }
        }
        if (isfinite(q_lo) && isfinite(q_hi)) {
            ratio_q[k] = q_hi / q_lo;
            ratio_g[k] = grains_henderson_contact_value(phi_lo) / grains_henderson_contact_value(phi_hi);
            ratio_w[k] = wall_factor(phi_hi) / wall_factor(phi_lo);
        }
    }
    fprintf(f, "</table>\n");
    if (isfinite(ratio_q[2])) {
        int within = ratio_q[2] > fmin(ratio_g[2], ratio_w[2]) && ratio_q[2] < fmax(ratio_g[2], ratio_w[2]);
        fprintf(f, "<p>Panel (c): from φ = 0.1 to φ = 0.4 our q changes by a factor %.2f; the disk contact value "
                   "alone predicts %.2f, with the wall's contact density %.2f. %s So at equal N φ the three "
                   "systems do <i>not</i> share q, and the paper's single q = 0.013 for the three is not what "
                   "our runs give. A poor collapse of panel (c) compares distributions at different q and does "
                   "not by itself contradict the claim that q (with η) sets the distribution; a test of the claim "
                   "needs runs at equal measured q (N adjusted at each φ). The strong spatial correlations at "
                   "φ = 0.4 (the paper's remark) are a further cause the mean field leaves out.</p>\n",
                ratio_q[2], ratio_g[2], ratio_w[2],
                within ? "Ours lies between the two estimates: the density dependence of the contact values "
                         "accounts for the spread."
                       : "Ours lies outside both estimates: the contact values give the direction at best, not "
                         "the size; the driven gas's own density and temperature profiles (it clusters at the "
                         "centre at φ = 0.4, η = 0.8) set q beyond the mean field.");
    }
    /* the q law with and without the contact value, over every point of the figure */
    int all[RP_MAX_RUNS], nall = 0;
    static const char *const law_groups[] = {"inset", "q1", "q2", "q3"};
    for (int k = 0; k < 4; ++k) {
        rp_group *g = rp_find_group(fig, law_groups[k]);
        for (int i = 0; g && i < g->nruns && nall < RP_MAX_RUNS; ++i) all[nall++] = g->runs[i];
    }
    double b, b_err, a, bg, bg_err, ag;
    int used = rp_fit_q_law(ctx, all, nall, &b, &b_err, &a);
    int used_g = rp_fit_q_law_enskog(ctx, all, nall, &bg, &bg_err, &ag);
    if (used >= 3 && used_g >= 3)
        fprintf(f, "<p id=collapse-q-law>The q law over all %d points of the figure (inset and panels): ln q against "
                   "ln(N φ) has slope %.3f ± %.3f; ln(q g(σ)) has slope %.3f ± %.3f (mean field: -0.5). Each point "
                   "is its replicas' mean q, with equal weights; the errors are the scatter of the points about the "
                   "line (the fit figure's line is this fit).</p>\n",
                used, b, b_err, bg, bg_err);
    /* the slope against the range of N phi fitted: the mean field assumes a homogeneous gas */
    static const double upto[] = {1, 2, 5, 10, 20, 40, INFINITY};
    fprintf(f, "<p id=collapse-q-law-range>The fitted exponent against the range of N φ (points with N φ at most "
               "the bound); the paper's own values imply (0.013/0.13) = (40/8)<sup>b</sup>, b = %.2f, between its "
               "panels (b) and (c):</p>\n<table><tr><th>N φ ≤</th><th>points</th><th>exponent b</th></tr>\n",
            log(0.013 / 0.13) / log(40.0 / 8.0));
    for (size_t k = 0; k < sizeof upto / sizeof upto[0]; ++k) {
        double bk, bk_err, ak;
        int nk = rp_fit_q_law_upto(ctx, all, nall, upto[k], &bk, &bk_err, &ak);
        if (nk < 3) continue;
        if (isinf(upto[k])) fprintf(f, "<tr><td>all</td><td>%d</td><td>%.3f ± %.3f</td></tr>\n", nk, bk, bk_err);
        else fprintf(f, "<tr><td>%g</td><td>%d</td><td>%.3f ± %.3f</td></tr>\n", upto[k], nk, bk, bk_err);
    }
    fprintf(f, "</table>\n");
    if (isfinite(ratio_q[1]))
        fprintf(f, "<p>Panels (a) and (b) for comparison (densest over most dilute point): q changes by %.2f and "
                   "%.2f; the disk contact alone predicts %.2f and %.2f, with the wall %.2f and %.2f.</p>\n",
                ratio_q[0], ratio_q[1], ratio_g[0], ratio_g[1], ratio_w[0], ratio_w[1]);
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
        int point_of[RP_MAX_GROUP_RUNS], first[RP_MAX_GROUP_RUNS];
        int npoints = rp_group_points(ctx, g->runs, g->nruns, point_of, first);
        fprintf(f, "<li><b>%s</b> (%d run%s: %d point%s x replicas", g->name, g->nruns, g->nruns == 1 ? "" : "s",
                npoints, npoints == 1 ? "" : "s");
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

/* The paper's mean N_6r = 3.6 at phi = 0.1 is 36 phi, the count of ideal points within
 * 6 radii; hard disks give rp_n6r_hard_disks(phi). Set beside ours (densityhist). */
static void n6r_section(rp_context *ctx, FILE *f)
{
    rp_figure *fig = find_figure(ctx, "densityhist");
    rp_group *g = fig ? rp_find_group(fig, "main") : NULL;
    if (!g) return;
    fprintf(f, "<h2 id=n6r-theory>Mean N<sub>6r</sub> of a uniform gas</h2>\n<p>The paper's 3.6 at φ = 0.1 is 36 φ, "
               "the number of <i>points</i> of an ideal gas within 6 radii. Hard disks exclude the core r &lt; σ "
               "(-4 φ) and are correlated: with the pair correlation to second order in density, g(r) = 1 + n A(r) "
               "(A the overlap area of two circles of radius σ at distance r), the mean is 32 φ + (12√3/π) φ² = "
               "%.3f at φ = 0.1 (<code>rp_n6r_hard_disks</code>). The row <a href=\"#n6r_mean_uniform_gas\">"
               "n6r_mean_uniform_gas</a> is measured in the homogeneous gas the statement is about (the last line: "
               "periodic box, uniform heating). The wall-heated box above it is not homogeneous (the density "
               "varies with r and disks near the wall have part of their 6r circle outside): a guide, not the "
               "statement's gas.</p>\n<table><tr><th>η</th><th>mean N<sub>6r</sub> (ours: mean ± s.e. over the replicas)</th>"
               "<th>hard-disk gas</th><th>ideal points (paper)</th></tr>\n",
            rp_n6r_hard_disks(0.1));
    int point_of[RP_MAX_GROUP_RUNS], first[RP_MAX_GROUP_RUNS];
    int np = rp_group_points(ctx, g->runs, g->nruns, point_of, first);
    for (int p = 0; p < np; ++p) {
        int reps[RP_MAX_GROUP_RUNS];
        int nr = rp_replicas_of(ctx, g->runs, g->nruns, first[p], reps, RP_MAX_GROUP_RUNS);
        const rp_run *r = &ctx->runs[g->runs[first[p]]];
        const char *eta = rp_param_get(r->params, r->nparams, "eta");
        const char *phi_s = rp_param_get(r->params, r->nparams, "phi");
        double phi = phi_s ? strtod(phi_s, NULL) : NAN;
        rp_stat m = rp_field_stat(ctx, reps, nr, "analysis", "n6r.mean");
        fprintf(f, "<tr><td>%s</td><td>%.3g ± %.2g</td><td>%.3f</td><td>%.2f</td></tr>\n", eta ? eta : "?", m.mean,
                m.n > 1 ? m.sem : NAN, rp_n6r_hard_disks(phi), 36 * phi);
    }
    rp_group *u = rp_find_group(fig, "uniform_gas");
    if (u && u->nruns) {
        rp_stat m = rp_field_stat(ctx, u->runs, u->nruns, "analysis", "n6r.mean");
        const rp_run *r = &ctx->runs[u->runs[0]];
        double phi = strtod(rp_param_get(r->params, r->nparams, "phi"), NULL);
        fprintf(f, "<tr><td>%s, periodic box, uniform heating (a homogeneous gas)</td><td>%.3g ± %.2g</td>"
                   "<td>%.3f</td><td>%.2f</td></tr>\n",
                rp_param_get(r->params, r->nparams, "eta"), m.mean, m.n > 1 ? m.sem : NAN, rp_n6r_hard_disks(phi),
                36 * phi);
    }
    fprintf(f, "</table>\n");
}

/* ---- statements that depend on a reading (the summary tables in docs/data) ---------- */

/* the column of a tab-separated header line named name, or -1 */
static int tsv_column(const char *header, const char *name)
{
    int col = 0;
    for (const char *p = header; *p; ++col) {
        const char *end = strchr(p, '\t');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (len == strlen(name) && !strncmp(p, name, len)) return col;
        if (!end) break;
        p = end + 1;
    }
    return -1;
}

/* field col of a tab-separated line into out */
static void tsv_field(const char *line, int col, char *out, size_t len)
{
    out[0] = '\0';
    for (int c = 0; line && c < col; ++c) {
        line = strchr(line, '\t');
        if (line) ++line;
    }
    if (!line || col < 0) return;
    const char *end = strchr(line, '\t');
    snprintf(out, len, "%.*s", (int)(end ? (size_t)(end - line) : strlen(line)), line);
}

/* the paper's quoted q at a wall-heated point (eta, N, phi), or NAN */
static double paper_wall_q(double n, double phi, double eta)
{
    static const double points[][4] = {{350, 0.02, 0.4, 0.08}, {100, 1e-3, 0.8, 1.3}, {400, 0.02, 0.8, 0.13}};
    for (size_t i = 0; i < sizeof points / sizeof points[0]; ++i)
        if (n == points[i][0] && fabs(phi - points[i][1]) < 1e-12 && fabs(eta - points[i][2]) < 1e-12)
            return points[i][3];
    return NAN;
}

/* One summary table of scripts/readings_q.sh as rows = its first column's values (the
 * reading, or h), columns = the (N, phi, eta[, h]) points, cells = q mean ± s.e. */
/* The columns of a readings table that name a point (N, phi, eta, h) and its row. */
typedef struct reading_columns {
    int row, n, phi, eta, h;
} reading_columns;

/* One line of a readings table: its N, phi, eta and row fields, and the point's key
 * ("N=.., φ=.., η=.." and ", h=.." where h is not 1, unless the rows are h). */
static void reading_point(const char *line, const reading_columns *c, const char *row_key, char n[16],
                          char phi[16], char eta[16], char row[32], char key[160])
{
    char h[16];
    tsv_field(line, c->n, n, 16);
    tsv_field(line, c->phi, phi, 16);
    tsv_field(line, c->eta, eta, 16);
    tsv_field(line, c->h, h, sizeof h);
    tsv_field(line, c->row, row, 32);
    if (!strcmp(row_key, "h")) snprintf(key, 160, "N=%s, φ=%s, η=%s", n, phi, eta);
    else snprintf(key, 160, "N=%s, φ=%s, η=%s%s%s", n, phi, eta, strcmp(h, "1") ? ", h=" : "", strcmp(h, "1") ? h : "");
}

static void readings_table(FILE *f, const char *path, const char *title, const char *row_key)
{
    char *text = rp_read_text(path);
    if (!text) {
        fprintf(f, "<p class=na>%s: <code>", title);
        html_text(f, path);
        fprintf(f, "</code> not found (scripts/readings_q.sh writes it).</p>\n");
        return;
    }
    enum { MAXL = 64, MAXP = 8, MAXR = 12 };
    char *lines[MAXL];
    int nl = 0;
    for (char *save = NULL, *l = strtok_r(text, "\n", &save); l && nl < MAXL; l = strtok_r(NULL, "\n", &save))
        lines[nl++] = l;
    if (nl < 2) {
        free(text);
        return;
    }
    const char *hdr = lines[0];
    reading_columns cols = {tsv_column(hdr, row_key), tsv_column(hdr, "n"), tsv_column(hdr, "phi"),
                            tsv_column(hdr, "eta"), tsv_column(hdr, "h")};
    int c_q = tsv_column(hdr, "q_mean");
    int c_se = tsv_column(hdr, "q_se"), c_dt = tsv_column(hdr, "dt");
    char points[MAXP][160], rows[MAXR][32];
    int np = 0, nr = 0;
    for (int i = 1; i < nl; ++i) {
        char n[16], phi[16], eta[16], row[32], key[160];
        reading_point(lines[i], &cols, row_key, n, phi, eta, row, key);
        int k = 0, r = 0;
        while (k < np && strcmp(points[k], key)) ++k;
        if (k == np && np < MAXP) snprintf(points[np++], sizeof points[0], "%s", key);
        while (r < nr && strcmp(rows[r], row)) ++r;
        if (r == nr && nr < MAXR) snprintf(rows[nr++], sizeof rows[0], "%s", row);
    }
    fprintf(f, "<h3>%s</h3>\n<p><small>from <code>", title);
    html_text(f, path);
    fprintf(f, "</code> (mean ± s.e. over replicas)</small></p>\n<table><tr><th>%s</th>", row_key);
    for (int k = 0; k < np; ++k) {
        fprintf(f, "<th>%s", points[k]);
        double n = NAN, phi = NAN, eta = NAN;
        if (sscanf(points[k], "N=%lf, φ=%lf, η=%lf", &n, &phi, &eta) == 3 && !strstr(points[k], "h=")) {
            double pq = paper_wall_q(n, phi, eta);
            if (isfinite(pq) && strcmp(row_key, "h")) fprintf(f, "<br>(paper %g)", pq);
        }
        if (!strcmp(row_key, "h")) fprintf(f, "<br>(paper 0.012 at dt = 1)");
        fprintf(f, "</th>");
    }
    if (c_dt >= 0) fprintf(f, "<th>dt</th>");
    fprintf(f, "</tr>\n");
    for (int r = 0; r < nr; ++r) {
        fprintf(f, "<tr><td>");
        html_text(f, rows[r]);
        fprintf(f, "</td>");
        char dt[32] = "";
        for (int k = 0; k < np; ++k) {
            int found = 0;
            for (int i = 1; i < nl && !found; ++i) {
                char n[16], phi[16], eta[16], row[32], key[160], q[32], se[32];
                reading_point(lines[i], &cols, row_key, n, phi, eta, row, key);
                if (strcmp(key, points[k]) || strcmp(row, rows[r])) continue;
                found = 1;
                tsv_field(lines[i], c_q, q, sizeof q);
                tsv_field(lines[i], c_se, se, sizeof se);
                if (c_dt >= 0) tsv_field(lines[i], c_dt, dt, sizeof dt);
                double qv = strtod(q, NULL), nv = strtod(n, NULL), pv = strtod(phi, NULL), ev = strtod(eta, NULL);
                double pq = strcmp(row_key, "h") ? (strstr(key, "h=") ? NAN : paper_wall_q(nv, pv, ev)) : 0.012;
                fprintf(f, "<td>%.4g ± %.2g", qv, strtod(se, NULL));
                if (isfinite(pq)) fprintf(f, " (%.0f%%)", 100.0 * qv / pq);
                fprintf(f, "</td>");
            }
            if (!found) fprintf(f, "<td>—</td>");
        }
        if (c_dt >= 0) fprintf(f, "<td>%s</td>", dt);
        fprintf(f, "</tr>\n");
    }
    fprintf(f, "</table>\n");
    free(text);
}

/* The statements whose value depends on a reading of the paper, with the value under
 * every reading: q of wall heating for each wall_kick (and start), q of two-point
 * heating against h. Generated from the data tables of scripts/readings_q.sh. */
static void readings_section(rp_context *ctx, FILE *f)
{
    char dir[RP_PATH + 32], path[RP_PATH + 96];
    snprintf(dir, sizeof dir, "%s/../docs/data", ctx->opt->presets_dir);
    fprintf(f, "<h2 id=readings>Statements that depend on a reading</h2>\n<p>Where the paper admits more than "
               "one reading (docs/reproduce.md, \"Readings and choices\"), q under every reading, in %% of the "
               "paper's value. Rows <a href=\"#q_wall\">q_wall</a>, <a href=\"#collapse_q_N100_phi1e-3\">collapse_q "
               "(q = 1.3)</a> and <a href=\"#collapse_q_N400_phi0.02\">(q = 0.13)</a> depend on the wall kick; "
               "<a href=\"#q_twopoint\">q_twopoint</a> on h. The presets use the one reading named at the top "
               "(<a href=\"#one-reading\">one reading</a>) from a start without rotation, and h = 9.4 for two-point "
               "heating. Regenerate with <code>scripts/readings_q.sh all</code> (q per kick; the re-heating "
               "readings' q per contact is the <code>q_per_contact</code> column of the same tables).</p>\n");
    snprintf(path, sizeof path, "%s/wall_readings_q_zero_summary.tsv", dir);
    readings_table(f, path, "Wall kick, start without rotation (init_angular_momentum = zero: the presets')", "wall_kick");
    snprintf(path, sizeof path, "%s/wall_readings_q_small_summary.tsv", dir);
    readings_table(f, path, "Wall kick, small start (init_temperature = 1e-3: the paper's)", "wall_kick");
    snprintf(path, sizeof path, "%s/wall_readings_q_summary.tsv", dir);
    readings_table(f, path, "Wall kick, start with its random rotation (init_temperature = 1; the vector readings "
                            "have no steady state)", "wall_kick");
    snprintf(path, sizeof path, "%s/two_point_q_h_summary.tsv", dir);
    readings_table(f, path, "Two-point heating: q against h (N = 350, φ = 0.02, η = 0.4)", "h");
}

/* Cause "clustered" holds only where our classifier (analysis.json cluster.clustered and
 * cluster.class) finds the row's point clustered in a majority of its finished replicas;
 * out says what it found. */
static int clustered_check(rp_context *ctx, const rp_statement *x, char *out, size_t len)
{
    rp_figure *fig = find_figure(ctx, x->figure);
    source_ref ref;
    rp_group *g;
    snprintf(out, len, "no runs to check");
    if (!fig || parse_source(x->source, &ref) || !(g = rp_find_group(fig, ref.group))) return 0;
    int runs[RP_MAX_GROUP_RUNS];
    int n = rp_select(ctx, g, ref.selector, runs, RP_MAX_GROUP_RUNS), yes = 0, done = 0;
    char classes[256] = "";
    for (int i = 0; i < n; ++i) {
        const rp_run *r = &ctx->runs[runs[i]];
        if (r->state != RP_DONE) continue;
        ++done;
        yes += cJSON_IsTrue(rp_json_path(r->analysis, "cluster.clustered"));
        const cJSON *c = rp_json_path(r->analysis, "cluster.class");
        if (cJSON_IsString(c) && !strstr(classes, c->valuestring) && strlen(classes) + strlen(c->valuestring) + 3 < sizeof classes)
            snprintf(classes + strlen(classes), sizeof classes - strlen(classes), "%s%s", classes[0] ? ", " : "",
                     c->valuestring);
    }
    if (!done) return 0;
    snprintf(out, len, "our classifier: %d of %d replicas clustered (cluster.class: %s)", yes, done,
             classes[0] ? classes : "none");
    return 2 * yes > done;
}

double rp_window_local_exponent(const char *dir, const char *object, double lo, double hi)
{
    char path[RP_PATH + 96];
    snprintf(path, sizeof path, "%s/%slocal_exponent.tsv", dir, object);
    char *text = rp_read_text(path);
    if (!text) return NAN;
    double sum = 0.0;
    int n = 0;
    for (char *save = NULL, *l = strtok_r(text, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        if (l[0] == '#') continue;
        double v[7];
        char *p = l;
        int k = 0;
        for (; k < 7; ++k) {
            char *end;
            v[k] = strtod(p, &end);
            if (end == p) break;
            p = end;
        }
        if (k == 7 && v[0] >= lo && v[0] <= hi && isfinite(v[6])) {
            sum += v[6];
            ++n;
        }
    }
    free(text);
    return n ? sum / n : NAN;
}

/* Check "local_exponent:LO-HI" (column 13): the cause holds only where the row's own runs'
 * mean local exponent over LO <= u <= HI (of the ring its source names, else the whole
 * box), mean over replicas +- its s.e., agrees with the paper's value under the table's
 * rule (2 sqrt(se^2 + paper_unc^2)). It is a diagnostic of the estimator's bias, the same
 * window for every row that carries it, never our value. out says what it found. */
static int local_exponent_check(rp_context *ctx, const rp_statement *x, char *out, size_t len)
{
    rp_figure *fig = find_figure(ctx, x->figure);
    source_ref ref;
    rp_group *g;
    double lo, hi;
    snprintf(out, len, "no runs to check");
    if (sscanf(x->check, "local_exponent:%lf-%lf", &lo, &hi) != 2 || !(lo < hi)) {
        snprintf(out, len, "unknown check '%s'", x->check);
        return 0;
    }
    if (!fig || parse_source(x->source, &ref) || !(g = rp_find_group(fig, ref.group))) return 0;
    char object[32] = "";
    int ring;
    if (sscanf(ref.path, "rings.%d.", &ring) == 1) snprintf(object, sizeof object, "ring%d_", ring);
    int runs[RP_MAX_GROUP_RUNS];
    int n = rp_select(ctx, g, ref.selector, runs, RP_MAX_GROUP_RUNS), m = 0;
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < n; ++i) {
        const rp_run *r = &ctx->runs[runs[i]];
        if (r->state != RP_DONE) continue;
        double v = rp_window_local_exponent(r->dir, object, lo, hi);
        if (!isfinite(v)) continue;
        sum += v;
        sum2 += v * v;
        ++m;
    }
    if (!m) return 0;
    double mean = sum / m, se = m > 1 ? sqrt(fmax(0.0, (sum2 - m * mean * mean) / (m - 1)) / m) : 0.0;
    double paper = strtod(x->paper, NULL), tol = 2.0 * sqrt(se * se + x->paper_unc * x->paper_unc);
    int holds = fabs(mean - paper) <= tol;
    snprintf(out, len, "diagnostic (not our value): the mean local exponent over u = %g-%g is %.3g ± %.2g over %d "
             "replicas against the paper's %s, %s the reading (2 σ = %.2g)", lo, hi, mean, se, m, x->paper,
             holds ? "within" : "outside", tol);
    return holds;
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
        statement_result res;
        evaluate(ctx, x->figure, x->paper, x->paper_unc, x->kind, x->source, x->note, &res);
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
            int holds = clustered_check(ctx, x, found, sizeof found);
            if (!holds) snprintf(why, sizeof why, "cause 'clustered', but %s", found);
            else snprintf(detail + strlen(detail), sizeof detail - strlen(detail), "; %s", found);
        } else if (x->cls == RP_EXPLAINED && x->check[0]) {
            char found[320];
            int holds = local_exponent_check(ctx, x, found, sizeof found);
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
        html_text(f, x->statement);
        fprintf(f, "</td><td>");
        html_text(f, x->paper);
        if (x->paper_unc > 0 && strcmp(x->kind, "verdict") && strcmp(x->kind, "transition"))
            fprintf(f, " ± %g", x->paper_unc);
        fprintf(f, "</td><td>");
        html_text(f, x->ours);
        fprintf(f, "</td><td><small>");
        html_text(f, x->method);
        fprintf(f, "</small></td><td class=%s>", x->cls == RP_AGREES ? "ok" : x->cls == RP_EXPLAINED ? "expl"
                                                 : x->cls == RP_UNEXPLAINED ? "bad" : "na");
        html_text(f, x->verdict);
        if (x->cls == RP_EXPLAINED && x->evidence[0]) {
            fprintf(f, " <a href=\"");
            html_text(f, x->evidence);
            fprintf(f, "\">evidence</a>");
        }
        if (x->cls == RP_EXPLAINED && x->command[0]) { /* the evidence, reproducible */
            fprintf(f, "<br><small>reproduce the evidence: <code>");
            html_text(f, x->command);
            fprintf(f, "</code></small>");
        }
        if (x->note[0] && strcmp(x->kind, "none")) {
            fprintf(f, "<br><small>");
            html_text(f, x->note);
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
    collapse_section(ctx, f);
    n6r_section(ctx, f);
    readings_section(ctx, f);
    rp_sensitivity_section(ctx, f);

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
        if (fig->rendered_png[0]) /* the disks to scale, drawn as `grains movie` draws a frame */
            fprintf(f, "<a href=\"../figures/%s/%s\"><img src=\"../figures/%s/%s\" width=440 alt=\"%s: the disks "
                       "to scale\"></a>\n", fig->name, fig->rendered_png, fig->name, fig->rendered_png, fig->name);
        fprintf(f, "<figcaption><p><b>");
        html_text(f, fig->title);
        fprintf(f, ".</b> ");
        html_text(f, fig->caption);
        if (fig->replica_note[0]) { /* how the curves and error bars use the replicas (plot.c) */
            fprintf(f, " <i>");
            html_text(f, fig->replica_note);
            fprintf(f, "</i>");
        }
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
    int lost = rp_out_close(&values) != 0;
    lost |= rp_out_close(&html) != 0;
    if (lost) {
        snprintf(err, errlen, "cannot write the report in %s", dir);
        return 1;
    }
    return 0;
}
