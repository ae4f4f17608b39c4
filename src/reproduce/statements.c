/* The paper's statements (presets/paper_values.tsv) evaluated on the runs: a source's
 * value over a point's replicas, the statement's verdict by its kind, the verdict class
 * from the cause column, and the checks that a cause holds (docs/reproduce.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/run.h"
#include "grains/theory.h"
#include "reproduce_internal.h"

rp_figure *rp_find_figure(rp_context *ctx, const char *name)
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

void rp_evaluate_statement(rp_context *ctx, const char *figure, const char *paper, double paper_unc, const char *kind,
                     const char *source, const char *note, rp_statement_result *res)
{
    res->agrees = -1;
    res->z = NAN;
    res->method[0] = '\0';
    snprintf(res->ours, sizeof res->ours, "—");
    if (!strcmp(kind, "none")) {
        snprintf(res->verdict, sizeof res->verdict, "not evaluated: %s", note);
        return;
    }
    rp_figure *fig = rp_find_figure(ctx, figure);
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

int rp_check_table_rows(const char *path, const char *text, rp_row_check row, void *arg, char *err, size_t errlen)
{
    int rows = 0, lineno = 0;
    for (const char *p = text; *p;) {
        size_t len = strcspn(p, "\n");
        ++lineno;
        if (len && p[0] != '#') {
            char line[4096], why[512];
            if (len >= sizeof line) {
                snprintf(err, errlen, "%s:%d: line longer than %zu bytes", path, lineno, sizeof line - 1);
                return -1;
            }
            memcpy(line, p, len);
            line[len] = '\0';
            if (row(line, arg, why, sizeof why)) {
                snprintf(err, errlen, "%s:%d: %s", path, lineno, why);
                return -1;
            }
            if (++rows > RP_MAX_STATEMENTS) {
                snprintf(err, errlen, "%s: more than %d statements", path, RP_MAX_STATEMENTS);
                return -1;
            }
        }
        p += len;
        if (*p == '\n') ++p;
    }
    return 0;
}

/* a row of paper_values.tsv the report can evaluate (arg: a scratch rp_statement) */
static int paper_row_ok(char *line, void *arg, char *why, size_t whylen)
{
    rp_statement *st = arg;
    if (rp_parse_statement(line, st)) {
        snprintf(why, whylen, "fewer than 7 tab-separated fields (id, figure, statement, paper, uncertainty, kind, "
                 "source)");
        return -1;
    }
    if (st->check[0] && !check_is_known(st->check)) {
        snprintf(why, whylen, "unknown check '%s' (column 13: local_exponent:LO-HI)", st->check);
        return -1;
    }
    return 0;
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
    int rc = rp_check_table_rows(path, text, paper_row_ok, st, err, errlen);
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

/* Cause "clustered" holds only where our classifier (analysis.json cluster.clustered and
 * cluster.class) finds the row's point clustered in a majority of its finished replicas;
 * out says what it found. */
int rp_clustered_check(rp_context *ctx, const rp_statement *x, char *out, size_t len)
{
    rp_figure *fig = rp_find_figure(ctx, x->figure);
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
int rp_local_exponent_check(rp_context *ctx, const rp_statement *x, char *out, size_t len)
{
    rp_figure *fig = rp_find_figure(ctx, x->figure);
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
