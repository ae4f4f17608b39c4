/* The report's sections beside the statements table: the collapse at equal N phi, each
 * figure's run statistics, the mean N_6r of hard disks, and q under the wall readings. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/run.h"
#include "grains/theory.h"
#include "reproduce_internal.h"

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

void rp_collapse_section(rp_context *ctx, FILE *f)
{
    rp_figure *fig = rp_find_figure(ctx, "collapse");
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

void rp_figure_statistics(rp_context *ctx, const rp_figure *fig, FILE *f)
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
        rp_html_text(f, desc);
        fprintf(f, ". Statistics: %.0f samples, %.3g velocity components in the histograms, %.0f s of simulation.",
                samples, values, seconds);
        for (int i = 0; i < g->nruns; ++i) {
            const rp_run *r = &ctx->runs[g->runs[i]];
            if (r->state == RP_DONE) continue;
            fprintf(f, " <span class=bad>Failed run %s: ", r->hash);
            rp_html_text(f, r->error);
            fprintf(f, "</span>");
        }
        fprintf(f, "</li>\n");
    }
}

/* The paper's mean N_6r = 3.6 at phi = 0.1 is 36 phi, the count of ideal points within
 * 6 radii; hard disks give rp_n6r_hard_disks(phi). Set beside ours (densityhist). */
void rp_n6r_section(rp_context *ctx, FILE *f)
{
    rp_figure *fig = rp_find_figure(ctx, "densityhist");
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
        rp_html_text(f, path);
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
    rp_html_text(f, path);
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
        rp_html_text(f, rows[r]);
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
void rp_readings_section(rp_context *ctx, FILE *f)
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
